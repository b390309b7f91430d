"""The ``drag_area_growth`` method on arrays of cases: :func:`drag_area_growth_arrays`.

It reads a :class:`parafill.case_arrays.CaseArrays` (the batch's validated rows, or a
case's one-row arrays), completes each row as
:meth:`parafill.solve.trajectory.setup.TrajectoryProblem.from_case` does (the
catalogue's values for the canopy type, filled at the input edge, where the row leaves
a key out; j = 1, C_k = 1 and t_k = t_f assumed otherwise), runs
:func:`.many.drag_area_growth_many` (the compiled kernel, or the one-case solver row by
row without numba) and returns an
:class:`parafill.case_arrays.ArrayOutput` with the keys of
``DragAreaGrowthResult.to_dict()`` and the one-case warnings rebuilt from the scalar
results (same text).

Not produced on arrays: reefed rows (reefing stages are no batch column; such a row
gets an error naming predict), the result's ``sources`` and histories, and the
one-case error texts (a failed row gets the kernel's status message instead).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...atmosphere import ALTITUDE_MIN_M
from ...case_arrays import ArrayOutput, BoolArray, CaseArrays, FloatArray, nan_columns
from ...models import drag_area_growth as dag
from ...models.knacke import LINEAR_FORM_RANGE_M_S
from ..handbook import steady_descent_warnings
from .many import FLAG_KEYS, RESULT_KEYS, STATUS_OK, drag_area_growth_many, status_message
from .setup import DEFAULT_GROWTH_EXPONENT, TrajectorySettings

#: The JSON keys of the result's scalars (end_altitude_m and steady are not in JSON).
JSON_KEYS: tuple[str, ...] = tuple(k for k in RESULT_KEYS if k != "end_altitude_m")
#: The ground flags, given (as 1.0 / 0.0) on the rows with a ground altitude.
GROUND_KEYS: tuple[str, ...] = tuple(k for k in FLAG_KEYS if k != "steady")


def _catalogue_value(inputs: CaseArrays, name: str) -> FloatArray:
    """canopy.<name> of each row, as given or filled from the catalogue at the input edge
    (NaN: neither)."""
    return np.array(inputs.values[f"canopy.{name}"], dtype=float)


def _setup_notes(inputs: CaseArrays, rows: BoolArray, j: FloatArray, ck: FloatArray,
                 relax: FloatArray, out: ArrayOutput, st: TrajectorySettings) -> None:
    """The set-up notes of setup._problem_from_case, in its order."""
    out.warn(rows & np.isnan(j), (
        f"no growth exponent in the case or the catalogue: j = {DEFAULT_GROWTH_EXPONENT:g} "
        "assumed (linear drag-area growth, as the seed paper's Eq 19)"))
    cx = _catalogue_value(inputs, "opening_force_coefficient")
    no_ck = rows & np.isnan(ck)
    no_overinflation = ("no overinflation factor in the case or the catalogue: C_k = 1 "
                        "assumed (the drag area does not overshoot)")
    out.warn(no_ck & np.isnan(cx), no_overinflation)
    out.warn(no_ck & ~np.isnan(cx), no_overinflation + (
        "; the opening-force coefficient C_x = {:g} is what C_k would be to match it in the "
        "infinite-mass limit"), cx)
    with np.errstate(invalid="ignore"):
        ramp = rows & np.isnan(relax) & (ck > 1.0)
    out.warn(ramp, (
        f"no overinflation_relaxation in the case: the drag area relaxes from C_k back to "
        f"the stage value over t_k = {st.ramp_down_fraction:g} t_f (assumed; CPAS fits t_k "
        "per test)"))


def _run_warnings(inputs: CaseArrays, ok: BoolArray, res: dict[str, Any],
                  out: ArrayOutput, st: TrajectorySettings) -> None:
    """The warnings of summary._end_warnings and build_result, from the scalar results."""
    v = inputs.values
    vel, mass, cds = v["deployment.velocity"], v["payload.mass"], res["_drag_area"]
    lo, hi = LINEAR_FORM_RANGE_M_S
    out.warn(ok & ((vel < lo) | (vel > hi)), (
        "the full canopy starts filling at {:.4g} m/s, outside " + f"{lo:.4g}-{hi:.4g} m/s "
        "where Knacke states t_f = n D/v (NWC TP 6575 p. 5-44): its fill time is uncertain"),
        vel)
    steady_descent_warnings(out.warnings, ok, vel, mass, st.gravity, inputs.density, cds)
    ground = v["deployment.ground_altitude"]
    before = ok & res["ground_before_opening"]
    full = res["fill_time_s"]
    reached = ("the trajectory reached the ground (deployment.ground_altitude = {:g} m) at "
               "t = {:.4g} s, before the canopy had fully opened: ")
    out.warn(before & np.isnan(full), reached + (
        "the fill time, fill distance and speed at full inflation are not reached, and the "
        "peak force is the largest up to the ground; deploy higher"), ground, res["end_time_s"])
    out.warn(before & ~np.isnan(full), reached + (
        "full inflation came at {:.4g} s but the overinflation ramp-down had not ended, and "
        "the peak force is the largest up to the ground; deploy higher"), ground,
        res["end_time_s"], full)
    if st.gravity <= 0.0:
        out.warn(ok, "gravity is zero: there is no steady descent (rate reported as 0)")
    else:
        unsteady = ok & ~res["steady"] & ~res["ground_before_opening"]
        at_ground = unsteady & res["stopped_at_ground"]
        altitude = v["deployment.altitude"]
        with np.errstate(invalid="ignore"):
            floor = (unsteady & ~at_ground & ~np.isnan(altitude)
                     & (res["end_altitude_m"] <= ALTITUDE_MIN_M + 1.0 + 1e-6))
        with np.errstate(invalid="ignore", divide="ignore"):
            lag = 100 * np.abs(res["end_velocity_m_s"] - res["steady_descent_rate_m_s"]) / (
                res["steady_descent_rate_m_s"])
        tail = ": the end velocity differs from the steady descent rate by {:.2g} %"
        out.warn(at_ground, "steady descent not reached before the ground "
                 "(deployment.ground_altitude = {:g} m)" + tail, ground, lag)
        out.warn(floor, f"steady descent not reached before the run reached {ALTITUDE_MIN_M:g} "
                 "m, the bottom of the US Standard Atmosphere 1976" + tail, lag)
        out.warn(unsteady & ~at_ground & ~floor, f"steady descent not reached within "
                 f"{st.max_descent_time_s:g} s of full inflation" + tail, lag)
    after = ok & ~np.isnan(res["max_force_after_opening_N"])
    out.warn(after, (
        "the drag force rises again after the opening, to {:.4g} N at t = {:.4g} s, "
        "above the opening peak {:.4g} N: the canopy cannot hold the payload back, "
        "which speeds up under gravity until the drag carries its weight (m g = "
        "{:.4g} N); size the parachute for that load too"),
        res["max_force_after_opening_N"], res["max_force_after_opening_time_s"],
        res["peak_force_N"], mass * st.gravity)
    if st.gravity > 0.0:
        never = ok & np.isnan(res["time_to_steady_descent_s"]) & ~res["ground_before_opening"]
        out.warn(never, (
            f"the descent rate never came within {100 * st.steady_band:g} % of the steady "
            "descent rate within the simulated {:.4g} s: altitude_loss_m and "
            "time_to_steady_descent_s are not given"), res["end_time_s"])


@dataclass
class Prepared:
    """The rows drag-area growth can run on arrays, completed as
    setup.TrajectoryProblem.from_case completes a case: out (the output, with the
    set-up notes), rows (mask) and idx (their indices), arrays (the inputs of
    drag_area_growth_many on those rows), cds and n_full (per row of n)."""

    out: ArrayOutput
    rows: BoolArray
    idx: NDArray[np.intp]
    arrays: dict[str, Any]
    cds: FloatArray
    n_full: FloatArray


def prepare(inputs: CaseArrays, st: TrajectorySettings, keys: tuple[str, ...],
            reefed_error: str | None = "reefed cases are not run on arrays: use predict"
            ) -> Prepared:
    """The active rows with a drag area and a fill constant (case or catalogue),
    unreefed, completed (module docstring), an output with NaN columns ``keys``; each
    reefed row gets ``reefed_error`` (None: no error)."""
    v = inputs.values
    n = inputs.n
    cds = _catalogue_value(inputs, "drag_area")
    n_full = _catalogue_value(inputs, "fill_constant")
    rows = inputs.active & ~np.isnan(cds) & ~np.isnan(n_full) & ~inputs.reefed
    columns = nan_columns(n, keys)
    out = ArrayOutput(columns, np.zeros(n, dtype=bool))
    if reefed_error is not None:
        for i in np.flatnonzero(inputs.active & inputs.reefed).tolist():
            out.errors[i].append(reefed_error)
    if not rows.any():
        return Prepared(out, rows, np.flatnonzero(rows), {}, cds, n_full)
    j = _catalogue_value(inputs, "growth_exponent")
    ck = _catalogue_value(inputs, "overinflation")
    relax = _catalogue_value(inputs, "overinflation_relaxation")
    _setup_notes(inputs, rows, j, ck, relax, out, st)
    convention = inputs.text.get("model.fill_constant_convention")
    if convention is not None:  # CPAS's n counts to 100 % of the drag area (setup._from_cpas)
        cpas = rows & (convention == "cpas")
        if cpas.any():
            n_cpas = n_full.copy()
            ck_used = np.where(np.isnan(ck), 1.0, ck)
            j_used = np.where(np.isnan(j), DEFAULT_GROWTH_EXPONENT, j)
            n_full = n_full.copy()
            n_full[cpas] = dag.fill_constant_from_cpas(n_cpas[cpas], ck_used[cpas],
                                                       j_used[cpas])
            out.warn(cpas, "fill constants are CPAS's (to 100 % of each stage's drag area): "
                     "converted to parafill's (to the overshoot peak) with C_k = {:g}, "
                     "j = {:g}: {:g} -> {:.4g}", ck_used, j_used, n_cpas, n_full)
    idx = np.flatnonzero(rows)
    altitude = v["deployment.altitude"][idx]
    forms = inputs.text["model.added_mass"][idx]
    arrays = {
        "mass": v["payload.mass"][idx], "nominal_diameter": v["canopy.nominal_diameter"][idx],
        "drag_area": cds[idx], "fill_constant": n_full[idx],
        "velocity": v["deployment.velocity"][idx], "altitude": altitude,
        "density": inputs.density[idx],  # at line stretch (the atmosphere's, looked up once)
        "growth_exponent": np.where(np.isnan(j[idx]), DEFAULT_GROWTH_EXPONENT, j[idx]),
        "overinflation": np.where(np.isnan(ck[idx]), 1.0, ck[idx]),
        "overinflation_relaxation": relax[idx],
        "flight_path_angle": inputs.value_or("deployment.flight_path_angle", 90.0)[idx],
        "ground_altitude": v["deployment.ground_altitude"][idx],
        "added_mass": np.array(["linear" if f is None else str(f) for f in forms.tolist()]),
    }
    return Prepared(out, rows, idx, arrays, cds, n_full)


def drag_area_growth_arrays(inputs: CaseArrays,
                            settings: TrajectorySettings | None = None) -> ArrayOutput:
    """The drag-area growth trajectory (CPAS form) on the active rows with a drag area
    and a fill constant (case or catalogue), unreefed; the keys and warnings of the
    one-case ``run_drag_area_growth`` (see the module docstring for what is left out)."""
    st = settings or TrajectorySettings()
    prep = prepare(inputs, st, JSON_KEYS + GROUND_KEYS)
    out, idx, arrays, cds, n_full = prep.out, prep.idx, prep.arrays, prep.cds, prep.n_full
    if not prep.rows.any():
        return out
    v = inputs.values
    n = inputs.n
    columns = out.columns
    got = drag_area_growth_many(arrays, settings=st)
    status = np.asarray(got["status"])
    ok = np.zeros(n, dtype=bool)
    ok[idx[status == STATUS_OK]] = True
    for i, code in zip(idx[status != STATUS_OK].tolist(), status[status != STATUS_OK].tolist(),
                       strict=True):
        out.errors[i].append(status_message(int(code)))
    res: dict[str, Any] = {}
    for key in RESULT_KEYS:
        res[key] = np.full(n, np.nan)
        res[key][idx] = got[key]
    for key in FLAG_KEYS:
        res[key] = np.zeros(n, dtype=bool)
        res[key][idx] = got[key]
    res["_drag_area"] = cds
    for key in JSON_KEYS:
        columns[key] = np.where(ok, res[key], np.nan)
    has_ground = ok & ~np.isnan(v["deployment.ground_altitude"])
    for key in GROUND_KEYS:
        columns[key] = np.where(has_ground, res[key].astype(float), np.nan)
    out.ran = ok
    # what the registry's validity flags read: the full stage's planned t_f and its n
    # (unreefed rows: one stage, the first column)
    planned = np.full(n, np.nan)
    planned[idx] = got["stage_fill_time_s"][:, 0]
    out.extras.update(stage_fill_time_s=planned, stage_fill_constant=n_full,
                      stage_count=np.where(ok, 1.0, np.nan))
    _run_warnings(inputs, ok, res, out, st)
    return out


__all__ = ["GROUND_KEYS", "JSON_KEYS", "Prepared", "drag_area_growth_arrays", "prepare"]
