"""The landing spread of a Monte Carlo run: every sample's descent to the ground.

The batch solves the fills (in still air, as ``predict`` does); the wind acts on the
descent after the fill only (:mod:`parafill.height`), so it is applied here. For each
sample, the case with that sample's inputs (the batch's dispersed columns and the
dispersed wind, ``wind.speed`` and ``wind.direction``) is run through
:func:`parafill.pipeline.predict` with one method, the one the design-load rule picked
on that sample's row (the batch's ``design_load.method``, :mod:`parafill.design`), or
the one asked for (where neither gives a state to descend from, the first other method
that ran and does); its hand-off to the descent gives the landing:

- ``drift_m`` [m], the horizontal distance from line stretch to the landing point
  (to steady descent when the case has no ground), and the landing point itself,
  ``landing_x_m`` along the line-stretch flight direction and ``landing_y_m`` across
  it (anticlockwise seen from above);
- with a ground: ``time_to_ground_s`` [s], ``landing_speed_m_s`` [m/s] and
  ``landing_kinetic_energy_J`` [J].

The spread: the statistics of each (as every Monte Carlo output), the mean landing
point, and the radii about it that hold 50 % and 95 % of the landing points
(``r50_m``, ``r95_m``: percentiles of the distances from the mean point; r50 is the
circular error probable about the mean point).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from ..errors import ParafillError
from ..inputs import Case
from ..io.fields import LANDING_UNCERTAIN
from .stats import statistics

#: The per-sample landing columns (table column -> DescentResult key or landing point).
KEYS: tuple[str, ...] = ("drift_m", "landing_x_m", "landing_y_m", "time_to_ground_s",
                         "landing_speed_m_s", "landing_kinetic_energy_J")
#: Column prefix in the samples table.
PREFIX = "landing."


def wanted(case: Case) -> bool:
    """Whether a Monte Carlo run of ``case`` gives a landing spread: it has a ground
    (``deployment.ground_altitude``) or disperses the wind."""
    return case.deployment.ground_altitude is not None or any(
        p in case.uncertainty for p in LANDING_UNCERTAIN)


def landing_columns(case: Case, inputs: Mapping[str, NDArray[np.float64]],
                    methods: Sequence[Sequence[str]], ok: NDArray[np.bool_]
                    ) -> dict[str, NDArray[Any]]:
    """The landing columns of every sample: ``inputs`` (dotted path -> the samples'
    values), ``methods`` (per sample, the methods to try in order: the first whose
    fill ends with a state lands it), ``ok`` (the batch solved the sample). A sample
    that no method lands, or whose case or descent fails, gets NaN and why in
    ``landing.error``."""
    from ..pipeline import predict

    n = len(methods)
    out: dict[str, NDArray[Any]] = {PREFIX + k: np.full(n, np.nan) for k in KEYS}
    out[PREFIX + "method"] = np.full(n, None, dtype=object)
    out[PREFIX + "error"] = np.full(n, None, dtype=object)
    for i, tried in enumerate(methods):
        if not ok[i]:
            continue
        why = "no method that ran ends its fill with a state to descend from"
        for method in tried:
            try:
                point = case.with_changes(**{p: float(v[i]) for p, v in inputs.items()})
                descent = predict(point, [method], strict=True).descent.get(method)
            except ParafillError as exc:
                why = " ".join(str(exc).split())
                break
            if descent is None:
                continue
            out[PREFIX + "method"][i] = method
            values = descent.to_dict()
            for k in KEYS:
                v = values.get(k)
                if isinstance(v, int | float) and not isinstance(v, bool):
                    out[PREFIX + k][i] = float(v)
            break
        if out[PREFIX + "method"][i] is None:
            out[PREFIX + "error"][i] = why
    return out


def spread(table: pd.DataFrame) -> dict[str, Any]:
    """The landing statistics of a samples table (its ``landing.*`` columns): each key's
    statistics, the mean landing point and the radii about it holding 50 % and 95 %
    of the points; ``methods``: how many samples each method landed."""
    out: dict[str, Any] = {}
    for k in KEYS:
        col = PREFIX + k
        if col in table.columns:
            out[k] = statistics(pd.to_numeric(table[col], errors="coerce").to_numpy(float))
    if PREFIX + "landing_x_m" in table.columns and PREFIX + "landing_y_m" in table.columns:
        xa = pd.to_numeric(table[PREFIX + "landing_x_m"], errors="coerce").to_numpy(float)
        ya = pd.to_numeric(table[PREFIX + "landing_y_m"], errors="coerce").to_numpy(float)
        good = np.isfinite(xa) & np.isfinite(ya)
        if good.sum() >= 2:
            cx, cy = float(xa[good].mean()), float(ya[good].mean())
            r = np.hypot(xa[good] - cx, ya[good] - cy)
            out["mean_point_m"] = [cx, cy]
            out["r50_m"] = float(np.percentile(r, 50))
            out["r95_m"] = float(np.percentile(r, 95))
    methods = table.get(PREFIX + "method")
    if methods is not None:
        out["methods"] = {str(k): int(v) for k, v in methods.dropna().value_counts().items()}
    errors = table.get(PREFIX + "error")
    out["failed"] = 0 if errors is None else int(errors.notna().sum())
    return out
