"""The height lost and the landing of every method on every batch row (``parafill batch
--descent``, ``run_batch(..., descent=True)``): the numbers ``predict --json`` gives for
each row's case, at array speed.

Columns, per method whose result can give a height (its result type has a fill
distance or a trajectory: :func:`parafill.height.gives_height`):
``<method>.altitude_loss_m``, ``.time_to_steady_descent_s``,
``.steady_descent_rate_m_s``, ``.drift_m`` and, with a ground, ``.time_to_ground_s``,
``.landing_speed_m_s``, ``.landing_kinetic_energy_J``; then
``design_load.altitude_loss_m`` (the height lost by the method the design-load rule
picked on the row) and ``descent.error`` (why a row has no descent).

How each method's columns are computed (:func:`descent_columns`):

- the straight-path methods (the seed model, Knacke, Pflanz) leave their end-of-fill
  state in their array output (:data:`parafill.solve.descent_arrays.FILL_END_KEYS`);
  :func:`parafill.solve.descent_arrays.descend_many` flies every row's descent from
  it, in closed form or in the compiled kernel;
- drag-area growth gives its own ``altitude_loss_m``, ``time_to_steady_descent_s`` and
  ``steady_descent_rate_m_s`` from its trajectory kernel; the kernel does not give the
  trajectory's end position, so on the rows with a ground the columns that need it
  (the drift and the landing) are computed row by row (the method's one-case run and
  its descent, :func:`parafill.height.descent_after_fill`); without a ground its
  ``drift_m`` is left empty (``predict`` gives it);
- any other method that can give a height (two_body) row by row.

tests/test_descent_arrays.py and tests/test_batch_descent.py compare every column
with :func:`parafill.pipeline.predict` on each row's case.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..case_arrays import ArrayOutput, CaseArrays
from ..errors import InputError, ParafillError

#: The descent keys written per method.
KEYS: tuple[str, ...] = ("altitude_loss_m", "time_to_steady_descent_s",
                         "steady_descent_rate_m_s", "time_to_ground_s", "landing_speed_m_s",
                         "landing_kinetic_energy_J", "drift_m")
#: The keys a trajectory method's own batch columns give.
OWN_KEYS: tuple[str, ...] = ("altitude_loss_m", "time_to_steady_descent_s",
                             "steady_descent_rate_m_s")
#: The keys that exist only with a ground.
GROUND_ONLY: tuple[str, ...] = ("time_to_ground_s", "landing_speed_m_s",
                                "landing_kinetic_energy_J")
#: The column of a row's descent error.
ERROR = "descent.error"
#: The design-load method's height lost.
DESIGN = "design_load.altitude_loss_m"


def check_descent(descent: bool | tuple[str, ...]) -> None:
    """InputError unless ``descent`` (run_batch's) is True, False or a tuple of KEYS."""
    if isinstance(descent, bool) or (isinstance(descent, tuple) and descent
                                     and all(k in KEYS for k in descent)):
        return
    raise InputError("descent", descent, "must be True, False or a tuple of "
                     + ", ".join(KEYS))


def descent_columns(arrays: CaseArrays, outputs: Sequence[tuple[str, ArrayOutput]],
                    results: Mapping[str, Any], keys: Sequence[str] | None = None
                    ) -> dict[str, NDArray[Any]]:
    """The descent columns of one batch chunk (module doc): ``arrays`` the chunk's
    CaseArrays, ``outputs`` each method's array output, ``results`` the chunk's result
    columns so far (``<method>.<key>``, ``design_load.method``). ``keys``: the
    per-method keys wanted (default all)."""
    from ..height import gives_height
    from ..methods import REGISTRY
    from ..solve.fill_end import FILL_END_KEYS

    keys = KEYS if keys is None else tuple(keys)
    n = arrays.n
    columns: dict[str, NDArray[Any]] = {}
    errors: dict[int, list[str]] = {}
    for method, output in outputs:
        if not gives_height(REGISTRY[method].result_type):
            continue
        got = {k: np.full(n, np.nan) for k in keys}
        if all(k in output.extras for k in FILL_END_KEYS):
            _straight(arrays, output, got, errors, method)
        else:
            has_own = f"{method}.altitude_loss_m" in results
            own = [k for k in keys if k in OWN_KEYS and has_own]
            for k in own:
                got[k] = np.asarray(results[f"{method}.{k}"], dtype=float).copy()
            wanted = [k for k in keys if k not in own]
            rows = output.ran.copy()
            if has_own:  # without a ground, a trajectory of its own gives no drift here
                rows &= ~np.isnan(arrays.values["deployment.ground_altitude"])
            if wanted:
                _one_by_one(arrays, method, np.flatnonzero(rows).tolist(), wanted, got, errors)
        for k in keys:
            columns[f"{method}.{k}"] = got[k]
    design = np.full(n, np.nan)
    chosen = results.get("design_load.method")
    if chosen is not None and "altitude_loss_m" in keys:
        for method in {m for m in np.asarray(chosen, dtype=object).tolist()
                       if isinstance(m, str)}:
            col = columns.get(f"{method}.altitude_loss_m")
            if col is not None:
                on = np.asarray(chosen, dtype=object) == method
                design[on] = col[on]
    columns[DESIGN] = design
    err = np.full(n, None, dtype=object)
    for i, messages in errors.items():
        err[i] = " | ".join(messages)
    columns[ERROR] = err
    return columns


def _straight(arrays: CaseArrays, output: ArrayOutput, got: dict[str, NDArray[Any]],
              errors: dict[int, list[str]], method: str) -> None:
    """The descent of a straight-path method's rows on arrays (the logic of
    parafill.height.descent_after_fill for a "straight" fill)."""
    from ..solve.descent_arrays import descend_many, start_of_descent

    v = arrays.values
    altitude = v["deployment.altitude"]
    geometric = ~np.isnan(altitude)
    h_ls = np.where(geometric, altitude, 0.0)
    ground = v["deployment.ground_altitude"]
    full = v["canopy.drag_area"]
    end = output.extras
    rows = output.ran & ~np.isnan(end["fill_end_time_s"]) & ~np.isnan(full)
    t0, x0, h0, u0, w0 = start_of_descent(dict(end), h_ls)
    below = rows & ~np.isnan(ground) & (h0 <= ground)
    for i in np.flatnonzero(below).tolist():
        errors.setdefault(i, []).append(
            f"{method}: deployment.ground_altitude = {ground[i]:g}: the fill ends "
            f"{ground[i] - h0[i]:.4g} m below the ground: the system lands before the canopy "
            "is open; deploy higher")
    rows &= ~below
    idx = np.flatnonzero(rows)
    if not idx.size:
        return
    mass = v["payload.mass"]
    drag = full + arrays.value_or("payload.drag_area", 0.0)
    run = descend_many(t0[idx], x0[idx], h0[idx], u0[idx], w0[idx], mass[idx], drag[idx],
                       arrays.density[idx], geometric[idx], ground[idx])
    has_ground = ~np.isnan(ground[idx])
    values = {
        "altitude_loss_m": h_ls[idx] - run["steady_altitude_m"],
        "time_to_steady_descent_s": run["steady_time_s"],
        "steady_descent_rate_m_s": run["steady_descent_rate_m_s"],
        "time_to_ground_s": run["ground_time_s"],
        "landing_speed_m_s": run["landing_speed_m_s"],
        "landing_kinetic_energy_J": 0.5 * mass[idx] * run["landing_speed_m_s"] ** 2,
        "drift_m": np.where(has_ground, run["ground_drift_m"], run["steady_drift_m"]),
    }
    for k, col in got.items():
        col[idx] = values[k]


def _one_by_one(arrays: CaseArrays, method: str, rows: list[int], keys: Sequence[str],
                got: dict[str, NDArray[Any]], errors: dict[int, list[str]]) -> None:
    """``keys`` of ``method`` on ``rows`` by its one-case run and its descent."""
    from ..height import descent_after_fill
    from ..methods import REGISTRY

    runner = REGISTRY[method].run
    for i in rows:
        try:
            case = arrays.case(i)
            result = runner(case)
            descent = None if result is None else descent_after_fill(case, result)
        except ParafillError as exc:
            errors.setdefault(i, []).append(f"{method}: " + " ".join(str(exc).split()))
            continue
        if descent is None:
            continue
        values = descent.to_dict()
        for k in keys:
            value = values.get(k)
            if isinstance(value, int | float) and not isinstance(value, bool):
                got[k][i] = value
