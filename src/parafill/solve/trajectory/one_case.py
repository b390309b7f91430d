"""Integrate the drag-area growth model (CPAS form, reefing stages) on a 2-D
point-mass trajectory, from line stretch to steady descent.

The physics is in :mod:`parafill.models.drag_area_growth`; the case's inputs are
gathered into a :class:`TrajectoryProblem` by :mod:`parafill.solve.trajectory.setup`.
This module integrates the equations of motion with
``scipy.integrate.solve_ivp`` piece by piece (every kink of the drag-area curve and
every disreef is a piece boundary, so no step straddles one), stops at steady descent
with a terminal event, and builds a :class:`parafill.results.DragAreaGrowthResult`.

The runner :func:`run_drag_area_growth` is the ``drag_area_growth`` record's one-case
runner in the method registry (:mod:`parafill.methods`). It returns None when the case has no drag
area or no fill constant (from the case, its reefing stages or the catalogue).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...atmosphere import ALTITUDE_MAX_M, ALTITUDE_MIN_M, LAYER_BASES_M, log_density_spline
from ...errors import InputError, SolverError, check_type
from ...inputs import Case
from ...models import drag_area_growth as dag
from ...models.added_mass import ADDED_MASS
from ...models.knacke import LINEAR_FORM_RANGE_M_S
from ...results import DragAreaGrowthResult

# The case -> problem set-up is in trajectory.setup.
from .setup import TrajectoryProblem, TrajectorySettings, _check_ground
from .summary import build_result

Rhs = Callable[[float, NDArray[np.float64]], tuple[float, ...]]

#: Largest lag behind the local steady descent rate, as a fraction of it, for which
#: the linearised quasi-steady velocity (models.drag_area_growth) is trusted.
QUASI_STEADY_MAX_LAG: float = 0.05

#: Top [km] of the ln rho table (atmosphere.log_density_spline): the whole standard.
FULL_TABLE_KM: int = 82

#: Altitudes [m] where d ln rho/dh has a kink: the layer bases of the US Standard
#: Atmosphere 1976 and 0 m, where ambiance joins two formulas. A piece ends where the
#: trajectory crosses one: a step across a kink loses the integrator's order (a
#: 20 km crossing cost 1.5e-6 in the peak force at rtol 1e-10).
DENSITY_KINKS_M: tuple[float, ...] = (0.0, *LAYER_BASES_M)
#: A kink closer than this [m] to a piece's start is the one it starts on.
KINK_CLEARANCE_M: float = 1e-6
#: Subintervals of each step of a descent piece where steady_gap is sampled
#: (_Integrator.first_steady_time).
STEADY_SAMPLES: int = 4
#: A steady-descent stop within this fraction of max(t, 1 s) of a piece's start is
#: taken at the start.
STEADY_AT_START: float = 1e-12


# ---------------------------------------------------------------- density


class _Density:
    """rho(h) [kg/m^3] and d ln rho/dh [1/m]: constant, or the standard atmosphere."""

    def __init__(self, problem: TrajectoryProblem, gravity: float) -> None:
        self.constant = problem.altitude is None
        self.rho0 = problem.density
        if not self.constant:
            assert problem.altitude is not None
            if problem.altitude < ALTITUDE_MIN_M + 1.0:
                raise InputError("deployment.altitude", problem.altitude,
                                 f"the trajectory needs room to fall: at least "
                                 f"{ALTITUDE_MIN_M + 1.0:g} m")
            climb = 0.0
            if problem.flight_path_angle_deg < 0.0 and gravity > 0.0:
                up = problem.velocity * math.sin(math.radians(-problem.flight_path_angle_deg))
                climb = up * up / (2.0 * gravity)
            top = problem.altitude + climb + 1000.0
            if top > ALTITUDE_MAX_M + 1000.0:
                raise InputError("deployment.altitude", problem.altitude,
                                 f"the trajectory would climb above {ALTITUDE_MAX_M:g} m, "
                                 "the top of the US Standard Atmosphere 1976")
            # one table for the whole atmosphere (cached), the one the compiled kernel uses
            self.spline = log_density_spline(FULL_TABLE_KM)
            self.slope = self.spline.derivative()
            # the table's range: a trial stage of a step may overshoot it, where the
            # cubic's extrapolation would overflow
            self.lo, self.hi = float(self.spline.x[0]), float(self.spline.x[-1])
            # the spline's pieces as floats: rho(h) of one state without scipy's call
            # overhead (about 60 us a call, most of a two-body step at altitude)
            self._x = self.spline.x.tolist()
            self._c = self.spline.c.T.tolist()
        _check_ground(problem.altitude, problem.ground_altitude)
        #: The run stops here [m]: the ground, else the bottom of the atmosphere model.
        self.ground = problem.ground_altitude
        self.floor_altitude = (problem.ground_altitude if problem.ground_altitude is not None
                               else ALTITUDE_MIN_M + 1.0)

    def rho(self, h: float) -> float:
        if self.constant:
            return self.rho0
        # the spline's value as scipy's PPoly computes it (same piece, same sums)
        h = min(max(h, self.lo), self.hi)
        i = min(max(bisect.bisect_right(self._x, h) - 1, 0), len(self._c) - 1)
        c0, c1, c2, c3 = self._c[i]
        d = h - self._x[i]
        z = d * d
        return math.exp(c3 + c2 * d + c1 * z + c0 * (z * d))

    def rho_array(self, h: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.constant:
            return np.full_like(h, self.rho0)
        return np.asarray(np.exp(self.spline(np.clip(h, self.lo, self.hi))), dtype=float)

    def log_gradient(self, h: float) -> float:
        return 0.0 if self.constant else float(self.slope(min(max(h, self.lo), self.hi)))


# ---------------------------------------------------------------- integration


@dataclass
class _Piece:
    stage: int
    curve: dag.StageCurve
    sol: Any
    t0: float
    t1: float


@dataclass
class _Run:
    pieces: list[_Piece] = field(default_factory=list)
    curves: list[dag.StageCurve] = field(default_factory=list)
    #: Speed [m/s] at the start of each stage.
    start_velocities: list[float] = field(default_factory=list)
    steady: bool = False
    #: True when the run stopped at the bottom of the atmosphere model or the ground.
    floor: bool = False
    #: True when the run stopped at deployment.ground_altitude.
    ground: bool = False
    #: True when the ground came before the last stage had fully opened (fill + ramp).
    ground_before_opening: bool = False
    warnings: list[str] = field(default_factory=list)


class _Integrator:
    """Integrates one problem through its stages."""

    def __init__(self, problem: TrajectoryProblem, settings: TrajectorySettings) -> None:
        self.pb = problem
        self.st = settings
        self.density = _Density(problem, settings.gravity)
        self._added = ADDED_MASS[problem.added_mass]
        self.p0 = problem.mass * problem.velocity
        self.evaluations = 0

    # -- functions of the state
    def added_mass(self, rho: float, drag_area: float) -> float:
        """m_a [kg] by the case's form, with T = C_D S/(C_D S)_full clipped to [0, 1]
        (the seed paper's Eq 19 makes T the drag-area fraction)."""
        T = min(max(drag_area / self.pb.full_drag_area, 0.0), 1.0)
        return self._added(rho, self.pb.nominal_diameter, T)[0]

    def velocity(self, t: float, y: NDArray[np.float64], curve: dag.StageCurve) -> float:
        rho = self.density.rho(float(y[3]))
        return float(y[0]) / (self.pb.mass + self.added_mass(rho, float(curve(t))))

    def _rhs(self, curve: dag.StageCurve) -> Rhs:
        pb, g, dens = self.pb, self.st.gravity, self.density

        budget = self.st.max_rhs_evaluations

        def rhs(t: float, y: NDArray[np.float64]) -> tuple[float, ...]:
            self.evaluations += 1
            if self.evaluations > budget:
                raise SolverError(self._budget_message(t))
            cds = float(curve(t))
            rho = dens.rho(float(y[3]))
            return dag.trajectory_rates(float(y[0]), float(y[1]), pb.mass,
                                        self.added_mass(rho, cds), rho, cds, g)

        return rhs

    def _budget_message(self, t: float) -> str:
        pb, g = self.pb, self.st.gravity
        vt = float(dag.steady_descent_rate(pb.mass, g, pb.density, pb.full_drag_area))
        return (f"the trajectory needs more than {self.st.max_rhs_evaluations} evaluations "
                f"(stopped at t = {t:.4g} s): a stage lasts far longer than the system's "
                f"response time v_t/(2 g) = {vt / (2.0 * g) if g > 0 else math.inf:.3g} s "
                "(a near-zero line-stretch speed or a very late disreef); check "
                "deployment.velocity and reefing[].disreef_time")

    # -- events
    def _events(self, curve: dag.StageCurve, steady: bool,
                h0: float) -> tuple[list[str], list[Any]]:
        """(names, terminal event functions) for one piece starting at altitude h0."""

        def stall(t: float, y: NDArray[np.float64]) -> float:
            return float(y[0]) - 1e-9 * self.p0

        def floor(t: float, y: NDArray[np.float64]) -> float:
            return float(y[3]) - self.density.floor_altitude

        def steady_gap(t: float, y: NDArray[np.float64]) -> float:
            return self.steady_gap(t, y, curve)

        steady_gap.direction = -1  # type: ignore[attr-defined]
        named: list[tuple[str, Any]] = [("stall", stall)]
        if not self.density.constant:
            named.append(("floor", floor))
        if steady:
            named.append(("steady", steady_gap))
        if not self.density.constant:
            for kink in DENSITY_KINKS_M:
                if abs(h0 - kink) > KINK_CLEARANCE_M:
                    named.append(("layer", _kink_event(kink)))
        for _, fn in named:
            fn.terminal = True
        return [n for n, _ in named], [f for _, f in named]

    def steady_gap(self, t: float, y: NDArray[np.float64], curve: dag.StageCurve) -> float:
        """max(|v - v_q|/v_t, |cos gamma|) - tolerance: negative at steady descent
        (positive while the lag v_t - v_q exceeds QUASI_STEADY_MAX_LAG of v_t)."""
        return self._steady_parts(t, y, curve)[0]

    def _steady_parts(self, t: float, y: NDArray[np.float64],
                      curve: dag.StageCurve) -> tuple[float, float]:
        """(steady_gap, (v - v_q)/v_t): the gap and the signed speed term."""
        pb, g = self.pb, self.st.gravity
        h, gamma = float(y[3]), float(y[1])
        rho = self.density.rho(h)
        v = self.velocity(t, y, curve)
        vt = float(dag.steady_descent_rate(pb.mass, g, rho, pb.full_drag_area))
        vq = float(dag.quasi_steady_velocity(vt, g, self.density.log_gradient(h), v, gamma))
        lag = (v - vq) / vt
        if abs(vq - vt) > QUASI_STEADY_MAX_LAG * vt:  # the linearisation does not hold
            return 1.0, lag
        return max(abs(lag), abs(math.cos(gamma))) - self.st.steady_tolerance, lag

    def first_steady_time(self, sol: Any, curve: dag.StageCurve, t_end: float) -> float | None:
        """The first time in [t0, t_end] of a solved descent piece where steady_gap
        reaches zero, or None. solve_ivp's event sees only sign changes between step
        ends: in thin air the gap can dip below zero for a few seconds and rise again,
        inside one step. So each step's dense output is sampled at STEADY_SAMPLES
        subintervals; a bracket is a sample pair whose gap goes from positive to <= 0,
        or whose signed speed term (v - v_q)/v_t changes sign (the gap's dip as v
        crosses v_q, however narrow) if the gap is <= 0 where that term is zero; the
        root is found by brentq. The samples are screened on arrays (_steady_screen),
        then checked one by one from the first pair the screen flags."""
        from scipy.optimize import brentq

        def gap(t: float) -> float:
            return self.steady_gap(t, sol.sol(t), curve)

        def lag(t: float) -> float:
            return self._steady_parts(t, sol.sol(t), curve)[1]

        ts = np.asarray(sol.sol.ts, dtype=float)
        ts = ts[ts <= t_end]
        if ts[-1] < t_end:
            ts = np.append(ts, t_end)
        grid = np.concatenate([ts[:1], *(np.linspace(lo, hi, STEADY_SAMPLES + 1)[1:]
                                          for lo, hi in zip(ts[:-1], ts[1:], strict=True))])
        g, lg = self._steady_screen(grid, np.asarray(sol.sol(grid), dtype=float), curve)
        flagged = (g[1:] <= 0.0) | (((lg[:-1] > 0.0) != (lg[1:] > 0.0))
                                    & (np.maximum(g[:-1], g[1:]) < 1.0))
        if g[0] > 0.0 and not flagged.any():
            return None
        first = 0 if g[0] <= 0.0 else int(np.argmax(flagged))
        t_a = float(grid[first])
        g_a, l_a = self._steady_parts(t_a, sol.sol(t_a), curve)
        if g_a <= 0.0:
            return t_a
        xtol = 4.0 * np.finfo(float).eps * max(abs(t_end), 1.0)
        for t_b in grid[first + 1:].tolist():
            g_b, l_b = self._steady_parts(t_b, sol.sol(t_b), curve)
            top = None
            if g_b <= 0.0:
                top = t_b
            elif (l_a > 0.0) != (l_b > 0.0) and max(g_a, g_b) < 1.0:
                t_z = float(brentq(lag, t_a, t_b, xtol=xtol))
                if gap(t_z) <= 0.0:
                    top = t_z
            if top is not None:
                return float(brentq(gap, t_a, top, xtol=xtol)) if top > t_a else top
            t_a, g_a, l_a = t_b, g_b, l_b
        return None

    def _steady_screen(self, t: NDArray[np.float64], y: NDArray[np.float64],
                       curve: dag.StageCurve) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """_steady_parts on arrays (states y (5, n) at times t) on a descent piece,
        where the drag area is the stage's final value, so the added mass is
        proportional to rho (every ADDED_MASS form is)."""
        pb, g = self.pb, self.st.gravity
        h, gamma = y[3], y[1]
        rho = self.density.rho_array(h)
        slope = (np.zeros_like(h) if self.density.constant
                 else self.density.slope(np.clip(h, self.density.lo, self.density.hi)))
        v = y[0] / (pb.mass + rho * self.added_mass(1.0, float(curve(float(t[0])))))
        vt = np.sqrt(2.0 * pb.mass * g / (rho * pb.full_drag_area))
        vq = dag.quasi_steady_velocity(vt, g, slope, v, gamma)
        lag = (v - vq) / vt
        gap = np.maximum(np.abs(lag), np.abs(np.cos(gamma))) - self.st.steady_tolerance
        return np.where(np.abs(vq - vt) > QUASI_STEADY_MAX_LAG * vt, 1.0, gap), lag

    # -- pieces
    def integrate_piece(self, curve: dag.StageCurve, t0: float, t1: float,
                        y0: NDArray[np.float64], steady: bool
                        ) -> tuple[Any, str | None, float, NDArray[np.float64]]:
        """(solve_ivp solution, name of the terminal event that stopped it or None,
        end time, end state). On a steady piece the end is the first time steady_gap
        reaches zero (first_steady_time) when that comes before solve_ivp's end."""
        from scipy.integrate import solve_ivp

        st = self.st
        length = max(self.pb.velocity * (t1 - t0), 1.0)
        scale = np.array([self.p0, 1.0, length, max(length, abs(float(y0[3]))), length])
        names, events = self._events(curve, steady, float(y0[3]))
        with np.errstate(all="ignore"):  # extreme inputs: overflow is handled below
            sol = solve_ivp(self._rhs(curve), (t0, t1), y0, method=st.method, rtol=st.rtol,
                            atol=st.atol_scale * scale, dense_output=True, events=events)
        if not sol.success or not np.all(np.isfinite(sol.y[:, -1])):
            raise SolverError(f"integration of the trajectory failed on t = [{t0:.6g}, "
                              f"{t1:.6g}] s with {st.method} (rtol {st.rtol:g}): {sol.message}")
        fired = next((n for n, te in zip(names, sol.t_events, strict=True) if te.size), None)
        if sol.status != 1:
            fired = None
        t_end, y_end = float(sol.t[-1]), sol.y[:, -1].copy()
        if steady and fired != "stall":
            t_s = self.first_steady_time(sol, curve, t_end)
            if t_s is not None:
                fired = "steady"
                if t_s <= t0 + STEADY_AT_START * max(abs(t0), 1.0):
                    # at the piece's start (a density kink, where v_q jumps with the
                    # slope of ln rho): no piece of round-off length
                    t_end, y_end = t0, np.array(y0, dtype=float)
                elif t_s < t_end:
                    t_end, y_end = t_s, np.asarray(sol.sol(t_s), dtype=float)
        if fired == "stall":
            raise SolverError(
                f"the speed fell to zero at t = {t_end:.4g} s (a climbing deployment "
                "stalled): the point-mass model cannot continue; use a larger "
                "deployment.flight_path_angle")
        return sol, fired, t_end, y_end


def _kink_event(kink: float) -> Callable[[float, NDArray[np.float64]], float]:
    """The event h - kink (a piece ends where the altitude crosses a density kink)."""

    def crossing(t: float, y: NDArray[np.float64]) -> float:
        return float(y[3]) - kink

    return crossing


def _stage_curve(integ: _Integrator, i: int, t_s: float, y: NDArray[np.float64],
                 start_area: float) -> tuple[dag.StageCurve, float]:
    """The curve of stage i started at t_s in state y, and the speed there."""
    pb, st = integ.pb, integ.st
    stage = pb.stages[i]
    probe = dag.StageCurve(t_s, start_area, stage.drag_area, 1.0, 1.0, 1.0, 0.0)
    v_s = integ.velocity(t_s, y, probe)
    t_f = float(dag.stage_fill_time(stage.fill_constant, stage.diameter, v_s))
    if not t_f <= st.max_fill_time_s:
        name = "the full canopy" if i == len(pb.stages) - 1 else f"reefing[{i}]"
        raise SolverError(
            f"{name} would take t_f = n D / v = {stage.fill_constant:g} x {stage.diameter:.4g} m"
            f" / {v_s:.4g} m/s = {t_f:.4g} s to fill, more than {st.max_fill_time_s:g} s: "
            "the fill-constant law does not describe an opening at this speed")
    relax = st.ramp_down_fraction if pb.relaxation is None else pb.relaxation
    t_k = relax * t_f if pb.overinflation > 1.0 else 0.0
    return dag.StageCurve(t_s, start_area, stage.drag_area, t_f, pb.growth_exponent,
                  pb.overinflation, t_k), v_s


def _integrate(integ: _Integrator) -> _Run:
    """All pieces, stage after stage, from line stretch to the end of the run."""
    pb = integ.pb
    y = np.array([integ.p0, math.radians(pb.flight_path_angle_deg), 0.0,
                  pb.altitude if pb.altitude is not None else 0.0, 0.0])
    run = _Run()
    t, area = 0.0, integ.st.initial_drag_area_m2
    for i in range(len(pb.stages)):
        y, end = _run_stage(integ, run, i, t, y, area)
        if run.steady or run.floor:
            break
        t, area = end, float(run.curves[-1](end))
    return run


def _run_stage(integ: _Integrator, run: _Run, i: int, t: float, y: NDArray[np.float64],
               area: float) -> tuple[NDArray[np.float64], float]:
    """Integrate stage i from t (state y, drag area ``area``) to its disreef, or for
    the last stage to steady descent; returns (state, time) at the stage's end."""
    st, last = integ.st, len(integ.pb.stages) - 1
    curve, v_s = _stage_curve(integ, i, t, y, area)
    run.curves.append(curve)
    run.start_velocities.append(v_s)
    _check_fill_law_speed(run, i, last, v_s)
    filled, opened = t + curve.fill_time, t + curve.fill_time + curve.ramp_down_time
    if i < last:
        end = float(integ.pb.stages[i].disreef_time or 0.0)
        if end < filled:
            run.warnings.append(
                f"reefing[{i}]: disreef at {end:.4g} s comes before the stage has filled "
                f"({filled:.4g} s): the next stage starts from the partly filled drag area")
    else:
        end = opened + (st.max_descent_time_s if st.gravity > 0.0 else 0.0)
    t0 = t
    for t1 in sorted({min(x, end) for x in (filled, opened, end)}):
        if t1 <= t0:
            continue
        steady = i == last and t0 >= opened and st.gravity > 0.0
        if steady and integ.steady_gap(t0, y, curve) <= 0.0:
            run.steady = True
            break
        while True:  # restarted where the trajectory crosses a density kink
            sol, fired, t_end, y = integ.integrate_piece(curve, t0, t1, y, steady)
            if t_end > t0 or not run.pieces:
                run.pieces.append(_Piece(i, curve, sol, t0, t_end))
            if fired != "layer":
                break
            t0 = t_end
            if t0 >= t1:
                fired = None
                break
        if fired == "steady":
            run.steady = True
            break
        if fired == "floor":
            _at_floor(integ, run, t_end, i == last, curve)
            break
        t0 = t1
    return y, end


def _check_fill_law_speed(run: _Run, i: int, last: int, v_s: float) -> None:
    """Warn when a stage starts outside the speeds where Knacke states t_f = n D/v."""
    lo, hi = LINEAR_FORM_RANGE_M_S
    if not lo <= v_s <= hi:
        name = "the full canopy" if i == last else f"reefing[{i}]"
        run.warnings.append(
            f"{name} starts filling at {v_s:.4g} m/s, outside {lo:.4g}-{hi:.4g} m/s where "
            "Knacke states t_f = n D/v (NWC TP 6575 p. 5-44): its fill time is uncertain")


def _at_floor(integ: _Integrator, run: _Run, t_end: float, last: bool,
              curve: dag.StageCurve) -> None:
    """The run reached the ground (a result, flagged when the opening had not finished)
    or the bottom of the atmosphere model (an error before full inflation)."""
    run.floor = True
    opened = curve.start_time + curve.fill_time + curve.ramp_down_time
    if integ.density.ground is not None:
        run.ground = True
        run.ground_before_opening = not last or t_end < opened
        return
    if not last or t_end < curve.start_time + curve.fill_time:
        raise SolverError(
            f"the trajectory reached {ALTITUDE_MIN_M:g} m, the bottom of the US Standard "
            f"Atmosphere 1976, at t = {t_end:.4g} s, before the canopy had fully opened: "
            "raise deployment.altitude or shorten the disreef times")


def solve_trajectory(
    problem: TrajectoryProblem | Case, settings: TrajectorySettings | None = None
) -> DragAreaGrowthResult:
    """Integrate the drag-area growth model from line stretch to steady descent.

    Raises InputError when a case lacks the drag area or the fill constant.
    """
    check_type(problem, (Case, TrajectoryProblem), "problem",
               "a parafill.Case or a TrajectoryProblem")
    st = check_type(settings or TrajectorySettings(), TrajectorySettings, "settings",
                    "a TrajectorySettings or None")
    if isinstance(problem, Case):
        built = TrajectoryProblem.from_case(problem, st)
        if built is None:
            raise InputError("canopy.fill_constant", None, "the drag-area growth model needs "
                             "canopy.drag_area and canopy.fill_constant (or canopy.type)")
        problem = built
    integ = _Integrator(problem, st)
    return build_result(integ, _integrate(integ))


def run_drag_area_growth(case: Case) -> DragAreaGrowthResult | None:
    """The drag-area growth model (CPAS form) on a 2-D trajectory; None when the case
    has no drag area or no fill constant from any source."""
    check_type(case, Case, "case", "a parafill.Case")
    problem = TrajectoryProblem.from_case(case)
    return None if problem is None else solve_trajectory(problem)
