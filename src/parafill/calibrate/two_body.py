"""The two-body fit: riser stiffness, snatch velocity, n and C_k from a record.

The forward model is parafill's own two-body solver
(:func:`parafill.solve.two_body.solve_two_body`, :mod:`parafill.models.two_body`:
the body and the canopy as two point masses on a tension-only Kelvin-Voigt riser,
the handbook's spring-mass snatch model, AFFDL-TR-78-151 p. 337, eqs 7-4 to 7-7,
with the canopy's drag area grown by the drag-area-growth law), run on the case with
the trial values at rtol FIT_RTOL. What it is compared with is what the record
holds:

- a force record (a load cell in the riser): the riser tension T;
- an acceleration record (a flight computer on the body): the record's force is
  F = m a with m = ``payload.mass`` (:mod:`parafill.records.read`), so the model's is
  m times the body's sensed acceleration |T e - D_b| / m_b.

Fitted (bounded least squares, :func:`parafill.calibrate.fit._fit`, intervals in log
space above each FLOORS value): ``riser_stiffness`` EA [N] (written as
``riser.stiffness``), ``snatch_velocity`` [m/s] (``deployment.snatch_velocity``),
``fill_constant`` n and ``overinflation`` C_k; the line-stretch time and a baseline
with them. Held at the case's values: the canopy mass, the riser length, its damping
ratio, j and t_k/t_f. The trial runs fly at the density of line stretch (as the other
fits' forward models; a case's altitude is replaced by its density ratio there: over
an opening of a second or two a rocket falls some tens of metres, a fraction of a per
cent of the density), the fitted case's peak, fill time and loads are the one-case
solver's on the case as given. EA is searched between the stiffnesses whose riser half-period
pi sqrt(m_eff/k) is MAX_HALF_PERIOD_S and MIN_HALF_PERIOD_S (a stiffer riser's run
costs more integrator steps than a fit can spend, and a softer one is not a riser);
where the fitted half-period is shorter than two sample steps the record does not
resolve the snatch, and the fit says so.

Only the products the record sees are determined: on an acceleration record the
accelerations depend on the masses, drag areas and stiffness through their ratios,
so EA scales with the mass the case gives (EA / m_b is what the record fixes).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from ..constants import RHO0
from ..errors import InputError, ParafillError
from ..inputs import Case
from ..records.events import TraceEvents
from ..records.read import FloatArray, Record
from ..solve.two_body import TwoBodyProblem, TwoBodySettings, solve_two_body
from ..solve.two_body.one_case import TwoBodyIntegrator, _integrate, sample
from . import forward as fw
from .fit import MethodFit, Spec, _curve_on_window, _Data, _fit, _line_stretch, _param, _Shifted

#: solve_ivp relative tolerance of the forward runs (the one-case solver's is 1e-9;
#: the peaks differ by about 1e-4 of themselves, far below a record's noise).
FIT_RTOL: float = 1e-7
#: Longest riser half-period searched [s].
MAX_HALF_PERIOD_S: float = 0.5
#: Shortest riser half-period searched [s].
MIN_HALF_PERIOD_S: float = 0.004
#: Relative finite-difference step of the fit's Jacobians. A damped riser's tension
#: jumps by c dx/dt where it comes taut again, so a sample near that instant moves by
#: the jump as a parameter moves its time: at steps of 1e-3 the differences measured
#: on a rocket main scattered by up to 8x (the snatch velocity's column), at 1e-2 they
#: agree with 3e-2 to within a third (docs/reconstruct.md).
JACOBIAN_STEP: float = 1e-2
#: Case key of each fitted parameter.
CASE_KEYS: dict[str, str] = {"riser_stiffness": "riser.stiffness",
                             "snatch_velocity": "deployment.snatch_velocity",
                             "fill_constant": "canopy.fill_constant",
                             "overinflation": "canopy.overinflation"}
#: Starting snatch velocity over the line-stretch speed when the case gives none.
START_SNATCH_FRACTION: float = 0.1


#: The other ways of giving the riser's stiffness, cleared where EA is written.
RISER_CLEARED: dict[str, None] = {"riser.material": None, "riser.rated_load": None,
                                  "riser.elongation_at_rated_load": None}


def trial_case(case: Case, stiffness: float, snatch_velocity: float, fill_constant: float,
               overinflation: float) -> Case:
    """The case with the trial values; the riser given by EA alone (a catalogue
    material or a rated load in the case is replaced by it)."""
    return case.with_changes(**{
        "riser.stiffness": float(stiffness), **RISER_CLEARED,
        "deployment.snatch_velocity": float(snatch_velocity),
        "canopy.fill_constant": float(fill_constant),
        "canopy.overinflation": float(overinflation)})


def two_body_signal(case: Case, signal: str, t: FloatArray, *, span_s: float | None = None,
                    rtol: float = FIT_RTOL) -> FloatArray:
    """What the record holds [N] at ``t`` [s after line stretch] for ``case``: the riser
    tension (``signal`` "force") or payload.mass times the body's sensed acceleration
    ("acceleration") (module doc), each from the integrator's dense output at that time
    (no interpolation between stored samples: the fit's finite differences need a
    forward model smooth in its parameters). The run goes on to ``span_s`` (default
    t.max()); ``t`` >= 0."""

    st = TwoBodySettings(rtol=rtol, atol_scale=1e-10)
    pb = TwoBodyProblem.from_case(case, st)
    if pb is None:
        raise InputError("canopy.drag_area", None, "required key is missing (the two-body "
                         "fit needs the full drag area and a fill constant, or canopy.type)")
    end = float(t.max()) if span_s is None else span_s
    t_f = pb.rigid.stages[0].fill_constant * pb.rigid.nominal_diameter / pb.rigid.velocity
    relax = pb.rigid.relaxation if pb.rigid.relaxation is not None else \
        st.trajectory.ramp_down_fraction
    opened = t_f * (1.0 + (relax if pb.rigid.overinflation > 1.0 else 0.0))
    settle = max(1.0, (end - opened) / t_f + 0.05)
    integ = TwoBodyIntegrator(pb, replace(st, settle_fill_times=settle))
    run = _integrate(integ)
    out = np.zeros(t.size)
    last = run.pieces[-1]
    for k, piece in enumerate(run.pieces):  # each sample from its piece's dense output
        sel = (t >= piece.t0) & ((t < piece.t1) | (k == len(run.pieces) - 1))
        if sel.any():
            times = np.minimum(t[sel], last.t1)  # held at the end of a run cut short
            got = sample(integ, piece, times)
            out[sel] = got.tension if signal == "force" else case.payload.mass * got.accel
    return out


def _data(record: Record, events: TraceEvents, op: fw.Opening, base: _Data,
          window_s: tuple[float, float] | None) -> _Data:
    """The fit window and line-stretch bounds of the two-body fit: from before the
    record's line stretch (a snatch spike's peak comes a quarter period after it), but
    not before ``window_s`` (a flight log's opening window starts after its charge
    pulse), to at least three fill times t_f = n D0/v_L of the case after it."""
    n_case = op.case.canopy.fill_constant or 8.0
    t_f = n_case * op.nominal_diameter / op.velocity
    step = 1.0 / events.sample_rate_hz
    t_ls = events.line_stretch_time_s
    first, last = (float(record.time_s[0]), float(record.time_s[-1])) if window_s is None \
        else (max(window_s[0], float(record.time_s[0])), min(window_s[1],
                                                              float(record.time_s[-1])))
    lo = max(first, t_ls - max(0.5 * events.fill_time_s, 0.3, 5 * step))
    hi = min(last, max(events.window_s[1], t_ls + 3.0 * t_f))
    sel = (record.time_s >= lo) & (record.time_s <= hi)
    fixed = events.line_stretch_source == "given"
    ls_lo = lo + step
    ls_hi = max(min(events.peak_force_time_s, t_ls + max(0.5 * events.fill_time_s, 3 * step)),
                t_ls + step) if events.line_stretch_source != "snatch" else t_ls
    return replace(base, t=record.time_s[sel], f=record.force_N[sel], t_ls=t_ls,
                   ls_fixed=fixed, ls_bounds=(ls_lo, max(ls_hi, ls_lo + step)))


def fit_two_body(op: fw.Opening, base: _Data, events: TraceEvents, record: Record,
                 window_s: tuple[float, float] | None = None) -> MethodFit:
    """EA, snatch velocity, n and C_k fitted to the record (module doc), within
    ``window_s`` [s] where given (the arguments in the order of the other fits',
    :class:`parafill.methods.Fit`, then the whole record and the window it was given)."""

    case = op.case
    if case.deployment.altitude is not None:  # the density of line stretch (module doc)
        case = case.with_changes(**{"deployment.density_ratio": op.density / RHO0,
                                    "deployment.ground_altitude": None})
    pb = TwoBodyProblem.from_case(case)
    if pb is None:
        raise InputError("canopy.fill_constant", None, "the two-body fit needs "
                         "canopy.drag_area (or canopy.type)")
    data = _data(record, events, op, base, window_s)
    step = 1.0 / events.sample_rate_hz
    m_eff, length = pb.effective_mass, pb.riser_length
    half_lo = MIN_HALF_PERIOD_S
    ea_hi = min(m_eff * (math.pi / half_lo) ** 2 * length, 1e10)
    ea_lo = m_eff * (math.pi / MAX_HALF_PERIOD_S) ** 2 * length
    ea0 = min(max(pb.riser_stiffness, 1.01 * ea_lo), 0.99 * ea_hi)
    v_hi = 0.9 * op.velocity
    vs0 = min(max(pb.snatch_velocity, START_SNATCH_FRACTION * op.velocity), 0.8 * v_hi)
    n0 = min(max(events.fill_time_s * op.velocity / op.nominal_diameter, 0.6), 45.0)
    if case.canopy.fill_constant is not None:
        n0 = float(case.canopy.fill_constant)
    ck0 = max(pb.rigid.overinflation, 1.05)
    specs = [Spec("riser_stiffness", ea0, ea_lo, ea_hi),
             Spec("snatch_velocity", vs0, 0.0, v_hi),
             Spec("fill_constant", n0, 0.5, 50.0),
             Spec("overinflation", ck0, 1.0, 3.0)]
    span = float(data.t[-1] - data.ls_bounds[0])
    signal = "force" if record.signal == "force" else "acceleration"

    def curve(x: Any, t: FloatArray) -> FloatArray:
        try:
            trial = trial_case(case, x[0], x[1], x[2], x[3])
            return two_body_signal(trial, signal, t, span_s=span)
        except ParafillError:  # a trial the solver refuses: as far from the record as can be
            return np.full(t.size, 1e3 * max(data.height, 1.0))

    model = _Shifted(curve, data)
    specs = _scan(specs, model, data)
    x, err, rms, ok, warn = _fit(specs, model, data, JACOBIAN_STEP)
    keys = [s.name for s in specs]
    params = {k: _param(float(x[i]), float(err[i]), specs[i]) for i, k in enumerate(keys)}
    # EA's bounds span four decades: on a bound means within 0.1 % of that span in ln
    ea_p, ea_s = params["riser_stiffness"], specs[0]
    ln_span = math.log(ea_s.high / ea_s.low)
    params["riser_stiffness"] = replace(ea_p, at_bound=bool(
        min(math.log(ea_p.value / ea_s.low), math.log(ea_s.high / ea_p.value))
        < 1e-3 * ln_span))
    half = _half_period(params["riser_stiffness"].value, m_eff, length)
    if params["riser_stiffness"].at_bound:
        warn.append(
            "riser_stiffness ran to its search bound "
            f"({params['riser_stiffness'].value:.4g} N, a half-period of {half:.3g} s; "
            f"half-periods of {half_lo:.3g} to {MAX_HALF_PERIOD_S:.3g} s are searched)")
    if half < 2.0 * step:
        warn.append(
            f"the fitted riser's half-period pi sqrt(m_eff/k) = {half:.3g} s is shorter than "
            f"two sample steps ({2.0 * step:.3g} s): the record does not resolve the "
            "snatch, so its stiffness and the snatch velocity rest on a sample or two")
    warn.append(f"held at the case's values: canopy mass {pb.canopy_mass:.4g} kg, riser "
                f"length {length:.4g} m, damping ratio {pb.damping_ratio:g}, growth exponent "
                f"{pb.rigid.growth_exponent:g}; on an acceleration record EA scales with the "
                "mass (EA / m_b is what it fixes)")
    case_keys: dict[str, Any] = {CASE_KEYS[k]: float(params[k].value) for k in keys}
    case_keys.update(RISER_CLEARED)
    ls = _line_stretch(data, x, err)
    fitted = trial_case(op.case, *(params[k].value for k in keys))
    outputs: dict[str, float | None] = {}
    try:
        res = solve_two_body(fitted)
        peak, fill = res.peak_force_N, res.fill_time_s
        outputs = {"snatch_force_N": res.snatch_force_N, "snatch_time_s": res.snatch_time_s,
                   "opening_force_N": res.opening_force_N,
                   "opening_time_s": res.opening_time_s, "peak_force_N": res.peak_force_N,
                   "max_strain": res.max_strain}
    except ParafillError as exc:
        ok = False
        warn.append(f"the fitted case does not solve: {exc}")
        peak, fill = math.nan, None
    curve_t, curve_f = _curve_on_window(model, [float(v) for v in x[:len(keys)]], ls.value,
                                        data)
    return MethodFit("two_body", params, ls, rms, peak, fill, ok, tuple(warn), curve_t,
                     curve_f, case_keys, outputs)


def _half_period(stiffness: float, m_eff: float, length: float) -> float:
    return math.pi * math.sqrt(m_eff * length / stiffness)


def _scan(specs: list[Spec], model: _Shifted, data: _Data) -> list[Spec]:
    """Start values: n first, at the best of seven values spaced geometrically over a
    factor 16 around its start; then EA and the snatch velocity together, at the best
    pair of a grid (EA at nine values spaced geometrically over its whole bounds, the
    snatch velocity at seven over 2 to 90 % of its bound: the snatch's height and width
    are set by the two together). Every trial takes the best line-stretch time of a
    grid over its bounds (the oscillating snatch makes the cost multimodal in that
    time)."""
    out = list(specs)
    lo, hi = data.ls_bounds
    times = np.linspace(lo, hi, 12) if not data.ls_fixed else np.array([data.t_ls])

    def best_time(x: list[float]) -> tuple[float, float]:
        costs = []
        for t_ls in times:
            r = model.at(x, float(t_ls), data.t) - data.f
            costs.append(float(np.sum(np.minimum(r * r, 9.0 * data.loss_scale**2))))
        k = int(np.argmin(costs))
        return costs[k], float(times[k])

    n = out[2]
    trials = [[s.start for s in out] for _ in range(7)]
    for x, value in zip(trials, np.geomspace(max(n.low, n.start / 4.0),
                                             min(n.high, n.start * 4.0), 7), strict=True):
        x[2] = float(value)
    scored = [(*best_time(x), x) for x in trials]
    best = min(scored, key=lambda c: c[0])
    ea, vs = out[0], out[1]
    for ea_value in np.geomspace(ea.low * 1.01, ea.high * 0.99, 9):
        for vs_value in np.geomspace(0.02 * vs.high, 0.9 * vs.high, 7):
            x = list(best[2])
            x[0], x[1] = float(ea_value), float(vs_value)
            cost, t_ls = best_time(x)
            if cost < best[0]:
                best = (cost, t_ls, x)
    data.t_ls = best[1]
    return [Spec(s.name, float(v), s.low, s.high) for s, v in zip(out, best[2], strict=True)]
