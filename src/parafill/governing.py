"""Which method's result governs a design: the design-load rule, for the design load,
the envelope, the staged sequence and the sensitivity analysis.

The rule (:data:`RULE`, stated in :mod:`parafill.design` and docs/design-load.md:
two_body where it runs, else the largest opening load of the methods whose peak is an
opening load, passing over a peak the method's own check rules out) is written here
once, on one case's results (:func:`candidates`, :func:`pick`) and on the batch's
columns (:func:`design_columns`), and read from the method records only, so the model
chain (a staged recovery's governing method) uses it below the design load, which adds
the spread against the published openings. :func:`governing_method` and
:func:`governing_rows` adapt it to the two shapes its callers hold: a one-case
:class:`parafill.pipeline.Prediction` and a batch table.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .methods import REGISTRY

if TYPE_CHECKING:
    import pandas as pd

    from .pipeline import Prediction

#: The rule's name, printed with every design load.
RULE = "two_body where it runs, else the largest opening load"


def preferred() -> tuple[str, ...]:
    """Methods picked before the largest peak, in registry order, where they ran (a
    record with ``design_first``: the two-body method)."""
    return tuple(m.name for m in REGISTRY.values() if m.design_first)


#: The safety factor when the case gives none. parafill's assumption, not a published
#: default: no published factor for this use was found (docs/design-load.md, "Safety
#: factor"); 2.0 is the value of the two-body method's interface example.
DEFAULT_SAFETY_FACTOR: float = 2.0

#: The batch's design-load columns.
COLUMNS = ("design_load.method", "design_load.peak_force_N", "design_load.design_load_N")


#: The result key the rule compares.
KEY = "peak_force_N"


def is_candidate(method: str) -> bool:
    """Whether ``method``'s peak force may be a design load (its record's
    ``opening_load``; an unregistered name is not)."""
    record = REGISTRY.get(method)
    return record is not None and record.opening_load


def _one_row(results: Mapping[str, Any]) -> dict[str, NDArray[Any]]:
    """One case's results as the one-row "<method>.<key>" columns the checks read."""
    out: dict[str, NDArray[Any]] = {}
    for name, result in results.items():
        for key, value in result.to_dict().items():
            if isinstance(value, int | float) and not isinstance(value, bool):
                out[f"{name}.{key}"] = np.array([float(value)])
    return out


def passed_over(results: Mapping[str, Any]) -> dict[str, str]:
    """method -> why the rule passes over its peak on this case (its record's
    ``design_check``), for the methods that ran and give a peak force."""
    columns = _one_row(results)
    out: dict[str, str] = {}
    for name in results:
        record = REGISTRY.get(name)
        if record is None or record.design_check is None:
            continue
        rows, why = record.design_check(1, columns)
        if bool(rows[0]):
            out[name] = why
    return out


def candidates(results: Mapping[str, Any]) -> dict[str, float]:
    """method -> peak force [N] of the results that give an opening load and that no
    design check passes over."""
    skip = passed_over(results)
    out: dict[str, float] = {}
    for name, result in results.items():
        peak = getattr(result, "peak_force_N", None)
        if (is_candidate(name) and name not in skip and peak is not None
                and math.isfinite(peak) and peak > 0):
            out[name] = float(peak)
    return out


def pick(peaks: Mapping[str, float]) -> str | None:
    """The rule: the first of :func:`preferred` among ``peaks``, else the largest."""
    for name in preferred():
        if name in peaks:
            return name
    return max(peaks, key=lambda k: peaks[k]) if peaks else None


def design_columns(results: Mapping[str, NDArray[Any]], methods: tuple[str, ...],
                   safety_factor: NDArray[np.float64]) -> dict[str, NDArray[Any]]:
    """The batch's :data:`COLUMNS` from its ``<method>.peak_force_N`` columns, by the
    same rule as :func:`parafill.design.design_load`, row by row (NaN/None where no method gave an
    opening load). safety_factor: the rows' ``design.safety_factor`` (NaN: the
    default)."""
    n = len(safety_factor)
    peaks = {m: np.asarray(results[f"{m}.peak_force_N"], dtype=float).copy()
             for m in methods if is_candidate(m) and f"{m}.peak_force_N" in results}
    for m, value in peaks.items():
        check = REGISTRY[m].design_check
        if check is not None:
            rows, _ = check(n, results)
            value[rows] = np.nan
    chosen = np.full(n, None, dtype=object)
    peak = np.full(n, np.nan)
    order = [m for m in preferred() if m in peaks]
    rest = [m for m in peaks if m not in order]
    for m in rest:  # the largest of the others ...
        value = peaks[m]
        better = np.isfinite(value) & (value > 0) & ~(value <= peak)
        chosen[better], peak[better] = m, value[better]
    for m in reversed(order):  # ... unless a preferred method ran on the row
        value = peaks[m]
        ran = np.isfinite(value) & (value > 0)
        chosen[ran], peak[ran] = m, value[ran]
    factor = np.where(np.isnan(safety_factor), DEFAULT_SAFETY_FACTOR, safety_factor)
    return {COLUMNS[0]: chosen, COLUMNS[1]: peak, COLUMNS[2]: factor * peak}




def governing_method(pred: Prediction) -> tuple[str | None, float | None]:
    """(the method the design-load rule picks on ``pred``, its peak force [N]); (None,
    None) when no method that ran gives an opening load."""
    peaks = candidates(pred.results)
    method = pick(peaks)
    return method, None if method is None else peaks[method]


def governing_rows(table: pd.DataFrame, methods: Sequence[str] | None = None
                   ) -> tuple[NDArray[np.float64], list[str | None]]:
    """The design-load rule on every row of a batch table (its ``<method>.peak_force_N``
    columns; ``methods``: the ones to consider, default every one with such a column):
    (the governing peak force [N] per row, NaN where no method gave an opening load;
    its method, None there)."""
    import pandas as pd  # on first use: the model chain imports this module

    results: dict[str, Any] = {str(c): table[c].to_numpy() for c in table.columns}
    present = [str(c).partition(".")[0] for c in table.columns
               if str(c).partition(".")[2] == KEY and not str(c).startswith("design_load.")]
    chosen = tuple(m for m in (methods if methods is not None else present) if m in present)
    for key, values in list(results.items()):
        if key.partition(".")[0] in chosen:
            results[key] = pd.to_numeric(pd.Series(values), errors="coerce").to_numpy(
                dtype=float) if key.endswith(KEY) else values
    columns = design_columns(results, chosen, np.full(len(table), np.nan))
    peak = np.asarray(columns[COLUMNS[1]], dtype=float)
    names = [None if m is None else str(m) for m in columns[COLUMNS[0]]]
    return peak, names
