"""Measured openings from published tests, and parafill's error against them.

The data live in ``catalogue/openings.toml`` (a data file, like ``canopies.toml``): one entry
per published opening, every input and every measured output an inline table
``{value, source, status, note}`` with status "measured", "derived" or "assumed"
(see the file's header and ``docs/validation.md``).

- :func:`all_openings` / :func:`lookup` give :class:`Opening` objects;
  :meth:`Opening.case` builds the parafill :class:`~parafill.inputs.Case`.
- :func:`validate` runs every registered method on every opening
  (``parafill.pipeline.predict(case, strict=False)``) and returns one row per
  opening and method with predicted over measured fill time and peak force.
- :func:`summary` reduces that table to the median and worst ratio per method.
- :func:`markdown` renders both as the tables of ``docs/validation.md``; the figure is
  :func:`parafill.plotting.validation.plot_validation`.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from typing import TYPE_CHECKING, Any

from .errors import InputError
from .io import case_from_dict, units
from .io.fields import FIELDS
from .io.units import split_quantity, to_si
from .methods import REGISTRY, check_names, get

if TYPE_CHECKING:
    import pandas as pd

    from .inputs import Case

__all__ = ["COLUMNS", "STATUSES", "Opening", "Value", "all_openings", "lookup", "markdown",
           "opening_keys", "peak_force_spread", "present", "problems", "sources", "summary",
           "validate"]

#: The only statuses a value may carry.
STATUSES = ("measured", "derived", "assumed")

#: The SI unit each measured output is converted to (anything else: SI base units).
_OUTPUT_UNITS = {"fill_time": "s", "peak_force": "N", "continuous_inflation_time": "s",
                 "inflation_start_delay": "s", "snatch_force": "N",
                 "line_stretch_time": "s", "full_inflation_time": "s",
                 "impulse_averaged_force": "N", "pulse_duration": "s"}

#: Columns of :func:`validate`'s table, in order.
COLUMNS = ("opening", "method", "status", "predicted_fill_time_s", "measured_fill_time_s",
           "fill_time_ratio", "fill_time_is_prediction", "predicted_peak_force_N",
           "measured_peak_force_N", "peak_force_ratio", "verified", "assumed_inputs", "note")

@dataclass(frozen=True)
class Value:
    """One cited value: ``value`` as written (number, unit string or text), its SI
    float ``si`` (None for text), ``source`` key, ``status`` and ``note``."""

    value: Any
    si: float | None
    source: str
    status: str
    note: str


@dataclass(frozen=True)
class Opening:
    """One published opening.

    key, name, test (what kind of test), regime (speed regime and its caveat);
    inputs: dotted case key -> :class:`Value`; measured: output name -> Value
    (``fill_time`` [s], ``peak_force`` [N], others as printed); conditions:
    printed test conditions that are not case keys; fill_time_given: the fill
    constant was derived from the measured fill time; unverified: why the entry's
    printed numbers are not verified ("" when they are; its rows are then left out of
    :func:`summary`); seed_model_basis: where the seed model's basis (a circular
    canopy without a vent) does not hold for this canopy.
    """

    key: str
    name: str
    test: str
    regime: str
    inputs: dict[str, Value]
    measured: dict[str, Value]
    conditions: dict[str, Value] = field(default_factory=dict)
    fill_time_given: bool = False
    unverified: str = ""
    seed_model_basis: str = ""

    def case(self) -> Case:
        """The parafill Case these inputs describe (catalogue keys filled from the type)."""
        data: dict[str, Any] = {"name": self.name}
        for path, val in self.inputs.items():
            section, _, name = path.partition(".")
            data.setdefault(section, {})[name] = val.value
        return case_from_dict(data)

    def measured_si(self, name: str) -> float | None:
        """A measured output in SI (fill_time in s, peak_force in N), or None."""
        val = self.measured.get(name)
        return None if val is None else val.si

    def assumed_inputs(self) -> tuple[str, ...]:
        """The input keys whose status is "assumed"."""
        return tuple(k for k, v in self.inputs.items() if v.status == "assumed")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: every value with its citation key, status and note."""
        def table(values: dict[str, Value]) -> dict[str, Any]:
            return {k: {"value": v.value, "si": v.si, "source": v.source, "status": v.status,
                        "note": v.note} for k, v in values.items()}

        return {"key": self.key, "name": self.name, "test": self.test, "regime": self.regime,
                "fill_time_given": self.fill_time_given, "unverified": self.unverified,
                "seed_model_basis": self.seed_model_basis, "inputs": table(self.inputs),
                "measured": table(self.measured), "conditions": table(self.conditions)}


@cache
def _raw() -> dict[str, Any]:
    data = resources.files("parafill.catalogue").joinpath("openings.toml")
    text = data.read_text(encoding="utf-8")
    return tomllib.loads(text)


def sources() -> dict[str, str]:
    """Citation key -> full citation text."""
    return dict(_raw()["sources"])


def _si(where: str, name: str, value: Any) -> float | None:
    """A number or unit string as an SI float (case keys in their case-file unit)."""
    if isinstance(value, bool) or (not isinstance(value, str | int | float)):
        raise InputError(where, value, "must be a number or a string with a unit")
    if isinstance(value, int | float):
        return float(value)

    if name in FIELDS:
        return to_si(FIELDS[name], value, where)
    try:
        number, unit = split_quantity(value, where)  # bounded before pint evaluates it
    except InputError:  # text, e.g. a canopy type
        return None
    try:
        q = units.registry().Quantity(number, unit or "dimensionless")
    except Exception:  # text, e.g. a canopy type
        return None
    target = _OUTPUT_UNITS.get(name)
    return float((q.to(target) if target else q.to_base_units()).magnitude)


def _value(where: str, name: str, raw: Any) -> Value:
    if not isinstance(raw, dict) or "value" not in raw:
        raise InputError(where, raw, "must be an inline table {value, source, status, note}")
    return Value(value=raw["value"], si=_si(where, name, raw["value"]),
                 source=str(raw.get("source", "")), status=str(raw.get("status", "")),
                 note=str(raw.get("note", "")))


def _entry(key: str, data: dict[str, Any]) -> Opening:
    def table(section: str) -> dict[str, Value]:
        return {name: _value(f"openings.{key}.{section}.{name}", name, raw)
                for name, raw in data.get(section, {}).items()}

    return Opening(key=key, name=str(data["name"]), test=str(data.get("test", "")),
                   regime=str(data.get("regime", "")), inputs=table("inputs"),
                   measured=table("measured"), conditions=table("conditions"),
                   fill_time_given=bool(data.get("fill_time_given", False)),
                   unverified=str(data.get("unverified", "")),
                   seed_model_basis=str(data.get("seed_model_basis", "")))


#: The tables of an entry whose values must each carry a citation and a status.
VALUE_TABLES = ("inputs", "measured", "conditions")


def problems(raw: dict[str, Any] | None = None) -> list[str]:
    """Every citation defect in the openings data (default: ``openings.toml``).

    A value with no source, a source not in [sources], a status not in
    :data:`STATUSES`, no note, or a non-number where a number belongs; an entry
    with no name, no inputs or no measured fill time and peak force. Empty when
    the data are sound.
    """
    data = _raw() if raw is None else raw
    refs = data.get("sources", {})
    found: list[str] = []
    for key, entry in data.get("openings", {}).items():
        if not entry.get("name"):
            found.append(f"{key}: no name")
        if not entry.get("inputs"):
            found.append(f"{key}: no inputs")
        if not {"fill_time", "peak_force"} & set(entry.get("measured", {})):
            found.append(f"{key}: neither a measured fill_time nor a peak_force")
        for section in VALUE_TABLES:
            for name, val in entry.get(section, {}).items():
                where = f"{key}.{section}.{name}"
                if not isinstance(val, dict) or "value" not in val:
                    found.append(f"{where}: not a {{value, source, status, note}} table")
                    continue
                if val.get("source") not in refs:
                    found.append(f"{where}: source {val.get('source')!r} not in [sources]")
                if val.get("status") not in STATUSES:
                    found.append(f"{where}: status {val.get('status')!r} not one of {STATUSES}")
                if not str(val.get("note", "")).strip():
                    found.append(f"{where}: no note (where printed, how derived, or why "
                                 "assumed)")
                if name != "canopy.type" and isinstance(val["value"], str):
                    try:
                        if _si(where, name, val["value"]) is None:
                            found.append(f"{where}: {val['value']!r} is not a quantity")
                    except InputError as exc:
                        found.append(f"{where}: {exc}")
    return found


@cache
def _openings() -> dict[str, Opening]:
    return {key: _entry(key, data) for key, data in _raw()["openings"].items()}


def opening_keys() -> tuple[str, ...]:
    """Every entry's key, in file order."""
    return tuple(_openings())


def all_openings() -> tuple[Opening, ...]:
    """Every entry, in file order."""
    return tuple(_openings().values())


def lookup(key: str) -> Opening:
    """The entry ``key``; InputError naming the valid keys when unknown."""
    table = _openings()
    if key not in table:
        raise InputError("opening", key, "unknown opening; valid: " + ", ".join(table))
    return table[key]


# ------------------------------------------------------------------ validation


def _ratio(predicted: float | None, measured: float | None) -> float | None:
    if predicted is None or measured is None or not math.isfinite(predicted) or measured <= 0:
        return None
    return float(predicted) / float(measured)


def _fill_time_is_prediction(opening: Opening, method: str, result: Any) -> bool:
    """False when this method's fill time was derived from the measured fill time: the
    entry's fill constant was (``fill_time_given``) and the method's record says this
    result's fill time comes from n (:attr:`parafill.methods.Method.fill_time_from_n`)."""
    return not (opening.fill_time_given and get(method).fill_time_from_n(result))


def _rows(opening: Opening, methods: tuple[str, ...] | None = None
          ) -> list[dict[str, Any]]:
    from .pipeline import predict

    names = check_names(methods)
    pred = predict(opening.case(), names, strict=False)
    t_meas = opening.measured_si("fill_time")
    f_meas = opening.measured_si("peak_force")
    assumed = ", ".join(opening.assumed_inputs())
    rows = []
    for method in names:
        row: dict[str, Any] = {c: None for c in COLUMNS}
        row.update(opening=opening.key, method=method, measured_fill_time_s=t_meas,
                   measured_peak_force_N=f_meas, assumed_inputs=assumed,
                   verified=not opening.unverified)
        res = pred.results.get(method)
        if res is None:
            failed = method in pred.failed
            why = pred.failed.get(method) or pred.not_applicable.get(method, "")
            row["status"] = "skipped" if failed else "not applicable"
            row["note"] = " ".join(why.split())
            rows.append(row)
            continue
        t_pred = getattr(res, "fill_time_s", None)
        f_pred = getattr(res, "peak_force_N", None)
        t_pred = None if t_pred is None else float(t_pred)
        f_pred = None if f_pred is None else float(f_pred)
        given = not _fill_time_is_prediction(opening, method, res)
        notes = list(getattr(res, "warnings", ()))
        if REGISTRY[method].seed_model_basis and opening.seed_model_basis:
            notes.insert(0, f"seed-model basis {opening.seed_model_basis}")
        row.update(status="run", predicted_fill_time_s=t_pred, predicted_peak_force_N=f_pred,
                   fill_time_is_prediction=not given,
                   fill_time_ratio=None if given else _ratio(t_pred, t_meas),
                   peak_force_ratio=_ratio(f_pred, f_meas), note="; ".join(notes))
        rows.append(row)
    return rows


def validate(openings: Iterable[Opening] | None = None,
             methods: Iterable[str] | None = None) -> pd.DataFrame:
    """Every registered method (or those of ``methods``) on every opening: one row per
    (opening, method).

    Columns (:data:`COLUMNS`): opening, method, status ("run"; "skipped": it
    raised, the note says why; "not applicable"), predicted_fill_time_s [s],
    measured_fill_time_s [s],
    fill_time_ratio [-] predicted/measured (None where either is missing or the
    fill time was given, not predicted), fill_time_is_prediction, predicted and
    measured peak force [N], peak_force_ratio [-], assumed_inputs (comma-separated
    keys), verified (False for an entry marked unverified), note (the method's
    warnings, or why it did not run; for the seed model first where its basis does not
    hold). Missing numbers are None, never NaN.
    """
    import pandas as pd

    names = None if methods is None else tuple(methods)
    rows = [row for op in (all_openings() if openings is None else openings)
            for row in _rows(op, names)]
    return pd.DataFrame(rows, columns=list(COLUMNS), dtype=object)


def present(x: Any) -> bool:
    """A usable number (not None, not NaN)."""
    return x is not None and isinstance(x, int | float) and math.isfinite(x)


def _worst(ratios: list[float]) -> float | None:
    """The ratio farthest from 1 on a log scale (a factor-2 miss either way ties)."""
    return max(ratios, key=lambda r: abs(math.log(r))) if ratios else None


def summary(table: pd.DataFrame) -> dict[str, dict[str, dict[str, Any]]]:
    """Per method: {"fill_time"|"peak_force": {"n", "median_ratio", "worst_ratio",
    "worst_opening"}}; ratios None where a method has no comparison. Rows of an
    unverified entry (``verified`` False) are left out."""
    import statistics

    out: dict[str, dict[str, dict[str, Any]]] = {}
    if "verified" in table:
        table = table[table["verified"] != False]  # noqa: E712 - None (old rows) counts
    for method in dict.fromkeys(table["method"]):
        sub = table[table["method"] == method]
        entry: dict[str, dict[str, Any]] = {}
        for quantity in ("fill_time", "peak_force"):
            pairs = [(r, o) for r, o in zip(sub[f"{quantity}_ratio"], sub["opening"],
                                             strict=True) if present(r)]
            ratios = [float(r) for r, _ in pairs]
            worst = _worst(ratios)
            entry[quantity] = {
                "n": len(ratios),
                "median_ratio": statistics.median(ratios) if ratios else None,
                "worst_ratio": worst,
                "worst_opening": next((o for r, o in pairs if r == worst), None),
            }
        out[str(method)] = entry
    return out


@cache
def peak_force_spread(method: str) -> dict[str, Any]:
    """``method``'s predicted/measured peak force over the published openings, as
    ``parafill validate`` computes it (:func:`validate` on that method alone, reduced by
    :func:`summary`; cached per process): {"n", "median_ratio", "worst_ratio",
    "worst_opening", "ratios": {opening: ratio}}, ratios [-] only where both forces
    exist, over the verified openings (as :func:`summary`). The design load's stated
    uncertainty (docs/design-load.md)."""
    table = validate(methods=(method,))
    if "verified" in table:
        table = table[table["verified"] != False]  # noqa: E712 - as summary()
    entry = dict(summary(table).get(method, {}).get("peak_force", {"n": 0}))
    entry["ratios"] = {str(o): float(r) for o, r in zip(
        table["opening"], table["peak_force_ratio"], strict=True) if present(r)}
    return entry


def _md(value: Any, digits: int = 4) -> str:
    return "-" if not present(value) else f"{float(value):.{digits}g}"


def markdown(table: pd.DataFrame) -> str:
    """The two tables of ``parafill validate`` as Markdown (docs/validation.md is made
    from this): predicted against measured per opening and method, then per method
    the number of comparisons, median and worst ratio."""
    lines = ["| opening | method | t_f pred [s] | t_f meas [s] | t_f ratio | F pred [N] "
             "| F meas [N] | F ratio |", "|---|---|---:|---:|---:|---:|---:|---:|"]
    for rec in table[table["status"] == "run"].to_dict(orient="records"):
        given = rec["fill_time_is_prediction"] is False
        name = rec["opening"] + (" (unverified)" if rec.get("verified") is False else "")
        lines.append(
            f"| {name} | {rec['method']} | {_md(rec['predicted_fill_time_s'])} "
            f"| {_md(rec['measured_fill_time_s'])} "
            f"| {'given' if given else _md(rec['fill_time_ratio'], 3)} "
            f"| {_md(rec['predicted_peak_force_N'])} | {_md(rec['measured_peak_force_N'])} "
            f"| {_md(rec['peak_force_ratio'], 3)} |")
    lines += ["", "| method | t_f n | t_f median | t_f worst | F n | F median | F worst "
              "| F worst on |", "|---|---:|---:|---:|---:|---:|---:|---|"]
    for method, entry in summary(table).items():
        t, f = entry["fill_time"], entry["peak_force"]
        lines.append(f"| {method} | {t['n']} | {_md(t['median_ratio'], 3)} "
                     f"| {_md(t['worst_ratio'], 3)} | {f['n']} | {_md(f['median_ratio'], 3)} "
                     f"| {_md(f['worst_ratio'], 3)} | {f['worst_opening'] or '-'} |")
    return "\n".join(lines) + "\n"
