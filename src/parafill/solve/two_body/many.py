"""The two-body method for arrays of cases: :func:`two_body_many`.

Backends: the compiled kernel (:mod:`.kernel`, numba, parallel over cases), or, where
numba is not installed or ``PARAFILL_NO_NUMBA=1`` is set, the one-case solver
(:func:`.one_case.solve_two_body`) row by row. Both give the same numbers (to 1e-6
relative, tests/test_two_body_kernel.py). Unreefed cases whose canopy grows by the
drag-area-growth law (``two_body_inflation = "drag_area_growth"``); the one-case
solver runs the others.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...atmosphere import ALTITUDE_MAX_M, ALTITUDE_MIN_M, log_density_spline
from ...errors import InputError, SolverError
from ..trajectory.many import FORMS, numba_enabled
from ..trajectory.setup import Stage, TrajectoryProblem
from . import layout as kn
from .setup import TwoBodyProblem, TwoBodySettings

FloatArray = NDArray[np.float64]

#: Scalar outputs (NaN where not given or status != 0).
RESULT_KEYS: tuple[str, ...] = (
    "snatch_force_N", "snatch_time_s", "opening_force_N", "opening_time_s", "peak_force_N",
    "peak_force_time_s", "max_strain", "fill_time_s", "end_time_s")
_OUT_COLUMNS = (kn.O_SNATCH, kn.O_TSNATCH, kn.O_OPEN, kn.O_TOPEN, kn.O_PEAK, kn.O_TPEAK,
                kn.O_STRAIN, kn.O_FILL, kn.O_TEND)
#: Columns two_body_many reads (SI; NaN = not given where optional).
COLUMNS: tuple[str, ...] = (
    "canopy_mass", "body_mass", "body_drag_area", "nominal_diameter", "drag_area",
    "fill_constant", "growth_exponent", "overinflation", "relaxation", "velocity",
    "flight_path_angle", "density", "altitude", "ground_altitude", "added_mass",
    "riser_length", "riser_stiffness", "damping_ratio", "snatch_velocity")
#: Most pieces of one run, as one_case.MAX_PIECES.
MAX_PIECES: int = 2000


def columns_from_problems(problems: Sequence[TwoBodyProblem]) -> dict[str, FloatArray]:
    """The COLUMNS of unreefed drag-area-growth problems (ValueError for others)."""
    rows = []
    for pb in problems:
        r = pb.rigid
        if len(r.stages) != 1 or pb.inflation != "drag_area_growth":
            raise ValueError("only unreefed drag-area-growth problems run on arrays")
        rows.append((
            pb.canopy_mass, pb.body_mass, pb.body_drag_area, r.nominal_diameter,
            r.full_drag_area, r.stages[0].fill_constant, r.growth_exponent, r.overinflation,
            math.nan if r.relaxation is None else r.relaxation, r.velocity,
            r.flight_path_angle_deg, r.density,
            math.nan if r.altitude is None else r.altitude,
            math.nan if r.ground_altitude is None else r.ground_altitude,
            float(FORMS.index(r.added_mass)), pb.riser_length, pb.riser_stiffness,
            pb.damping_ratio, pb.snatch_velocity))
    table = np.array(rows, dtype=float).reshape(len(rows), len(COLUMNS))
    return {k: table[:, i].copy() for i, k in enumerate(COLUMNS)}


def _problem(cols: Mapping[str, FloatArray], i: int) -> TwoBodyProblem:
    """Row i of the columns as a TwoBodyProblem (the per-case backend)."""
    def val(key: str) -> float:
        return float(cols[key][i])

    def opt(key: str) -> float | None:
        v = val(key)
        return None if math.isnan(v) else v

    rigid = TrajectoryProblem(
        mass=val("canopy_mass") + val("body_mass"), nominal_diameter=val("nominal_diameter"),
        full_drag_area=val("drag_area"),
        stages=(Stage(val("drag_area"), val("fill_constant"), val("nominal_diameter"), None),),
        growth_exponent=val("growth_exponent"), overinflation=val("overinflation"),
        velocity=val("velocity"), flight_path_angle_deg=val("flight_path_angle"),
        density=val("density"), relaxation=opt("relaxation"), altitude=opt("altitude"),
        added_mass=FORMS[int(val("added_mass"))], ground_altitude=opt("ground_altitude"))
    return TwoBodyProblem(
        rigid=rigid, canopy_mass=val("canopy_mass"), body_mass=val("body_mass"),
        body_drag_area=val("body_drag_area"), riser_length=val("riser_length"),
        riser_stiffness=val("riser_stiffness"), damping_ratio=val("damping_ratio"),
        snatch_velocity=val("snatch_velocity"))


def _pack(cols: Mapping[str, FloatArray], st: TwoBodySettings
          ) -> tuple[FloatArray, FloatArray, list[str | None]]:
    """(P (n, NPARAM), the states at line stretch Y0 (n, 8), each row's error before the
    run or None) -- the checks of one_case._curve and _check_span and of the
    trajectory's _Density, in their words."""
    c = {k: np.asarray(cols[k], dtype=float) for k in COLUMNS}
    n = c["velocity"].shape[0]
    tr = st.trajectory
    m_c, m_b = c["canopy_mass"], c["body_mass"]
    v = c["velocity"]
    d0 = c["nominal_diameter"]
    with np.errstate(all="ignore"):
        t_f = c["fill_constant"] * d0 / v
        relax = np.where(np.isnan(c["relaxation"]), tr.ramp_down_fraction, c["relaxation"])
        t_k = np.where(c["overinflation"] > 1.0, relax * t_f, 0.0)
        end = t_f + t_k + st.settle_fill_times * t_f
        k = c["riser_stiffness"] / c["riser_length"]
        m_eff = m_c * m_b / (m_c + m_b)
        half = math.pi * np.sqrt(m_eff / k)
        damping = 2.0 * c["damping_ratio"] * np.sqrt(k * m_eff)
    alt = c["altitude"]
    constant = np.isnan(alt)
    gamma = np.radians(c["flight_path_angle"])
    errors: list[str | None] = [None] * n
    up = np.where(c["flight_path_angle"] < 0.0, v * np.sin(-gamma), 0.0)
    climb = up * up / (2.0 * st.gravity) if st.gravity > 0.0 else np.zeros(n)
    for i in range(n):
        if not constant[i] and alt[i] < ALTITUDE_MIN_M + 1.0:
            errors[i] = (f"deployment.altitude = {alt[i]!r}: the trajectory needs room to "
                         f"fall: at least {ALTITUDE_MIN_M + 1.0:g} m")
        elif not constant[i] and alt[i] + climb[i] + 1000.0 > ALTITUDE_MAX_M + 1000.0:
            errors[i] = (f"deployment.altitude = {alt[i]!r}: the trajectory would climb "
                         f"above {ALTITUDE_MAX_M:g} m, the top of the US Standard "
                         "Atmosphere 1976")
        elif not t_f[i] <= tr.max_fill_time_s:
            errors[i] = (f"stage 0 would take t_f = n D / v = {t_f[i]:.4g} s to fill: the "
                         "fill-constant law does not describe an opening at this speed")
        elif end[i] / half[i] > st.max_half_periods:
            errors[i] = (
                f"the run to {end[i]:.4g} s spans {end[i] / half[i]:.3g} half-periods of the "
                f"riser (pi sqrt(m_eff/k) = {half[i]:.3g} s), more than "
                f"{st.max_half_periods:g}: the opening is far slower than the riser "
                "(check deployment.velocity and the fill constant, or use drag_area_growth)")
    P = np.zeros((n, kn.NPARAM))
    P[:, kn.M] = m_c + m_b
    P[:, kn.D0] = d0
    P[:, kn.CDSF] = c["drag_area"]
    P[:, kn.J] = c["growth_exponent"]
    P[:, kn.CK] = c["overinflation"]
    P[:, kn.RELAX] = relax
    P[:, kn.VL] = v
    P[:, kn.GAM0] = gamma
    P[:, kn.RHOC] = c["density"]
    P[:, kn.ALT] = alt
    P[:, kn.GROUND] = c["ground_altitude"]
    P[:, kn.NST] = 1.0
    P[:, kn.FORM] = c["added_mass"]
    P[:, kn.G] = st.gravity
    P[:, kn.MC], P[:, kn.MB], P[:, kn.CDSB] = m_c, m_b, c["body_drag_area"]
    P[:, kn.KR], P[:, kn.CR], P[:, kn.LR] = k, damping, c["riser_length"]
    P[:, kn.VS], P[:, kn.TF], P[:, kn.TK] = c["snatch_velocity"], t_f, t_k
    P[:, kn.T_END], P[:, kn.HALF] = end, half
    P[:, kn.FLOOR] = np.where(np.isnan(c["ground_altitude"]), ALTITUDE_MIN_M + 1.0,
                              c["ground_altitude"])
    P[:, kn.CONSTANT] = constant.astype(float)
    # line stretch (one_case._initial_state)
    ux, uh = np.cos(gamma), -np.sin(gamma)
    h0 = np.where(constant, 0.0, alt)
    L = c["riser_length"]
    v_c = v - c["snatch_velocity"]
    Y0 = np.stack([m_c * v_c * ux, m_c * v_c * uh, -L * ux, -L * uh, v * ux, v * uh,
                   np.zeros(n), h0], axis=1)  # the kernel's state: r_c - r_b, not r_c
    return P, np.ascontiguousarray(Y0), errors


def _status_message(code: int, st: TwoBodySettings) -> str:
    if code == kn.BUDGET:
        return (f"the two-body run needs more than {st.max_rhs_evaluations} evaluations: the "
                "riser's period is far shorter than the opening; a softer or longer riser, "
                "or drag_area_growth for the rigid system")
    if code == kn.PIECES:
        return (f"the riser went slack and taut more than {MAX_PIECES} times; add riser "
                "damping or check the riser stiffness")
    return "integration of the two-body run failed (step size underflow or a non-finite state)"


def two_body_many(cols: Mapping[str, Any], *, settings: TwoBodySettings | None = None,
                  backend: str = "auto") -> dict[str, Any]:
    """The two-body method on n cases: ``cols`` the COLUMNS (SI arrays of n; relaxation,
    altitude and ground_altitude NaN where not given; added_mass the form's code 0, 1,
    2). Returns RESULT_KEYS (float arrays), ``ground`` (bool), ``error`` (a list of n:
    the row's error message or None). backend: "auto", "numba" or "per-case"."""
    st = settings or TwoBodySettings()
    if backend not in ("auto", "numba", "per-case"):
        raise ValueError(f"backend must be 'auto', 'numba' or 'per-case', got {backend!r}")
    use_numba = backend == "numba" or (backend == "auto" and numba_enabled())
    if not use_numba:
        return _per_case(cols, st)
    from ..kernel_lock import parallel_region
    from .kernel import solve_all

    P, Y0, errors = _pack(cols, st)
    n = P.shape[0]
    out = np.full((n, kn.NOUT), np.nan)
    good = np.array([e is None for e in errors], dtype=bool)
    idx = np.flatnonzero(good)
    if idx.size:
        table = log_density_spline(82)
        S = np.array([st.kernel_rtol, st.atol_scale, float(st.history_subdivisions),
                      float(st.max_rhs_evaluations), float(MAX_PIECES)])
        with parallel_region(16):
            out[idx] = solve_all(np.ascontiguousarray(P[idx]), S,
                                 np.ascontiguousarray(table.x), np.ascontiguousarray(table.c),
                                 np.ascontiguousarray(Y0[idx]))
    for i in idx.tolist():
        code = int(out[i, kn.O_STATUS])
        if code != kn.OK:
            errors[i] = _status_message(code, st)
    failed = np.array([e is not None for e in errors], dtype=bool)
    res: dict[str, Any] = {key: np.where(failed, np.nan, out[:, col])
                           for key, col in zip(RESULT_KEYS, _OUT_COLUMNS, strict=True)}
    res["ground"] = ~failed & (out[:, kn.O_GROUND] == 1.0)
    res["evaluations"], res["steps"] = out[:, kn.O_EVALS], out[:, kn.O_STEPS]
    res["error"] = errors
    return res


def _per_case(cols: Mapping[str, Any], st: TwoBodySettings) -> dict[str, Any]:
    from .one_case import solve_two_body

    n = int(np.shape(cols["velocity"])[0])
    res: dict[str, Any] = {key: np.full(n, np.nan) for key in RESULT_KEYS}
    res["ground"] = np.zeros(n, dtype=bool)
    errors: list[str | None] = [None] * n
    for i in range(n):
        try:
            r = solve_two_body(_problem(cols, i), st)
        except (SolverError, InputError) as exc:
            errors[i] = str(exc)
            continue
        for key in RESULT_KEYS[:-1]:
            value = getattr(r, key)
            res[key][i] = math.nan if value is None else float(value)
        res["end_time_s"][i] = float(r.time_s[-1])
        res["ground"][i] = any("reached the ground" in w for w in r.warnings)
    res["error"] = errors
    return res


__all__ = ["COLUMNS", "RESULT_KEYS", "columns_from_problems", "two_body_many"]
