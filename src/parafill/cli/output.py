"""Printing results: rich tables and JSON. Presentation only."""

from __future__ import annotations

import json
import math
import unicodedata
from typing import Any

from rich.console import Console
from rich.markup import escape
from rich.table import Table

from ..io.units import US_UNITS as _US_UNITS
from ..io.units import display
from ..labels import label_and_unit, quantity, unit_of
from ..methods import REGISTRY, names


def plain(text: Any) -> str:
    """``text`` as a string with control characters (ESC, BEL, CR, ...) shown as
    ``\\xNN`` escapes, so that nothing a user wrote can drive the terminal."""
    return "".join(ch if ch in "\t\n" or unicodedata.category(ch) not in ("Cc", "Cf", "Cs")
                   else ascii(ch)[1:-1] for ch in str(text))


def user_text(text: Any) -> str:
    """``text`` safe to print through rich: control characters escaped, and rich
    markup brackets escaped (so "C-9 [reefed]" prints as written and "[/]" cannot
    break the line)."""
    return escape(plain(text))


def method_names() -> tuple[str, ...]:
    """The registered method names (:mod:`parafill.methods`)."""
    return tuple(names())


def method_help(what: str = "Method to run (repeatable; default: every one)") -> str:
    """Help text of a ``--method`` option, with the valid names."""
    return f"{what}. One of: {', '.join(method_names())}."


#: US customary display units of the SI units (converted with pint).
US_UNITS = _US_UNITS


def fmt(value: Any, digits: int = 5) -> str:
    if isinstance(value, float):
        if not math.isfinite(value):
            return str(value)
        return f"{value:.{digits}g}"
    return str(value)


def convert(value: float, unit: str, system: str) -> tuple[float, str]:
    """(value, unit) in the display system: 'si' as is, 'us' via pint
    (:func:`parafill.io.units.display`)."""
    return display(value, unit, system)


def method_table(title: str, values: dict[str, Any], system: str = "si") -> Table:
    """One row per scalar entry of ``values``, labelled and converted by its result
    field's quantity (:mod:`parafill.labels`)."""
    table = Table(title=title, title_justify="left", show_header=True)
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for key, value in values.items():
        if isinstance(value, list | dict):
            continue
        label, unit = label_and_unit(key)
        if isinstance(value, float):
            value, unit = convert(value, unit, system)
        table.add_row(user_text(label), user_text(fmt(value)), user_text(unit))
    return table


def stage_table(stages: list[dict[str, Any]], system: str = "si") -> Table:
    """One row per reefing stage (the last is the full canopy)."""
    keys = [k for k in stages[0] if any(isinstance(st.get(k), int | float) for st in stages)]
    table = Table(title="  stages", title_justify="left")
    table.add_column("stage", justify="right")
    for k in keys:
        unit = unit_of(k)
        _, shown = convert(1.0, unit, system)
        q = quantity(k)
        header = k if q is None else q.heading
        table.add_column(f"{header}\n{shown}" if shown else header, justify="right")
    for i, st in enumerate(stages, 1):
        row = [str(i)]
        for k in keys:
            unit = unit_of(k)
            value = st.get(k)
            row.append("-" if value is None else fmt(convert(float(value), unit, system)[0]))
        table.add_row(*row)
    return table


def _title(method: str) -> str:
    """The method's title from the registry (the key itself for an unknown one)."""
    if method == "release":
        return "Release to line stretch (free flight)"
    return REGISTRY[method].title if method in REGISTRY else method


def print_sequence(data: dict[str, Any], console: Console, system: str = "si") -> None:
    """A drogue-then-main sequence (parafill.staged): each stage's line stretch,
    governing method and peak force; the height lost over the sequence; its notes."""
    table = Table(title="Drogue, then main (the method entries below are the main's)",
                  title_justify="left")
    heads = (("time_s", "t", "s"), ("altitude_m", "altitude", "m"),
             ("velocity_m_s", "speed", "m/s"), ("flight_path_angle_deg", "angle", "deg"))
    table.add_column("stage")
    for _, head, unit in heads:
        table.add_column(f"{head}\n{convert(1.0, unit, system)[1]}", justify="right")
    table.add_column("method")
    table.add_column(f"peak force\n{convert(1.0, 'N', system)[1]}", justify="right")
    for st in data["stages"]:
        ls = st["line_stretch"]
        peak = st.get("peak_force_N")
        table.add_row(st["canopy"], *(fmt(convert(float(ls[k]), u, system)[0])
                                      for k, _, u in heads),
                      st.get("governing_method") or "-",
                      "-" if peak is None else fmt(convert(float(peak), "N", system)[0]))
    console.print(table)
    if data.get("height_lost_m") is not None:
        value, unit = convert(float(data["height_lost_m"]), "m", system)
        console.print(f"height lost, start to steady descent under the main: {fmt(value)} "
                      f"{unit} ({user_text(data['rule'])})", highlight=False)
    for note in data.get("notes", ()):
        console.print(f"[dim]{user_text(note)}[/dim]")


def print_prediction(pred_dict: dict[str, Any], console: Console, system: str = "si") -> None:
    case = pred_dict["case"]
    console.print(f"[bold]{user_text(case.get('name', 'case'))}[/bold]")
    for key, values in pred_dict.items():
        if key in ("case", "skipped", "warnings", "design_load"):
            continue
        if key == "sequence":
            print_sequence(values, console, system)
            continue
        console.print(method_table(user_text(_title(key)), values, system))
        stages = values.get("stages") if isinstance(values, dict) else None
        if stages:
            console.print(stage_table(stages, system))
    for key, messages in pred_dict.get("warnings", {}).items():
        for msg in messages:
            console.print(f"[yellow]warning ({user_text(key)}):[/yellow] {user_text(msg)}")
    for key, why in pred_dict.get("skipped", {}).items():
        console.print(f"[dim]{user_text(key)} not run: {user_text(why)}[/dim]")
    supplied = case.get("catalogue_supplied")
    if supplied:
        console.print(f"[dim]from the catalogue: {user_text(', '.join(supplied))}[/dim]")
    if "design_load" in pred_dict:
        print_design_load(pred_dict["design_load"], console, system)


def design_table(data: dict[str, Any], system: str = "si") -> Table:
    """The design load as a table: the method the rule picked, its peak, the safety
    factor, the design load, the rule."""
    rows: list[tuple[str, Any, str]] = [("method", data.get("method") or "none", "")]
    for label, key in (("its peak force", "peak_force_N"), ("safety factor", "safety_factor"),
                       ("design load", "design_load_N")):
        value, unit = data.get(key), "N" if key.endswith("_N") else "-"
        if isinstance(value, float) and unit == "N":
            value, unit = convert(value, unit, system)
        rows.append((label, "-" if value is None else value, unit))
    rows.append(("rule", data["rule"], ""))
    table = Table(title="Design load (docs/design-load.md)", title_justify="left")
    for heading in ("quantity", "value", "unit"):
        table.add_column(heading, justify="right" if heading == "value" else "left")
    for label, value, unit in rows:
        table.add_row(user_text(label), user_text(fmt(value)), user_text(unit))
    return table


def print_design_load(data: dict[str, Any], console: Console, system: str = "si") -> None:
    """The design load's table, then its uncertainty and notes
    (parafill.design.design_lines)."""
    from ..design import design_lines

    console.print(design_table(data, system))
    for line in design_lines(data)[1:]:
        console.print(user_text(line))


def print_json(data: Any) -> None:
    """One JSON object on stdout; a non-finite number (never expected) is null."""
    print(json.dumps(_finite(data), indent=2, default=_json_default, allow_nan=False))


def _finite(obj: Any) -> Any:
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_finite(v) for v in obj]
    return obj


def _json_default(obj: Any) -> Any:
    import numpy as np

    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.floating | np.integer):
        return obj.item()
    if isinstance(obj, tuple | set):
        return list(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")
