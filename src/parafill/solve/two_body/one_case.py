"""Integrate the two-body method (:mod:`parafill.models.two_body`) for one case with
``scipy.integrate.solve_ivp`` and build a :class:`parafill.results.TwoBodyResult`.

The run is integrated piece by piece: every kink of the canopy's drag-area curve (end
of a stage's fill, end of its overinflation ramp-down, a disreef) ends a piece, and so
does every instant the riser comes taut when it is damped (its tension jumps there by
c dx/dt), so no step straddles a jump. It starts at line stretch (the riser just taut,
the body moving away from the canopy at ``deployment.snatch_velocity``) and ends
``settle_fill_times`` fill times after the opening, or at the ground.

The peaks (and the largest strain) are found on the integrator's own steps (sampled
``history_subdivisions`` times inside each, so every riser oscillation the integrator
resolves is sampled) and refined by a bounded scalar search around the largest sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...errors import InputError, SolverError, check_type
from ...inputs import Case
from ...models import drag_area_growth as dag
from ...models import two_body as tb
from ...models.added_mass import ADDED_MASS
from ...results import TwoBodyResult
from ..trajectory.one_case import _Density
from .setup import TwoBodyProblem, TwoBodySettings

#: solve_ivp's relative tolerance: its floor (100 eps); the tolerance is in atol
#: (settings.rtol times each component's size, TwoBodyProblem.error_scales).
RTOL_FLOOR: float = 100.0 * float(np.finfo(float).eps)
#: Largest number of pieces of one run (slack-taut restarts included).
MAX_PIECES: int = 2000
#: The warning of a run without a snatch (deployment.snatch_velocity = 0).
NO_SNATCH: str = ("no snatch: deployment.snatch_velocity = 0, the riser comes taut with no "
                  "relative speed (snatch_force_N 0, no snatch time; the opening window "
                  "starts at line stretch)")


@dataclass
class _Piece:
    curve: dag.StageCurve
    sol: Any
    t0: float
    t1: float


@dataclass
class _Run:
    pieces: list[_Piece] = field(default_factory=list)
    curves: list[dag.StageCurve] = field(default_factory=list)
    ground: bool = False
    warnings: list[str] = field(default_factory=list)


class TwoBodyIntegrator:
    """The right side, its events and the pieces of one problem."""

    def __init__(self, problem: TwoBodyProblem, settings: TwoBodySettings) -> None:
        self.pb = problem
        self.st = settings
        self.density = _Density(problem.rigid, settings.gravity)
        self._added = ADDED_MASS[problem.rigid.added_mass]
        self.k = problem.spring_constant
        self.c = problem.damping
        self.evaluations = 0

    def added_mass(self, rho: float, drag_area: float) -> float:
        """m_a [kg] by the case's form at T = C_D S/(C_D S)_full in [0, 1], as the
        drag-area-growth method takes it (solve.trajectory.one_case)."""
        T = min(max(drag_area / self.pb.rigid.full_drag_area, 0.0), 1.0)
        return self._added(rho, self.pb.rigid.nominal_diameter, T)[0]

    def rates(self, t: float, y: NDArray[np.float64], curve: dag.StageCurve
              ) -> tuple[float, ...]:
        """The rates of the absolute state y (p_c, r_c, v_b, r_b) and the tension at
        (t, y) (models.two_body.two_body_rates)."""
        pb = self.pb
        cds = float(curve(t))
        rho_c = self.density.rho(float(y[3]))
        rho_b = self.density.rho(float(y[7]))
        return tb.two_body_rates(y.tolist(), pb.canopy_mass, self.added_mass(rho_c, cds),
                                 pb.body_mass, rho_c, rho_b, cds, pb.body_drag_area, self.k,
                                 self.c, pb.riser_length, self.st.gravity)

    def _rhs(self, curve: dag.StageCurve) -> Any:
        budget = self.st.max_rhs_evaluations

        def rhs(t: float, y: NDArray[np.float64]) -> tuple[float, ...]:
            self.evaluations += 1
            if self.evaluations > budget:
                period = 2.0 * tb.half_period(self.k, self.pb.effective_mass)
                raise SolverError(
                    f"the two-body run needs more than {budget} evaluations (stopped at "
                    f"t = {t:.4g} s): the riser's period {period:.3g} s "
                    "is far shorter than the opening; a softer or longer riser, or "
                    "drag_area_growth for the rigid system")
            o = self.rates(t, absolute(y), curve)
            return (o[0], o[1], o[2] - o[6], o[3] - o[7], o[4], o[5], o[6], o[7])

        return rhs

    def extension(self, y: NDArray[np.float64]) -> float:
        """d - L [m] at the integrated state y (p_c, r_c - r_b, v_b, r_b)."""
        return float(math.hypot(y[2], y[3]) - self.pb.riser_length)

    def extension_rate(self, t: float, y: NDArray[np.float64], curve: dag.StageCurve
                       ) -> float:
        """dx/dt [m/s] of the riser's extension, (v_c - v_b) . e (y integrated)."""
        dx, dh = float(y[2]), float(y[3])
        d = math.hypot(dx, dh) or 1.0
        m_cal = self.pb.canopy_mass + self.added_mass(self.density.rho(float(y[3] + y[7])),
                                                       float(curve(t)))
        v_cx, v_ch = float(y[0]) / m_cal, float(y[1]) / m_cal
        return ((v_cx - float(y[4])) * dx + (v_ch - float(y[5])) * dh) / d

    def taut(self, t: float, y: NDArray[np.float64], curve: dag.StageCurve) -> bool:
        """Whether the riser is (or, at zero extension, is becoming) taut."""
        x = self.extension(y)
        if abs(x) > 1e-9 * self.pb.riser_length:
            return x > 0.0
        return self.extension_rate(t, y, curve) >= 0.0

    def integrate(self, curve: dag.StageCurve, t0: float, t1: float, y0: NDArray[np.float64],
                  taut: bool) -> tuple[Any, str | None, float, NDArray[np.float64]]:
        """One piece from a taut or a slack riser: (solution, the terminal event that
        ended it or None, end, state). A damped riser's piece ends where it changes."""
        from scipy.integrate import solve_ivp

        pb, st = self.pb, self.st
        scale = np.array(pb.error_scales())
        events: list[Any] = []
        names: list[str] = []
        if self.c > 0.0:  # the tension jumps by c dx/dt where a damped riser comes taut
            def riser(t: float, y: NDArray[np.float64]) -> float:
                return self.extension(y)

            riser.terminal = True  # type: ignore[attr-defined]
            # taut now: end the piece where it goes slack; slack: where it comes taut
            riser.direction = -1 if taut else 1  # type: ignore[attr-defined]
            events.append(riser)
            names.append("riser")
        if not self.density.constant:
            def floor(t: float, y: NDArray[np.float64]) -> float:
                return float(y[7]) - self.density.floor_altitude

            floor.terminal = True  # type: ignore[attr-defined]
            events.append(floor)
            names.append("floor")
        with np.errstate(all="ignore"):
            sol = solve_ivp(self._rhs(curve), (t0, t1), y0, method=st.method,
                            rtol=RTOL_FLOOR, atol=(st.rtol + st.atol_scale) * scale,
                            dense_output=True,
                            events=events or None)
        if not sol.success or not np.all(np.isfinite(sol.y[:, -1])):
            raise SolverError(f"integration of the two-body run failed on t = [{t0:.6g}, "
                              f"{t1:.6g}] s with {st.method}: {sol.message}")
        fired = None
        if sol.status == 1:
            fired = next((n for n, te in zip(names, sol.t_events, strict=True) if te.size),
                         None)
        return sol, fired, float(sol.t[-1]), sol.y[:, -1].copy()


def absolute(y: NDArray[np.float64]) -> NDArray[np.float64]:
    """The absolute state (p_c, r_c, v_b, r_b) of the integrated one (p_c, r_c - r_b,
    v_b, r_b), along the first axis."""
    out = np.array(y, dtype=float)
    out[2] = out[2] + out[6]
    out[3] = out[3] + out[7]
    return out


def _initial_state(pb: TwoBodyProblem) -> NDArray[np.float64]:
    """Line stretch: the canopy L behind the body on its path, the riser just taut, the
    body at v_L and the canopy at v_L - snatch_velocity, both along the path; the
    integrated state (p_c, r_c - r_b, v_b, r_b): the riser's vector is integrated, not
    the canopy's position, so that its length minus L, the extension, is not the
    difference of two large numbers."""
    gamma = math.radians(pb.rigid.flight_path_angle_deg)
    ux, uh = math.cos(gamma), -math.sin(gamma)
    h0 = pb.rigid.altitude if pb.rigid.altitude is not None else 0.0
    v_b = pb.rigid.velocity
    v_c = v_b - pb.snatch_velocity
    return np.array([pb.canopy_mass * v_c * ux, pb.canopy_mass * v_c * uh,
                     -pb.riser_length * ux, -pb.riser_length * uh,
                     v_b * ux, v_b * uh, 0.0, h0])


def _curve(integ: TwoBodyIntegrator, i: int, t_s: float, y: NDArray[np.float64],
           start_area: float) -> dag.StageCurve:
    """Stage i's drag-area curve from t_s: t_f = n D / v_s (Knacke p. 5-43) with v_s the
    line-stretch speed for the first stage (as drag_area_growth), the canopy's speed at
    a disreef; or the seed model's linear growth over its t_f (mass_balance)."""
    pb = integ.pb
    rigid = pb.rigid
    if pb.inflation == "mass_balance":
        assert pb.seed_fill_time is not None
        return dag.StageCurve(0.0, 0.0, rigid.full_drag_area, pb.seed_fill_time, 1.0, 1.0,
                              0.0)
    stage = rigid.stages[i]
    if i == 0:
        v_s = rigid.velocity
    else:
        rho = integ.density.rho(float(y[3] + y[7]))
        v_s = float(math.hypot(y[0], y[1])) / (pb.canopy_mass
                                               + integ.added_mass(rho, start_area))
    t_f = float(dag.stage_fill_time(stage.fill_constant, stage.diameter, v_s))
    if not t_f <= integ.st.trajectory.max_fill_time_s:
        raise SolverError(f"stage {i} would take t_f = n D / v = {t_f:.4g} s to fill: the "
                          "fill-constant law does not describe an opening at this speed")
    relax = (integ.st.trajectory.ramp_down_fraction if rigid.relaxation is None
             else rigid.relaxation)
    t_k = relax * t_f if rigid.overinflation > 1.0 else 0.0
    return dag.StageCurve(t_s, start_area, stage.drag_area, t_f, rigid.growth_exponent,
                          rigid.overinflation, t_k)


def _check_span(integ: TwoBodyIntegrator, end: float) -> None:
    """A SolverError before integrating when the run spans more riser half-periods
    than settings.max_half_periods."""
    half = tb.half_period(integ.k, integ.pb.effective_mass)
    if end / half > integ.st.max_half_periods:
        raise SolverError(
            f"the run to {end:.4g} s spans {end / half:.3g} half-periods of the riser "
            f"(pi sqrt(m_eff/k) = {half:.3g} s), more than "
            f"{integ.st.max_half_periods:g}: the opening is far slower than the riser "
            "(check deployment.velocity and the fill constant, or use drag_area_growth)")


def _integrate(integ: TwoBodyIntegrator) -> _Run:
    pb = integ.pb
    run = _Run()
    y = _initial_state(pb)
    t, area = 0.0, 0.0
    n_stages = 1 if pb.inflation == "mass_balance" else len(pb.rigid.stages)
    taut: bool | None = None
    for i in range(n_stages):
        curve = _curve(integ, i, t, y, area)
        if taut is None:
            taut = integ.taut(t, y, curve)
        run.curves.append(curve)
        filled = t + curve.fill_time
        opened = filled + curve.ramp_down_time
        if i < n_stages - 1:
            end = float(pb.rigid.stages[i].disreef_time or 0.0)
        else:
            end = opened + integ.st.settle_fill_times * curve.fill_time
        _check_span(integ, end)
        for t1 in sorted({min(x, end) for x in (filled, opened, end)}):
            while t < t1:
                if len(run.pieces) >= MAX_PIECES:
                    raise SolverError(f"the riser went slack and taut more than {MAX_PIECES} "
                                      f"times by t = {t:.4g} s; add riser damping or check "
                                      "the riser stiffness")
                sol, fired, t_end, y = integ.integrate(curve, t, t1, y, taut)
                run.pieces.append(_Piece(curve, sol, t, t_end))
                if fired == "floor":
                    run.ground = True
                    return run
                if fired == "riser":  # it went slack, or came taut (also a wrong guess
                    taut = not taut   # of the state at zero extension, corrected at once)
                t = t_end
        t = end
        area = float(curve(end))
    return run


@dataclass
class Samples:
    """t [s], y (8, n), riser tension [N], canopy drag area [m^2], body speed, canopy
    speed [m/s], body sensed acceleration [m/s^2]."""

    t: NDArray[np.float64]
    y: NDArray[np.float64]
    tension: NDArray[np.float64]
    area: NDArray[np.float64]
    v_body: NDArray[np.float64]
    v_canopy: NDArray[np.float64]
    accel: NDArray[np.float64]


def sample(integ: TwoBodyIntegrator, piece: _Piece, t: NDArray[np.float64]) -> Samples:
    """The samples at t (in the piece) on its dense output; y absolute."""
    y = absolute(np.atleast_2d(piece.sol.sol(t).T).T)
    out = [integ.rates(float(tt), y[:, k], piece.curve) for k, tt in enumerate(t.tolist())]
    tension = np.array([o[8] for o in out])
    area = np.asarray(piece.curve(t), dtype=float) * np.ones_like(t)
    g = integ.st.gravity
    ax = np.array([o[4] for o in out])
    ah = np.array([o[5] for o in out]) + g
    v_c = np.array([math.hypot(o[2], o[3]) for o in out])
    return Samples(t, y, tension, area, np.hypot(y[4], y[5]), v_c, np.hypot(ax, ah))


def _grid(piece: _Piece, subdivisions: int) -> NDArray[np.float64]:
    ts = np.asarray(piece.sol.t, dtype=float)
    if ts.size < 2:
        return np.array([piece.t0, piece.t1]) if piece.t1 > piece.t0 else ts
    parts = [ts[:1]] + [np.linspace(a, b, subdivisions + 1)[1:]
                        for a, b in zip(ts[:-1], ts[1:], strict=True)]
    return np.concatenate(parts)


def histories(integ: TwoBodyIntegrator, run: _Run) -> Samples:
    parts = []
    for k, piece in enumerate(run.pieces):
        t = _grid(piece, integ.st.history_subdivisions)
        parts.append(sample(integ, piece, t if k == 0 else t[1:]))
    return Samples(*(np.concatenate([getattr(p, f) for p in parts], axis=-1)
                     for f in ("t", "y", "tension", "area", "v_body", "v_canopy", "accel")))


def _extension(integ: TwoBodyIntegrator, y: NDArray[np.float64]) -> NDArray[np.float64]:
    """The riser's extension d - L [m] at the states y (8, n)."""
    return np.asarray(np.hypot(y[2] - y[6], y[3] - y[7]) - integ.pb.riser_length)


def max_tension(integ: TwoBodyIntegrator, run: _Run, hist: Samples, lo: float,
                hi: float, quantity: str = "tension") -> tuple[float, float] | None:
    """(largest tension [N], its time [s]) over [lo, hi], None when the window is empty:
    the largest history sample, refined by a bounded search between its neighbours
    (quantity "extension": the largest extension d - L [m] instead)."""
    from scipy.optimize import minimize_scalar

    values = hist.tension if quantity == "tension" else _extension(integ, hist.y)
    inside = np.flatnonzero((hist.t >= lo) & (hist.t <= hi))
    if inside.size == 0:
        return None
    k = int(inside[np.argmax(values[inside])])
    best = (float(values[k]), float(hist.t[k]))
    left = max(float(hist.t[max(k - 1, 0)]), lo)
    right = min(float(hist.t[min(k + 1, hist.t.size - 1)]), hi)
    if not right > left:
        return best
    # each piece the neighbours' interval overlaps (a peak just across a piece boundary
    # is in the next piece, where the riser stays taut)
    for piece in (p for p in run.pieces if p.t0 < right and p.t1 > left):
        lo_p, hi_p = max(left, piece.t0), min(right, piece.t1)
        if not hi_p > lo_p:
            continue

        def neg(x: float, piece: Any = piece) -> float:
            at = sample(integ, piece, np.array([x]))
            if quantity == "tension":
                return -float(at.tension[0])
            return -float(_extension(integ, at.y)[0])

        opt = minimize_scalar(neg, bounds=(lo_p, hi_p), method="bounded",
                              options={"xatol": 1e-12 * max(hi_p, 1e-300)})
        best = max(best, (float(-opt.fun), float(opt.x)))
    return best


def build_result(integ: TwoBodyIntegrator, run: _Run) -> TwoBodyResult:
    pb = integ.pb
    hist = histories(integ, run)
    last = run.curves[-1]
    full = last.start_time + last.fill_time
    opening_end = full + last.ramp_down_time
    run_end = float(hist.t[-1])
    # no snatch velocity, no snatch: the riser comes taut with no relative speed, the
    # tension grows with the canopy's drag (a tension in the first half-period is the
    # opening's, or a numerical remnant of zero); the opening window starts at 0
    snatch_end = (min(tb.half_period(integ.k, pb.effective_mass), opening_end, run_end)
                  if pb.snatch_velocity > 0.0 else 0.0)
    snatch = max_tension(integ, run, hist, 0.0, snatch_end) if snatch_end > 0.0 else None
    opening = max_tension(integ, run, hist, snatch_end, min(opening_end, run_end)) \
        if snatch_end < min(opening_end, run_end) else None
    peak = max_tension(integ, run, hist, 0.0, run_end)
    assert peak is not None
    warnings = list(pb.notes) + run.warnings
    if snatch is None:
        warnings.append(NO_SNATCH)
    if opening is None:
        warnings.append("the riser's half-period pi sqrt(m_eff/k) outlasts the opening: the "
                        "snatch and the opening are one hump (opening_force_N not given)")
    stretch = max_tension(integ, run, hist, 0.0, run_end, "extension")
    assert stretch is not None
    strain = max(stretch[0], 0.0) / pb.riser_length
    passes = None if pb.elongation_at_break is None else bool(strain < pb.elongation_at_break)
    if pb.elongation_at_break is not None and passes is False:
        warnings.append(f"the riser's largest strain {100 * strain:.3g} % exceeds its "
                        f"elongation at break {100 * pb.elongation_at_break:.3g} %: it breaks "
                        "(a linear spring past its break); use a stronger riser")
    if pb.rated_load is not None and peak[0] > pb.rated_load:
        warnings.append(f"the peak riser force {peak[0]:.4g} N exceeds the riser's rated load "
                        f"{pb.rated_load:.4g} N")
    if run.ground:
        warnings.append(f"the body reached the ground at t = {run_end:.4g} s"
                        + (", before full inflation" if run_end < full else ""))
    return TwoBodyResult(
        snatch_force_N=0.0 if snatch is None else snatch[0],
        snatch_time_s=None if snatch is None else snatch[1],
        opening_force_N=None if opening is None else opening[0],
        opening_time_s=None if opening is None else opening[1],
        peak_force_N=peak[0], peak_force_time_s=peak[1],
        max_strain=strain, elongation_at_break=pb.elongation_at_break,
        passes_elongation_at_break=passes,
        fill_time_s=full if full <= run_end else None,
        riser_stiffness_N=pb.riser_stiffness, riser_length_m=pb.riser_length,
        canopy_mass_kg=pb.canopy_mass, damping_ratio=pb.damping_ratio,
        time_s=hist.t, velocity_m_s=hist.v_body, canopy_velocity_m_s=hist.v_canopy,
        force_N=hist.tension, body_acceleration_m_s2=hist.accel, drag_area_m2=hist.area,
        inflation=pb.inflation, added_mass=pb.rigid.added_mass,
        altitude_m=hist.y[7].copy(), horizontal_distance_m=hist.y[6].copy(),
        flight_path_angle_deg=np.degrees(np.arctan2(-hist.y[5], hist.y[4])),
        sources=pb.sources, warnings=tuple(warnings))


def solve_two_body(problem: TwoBodyProblem | Case,
                   settings: TwoBodySettings | None = None) -> TwoBodyResult:
    """The two-body method on one problem (or case); InputError when a case lacks the
    drag area or the fill constant, SolverError when the integration fails."""
    check_type(problem, (Case, TwoBodyProblem), "problem", "a parafill.Case or a TwoBodyProblem")
    st = check_type(settings or TwoBodySettings(), TwoBodySettings, "settings",
                    "a TwoBodySettings or None")
    if isinstance(problem, Case):
        built = TwoBodyProblem.from_case(problem, st)
        if built is None:
            raise InputError("canopy.fill_constant", None, "the two-body method needs "
                             "canopy.drag_area and canopy.fill_constant (or canopy.type)")
        problem = built
    integ = TwoBodyIntegrator(problem, st)
    return build_result(integ, _integrate(integ))


def run_two_body(case: Case) -> TwoBodyResult | None:
    """The registry's one-case runner: None when the case has no drag area or no fill
    constant from any source."""
    check_type(case, Case, "case", "a parafill.Case")
    problem = TwoBodyProblem.from_case(case)
    return None if problem is None else solve_two_body(problem)
