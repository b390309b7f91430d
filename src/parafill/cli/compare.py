"""``parafill compare`` (``parafill canopies`` lives in :mod:`parafill.cli.core`).

- ``parafill compare CASE.toml [--json] [--plot DIR] [--units si|us]``: every
  applicable method on one case, one row each (fill time, fill distance, peak force,
  shock factor), with the altitude lost to steady descent below it where a method
  gives it; flagged where the method warns that the case is outside what it assumes or its
  registry record flags the result; the methods not run and why;
  overlays of force and velocity histories. The methods and their titles come from
  the registry (:mod:`parafill.methods`).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from ..errors import InputError
from ..io import read_case
from ..labels import label_and_unit
from ..methods import REGISTRY
from .core import with_design_load
from .output import convert, fmt, print_json

if TYPE_CHECKING:
    from ..pipeline import Prediction

#: The compared result keys; each column's heading and SI unit are its result field's
#: (:func:`headings`, :mod:`parafill.labels`).
COMPARED: tuple[str, ...] = ("fill_time_s", "fill_distance_m", "peak_force_N",
                             "opening_shock_factor")


def headings() -> tuple[tuple[str, str, str], ...]:
    """(JSON key, column heading, SI unit) of each compared key, the heading and unit
    read from the result fields' metadata (:class:`~parafill.quantities.Quantity`)."""
    out = []
    for key in COMPARED:
        heading, unit = label_and_unit(key)
        out.append((key, heading, unit))
    return tuple(out)


# ------------------------------------------------------------------ compare

def not_applicable(pred: Prediction) -> dict[str, str]:
    """Methods the case lacks inputs for, with what exactly it lacks."""
    return dict(pred.not_applicable)


def compare_dict(pred: Prediction) -> dict[str, Any]:
    """The JSON object: "case", one object per method run, "skipped" (every method not
    run, with why), "not_applicable" (those the case lacks inputs for), "design_load"
    (parafill.design) where a method that ran gives a peak force."""
    data = with_design_load(pred)
    na = not_applicable(pred)
    if na:
        data["not_applicable"] = na
    return data


def compare_table(pred: Prediction, system: str = "si") -> tuple[Table, list[str]]:
    """One row per method run; flagged rows point to notes (their warnings and flags)."""
    table = Table(title=escape(f"{pred.case.name}: methods compared"), title_justify="left")
    table.add_column("method", no_wrap=True)
    columns = headings()
    units = [convert(1.0, unit, system)[1] for _, _, unit in columns]
    for (_, heading, _), unit in zip(columns, units, strict=True):
        table.add_column(escape(f"{heading}\n[{unit}]"), justify="right")
    table.add_column("flag")
    notes: list[str] = []
    for key, result in pred.results.items():
        values = result.to_dict()
        cells = []
        for field, _, unit in columns:
            value = values.get(field, getattr(result, field, None))
            cells.append("-" if value is None else fmt(convert(float(value), unit, system)[0]))
        marks = []
        for message in getattr(result, "warnings", ()):
            notes.append(f"[{len(notes) + 1}] {key}: {message}")
            marks.append(f"[{len(notes)}]")
        flag = escape("warn " + " ".join(marks)) if marks else "ok"
        table.add_row(key, *cells, flag)
    _design_row(table, pred, system)
    return table, notes


def _design_row(table: Table, pred: Prediction, system: str) -> None:
    """The design load as the table's last row: the load in the peak-force column,
    the method and factor in the flag column (the rule: docs/design-load.md)."""
    from ..design import design_load, gives_a_load

    if not gives_a_load(pred):
        return
    load = design_load(pred, uncertainty=False)
    cells = ["-"] * len(COMPARED)
    if load.design_load_N is not None:
        cells[COMPARED.index("peak_force_N")] = fmt(convert(load.design_load_N, "N", system)[0])
    why = f"{load.safety_factor:g} x {load.method}" if load.method else "none"
    table.add_row("design load", *cells, escape(why), style="bold")


def descent_lines(pred: Prediction, system: str = "si") -> list[str]:
    """One line per method that gives the altitude lost from line stretch to steady
    descent (outside the table, which stays 80 columns wide)."""
    out = []
    for key, result in pred.results.items():
        loss = getattr(result, "altitude_loss_m", None)
        if loss is None:
            continue
        value, unit = convert(float(loss), "m", system)
        line = f"{key}: altitude lost from line stretch to steady descent {fmt(value)} {unit}"
        when = getattr(result, "time_to_steady_descent_s", None)
        out.append(line + (f" in {fmt(float(when))} s" if when is not None else ""))
    return out


def print_compare(pred: Prediction, console: Console, system: str = "si") -> None:
    """The comparison table, its notes, the methods not run, the catalogue's values."""
    table, notes = compare_table(pred, system)
    console.print(table)
    for key in pred.results:
        title = REGISTRY[key].title if key in REGISTRY else key
        console.print(f"[dim]{key}: {escape(title)}[/dim]")
    for line in descent_lines(pred, system):
        console.print(escape(line))
    for note in notes:
        console.print(f"[yellow]{escape(note)}[/yellow]")
    for key, why in pred.failed.items():
        console.print(f"[dim]{key} failed: {escape(' '.join(why.split()))}[/dim]")
    for key, why in not_applicable(pred).items():
        console.print(f"[dim]{key} not applicable: {escape(why)}[/dim]")
    if pred.case.catalogue_supplied:
        console.print(escape(f"from the catalogue ({pred.case.canopy.type}): "
                             f"{', '.join(pred.case.catalogue_supplied)}"), style="dim")
    from ..design import design_dict, design_lines

    load = design_dict(pred)
    if load is not None:
        for line in design_lines(load):
            console.print(escape(line))


def write_overlays(pred: Prediction, out_dir: Path) -> list[Path]:
    """compare_force.png and compare_velocity.png: every method's history on one axes."""
    from ..plotting.methods import write_overlays as write

    return write(pred, out_dir)


def compare_cmd(
    case_file: Annotated[Path, typer.Argument(help="Case file (TOML).")],
    json_out: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    plot_dir: Annotated[Path | None, typer.Option(
        "--plot", help="Directory for force and velocity overlay PNGs.")] = None,
    units: Annotated[str, typer.Option("--units", help="Display units: si or us.")] = "si",
) -> None:
    """Every applicable method on one case: fill time, fill distance, peak force, shock factor."""
    from ..pipeline import predict

    if units not in ("si", "us"):
        raise InputError("--units", units, "must be 'si' or 'us'")
    pred = predict(read_case(case_file))
    if json_out:
        print_json(compare_dict(pred))
    else:
        print_compare(pred, Console(), units)
    if plot_dir is not None:
        paths = write_overlays(pred, plot_dir)
        if not json_out:  # keep stdout one JSON object under --json
            for path in paths:
                print(path)


def register(app: typer.Typer) -> None:
    """Add this module's commands to ``app``."""
    app.command("compare")(compare_cmd)
