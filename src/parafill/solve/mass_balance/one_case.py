"""Solve the seed paper's mass-balance model for the fill time t_f.

For a trial t_f, the velocity ODE (paper Eq 16, in T) and the volume integral
(Eq 21) are integrated together from T = 0 to 1. The fill time is the t_f at
which V(T = 1) equals V_max:

- ``root``: the first crossing is bracketed on a geometric grid of trial t_f,
  then refined by Brent's method (scipy.optimize.brentq) to 1e-10 relative
  (1e-9 is the accuracy asked of the fill time);
- ``paper-steps``: the paper's own search, t_f = 0.01, 0.02, ... s, the first
  step whose volume reaches V_max.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...constants import G0, PAPER_SEARCH_STEP_S
from ...errors import InputError, NoFillError, SolverError
from ...inputs import Case
from ...models import geometry
from ...models.added_mass import ADDED_MASS
from ...models.descent import below_steady_descent_warning
from ...models.mass_balance import drag_force, momentum_rate, volume_rate
from ...results import MassBalanceResult


@dataclass(frozen=True)
class MassBalanceSettings:
    """Integrator and search settings.

    rtol, atol_scale: solve_ivp tolerances (atol is atol_scale times each state's
    natural size); method: solve_ivp method. The momentum form removes the added-mass
    stiffness (see models.mass_balance), but the drag term is still stiff for light
    payloads without added mass and for very long trial fills, so the default is
    LSODA, which switches between Adams and BDF as the problem needs (it agrees with
    DOP853 and with Radau on the velocity form to ~1e-11 where they all run);
    root_rtol: relative tolerance on t_f; max_fill_time_s: the longest t_f tried;
    paper_step_s, max_paper_steps, max_literal_steps: the paper's search (see
    :func:`find_fill_time_paper_steps`);
    history_points: uniform samples in the returned histories (40 more are spaced
    geometrically before the first, see :func:`history_grid`); gravity [m/s^2].
    """

    rtol: float = 1e-11
    atol_scale: float = 1e-13
    method: str = "LSODA"
    root_rtol: float = 1e-10
    max_fill_time_s: float = 1.0e5
    paper_step_s: float = PAPER_SEARCH_STEP_S
    max_paper_steps: int = 10_000_000
    max_literal_steps: int = 2000
    history_points: int = 201
    gravity: float = G0
    #: Right-side evaluations allowed per trial integration: a bound on every trial,
    #: so that inputs at the edge of floating point (D0 = 1e-100 m gives volumes near
    #: 1e-300 m^3, whose tolerances underflow) end in a SolverError, not a hang.
    max_rhs_evaluations: int = 400_000

    def __post_init__(self) -> None:
        """Refuse settings that would change the answer without a word (rtol = nan or
        10 moved fill times by 3-15 %) or cannot run (InputError naming the field)."""
        for name, low, high, why in _SETTING_RANGES:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) \
                    or not (math.isfinite(value) and low <= value <= high):
                raise InputError(f"MassBalanceSettings.{name}", value,
                                 f"must be a number in [{low:g}, {high:g}]: {why}")
        for name, low in _SETTING_COUNTS:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise InputError(f"MassBalanceSettings.{name}", value,
                                 f"must be a whole number >= {low}")
        if self.method not in SOLVE_IVP_METHODS:
            raise InputError("MassBalanceSettings.method", self.method,
                             "must be one of " + ", ".join(SOLVE_IVP_METHODS))


#: scipy.integrate.solve_ivp's methods.
SOLVE_IVP_METHODS: tuple[str, ...] = ("LSODA", "RK45", "RK23", "DOP853", "Radau", "BDF")

#: (setting, lowest, highest, why) of the float settings of MassBalanceSettings.
_SETTING_RANGES: tuple[tuple[str, float, float, str], ...] = (
    ("rtol", 100 * 2.220446049250313e-16, 1e-6,
     "below 100 machine epsilons scipy cannot meet it; above 1e-6 the fill time moves by "
     "more than the results' last digit"),
    ("atol_scale", 1e-300, 1e-6, "a fraction of each state's natural size"),
    ("root_rtol", 2.220446049250313e-16, 1e-3, "the relative tolerance on t_f"),
    ("max_fill_time_s", 1e-9, 1e7, "the longest trial fill time [s]"),
    ("paper_step_s", 1e-9, 10.0, "the paper's search step [s]"),
    ("gravity", 0.0, 300.0, "m/s^2"),
)

#: (setting, lowest) of the whole-number settings.
_SETTING_COUNTS: tuple[tuple[str, int], ...] = (
    ("max_paper_steps", 1), ("max_literal_steps", 1), ("history_points", 2),
    ("max_rhs_evaluations", 1000),
)


@dataclass(frozen=True)
class MassBalanceProblem:
    """The case reduced to SI floats the model needs."""

    nominal_diameter: float
    suspension_line_length: float
    drag_area: float
    effective_porosity: float
    mass: float
    rho: float
    line_stretch_velocity: float
    full_volume: float
    added_mass: str = "linear"
    #: k: mean inlet velocity over the system velocity (1 = the paper; a calibration factor)
    inflow_coefficient: float = 1.0

    @classmethod
    def from_case(cls, case: Case) -> MassBalanceProblem:
        c = case.canopy
        model = "mass-balance model"
        d0 = c.nominal_diameter
        full_volume = c.full_volume if c.full_volume is not None else geometry.hemisphere_volume(d0)
        return cls(
            nominal_diameter=d0,
            suspension_line_length=c.require("suspension_line_length", model),
            drag_area=c.require("drag_area", model),
            effective_porosity=c.require("effective_porosity", model),
            mass=case.payload.mass,
            rho=case.deployment.density,
            line_stretch_velocity=case.deployment.velocity,
            full_volume=full_volume,
            added_mass=case.model.added_mass,
            inflow_coefficient=case.model.inflow_coefficient,
        )

    def infinite_mass_fill_time(self) -> float:
        """t_f if v stayed v_L [s]: V_max / ((D0^2/pi) v_L int (1-T) T G dT)."""
        from scipy.integrate import quad

        def integrand(T: float) -> float:
            return float(volume_rate(T, 1.0, 1.0, self.nominal_diameter,
                                     self.suspension_line_length, self.effective_porosity,
                                     self.inflow_coefficient))

        integral, _ = quad(integrand, 0.0, 1.0, epsabs=0.0, epsrel=1e-12)
        if integral <= 0.0:
            return math.inf
        return self.full_volume / (self.line_stretch_velocity * integral)


    def terminal_volume_rate(self, gravity: float) -> float:
        """lim V(t_f)/t_f as t_f -> infinity [m^3/s]: Eq 21 with v at the terminal
        velocity of the growing drag area, v_t(T) = sqrt(2 m g / (rho (C_D S)max T))."""
        from scipy.integrate import quad

        if gravity <= 0.0:
            return 0.0
        k = math.sqrt(2.0 * self.mass * gravity / (self.rho * self.drag_area))

        def integrand(T: float) -> float:
            return float(volume_rate(T, k / math.sqrt(T), 1.0, self.nominal_diameter,
                                     self.suspension_line_length, self.effective_porosity,
                                     self.inflow_coefficient))

        value, _ = quad(integrand, 0.0, 1.0, epsabs=0.0, epsrel=1e-10)
        return float(value)


class _BudgetExceeded(Exception):
    """A trial integration used up MassBalanceSettings.max_rhs_evaluations."""


class _Integrator:
    """Integrates one problem for trial fill times; counts the trials."""

    def __init__(self, problem: MassBalanceProblem, settings: MassBalanceSettings) -> None:
        self.problem = problem
        self.settings = settings
        self.trials = 0
        self._added = ADDED_MASS[problem.added_mass]

    def _rhs(self, fill_time: float) -> Callable[[float, NDArray[np.float64]], list[float]]:
        pb, g = self.problem, self.settings.gravity
        added = self._added
        budget = [self.settings.max_rhs_evaluations]

        def rhs(T: float, y: NDArray[np.float64]) -> list[float]:
            budget[0] -= 1
            if budget[0] < 0:
                raise _BudgetExceeded
            m_add, _ = added(pb.rho, pb.nominal_diameter, T)
            v = y[0] / (pb.mass + m_add)
            return [
                momentum_rate(T, v, fill_time, pb.mass, pb.rho, pb.drag_area, g),
                volume_rate(T, v, fill_time, pb.nominal_diameter,
                            pb.suspension_line_length, pb.effective_porosity,
                            pb.inflow_coefficient),
                fill_time * v,
            ]

        return rhs

    def integrate(self, fill_time: float, dense: bool = False) -> Any:
        from scipy.integrate import solve_ivp

        pb, st = self.problem, self.settings
        self.trials += 1
        p0 = pb.mass * pb.line_stretch_velocity
        scale = np.array([p0, pb.full_volume, max(pb.line_stretch_velocity * fill_time, 1e-300)])
        try:
            with np.errstate(over="ignore", invalid="ignore"):  # rejected trial steps only
                sol = solve_ivp(
                    self._rhs(fill_time), (0.0, 1.0), [p0, 0.0, 0.0], method=st.method,
                    rtol=st.rtol, atol=st.atol_scale * scale, dense_output=dense,
                )
        except _BudgetExceeded:
            raise SolverError(
                f"integration of the velocity and volume equations for trial t_f = "
                f"{fill_time:.6g} s with {st.method} (rtol {st.rtol:g}) did not finish in "
                f"{st.max_rhs_evaluations:,} right-side evaluations; the inputs are at the "
                f"edge of what floating point resolves (D0 = {pb.nominal_diameter:.3g} m, "
                f"V_max = {pb.full_volume:.3g} m^3)") from None
        if not sol.success or not np.all(np.isfinite(sol.y[:, -1])):
            raise SolverError(
                f"integration of the velocity and volume equations failed for trial "
                f"t_f = {fill_time:.6g} s with {st.method} (rtol {st.rtol:g}): {sol.message}"
            )
        return sol

    def full_volume_at(self, fill_time: float) -> float:
        """V(T = 1) [m^3] for a trial fill time."""
        return float(self.integrate(fill_time).y[1, -1])


def _bracket(integ: _Integrator) -> tuple[float, float, float, float]:
    """(t_lo, V_lo, t_hi, V_hi) with V_lo < V_max <= V_hi: the first crossing on a
    geometric grid (ratio 1.5) started below the infinite-mass estimate."""
    pb, st = integ.problem, integ.settings
    v_max = pb.full_volume
    guess = pb.infinite_mass_fill_time()
    if not math.isfinite(guess):
        guess = 10.0 * pb.nominal_diameter / pb.line_stretch_velocity
    t_lo = 0.25 * guess
    v_lo = integ.full_volume_at(t_lo)
    while v_lo >= v_max:  # gravity sped the system up: start lower
        t_lo *= 0.125
        v_lo = integ.full_volume_at(t_lo)
        if t_lo < 1e-12:
            raise SolverError("could not find a trial fill time short enough to under-fill")
    best = v_lo
    t = t_lo
    falling = 0
    slope = pb.terminal_volume_rate(st.gravity)
    while t < st.max_fill_time_s:
        t_next = min(1.5 * t, st.max_fill_time_s)
        v_next = integ.full_volume_at(t_next)
        if v_next >= v_max:
            return t, v_lo, t_next, v_next
        falling = falling + 1 if v_next < v_lo else 0
        best = max(best, v_next)
        t, v_lo = t_next, v_next
        if slope <= 0.0 and falling >= 3:
            # long fills approach V = slope * t_f + const: it only falls from here
            raise NoFillError(_no_fill_reason(pb, t, best) + (
                f"; at terminal velocity the net inflow is negative "
                f"({slope:.3g} m^3 per second of fill time), so longer fills hold less air"))
    raise NoFillError(_no_fill_reason(pb, st.max_fill_time_s, best))


def _no_fill_reason(pb: MassBalanceProblem, t_max: float, best_volume: float) -> str:
    g0 = float(geometry.net_inflow_factor(pb.nominal_diameter, pb.suspension_line_length,
                                          pb.effective_porosity, 0.0,
                                          pb.inflow_coefficient))
    why = (
        f"the canopy cannot fill: with trial fill times up to {t_max:g} s the volume "
        f"reached at most {best_volume:.4g} m^3 of V_max = {pb.full_volume:.4g} m^3"
    )
    if g0 < 0:
        why += (
            f"; the outflow through the cloth (2C = {2 * pb.effective_porosity:g}) exceeds the "
            f"inflow through the mouth early in the fill (inlet/projected area ratio "
            f"{(g0 + 2 * pb.effective_porosity) / pb.inflow_coefficient:.3g} at line "
            f"stretch); lower the effective porosity or lengthen the suspension lines"
        )
    return why


def find_fill_time_root(integ: _Integrator) -> float:
    """t_f [s] with V(t_f) = V_max, by brentq to root_rtol relative."""
    from scipy.optimize import brentq

    v_max = integ.problem.full_volume
    t_lo, _, t_hi, _ = _bracket(integ)
    root, info = brentq(
        lambda t: integ.full_volume_at(t) - v_max, t_lo, t_hi,
        xtol=1e-300, rtol=integ.settings.root_rtol, maxiter=200, full_output=True,
    )
    if not info.converged:
        raise SolverError(f"brentq did not converge on t_f in [{t_lo:g}, {t_hi:g}] s: {info.flag}")
    return float(root)


def find_fill_time_paper_steps(integ: _Integrator) -> float:
    """The paper's search: the first t_f = k * step whose V(t_f) >= V_max [s].

    The steps are taken one by one, as the paper does, up to ``max_literal_steps``
    (2000, i.e. 20 s at the paper's 0.01 s). A longer fill would need thousands of
    integrations, so beyond that the root is found first and the step is placed by
    it: k = ceil(t_root / step), checked by integrating V(k step) >= V_max and
    V((k - 1) step) < V_max, which is the same answer wherever V(t_f) rises through
    V_max once (the root search itself takes the first crossing it meets).
    """
    pb, st = integ.problem, integ.settings
    h = st.paper_step_s
    best = 0.0
    for k in range(1, min(st.max_literal_steps, st.max_paper_steps) + 1):
        v = integ.full_volume_at(k * h)
        if v >= pb.full_volume:
            return k * h
        best = max(best, v)
    if st.max_literal_steps >= st.max_paper_steps:
        raise NoFillError(_no_fill_reason(pb, st.max_paper_steps * h, best))
    k = math.ceil(find_fill_time_root(integ) / h)
    while integ.full_volume_at(k * h) < pb.full_volume:  # root just below k * h
        k += 1
    while k > 1 and integ.full_volume_at((k - 1) * h) >= pb.full_volume:
        k -= 1
    return k * h


def solve_mass_balance(
    case: Case | MassBalanceProblem,
    settings: MassBalanceSettings | None = None,
    search: str | None = None,
) -> MassBalanceResult:
    """Fill time, fill distance, velocity, peak force and histories by the seed model.

    ``search`` overrides the case's ``model.fill_time_search`` ('root' or 'paper-steps').
    """
    st = settings or MassBalanceSettings()
    warnings: tuple[str, ...] = ()
    if isinstance(case, Case):
        problem = MassBalanceProblem.from_case(case)
        search = search or case.model.fill_time_search
        warnings = _case_warnings(case) + _slow_deployment_warnings(case)
    else:
        problem = case
        search = search or "root"
    integ = _Integrator(problem, st)
    if search == "paper-steps":
        t_f = find_fill_time_paper_steps(integ)
    elif search == "root":
        t_f = find_fill_time_root(integ)
    else:
        raise SolverError(f"unknown fill_time_search {search!r}: use 'root' or 'paper-steps'")
    result = _result(integ, t_f, search)
    v_min = float(np.min(result.volume_m3))
    if v_min < 0.0:
        warnings += (
            f"the model's canopy volume goes negative early in the fill (down to "
            f"{v_min:.4g} m^3, V_max = {problem.full_volume:.4g} m^3): the cloth's outflow "
            f"(2C = {2 * problem.effective_porosity:g}) exceeds the mouth's inflow at first, "
            "which no real canopy does; the fill time is outside the model's validity",
        )
    return replace(result, warnings=warnings)


#: Above this line-stretch speed [m/s], Mach 0.3 at sea level (0.3 x 340.3 m/s), the seed
#: model's incompressible flow is in doubt.
MACH_03_SPEED_M_S = 0.3 * 340.3
#: The seed model's case warnings as str.format templates of one value each.
OFF_VERTICAL_WARNING = ("the seed model flies straight down with all of the weight along "
                        "the path; flight_path_angle = {:g} deg is not used by it")
COMPRESSIBLE_WARNING = "v_L = {:g} m/s is above Mach 0.3: the model is incompressible"


def case_warning_rules(velocity: Any, flight_path_angle: Any) -> tuple[tuple[Any, str, Any], ...]:
    """Where the case lies outside what the seed model assumes, as (condition, template,
    value) on scalars or arrays (the batch formats the templates on arrays): a flight
    path off the vertical, and v_L above Mach 0.3."""
    return ((flight_path_angle != 90.0, OFF_VERTICAL_WARNING, flight_path_angle),
            (velocity > MACH_03_SPEED_M_S, COMPRESSIBLE_WARNING, velocity))


def _case_warnings(case: Case) -> tuple[str, ...]:
    """Where the case lies outside what the seed model assumes (case_warning_rules)."""
    rules = case_warning_rules(case.deployment.velocity, case.deployment.flight_path_angle)
    return tuple(template.format(value) for on, template, value in rules if on)


def _slow_deployment_warnings(case: Case) -> tuple[str, ...]:
    """A warning when v_L is below the steady descent rate (the shock factor is then
    meaningless; models.descent)."""
    if case.canopy.drag_area is None:
        return ()
    slow = below_steady_descent_warning(case.deployment.velocity, case.payload.mass, G0,
                                        case.deployment.density, case.canopy.drag_area)
    return () if slow is None else (slow,)


def history_grid(points: int) -> NDArray[np.float64]:
    """The T grid of the histories: ``points`` uniform samples of [0, 1] plus 40
    geometric ones below the first, where light payloads have their added-mass layer."""
    uniform = np.linspace(0.0, 1.0, points)
    early = np.geomspace(1e-7, uniform[1], 40, endpoint=False)
    return np.unique(np.concatenate([uniform, early]))


#: Local maxima of the sampled force refined by _peak_force, the highest first.
PEAK_CANDIDATES: int = 8


def _peak_force(
    T: NDArray[np.float64], force: NDArray[np.float64], force_at: Callable[[float], float]
) -> tuple[float, float]:
    """(T_peak, F_peak): the largest F, from the local maxima of F on the grid (the
    PEAK_CANDIDATES highest) and the highest sample (wherever it is), each refined
    between its neighbours. Every hump is refined, not only the highest
    sample: a narrow peak between two samples can sit below another hump's samples
    (light payloads: an early peak in the added-mass layer, a second rise later)."""
    from scipy.optimize import minimize_scalar

    i_max = int(np.argmax(force))
    best_T, best_f = float(T[i_max]), float(force[i_max])
    inner = np.flatnonzero((force[1:-1] >= force[:-2]) & (force[1:-1] >= force[2:])) + 1
    top = inner[np.argsort(force[inner])[::-1][:PEAK_CANDIDATES]]
    for i in np.unique(np.append(top, i_max)):
        lo, hi = T[max(i - 1, 0)], T[min(i + 1, len(T) - 1)]
        opt = minimize_scalar(lambda x: -force_at(x), bounds=(lo, hi), method="bounded",
                              options={"xatol": 1e-12 * max(hi, 1e-300)})
        if -opt.fun > best_f:
            best_T, best_f = float(opt.x), float(-opt.fun)
    return best_T, best_f


def _sample(
    problem: MassBalanceProblem, sol: Any, T: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """(state, v [m/s], F [N]) of a dense solution at the normalised times T."""
    added = ADDED_MASS[problem.added_mass]
    state = sol.sol(T)
    m_add = np.array([added(problem.rho, problem.nominal_diameter, x)[0] for x in T])
    v = state[0] / (problem.mass + m_add)
    force = np.asarray(drag_force(problem.rho, problem.drag_area, T, v), dtype=float)
    return state, v, force


def _result(integ: _Integrator, t_f: float, search: str) -> MassBalanceResult:
    pb, st = integ.problem, integ.settings
    sol = integ.integrate(t_f, dense=True)
    added = ADDED_MASS[pb.added_mass]

    def velocity(T: float) -> float:
        return float(sol.sol(T)[0] / (pb.mass + added(pb.rho, pb.nominal_diameter, T)[0]))

    def force_at(T: float) -> float:
        return float(drag_force(pb.rho, pb.drag_area, T, velocity(T)))

    T = history_grid(st.history_points)
    state, v, force = _sample(pb, sol, T)
    # the peak: on the history grid and the integrator's own steps, which crowd
    # where the motion changes fast (the added-mass layer of a light payload)
    steps = np.unique(np.concatenate([T, sol.t]))
    step_force = np.array([force_at(x) for x in steps])
    T_peak, f_peak = _peak_force(steps, step_force, force_at)
    q_full = 0.5 * pb.rho * pb.line_stretch_velocity**2 * pb.drag_area
    return MassBalanceResult(
        fill_time_s=t_f,
        fill_distance_m=float(sol.y[2, -1]),
        velocity_at_full_inflation_m_s=velocity(1.0),
        peak_force_N=f_peak,
        peak_force_time_s=T_peak * t_f,
        opening_shock_factor=f_peak / q_full,
        full_volume_m3=pb.full_volume,
        effective_fill_constant=t_f * pb.line_stretch_velocity / pb.nominal_diameter,
        time_s=T * t_f,
        velocity_m_s=v,
        volume_m3=state[1],
        projected_diameter_m=geometry.projected_diameter(pb.nominal_diameter, T),
        inlet_diameter_m=geometry.inlet_diameter(pb.nominal_diameter, pb.suspension_line_length, T),
        force_N=force,
        fill_time_search=search,
        added_mass=pb.added_mass,
        trials=integ.trials,
    )


def trial_history(
    case_or_problem: Case | MassBalanceProblem,
    fill_time_s: float,
    points: int = 201,
    settings: MassBalanceSettings | None = None,
) -> dict[str, NDArray[np.float64]]:
    """Histories for one trial fill time, solved or not (the curves of paper Fig 2).

    Integrates the same equations as the search (paper Eqs 16 corrected, 19, 21)
    from T = 0 to 1 with t = T * fill_time_s, and returns ``points`` samples:
    time_s [s], velocity_m_s [m/s], volume_m3 [m^3] (V(T), reaching V(t_f) at the
    end, which equals V_max only at the fill time) and force_N [N], on the grid of
    :func:`history_grid` (``points`` uniform samples plus 40 early ones).
    """
    if not (math.isfinite(fill_time_s) and fill_time_s > 0.0):
        raise InputError("fill_time_s", fill_time_s, "a trial fill time must be finite and > 0 s")
    if points < 2:
        raise InputError("points", points, "at least 2 samples are needed")
    problem = (MassBalanceProblem.from_case(case_or_problem)
               if isinstance(case_or_problem, Case) else case_or_problem)
    integ = _Integrator(problem, settings or MassBalanceSettings())
    sol = integ.integrate(float(fill_time_s), dense=True)
    T = history_grid(points)
    state, v, force = _sample(problem, sol, T)
    return {"time_s": T * fill_time_s, "velocity_m_s": v, "volume_m3": state[1], "force_N": force}
