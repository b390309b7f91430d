"""The three fits (drag-area growth, seed mass balance, Pflanz) and :func:`reconstruct`.

See :mod:`parafill.calibrate.fit` for the method; the predicted peak force and
fill time of each fit are those of parafill's own solver on the fitted case
(``solve_trajectory``, ``solve_mass_balance``, the Pflanz runner), so
``parafill predict FITTED.toml`` gives the same numbers.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..constants import G0
from ..errors import InputError, ParafillError, check_type
from ..inputs import Case
from ..methods import REGISTRY
from ..models import pflanz as pf
from ..models.geometry import hemisphere_volume
from ..records.events import OpeningContext, TraceEvents, find_events
from ..records.read import Record
from ..solve.handbook import run_knacke, run_pflanz
from ..solve.mass_balance import solve_mass_balance
from ..solve.trajectory import solve_trajectory
from . import forward as fw
from .fit import (
    FLOORS,
    MethodFit,
    Parameter,
    Spec,
    _curve_on_window,
    _Data,
    _fit,
    _line_stretch,
    _param,
    _Shifted,
    default_fit_methods,
    fit_methods,
    scan_start,
    window_data,
)

#: Seed-model parameter fitted by default (the other is held at the case's value).
SEED_PARAMETERS: tuple[str, ...] = ("inflow_coefficient", "effective_porosity")
#: C_k above which the ramp-down fraction is fitted too.
RAMP_FIT_MIN_OVERINFLATION: float = 1.05


@dataclass(frozen=True)
class Reconstruction:
    """A record, its events and every method's fit."""

    record: Record
    events: TraceEvents
    fits: dict[str, MethodFit]
    case: Case

    def to_dict(self) -> dict[str, Any]:
        """What ``parafill reconstruct --json`` prints."""
        return {"trace": self.events.to_dict(),
                "fits": {m: f.to_dict() for m, f in self.fits.items()}}


def opening_context(case: Case, gravity: float = G0) -> OpeningContext:
    op = fw.Opening.from_case(case, gravity)
    return OpeningContext(op.mass, op.density, op.velocity,
                          gravity * math.sin(op.gamma_rad), op.full_drag_area,
                          op.nominal_diameter, op.added_mass)


# ------------------------------------------------------------------ drag-area growth


def fit_drag_area_growth(op: fw.Opening, data: _Data, events: TraceEvents) -> MethodFit:
    """n, j, C_k and, where the record shows a ramp-down, t_k/t_f: the four are fitted
    first when the record runs on after the fill; if C_k then comes out at most
    RAMP_FIT_MIN_OVERINFLATION (no overshoot, so no ramp to see) or the four are not
    fixed together, the fit is redone with t_k/t_f held at the case's value (or 1)."""
    c = op.case.canopy
    relax0 = c.overinflation_relaxation if c.overinflation_relaxation is not None else 1.0
    n0 = min(max(events.fill_time_s * op.velocity / op.nominal_diameter, 0.6), 45.0)
    specs = [Spec("fill_constant", n0, 0.5, 50.0),
             Spec("growth_exponent", c.growth_exponent or 2.0, 0.3, 6.0),
             Spec("overinflation", max(c.overinflation or 1.2, 1.05), 1.0, 3.0),
             Spec("overinflation_relaxation", relax0, 0.05, 10.0)]
    keys = [s.name for s in specs]
    after = data.t > events.fill_end_time_s
    warn: list[str] = []
    fitted4 = False
    why = (f"the record has {int(after.sum())} samples after the end of the fill (at "
           "least 4 are needed to see a ramp-down)")
    if after.sum() >= 4:
        model = _Shifted(lambda y, t: fw.dag_force(op, y[0], y[1], y[2], y[3], t), data)
        specs = scan_start(specs, 0, model, data, points=10)
        x, err, rms, ok, warn = _fit(specs, model, data)
        relax_p = _param(float(x[3]), float(err[3]), specs[3])
        fitted4 = ok and x[2] > RAMP_FIT_MIN_OVERINFLATION and not relax_p.at_bound
        if not ok:
            why = "the four-parameter fit (with t_k/t_f) did not converge"
        elif not x[2] > RAMP_FIT_MIN_OVERINFLATION:
            why = (f"the record shows no overshoot: the fit gives C_k = {x[2]:.4g} <= "
                   f"{RAMP_FIT_MIN_OVERINFLATION}, so there is no ramp-down to see")
        else:
            why = f"t_k/t_f ran to its search bound ({relax_p.value:.4g})"
    if not fitted4:
        specs, keys = specs[:3], keys[:3]
        model = _Shifted(lambda y, t: fw.dag_force(op, y[0], y[1], y[2], relax0, t), data)
        x, err, rms, ok, warn = _fit(specs, model, data)
        warn.append(f"overinflation_relaxation not fitted: {why}; t_k/t_f = {relax0:g} "
                    "is used")
    params = {k: _param(float(x[i]), float(err[i]), specs[i]) for i, k in enumerate(keys)}
    case_keys = {f"canopy.{k}": float(params[k].value) for k in keys}
    case_keys.setdefault("canopy.overinflation_relaxation", float(relax0))
    ls = _line_stretch(data, x, err)
    res = solve_trajectory(op.case.with_changes(**case_keys))
    curve_t, curve_f = _curve_on_window(model, [float(v) for v in x[:len(keys)]], ls.value,
                                        data)
    return MethodFit("drag_area_growth", params, ls, rms, res.peak_force_N, res.fill_time_s,
                     ok, tuple(warn), curve_t, curve_f, case_keys)


# ------------------------------------------------------------------ seed model


def fit_mass_balance(op: fw.Opening, data: _Data, events: TraceEvents,
                     parameter: str = "inflow_coefficient") -> MethodFit:
    """The seed model: fit its fill time, then k (or C) from it (module doc of forward)."""
    if parameter not in SEED_PARAMETERS:
        raise InputError("--seed-parameter", parameter, f"must be one of {SEED_PARAMETERS}")
    c = op.case.canopy.require("effective_porosity", "mass-balance model")
    k = op.case.model.inflow_coefficient
    v_max = _full_volume(op)
    t0 = max(events.fill_time_s, 0.02)
    specs = [Spec("fill_time", t0, 0.1 * t0, 10.0 * t0)]
    model = _Shifted(lambda x, t: fw.seed_force(op, float(x[0]), t), data)
    specs = scan_start(specs, 0, model, data)
    x, err, rms, ok, warn = _fit(specs, model, data)
    t_f = float(x[0])

    def solved(tf: float) -> float:
        a, b = fw.seed_volume_terms(op, tf)
        if parameter == "inflow_coefficient":
            return (v_max + 2.0 * c * b) / a
        return (k * a - v_max) / (2.0 * b)

    value = solved(t_f)
    bounds = (1e-6, 10.0) if parameter == "inflow_coefficient" else (0.0, 0.5)
    fill = _param(t_f, float(err[0]), specs[0])  # in log space, within the search bounds
    log_sigma = math.inf
    if math.isfinite(fill.log_sigma):  # the t_f interval mapped through the volume
        ends = [float(np.clip(solved(x), *bounds)) for x in (fill.low, fill.high)]
        # d ln(value) / d ln(t_f) over the interval, times t_f's log standard error
        if min(ends) > 0.0 and value > 0.0 and fill.high > fill.low:
            log_sigma = (abs(math.log(ends[1] / ends[0]) / math.log(fill.high / fill.low))
                         * fill.log_sigma)
    else:
        ends = list(bounds)
    on = bool(fill.at_bound or not bounds[0] <= value <= bounds[1])
    # the values the search tried: those of the fill times at its bounds
    tried = sorted(float(np.clip(solved(x), *bounds)) for x in (specs[0].low, specs[0].high))
    param = Parameter(value, float(min(ends)), float(max(ends)), on, FLOORS[parameter],
                      log_sigma, (tried[0], tried[1]))
    ls = _line_stretch(data, x, err)
    held = "effective_porosity" if parameter == "inflow_coefficient" else "inflow_coefficient"
    warn.append(f"{parameter} fitted with {held} held at the case's "
                f"{c if held == 'effective_porosity' else k:g}: the seed model's force "
                "depends on its fill time alone, so one record fixes one of the two")
    path = f"model.{parameter}" if parameter == "inflow_coefficient" else f"canopy.{parameter}"
    case_keys = {path: value}
    if on:
        ok = False
        warn.append(f"{parameter} = {value:.4g} lies outside its valid range "
                    f"{bounds[0]:g}..{bounds[1]:g} or its fill time on the search bound")
        res_peak, res_fill = math.nan, t_f
    else:
        res = solve_mass_balance(op.case.with_changes(**case_keys))
        res_peak, res_fill = res.peak_force_N, res.fill_time_s
    curve_t, curve_f = _curve_on_window(model, [t_f], ls.value, data)
    return MethodFit("mass_balance", {parameter: param}, ls, rms, res_peak, res_fill, ok,
                     tuple(warn), curve_t, curve_f, case_keys)


def _full_volume(op: fw.Opening) -> float:
    v = op.case.canopy.full_volume
    return float(v) if v is not None else hemisphere_volume(op.nominal_diameter)


# ------------------------------------------------------------------ Pflanz


def pflanz_fill_time(case: Case) -> float:
    """t_f [s] the case gives Pflanz's method (model.pflanz_fill_time); InputError."""

    choice = case.model.pflanz_fill_time
    if choice == "knacke":
        fill = run_knacke(case)
        if fill is None:
            raise InputError("canopy.fill_constant", None, "required key is missing (the "
                             "Pflanz fit takes t_f = n D0/v_L; or set model.pflanz_fill_time)")
        return float(fill.fill_time_s)
    if choice == "mass_balance":
        return float(solve_mass_balance(case).fill_time_s)
    return float(choice)


def fit_pflanz(op: fw.Opening, data: _Data, events: TraceEvents) -> MethodFit:

    t_f = pflanz_fill_time(op.case)
    j0 = op.case.canopy.growth_exponent or 2.0
    a = float(pf.ballistic_parameter(op.mass, op.full_drag_area, op.density, op.velocity, t_f))
    x1 = float(pf.reduction_factor_x1(a, j0))
    cx0 = min(max((events.peak_force_N - events.baseline_N)
                  / (op.dynamic_pressure * op.full_drag_area * x1), 0.35), 4.5)
    specs = [Spec("opening_force_coefficient", cx0, 0.3, 5.0),
             Spec("growth_exponent", j0, 0.3, 6.0)]
    end = (data.t_ls if data.ls_fixed else data.ls_bounds[1]) + t_f
    keep = data.t <= max(end, events.fill_end_time_s)
    sub = _Data(data.t[keep], data.f[keep], data.baseline, data.noise, data.t_ls,
                data.ls_fixed, data.ls_bounds, data.height)
    model = _Shifted(lambda x, t: fw.pflanz_force(op, x[0], x[1], t_f, t), sub)
    specs = scan_start(specs, 0, model, sub)
    x, err, rms, ok, warn = _fit(specs, model, sub)
    keys = ("opening_force_coefficient", "growth_exponent")
    params = {k: _param(float(x[i]), float(err[i]), specs[i]) for i, k in enumerate(keys)}
    case_keys: dict[str, Any] = {f"canopy.{k}": params[k].value for k in keys}
    case_keys["model.pflanz_fill_time"] = t_f
    warn.append(f"fitted over the fill only (Pflanz's method ends at t_f = {t_f:.4g} s, the "
                f"fill time the case gives it: {op.case.model.pflanz_fill_time})")
    res = run_pflanz(op.case.with_changes(**case_keys))
    assert res is not None
    ls = _line_stretch(sub, x, err)
    curve_t, curve_f = _curve_on_window(model, list(x[:2]), ls.value, sub)
    return MethodFit("pflanz", params, ls, rms, res.peak_force_N, res.fill_time_s, ok,
                     tuple(warn), curve_t, curve_f, case_keys)


# ------------------------------------------------------------------ all of them


def reconstruct(record: Record, case: Case, methods: Iterable[str] | None = None, *,
                line_stretch_s: float | None = None,
                window_s: tuple[float, float] | None = None,
                seed_parameter: str = "inflow_coefficient",
                gravity: float = G0) -> Reconstruction:
    """Find the events of ``record`` and fit every method in ``methods`` (default
    :func:`~parafill.calibrate.fit.default_fit_methods`: drag-area growth, the seed
    model and Pflanz; two_body by name; any of
    :func:`~parafill.calibrate.fit.fit_methods`) to it, each by its registry record's
    fit (:class:`parafill.methods.Fit`). A method that cannot run on the case is left
    out with its reason in the trace warnings; InputError if none can."""
    check_type(record, Record, "record", "a Record (parafill.records.read_record)")
    check_type(case, Case, "case", "a parafill.Case")
    known = fit_methods()
    names = list(methods) if methods is not None else list(default_fit_methods())
    for name in names:
        if name not in known:
            raise InputError("--method", name, f"must be one of {', '.join(known)}")
    if seed_parameter not in SEED_PARAMETERS:  # before the work, not as one fit's skip
        raise InputError("--seed-parameter", seed_parameter,
                         f"must be one of {', '.join(SEED_PARAMETERS)}")
    options = {"seed_parameter": seed_parameter, "record": record, "window_s": window_s}
    op = fw.Opening.from_case(case, gravity)
    ctx = opening_context(case, gravity)
    events = find_events(record, ctx, line_stretch_s, window_s)
    events = _with_descent_check(record, events, ctx)
    fixed = events.line_stretch_source in ("given", "snatch")
    fits: dict[str, MethodFit] = {}
    skipped: list[str] = []
    for name in names:
        data = window_data(record, events, fixed)
        fit = REGISTRY[name].fit
        assert fit is not None  # every name is one of fit_methods()
        try:
            fits[name] = fit.run(op, data, events, options)
        except ParafillError as exc:
            if methods is not None and len(names) == 1:
                raise
            skipped.append(f"{name} not fitted: {exc}")
    if not fits:
        raise InputError("--method", ", ".join(names), "no method could be fitted: "
                         + "; ".join(skipped))
    if skipped:
        from dataclasses import replace

        events = replace(events, warnings=events.warnings + tuple(skipped))
    return Reconstruction(record, events, fits, case)


#: Largest relative difference between the case's mass and the mass the record's
#: steady descent implies before a warning.
DESCENT_MASS_TOLERANCE: float = 0.25
#: Length [s] of the steady-descent stretch the check reads, from max(5 t_f, 2 s)
#: after the end of the fill.
DESCENT_WINDOW_S: float = 10.0


def _with_descent_check(record: Record, events: TraceEvents, ctx: OpeningContext
                        ) -> TraceEvents:
    """Warn when the case's mass contradicts the steady descent the record ends in:
    m = rho (C_D S) v_s^2 / (2 g) from the speed (or altitude rate), or F_s / g from the
    force of a force record (median over DESCENT_WINDOW_S from max(5 t_f, 2 s) after
    the fill; nothing is said when the record is too short for it)."""
    from dataclasses import replace

    if ctx.full_drag_area is None:
        return events
    start = events.fill_end_time_s + max(5.0 * events.fill_time_s, 2.0)
    t = record.time_s
    tail = (t >= start) & (t <= start + DESCENT_WINDOW_S)
    if tail.sum() < 5:
        return events
    implied: float | None = None
    how = ""
    if record.speed_m_s is not None and np.isfinite(record.speed_m_s[tail]).all():
        v = float(np.median(record.speed_m_s[tail]))
        implied, how = ctx.density * ctx.full_drag_area * v * v / (2.0 * G0), \
            f"its steady descent at {v:.3g} m/s"
    elif record.altitude_m is not None and np.isfinite(record.altitude_m[tail]).all():
        rate = abs(float(np.polyfit(t[tail], record.altitude_m[tail], 1)[0]))
        implied, how = ctx.density * ctx.full_drag_area * rate**2 / (2.0 * G0), \
            f"its steady descent at {rate:.3g} m/s (altitude rate)"
    elif record.signal == "force":
        f_s = float(np.median(record.force_N[tail]))
        implied, how = f_s / G0, f"its steady force {f_s:.4g} N"
    if implied is None or implied <= 0.0:
        return events
    diff = ctx.mass / implied - 1.0
    if abs(diff) <= DESCENT_MASS_TOLERANCE:
        return events
    note = (f"the case's mass {ctx.mass:.4g} kg contradicts the record: {how} implies "
            f"{implied:.4g} kg (with C_D S = {ctx.full_drag_area:.4g} m^2, rho = "
            f"{ctx.density:.4g} kg/m^3), {100 * diff:+.0f} %, beyond the "
            f"{100 * DESCENT_MASS_TOLERANCE:.0f} % tolerance")
    return replace(events, warnings=events.warnings + (note,))


def fitted_case(rec: Reconstruction, allow_unconverged: bool = False) -> tuple[Case, list[str]]:
    """The case with every fit's keys, in the order of the fits' ranks (drag-area
    growth first; the seed model's k or C;
    Pflanz's C_x, its j only when drag-area growth was not fitted, and its t_f as
    ``model.pflanz_fill_time``; two_body's riser stiffness and snatch velocity, its n
    and C_k only when drag-area growth was not fitted), and comment lines saying where
    each came from.

    A fit that did not converge is refused (InputError naming it and its reason)
    unless ``allow_unconverged``; then it is written, and the comment lines say NOT CONVERGED
    with the fit's warnings."""
    order = [n for n in fit_methods() if n in rec.fits]
    order += [n for n in rec.fits if n not in order]
    loose = [n for n in order if not rec.fits[n].converged]
    if loose and not allow_unconverged:
        why = next((w for w in rec.fits[loose[0]].warnings), "")
        raise InputError("-o", ", ".join(loose), "the fit did not converge, so its values "
                         f"are not determined by the record ({why}); choose converged "
                         "fits with --method, or write it anyway, marked, with "
                         "--allow-unconverged")
    changes: dict[str, Any] = {}
    written: dict[str, str] = {}  # case key -> the method whose value is written
    notes = [f"fitted by parafill reconstruct to the record of {rec.case.name}"]
    for name in order:
        fit = rec.fits[name]
        if not fit.converged:
            notes.append(f"{name}: NOT CONVERGED, written by --allow-unconverged: its "
                         "values are not determined by the record")
            notes.extend(f"{name}: {w}" for w in fit.warnings)
        try:
            rec.case.with_changes(**fit.case_keys)
        except ParafillError as exc:
            notes.append(f"{name}: not written, its fitted values are not a valid case ({exc})")
            continue
        for key, value in fit.case_keys.items():
            if key in ("canopy.growth_exponent", "canopy.fill_constant",
                       "canopy.overinflation") and key in changes:
                notes.append(f"{name} fitted {key.split('.')[1]} = {value:.6g}; the file "
                             f"keeps {written[key]}'s {changes[key]:.6g}")
                continue
            changes[key] = value
            written[key] = name
        notes.append(f"{name}: " + ", ".join(f"{k} = {p.value:.6g} [{p.low:.4g}, {p.high:.4g}]"
                                             for k, p in fit.parameters.items())
                     + f"; line stretch at {fit.line_stretch.value:.6g} s in the record")
    case = rec.case.with_changes(**changes)
    if loose:  # marked where predict and report show it too
        mark = f" (NOT CONVERGED: {', '.join(loose)})"
        case = case.model_copy(update={"name": case.name[:200 - len(mark)] + mark})
    return case, notes
