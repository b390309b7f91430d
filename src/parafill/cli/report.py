"""``parafill report CASE.toml -o report.html``: the design report of one case."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..errors import InputError
from ..io import read_case
from ..io.atomic import check_output
from .core import UnitsOption, check_units


def report_cmd(
    case_file: Annotated[Path, typer.Argument(help="Case file (TOML).")],
    out: Annotated[Path, typer.Option(
        "-o", "--out", help="The HTML file to write (self-contained; prints to PDF).")],
    title: Annotated[str | None, typer.Option(
        "--title", help="Report title (default: the case's name).")] = None,
    envelope: Annotated[list[str] | None, typer.Option(
        "--envelope", help="Add the minimum deployment height chart over a grid, as "
        "parafill envelope's --vary: velocity, flight_path_angle or mass as "
        "name=start:stop:count (repeatable).")] = None,
    margin: Annotated[float, typer.Option(
        "--margin", help="The envelope's margin [m], >= 0.")] = 0.0,
    units: UnitsOption = "si",
) -> None:
    """One self-contained HTML report: inputs, every method side by side, figures, sources."""
    from ..pipeline import predict
    from ..report import ReportSection, write_report

    check_units(units)
    check_output(out, [case_file], "-o")  # before any work
    if out.suffix.lower() not in (".html", ".htm"):
        raise InputError("-o", str(out), "must end in .html (the report is one HTML file)")
    varies = None
    if envelope:
        from ..many.sweep import parse_vary

        varies = [parse_vary(v) for v in envelope]
    case = read_case(case_file)
    text = case_file.read_text(encoding="utf-8")
    pred = predict(case, strict=False)
    env = None
    if varies is not None:
        from ..many.envelope import run_envelope

        env = run_envelope(case, varies, margin)
    section = ReportSection(title=case.name, prediction=pred, source_text=text,
                            source_name=case_file.name, envelope=env)
    path = write_report(out, [section], title=title or f"{case.name}: parachute opening",
                        inputs=[case_file], units=units)
    print(path)


def register(app: typer.Typer) -> None:
    """Add ``report`` to ``app``."""
    app.command("report")(report_cmd)
