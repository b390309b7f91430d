"""``parafill envelope CASE --vary velocity=A:B:N [--vary flight_path_angle=...]
[--vary mass=...] [--margin M] [--json] [--plot DIR]``: the minimum deployment height
over a grid (:mod:`parafill.many.envelope`). Thin: read, run, print."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console

from ..io import read_case
from .batch import MethodOption, PlotOption, check_plot_dir
from .output import fmt, print_json, user_text


def envelope_cmd(
    case_file: Annotated[Path, typer.Argument(help="Case file (TOML).")],
    vary: Annotated[list[str], typer.Option(
        "--vary", help="velocity, flight_path_angle or mass as name=start:stop:count "
        "(repeatable), e.g. velocity=40:120:9; for a case that starts at release, the "
        "release's speed and angle.")],
    margin: Annotated[float, typer.Option(
        "--margin", help="Height added to every point [m], >= 0.")] = 0.0,
    json_out: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    plot: PlotOption = None,
    method: MethodOption = None,
) -> None:
    """Minimum deployment height (start of the case to steady descent) over a grid."""
    from ..many.envelope import run_envelope
    from ..many.sweep import parse_vary
    from ..plotting.many import plot_envelope

    varies = [parse_vary(v) for v in vary]
    check_plot_dir(plot)
    result = run_envelope(read_case(case_file), varies, margin, method)
    if json_out:
        print_json(result.to_dict())
    else:
        print_envelope(result, Console())
    if plot is not None:
        Console(stderr=True).print(str(plot_envelope(result, plot)))


def print_envelope(result: Any, console: Console) -> None:
    """The rows as a rich table, then the rule and the margin."""
    from rich.table import Table

    from ..governing import RULE


    table = Table(title=f"Minimum deployment height (from {result.starts_at.replace('_', ' ')}"
                  " to steady descent)", title_justify="left")
    for col in ("v [m/s]", "angle [deg]", "mass [kg]", "height [m]", "method", "note"):
        table.add_column(col, justify="left" if col in ("method", "note") else "right")
    for row in result.rows:
        height = row.get("minimum_deployment_height_m")
        table.add_row(fmt(row["velocity_m_s"]), fmt(row["flight_path_angle_deg"]),
                      fmt(row["mass_kg"]), "-" if height is None else fmt(height, 4),
                      row.get("method") or "-", user_text(row.get("error", "")))
    console.print(table)
    console.print(f"method: {RULE}; margin {result.margin_m:g} m", highlight=False)


def register(app: typer.Typer) -> None:
    """Add this module's command to ``app``."""
    app.command("envelope")(envelope_cmd)
