"""``parafill validate [--json] [--plot DIR]``: every method against published openings.

Presentation only: :func:`parafill.openings.validate` does the work. The
table gives predicted over measured fill time and peak force for every opening and
method; a second table the median and worst ratio per method.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from ..errors import InputError
from ..io.atomic import atomic_path
from .core import UnitsOption, check_units
from .output import convert, fmt, print_json

if TYPE_CHECKING:
    import pandas as pd

#: Name of the figure ``--plot DIR`` writes.
FIGURE_NAME = "validation.png"


def _num(value: Any) -> float | None:
    return None if value is None else float(value)


def validate_dict(table: pd.DataFrame) -> dict[str, Any]:
    """The JSON object: "rows" (one per opening and method, the columns of
    :data:`parafill.openings.COLUMNS`), "summary" (per method and quantity:
    n, median_ratio, worst_ratio, worst_opening), "openings" (every entry with each
    value's citation, status and note, and its assumed_inputs) and "sources"."""
    from .. import openings as op

    rows = []
    for rec in table.to_dict(orient="records"):
        rows.append({str(k): (_num(v) if str(k).endswith(("_s", "_N", "_ratio")) else v)
                     for k, v in rec.items()})
    return {
        "rows": rows,
        "summary": op.summary(table),
        "openings": {o.key: {**o.to_dict(), "assumed_inputs": list(o.assumed_inputs())}
                     for o in op.all_openings()},
        "sources": op.sources(),
    }


def _cell(value: Any, digits: int = 4, unit: str = "", system: str = "si") -> str:
    return "-" if value is None else fmt(convert(float(value), unit, system)[0], digits)


def results_table(table: pd.DataFrame, system: str = "si") -> Table:
    """One row per opening and method that ran: predicted, measured, ratio (forces in
    lbf with ``system`` 'us'; ratios are the same in any units)."""
    out = Table(title="Predicted against measured, by opening and method", title_justify="left")
    force = convert(1.0, "N", system)[1]
    for heading in ("opening", "method", "t_f pred\n[s]", "t_f meas\n[s]", "t_f\nratio",
                    f"F pred\n[{force}]", f"F meas\n[{force}]", "F\nratio"):
        out.add_column(escape(heading), justify="left" if heading in ("opening", "method")
                       else "right", no_wrap=heading in ("opening", "method"))
    for rec in table[table["status"] == "run"].to_dict(orient="records"):
        given = rec["fill_time_is_prediction"] is False
        name = rec["opening"] + (" (unverified)" if rec.get("verified") is False else "")
        out.add_row(name, rec["method"], _cell(rec["predicted_fill_time_s"]),
                    _cell(rec["measured_fill_time_s"]),
                    "given" if given else _cell(rec["fill_time_ratio"], 3),
                    _cell(rec["predicted_peak_force_N"], unit="N", system=system),
                    _cell(rec["measured_peak_force_N"], unit="N", system=system),
                    _cell(rec["peak_force_ratio"], 3))
    return out


def summary_table(summary: dict[str, dict[str, dict[str, Any]]]) -> Table:
    """Per method: number of comparisons, median and worst ratio, for t_f and F."""
    out = Table(title="Per method: predicted/measured", title_justify="left")
    for heading in ("method", "t_f n", "t_f median", "t_f worst", "F n", "F median",
                    "F worst", "F worst on"):
        out.add_column(heading, justify="left" if heading in ("method", "F worst on")
                       else "right")
    for method, entry in summary.items():
        t, f = entry["fill_time"], entry["peak_force"]
        out.add_row(method, str(t["n"]), _cell(t["median_ratio"], 3),
                    _cell(t["worst_ratio"], 3), str(f["n"]), _cell(f["median_ratio"], 3),
                    _cell(f["worst_ratio"], 3), f["worst_opening"] or "-")
    return out


def print_validation(table: pd.DataFrame, console: Console, system: str = "si") -> None:
    """Both tables, the methods that did not run, the assumed inputs, the sources."""
    from .. import openings as op

    console.print(results_table(table, system))
    console.print(summary_table(op.summary(table)))
    for rec in table[table["status"] != "run"].to_dict(orient="records"):
        why = f": {rec['note']}" if rec["note"] else ""
        console.print(f"[dim]{rec['opening']} / {rec['method']} {rec['status']}"
                      f"{escape(why)}[/dim]")
    for o in op.all_openings():
        if o.unverified:
            console.print(f"[red]{o.key}: UNVERIFIED (shown, left out of the per-method "
                          f"statistics): {escape(o.unverified)}[/red]")
        if o.seed_model_basis:
            console.print(f"[yellow]{o.key}: seed-model basis (a circular canopy without "
                          f"a vent) {escape(o.seed_model_basis)}[/yellow]")
        if o.assumed_inputs():
            console.print(f"[yellow]{o.key}: assumed inputs: "
                          f"{', '.join(o.assumed_inputs())}[/yellow]")
    console.print("[dim]Every input and output with its citation and status: "
                  "src/parafill/catalogue/openings.toml, docs/validation.md.[/dim]")
    for key, text in op.sources().items():
        console.print(f"[dim]{key}: {escape(text)}[/dim]")


def _plot_dir(plot_dir: Path) -> Path:
    """The directory, created if needed; InputError when it cannot be."""
    if plot_dir.exists() and not plot_dir.is_dir():
        raise InputError("--plot", str(plot_dir), "must be a directory, not a file")
    from ..io.atomic import make_directory

    make_directory(plot_dir, "--plot")
    if not os.access(plot_dir, os.W_OK):
        raise InputError("--plot", str(plot_dir), "is not writable")
    return plot_dir


def write_figure(table: pd.DataFrame, plot_dir: Path) -> Path:
    """validation.png in ``plot_dir``, complete or absent (parafill.io.atomic: a temp
    file beside it, then os.replace)."""
    from ..plotting import validation as figures

    target = _plot_dir(plot_dir) / FIGURE_NAME
    fig = figures.plot_validation(table)
    with atomic_path(target, field="--plot") as tmp:
        fig.savefig(tmp, format="png", dpi=120)
    return target


def validate_cmd(
    json_out: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    plot_dir: Annotated[Path | None, typer.Option(
        "--plot", help="Directory for the predicted-against-measured figure (validation.png)."
    )] = None,
    units: UnitsOption = "si",
) -> None:
    """Every applicable method against published measured openings: predicted/measured."""
    from ..openings import validate

    check_units(units)
    table = validate()
    path = write_figure(table, plot_dir) if plot_dir is not None else None
    if json_out:
        print_json(validate_dict(table))
    else:
        print_validation(table, Console(), units)
        if path is not None:
            print(path)


def register(app: typer.Typer) -> None:
    """Add this module's command to ``app``."""
    app.command("validate")(validate_cmd)
