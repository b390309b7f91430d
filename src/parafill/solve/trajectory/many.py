"""The drag-area growth trajectory for arrays of cases: :func:`drag_area_growth_many`.

Backends: the compiled kernel (:mod:`.kernel`, numba, parallel over cases), or, where
numba is not installed or ``PARAFILL_NO_NUMBA=1`` is set, the one-case solver
(:func:`.one_case.solve_trajectory`) case by case. Both give the same numbers (to
1e-6 relative, tests/test_trajectory_kernel.py).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...atmosphere import ALTITUDE_MAX_M, ALTITUDE_MIN_M, density_array, log_density_spline
from ...constants import RHO0
from ...errors import InputError, ParafillError, SolverError
from . import layout as kn
from .one_case import DENSITY_KINKS_M, solve_trajectory
from .setup import Stage, TrajectoryProblem, TrajectorySettings

#: Added-mass forms by code (as solve.mass_balance.batch.FORMS).
FORMS: tuple[str, ...] = ("linear", "full", "none")

STATUS_OK, STATUS_FILL_TOO_LONG, STATUS_STALL, STATUS_FLOOR = 0, 1, 2, 3
STATUS_BUDGET, STATUS_FAILED, STATUS_INPUT = 4, 5, 6
STATUS_MESSAGES: dict[int, str] = {
    STATUS_OK: "ok",
    STATUS_FILL_TOO_LONG: "a stage's fill time t_f = n D / v exceeds max_fill_time_s (a "
                          "near-zero speed at line stretch or disreef)",
    STATUS_STALL: "the speed fell to zero (a climbing deployment stalled): use a larger "
                  "flight_path_angle",
    STATUS_FLOOR: "the trajectory reached -5004 m, the bottom of the US Standard Atmosphere "
                  "1976, before the canopy had fully opened: raise the altitude",
    STATUS_BUDGET: "the trajectory needs more integration steps than max_rhs_evaluations "
                   "allows (a stage far longer than the system's response time)",
    STATUS_FAILED: "the integration failed (step size underflow)",
    STATUS_INPUT: "invalid inputs for the trajectory (ground_altitude without an altitude or "
                  "not below it, an altitude out of the atmosphere's range, or a reefed "
                  "drag area not below the full one)",
}

#: Scalar result keys (float arrays, NaN where not given or status != 0), then flags.
RESULT_KEYS: tuple[str, ...] = (
    "fill_time_s", "fill_distance_m", "velocity_at_full_inflation_m_s", "peak_force_N",
    "peak_force_time_s", "opening_shock_factor", "opening_end_time_s",
    "max_force_after_opening_N", "max_force_after_opening_time_s", "altitude_loss_m",
    "time_to_steady_descent_s", "steady_descent_rate_m_s", "end_velocity_m_s", "end_time_s",
    "end_altitude_m",
)
FLAG_KEYS: tuple[str, ...] = ("steady", "stopped_at_ground", "ground_before_opening")


def status_message(code: int) -> str:
    """The message for a ``status`` code of :func:`drag_area_growth_many`."""
    return STATUS_MESSAGES.get(int(code), f"unknown status {code}")


def numba_enabled() -> bool:
    """True when the compiled kernel will run: numba importable and PARAFILL_NO_NUMBA
    not set to 1 (the same switch as the mass-balance batch)."""
    if os.environ.get("PARAFILL_NO_NUMBA", "") == "1":
        return False
    try:
        from . import kernel  # noqa: F401  (imports numba)
    except ImportError:
        return False
    return True


#: Cases a thread takes at a time in the kernel (solve.kernel_lock.parallel_region): a
#: case costs 10-300 us, so 16 is a few ms of work.
PARALLEL_BLOCK = 16
_REQUIRED = ("mass", "nominal_diameter", "drag_area", "fill_constant", "velocity")


def _length(arrays: Mapping[str, Any]) -> int:
    """The number of cases: the broadcast length of the required arrays."""
    missing = [k for k in _REQUIRED if k not in arrays]
    if missing:
        raise InputError(missing[0], None, "required array is missing")
    shape = np.broadcast_shapes(*(np.shape(np.atleast_1d(arrays[k])) for k in _REQUIRED))
    return int(shape[0])


def _column(arrays: Mapping[str, Any], key: str, n: int, default: float) -> NDArray[Any]:
    if key not in arrays or arrays[key] is None:
        return np.full(n, default)
    col = np.asarray(arrays[key], dtype=float)
    return np.ascontiguousarray(np.broadcast_to(col, (n,)), dtype=float)


def _reef(arrays: Mapping[str, Any], key: str, n: int, k: int) -> NDArray[Any]:
    if key not in arrays or arrays[key] is None:
        return np.full((n, k), np.nan)
    col = np.asarray(arrays[key], dtype=float)
    col = col.reshape(n, -1) if col.ndim == 2 or col.size == n * k else col
    return np.broadcast_to(col, (n, k)).astype(float)


def _form_codes(value: Any, n: int) -> NDArray[np.int64]:
    arr = np.asarray(value if value is not None else "linear")
    if arr.dtype.kind in "iu":
        return np.broadcast_to(arr.astype(np.int64), (n,)).copy()
    out = np.zeros(arr.shape, dtype=np.int64)
    for name in np.unique(arr):
        if str(name) not in FORMS:
            raise InputError("model.added_mass", str(name), f"must be one of {FORMS}")
        out[arr == name] = FORMS.index(str(name))
    return np.broadcast_to(out, (n,)).copy()


def _pack(arrays: Mapping[str, Any], st: TrajectorySettings) -> tuple[Any, ...]:
    """(P (n, NPARAM), ST (n, K + 1, 4), input-error mask) from the arrays."""

    n = _length(arrays)
    col = {k: _column(arrays, k, n, math.nan) for k in (
        "mass", "nominal_diameter", "drag_area", "fill_constant", "velocity", "altitude",
        "ground_altitude", "density", "density_ratio")}
    alt = col["altitude"]
    rho = np.where(np.isnan(col["density"]), col["density_ratio"] * RHO0, col["density"])
    has_alt = ~np.isnan(alt)
    bad = np.zeros(n, dtype=bool)
    bad |= has_alt & ~((alt >= ALTITUDE_MIN_M + 1.0) & (alt <= ALTITUDE_MAX_M))
    # the atmosphere's density at line stretch, unless the caller has it already
    need = has_alt & ~bad & np.isnan(col["density"])
    if np.any(need):
        rho[need] = density_array(alt[need])
    gamma = _column(arrays, "flight_path_angle", n, 90.0)
    up = np.where(gamma < 0.0, col["velocity"] * np.sin(np.radians(-gamma)), 0.0)
    climb = up * up / (2.0 * st.gravity) if st.gravity > 0.0 else np.zeros(n)
    bad |= has_alt & (alt + climb > ALTITUDE_MAX_M)  # as one_case._Density
    gr = col["ground_altitude"]
    bad |= ~np.isnan(gr) & (~has_alt | ~(gr < np.where(has_alt, alt, np.inf)))
    bad |= ~has_alt & ~(rho > 0.0)
    full = col["drag_area"]
    k = 0
    for key in ("reefing_drag_area", "reefing_fill_constant", "disreef_time"):
        if key in arrays and arrays[key] is not None:
            a = np.asarray(arrays[key])
            k = max(k, a.shape[1] if a.ndim == 2 else 1)
    r_area = _reef(arrays, "reefing_drag_area", n, k)
    r_n = _reef(arrays, "reefing_fill_constant", n, k)
    r_t = _reef(arrays, "disreef_time", n, k)
    count = np.sum(~np.isnan(r_area), axis=1)
    bad |= np.any(r_area >= full[:, None], axis=1)
    ST = np.zeros((n, k + 1, 4))
    d0 = col["nominal_diameter"]
    if k:
        ST[:, :k, 0] = r_area
        ST[:, :k, 1] = np.where(np.isnan(r_n), col["fill_constant"][:, None], r_n)
        with np.errstate(invalid="ignore"):
            ST[:, :k, 2] = (d0[:, None] * np.sqrt(r_area / full[:, None])
                            if st.stage_diameter == "equivalent" else d0[:, None])
        ST[:, :k, 3] = r_t
    rows = np.arange(n)
    ST[rows, count, 0] = full
    ST[rows, count, 1] = col["fill_constant"]
    ST[rows, count, 2] = d0
    ST[rows, count, 3] = np.inf
    ck = _column(arrays, "overinflation", n, 1.0)
    relax = _column(arrays, "overinflation_relaxation", n, st.ramp_down_fraction)
    P = np.zeros((n, kn.NPARAM))
    P[:, kn.M] = col["mass"]
    P[:, kn.D0] = d0
    P[:, kn.CDSF] = full
    P[:, kn.J] = _column(arrays, "growth_exponent", n, 1.0)
    P[:, kn.CK] = np.where(np.isnan(ck), 1.0, ck)
    P[:, kn.RELAX] = np.where(np.isnan(relax), st.ramp_down_fraction, relax)
    P[:, kn.VL] = col["velocity"]
    P[:, kn.GAM0] = np.radians(gamma)
    P[:, kn.RHOC] = rho
    P[:, kn.ALT] = alt
    P[:, kn.GROUND] = gr
    P[:, kn.NST] = count + 1
    P[:, kn.FORM] = _form_codes(arrays.get("added_mass"), n)
    P[:, kn.G] = st.gravity
    return P, ST, bad


def drag_area_growth_many(
    arrays: Mapping[str, ArrayLike], *, settings: TrajectorySettings | None = None,
    backend: str = "auto",
) -> dict[str, NDArray[Any]]:
    """The drag-area growth trajectory (CPAS form) for many cases at once, SI in and out.

    ``arrays`` (1-D, broadcast to one length n; validated inputs, as inputs.Case
    checks them): mass [kg], nominal_diameter [m], drag_area [m^2] (the full canopy's),
    fill_constant [-], velocity [m/s] at line stretch; per case either altitude [m
    above sea level] (standard atmosphere) or density [kg/m^3] / density_ratio [-]
    (constant density; NaN altitude); with an altitude, a density given beside it is
    taken as the atmosphere's there (the batch has looked it up once). Optional:
    growth_exponent [-] (1), overinflation [-] (1), overinflation_relaxation [-] (the settings'
    ramp_down_fraction), flight_path_angle [deg] (90), ground_altitude [m above sea
    level] (NaN: none), added_mass ("linear", "full", "none" or their codes 0, 1, 2;
    "linear"), and reefing as (n, K) arrays, NaN-padded after each row's stages:
    reefing_drag_area [m^2], reefing_fill_constant [-] (NaN: the canopy's),
    disreef_time [s].

    Returns float arrays under RESULT_KEYS (the DragAreaGrowthResult scalars of the
    same names; NaN where the result has None, and everywhere when status != 0),
    bool arrays under FLAG_KEYS, ``stage_fill_time_s`` (n, K + 1) per stage (NaN
    beyond a row's stages) and ``status`` (int8, :func:`status_message`).
    backend: "auto" (the kernel when :func:`numba_enabled`), "numba" or "per-case".
    """
    from ..kernel_lock import parallel_region

    if not isinstance(arrays, Mapping):
        raise InputError("arrays", arrays, "must be a mapping of input names to arrays")
    st = settings or TrajectorySettings()
    if backend not in ("auto", "numba", "per-case"):
        raise ValueError(f"backend must be 'auto', 'numba' or 'per-case', got {backend!r}")
    use_numba = backend == "numba" or (backend == "auto" and numba_enabled())
    if not use_numba:
        return _per_case(arrays, st)
    from .kernel import solve_all

    P, ST, bad = _pack(arrays, st)
    table = log_density_spline(82)
    # scipy's DOP853 with dense output spends 15 evaluations a step
    S = np.array([st.rtol, st.atol_scale, st.max_fill_time_s, st.max_rhs_evaluations / 15.0,
                  st.max_descent_time_s, st.steady_tolerance, st.steady_band,
                  st.initial_drag_area_m2, 0.05])
    good = np.flatnonzero(~bad)
    out = np.full((P.shape[0], kn.NOUT), np.nan)
    stage_tf = np.full(ST.shape[:2], np.nan)
    if good.size:
        with parallel_region(PARALLEL_BLOCK):
            o, s_tf = solve_all(np.ascontiguousarray(P[good]), np.ascontiguousarray(ST[good]),
                                S, np.ascontiguousarray(table.x),
                                np.ascontiguousarray(table.c), np.array(DENSITY_KINKS_M))
        out[good], stage_tf[good] = o, s_tf
    out[bad, kn.O_STATUS] = STATUS_INPUT
    return _unpack(out, stage_tf)


def _unpack(out: NDArray[Any], stage_tf: NDArray[Any]) -> dict[str, NDArray[Any]]:
    status = out[:, kn.O_STATUS].astype(np.int8)
    failed = status != STATUS_OK
    cols = (kn.O_FILL, kn.O_DIST, kn.O_VFULL, kn.O_PEAK, kn.O_TPEAK, kn.O_SHOCK, kn.O_OPEN,
            kn.O_AFTER, kn.O_TAFTER, kn.O_LOSS, kn.O_TSTEADY, kn.O_VT, kn.O_VEND, kn.O_TEND,
            kn.O_HEND)
    res: dict[str, NDArray[Any]] = {}
    for key, c in zip(RESULT_KEYS, cols, strict=True):
        res[key] = np.where(failed, np.nan, out[:, c])
    for key, c in zip(FLAG_KEYS, (kn.O_STEADY, kn.O_GROUND, kn.O_GBEFORE), strict=True):
        res[key] = ~failed & (out[:, c] == 1.0)
    res["stage_fill_time_s"] = np.where(failed[:, None], np.nan, stage_tf)
    res["status"] = status
    return res


def _solver_status(exc: ParafillError) -> int:
    if isinstance(exc, InputError):
        return STATUS_INPUT
    text = str(exc)
    for fragment, code in (("to fill, more than", STATUS_FILL_TOO_LONG),
                           ("stalled", STATUS_STALL), ("bottom of the US", STATUS_FLOOR),
                           ("evaluations", STATUS_BUDGET)):
        if fragment in text:
            return code
    return STATUS_FAILED


def problems_from_arrays(arrays: Mapping[str, ArrayLike],
                         st: TrajectorySettings) -> list[TrajectoryProblem | None]:
    """One TrajectoryProblem per row (None where the inputs are invalid)."""
    n = _length(arrays)
    get = {k: _column(arrays, k, n, math.nan) for k in (
        "mass", "nominal_diameter", "drag_area", "fill_constant", "velocity", "altitude",
        "ground_altitude", "density", "density_ratio", "growth_exponent", "overinflation",
        "overinflation_relaxation", "flight_path_angle")}
    forms = _form_codes(arrays.get("added_mass"), n)
    k = 0
    for key in ("reefing_drag_area", "reefing_fill_constant", "disreef_time"):
        if key in arrays and arrays[key] is not None:
            a = np.asarray(arrays[key])
            k = max(k, a.shape[1] if a.ndim == 2 else 1)
    r_area, r_n, r_t = (_reef(arrays, key, n, k) for key in (
        "reefing_drag_area", "reefing_fill_constant", "disreef_time"))
    out: list[TrajectoryProblem | None] = []
    for i in range(n):
        alt = None if math.isnan(get["altitude"][i]) else float(get["altitude"][i])
        rho = get["density"][i] if not math.isnan(get["density"][i]) else (
            get["density_ratio"][i] * RHO0)
        if alt is not None:
            try:
                rho = float(density_array(np.array([alt]))[0])
            except InputError:
                out.append(None)
                continue
        full, d0, n_full = (float(get[x][i]) for x in ("drag_area", "nominal_diameter",
                                                       "fill_constant"))
        stages = []
        for a, nn, td in zip(r_area[i], r_n[i], r_t[i], strict=True):
            if math.isnan(a):
                break
            diameter = d0 * math.sqrt(a / full) if st.stage_diameter == "equivalent" else d0
            stages.append(Stage(float(a), n_full if math.isnan(nn) else float(nn), diameter,
                                float(td)))
        if any(s.drag_area >= full for s in stages):
            out.append(None)
            continue
        stages.append(Stage(full, n_full, d0, None))

        def value(key: str, default: float, i: int = i) -> float:
            v = get[key][i]
            return default if math.isnan(v) else float(v)

        relax, ground = get["overinflation_relaxation"][i], get["ground_altitude"][i]
        out.append(TrajectoryProblem(
            mass=float(get["mass"][i]), nominal_diameter=d0, full_drag_area=full,
            stages=tuple(stages), growth_exponent=value("growth_exponent", 1.0),
            overinflation=value("overinflation", 1.0), velocity=float(get["velocity"][i]),
            flight_path_angle_deg=value("flight_path_angle", 90.0), density=float(rho),
            relaxation=None if math.isnan(relax) else float(relax), altitude=alt,
            added_mass=FORMS[int(forms[i])],
            ground_altitude=None if math.isnan(ground) else float(ground)))
    return out


def _per_case(arrays: Mapping[str, ArrayLike], st: TrajectorySettings) -> dict[str, Any]:
    problems = problems_from_arrays(arrays, st)
    n = len(problems)
    out = np.full((n, kn.NOUT), np.nan)
    k = max((len(p.stages) for p in problems if p is not None), default=1)
    stage_tf = np.full((n, k), np.nan)
    fields = ("fill_time_s", "fill_distance_m", "velocity_at_full_inflation_m_s",
              "peak_force_N", "peak_force_time_s", "opening_shock_factor", "opening_end_time_s",
              "max_force_after_opening_N", "max_force_after_opening_time_s", "altitude_loss_m",
              "time_to_steady_descent_s", "steady_descent_rate_m_s", "end_velocity_m_s",
              "end_time_s", "end_altitude_m", "steady", "stopped_at_ground",
              "ground_before_opening")
    for i, pb in enumerate(problems):
        if pb is None:
            out[i, kn.O_STATUS] = STATUS_INPUT
            continue
        try:
            res = solve_trajectory(pb, st)
        except (SolverError, InputError) as exc:
            out[i, kn.O_STATUS] = _solver_status(exc)
            continue
        for c, name in enumerate(fields):
            value = getattr(res, name)
            out[i, c] = math.nan if value is None else float(value)
        for j, stage in enumerate(res.stages):
            stage_tf[i, j] = stage.fill_time_s
        out[i, kn.O_STATUS] = STATUS_OK
    return _unpack(out, stage_tf)


__all__ = ["FLAG_KEYS", "RESULT_KEYS", "STATUS_MESSAGES", "drag_area_growth_many",
           "numba_enabled", "problems_from_arrays", "status_message"]
