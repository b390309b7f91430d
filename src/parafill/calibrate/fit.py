"""Fit each method's parameters to one record by robust, bounded least squares.

``scipy.optimize.least_squares`` (trust-region reflective, bounds on every
parameter, ``soft_l1`` loss with f_scale five times the record's noise or a tenth
of the opening's force rise, whichever is larger, so ordinary noise is treated as
least squares and only outliers, spikes and dropouts, are down-weighted) on the
force from the start of the fit window (a little before line stretch) to the end of
it (twice the fill time after the fill), at the record's own sample times. The model
is a baseline (a sensor offset, a drogue; fitted, started at the record's median
force before the opening) plus the method's force from the trial line stretch on, so
it is continuous in that time. Parameters, as case keys:

- ``drag_area_growth``: fill_constant n, growth_exponent j, overinflation C_k;
  then overinflation_relaxation (the ramp-down time over the fill time) as well
  when the fit finds C_k > 1.05 and the record has samples in the ramp-down;
- ``mass_balance``: inflow_coefficient k, with C the case's; or effective_porosity
  C with k the case's. The seed model's force depends on its fill time alone
  (:mod:`parafill.calibrate.forward`), so one record fixes one of the two;
- ``pflanz``: opening_force_coefficient C_x and growth_exponent j, over the fill
  (t_f as the case gives it to Pflanz's method, ``model.pflanz_fill_time``);
- ``two_body`` (asked for by name, :func:`default_fit_methods`): riser stiffness EA,
  snatch velocity, n and C_k,
  against the riser force or the body's sensed acceleration
  (:mod:`parafill.calibrate.two_body`).

Every fit also estimates the line-stretch time, unless it is given or a snatch spike
marks it. The standard errors come from the Jacobian at the solution, cov = s^2
(J^T J)^-1 with s^2 the residual variance (linearised: they assume independent noise
and a model that fits), times 1.5 (INTERVAL_FACTOR, measured on synthetic records).
Every fitted parameter is positive, or above 1 (C_k): its 95 % interval is computed
on ln(value - floor) (FLOORS), so it is (floor + (value - floor) exp(-+1.96 s_u)) with
s_u = 1.5 se / (value - floor), the delta method in log space. It never reaches
below the floor, and for a precise fit (s_u small) it is the linear value +- 1.96 x
1.5 se. The line-stretch time, a time on the record's clock, keeps a linear interval.
The seed model's C or k interval is its fill time's, mapped through the volume
condition. A value within 0.1 % of the bound's span of a bound is flagged
``at_bound``, and its interval is then not a confidence interval. Intervals are
clipped to the search bounds. ``converged`` is
False when the solver did not converge, or when a parameter's interval is wider than
the value itself (the record does not determine it).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..methods import fits
from ..records.events import TraceEvents
from ..records.read import FloatArray, Record


def fit_methods() -> tuple[str, ...]:
    """The methods that can be fitted: those whose registry record has a fit
    (:attr:`parafill.methods.Method.fit`), in the order of their ranks."""
    return fits()


def default_fit_methods() -> tuple[str, ...]:
    """The methods fitted when none is named: those whose fit has
    :attr:`~parafill.methods.Fit.fit_by_default` (not two_body, asked for by name:
    each of its fits runs the two-body solver a few hundred times, about 10-60 s)."""
    return fits(by_default=True)


Z95: float = 1.959964
#: The linearised 95 % half-widths are multiplied by this. On synthetic drag-area
#: growth records (60 seeds, 3 % noise, the fit of tests/test_calibrate_recovery.py)
#: (estimate - truth) / standard error scattered with a standard deviation of 1.23
#: (n), 1.01 (j), 0.90 (C_k) at 10 Hz, n biased by +0.5, and 1.04, 1.16, 0.96 at
#: 1000 Hz: the plain intervals held n in 85 % of seeds at 10 Hz, n and j together
#: in 6-7 of 10 seeds at 10 and 1000 Hz. The forces have kinks (end of the fill and
#: of the ramp-down) and a coarse record is far from linear. 1.5 brings the coverage
#: of n and j together to at least 90 % at every rate tested (measured, not derived).
INTERVAL_FACTOR: float = 1.5
#: Grid points per second of the shifted model curve (at least 400 in the window).
GRID_PER_S: float = 1000.0
#: Gauss-Newton steps after least_squares, with the central-difference Jacobian (the
#: solver's own forward differences leave it short of the minimum by up to a standard
#: error on precise records).
POLISH_STEPS: int = 4


def finite(x: float | None) -> float | None:
    """``x``, or None where it is None or not finite (JSON has no NaN or infinity)."""
    return float(x) if x is not None and math.isfinite(x) else None


#: The lower limit of each fitted parameter (its case key's valid range): the
#: intervals are computed on ln(value - floor). A name not here (the line-stretch
#: time) has a linear interval.
FLOORS: dict[str, float] = {
    "fill_constant": 0.0, "growth_exponent": 0.0, "overinflation": 1.0,
    "overinflation_relaxation": 0.0, "opening_force_coefficient": 0.0, "fill_time": 0.0,
    "inflow_coefficient": 0.0, "effective_porosity": 0.0,
    "riser_stiffness": 0.0, "snatch_velocity": 0.0,
}


@dataclass(frozen=True)
class Parameter:
    """A fitted value [SI] with its 95 % interval and whether it sits on a bound.

    floor: the limit the interval was computed above (None: a linear interval);
    log_sigma: the standard error of ln(value - floor), INTERVAL_FACTOR included (inf
    where it is unknown); search: the bounds the fit searched within."""

    value: float
    low: float
    high: float
    at_bound: bool
    floor: float | None = None
    log_sigma: float = math.inf
    search: tuple[float, float] = (-math.inf, math.inf)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: an unbounded interval end is null."""
        return {"value": finite(self.value), "low": finite(self.low),
                "high": finite(self.high), "at_bound": self.at_bound}


@dataclass(frozen=True)
class MethodFit:
    """One method's fit: parameters by case key, line_stretch_time_s, rms_residual_N,
    peak_force_N and fill_time_s the fitted model predicts, converged, warnings, and
    the model curve (time_s, force_N) over the window for plotting."""

    method: str
    parameters: dict[str, Parameter]
    line_stretch: Parameter
    rms_residual_N: float
    peak_force_N: float
    fill_time_s: float | None
    converged: bool
    warnings: tuple[str, ...] = ()
    time_s: FloatArray = field(default_factory=lambda: np.zeros(0))
    force_N: FloatArray = field(default_factory=lambda: np.zeros(0))
    #: Case keys to write for this fit (may differ from ``parameters``: Pflanz's t_f).
    case_keys: dict[str, Any] = field(default_factory=dict)
    #: Further results of the fitted model (two_body: its snatch and opening loads).
    outputs: dict[str, float | None] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The ``fits.<method>`` object of ``parafill reconstruct --json``."""
        return {"parameters": {k: p.to_dict() for k, p in self.parameters.items()},
                "line_stretch_time_s": self.line_stretch.to_dict(),
                "rms_residual_N": finite(self.rms_residual_N),
                "peak_force_N": finite(self.peak_force_N),
                "fill_time_s": finite(self.fill_time_s), "converged": self.converged,
                "warnings": list(self.warnings),
                **({"outputs": {k: None if v is None else finite(v)
                                for k, v in self.outputs.items()}} if self.outputs else {})}


@dataclass(frozen=True)
class Spec:
    """One fitted parameter: name, start value, bounds."""

    name: str
    start: float
    low: float
    high: float


@dataclass
class _Data:
    t: FloatArray
    f: FloatArray
    baseline: float
    noise: float
    t_ls: float
    ls_fixed: bool
    ls_bounds: tuple[float, float]
    height: float = 0.0

    @property
    def loss_scale(self) -> float:
        """f_scale of the robust loss [N]: 5 noise levels, or a tenth of the opening's
        force rise if larger (a coarse record's few opening samples are not outliers)."""
        return max(5.0 * self.noise, 0.1 * self.height)


def window_data(record: Record, events: TraceEvents, line_stretch_fixed: bool) -> _Data:
    """The samples the fits use and the line-stretch bounds."""
    lo, hi = events.window_s
    sel = (record.time_s >= lo) & (record.time_s <= hi)
    t, f = record.time_s[sel], record.force_N[sel]
    step = 1.0 / events.sample_rate_hz
    t_ls = events.line_stretch_time_s
    ls_lo = max(lo - step, t_ls - max(0.5 * events.fill_time_s, 3 * step))
    ls_hi = max(min(events.peak_force_time_s, events.fill_end_time_s) - 0.5 * step,
                t_ls + step)
    return _Data(t, f, events.baseline_N, max(events.noise_N, 1e-9 * abs(events.peak_force_N)),
                 t_ls, line_stretch_fixed, (ls_lo, ls_hi),
                 events.peak_force_N - events.baseline_N)


class _Shifted:
    """A model curve on a relative-time grid, cached by its shape parameters, shifted
    by the trial line-stretch time."""

    def __init__(self, curve: Callable[[Any, FloatArray], FloatArray],
                 data: _Data) -> None:
        self.curve = curve
        self.data = data
        span = float(data.t[-1] - data.ls_bounds[0])
        self.grid = np.linspace(0.0, span, max(400, int(GRID_PER_S * span)))
        self._key: tuple[float, ...] | None = None
        self._values = np.zeros(0)
        #: The baseline [N] the curve sits on (fitted with the curve's parameters).
        self.baseline = data.baseline

    def at(self, shape: Sequence[float] | FloatArray, t_ls: float, t: FloatArray) -> FloatArray:
        key = tuple(float(x) for x in shape)
        if key != self._key:
            self._values = self.curve(shape, self.grid)
            self._key = key
        rel = np.maximum(t - t_ls, 0.0)  # every model's force is 0 at line stretch
        return self.baseline + np.interp(rel, self.grid, self._values)

    def d_line_stretch(self, shape: Sequence[float] | FloatArray, t_ls: float,
                       t: FloatArray) -> FloatArray:
        """d(model)/d(t_ls) = -F'(t - t_ls) (0 before line stretch), from the gradient of
        the cached curve: smooth, where a finite difference in t_ls would see the grid."""
        self.at(shape, t_ls, t[:1])
        rel = t - t_ls
        slope = np.interp(np.maximum(rel, 0.0), self.grid, np.gradient(self._values, self.grid))
        return np.where(rel > 0.0, -slope, 0.0)


def _fit(specs: list[Spec], model: _Shifted, data: _Data, rel_step: float = 1e-3,
         ) -> tuple[FloatArray, FloatArray, float, bool, list[str]]:
    """(values, standard errors, rms [N], converged, warnings): the shape parameters,
    then the line-stretch time (unless fixed), then the baseline [N], a nuisance
    parameter fitted with them (a wrong baseline would bias the others). ``rel_step``: the
    relative finite-difference step of the Jacobians (least_squares' and the
    polish's)."""
    from scipy.optimize import least_squares

    all_specs = list(specs)
    if not data.ls_fixed:
        all_specs.append(Spec("line_stretch_time", data.t_ls, *data.ls_bounds))
    span = max(data.height, 10.0 * data.noise)
    all_specs.append(Spec("baseline", data.baseline, data.baseline - span,
                          data.baseline + span))
    n_shape = len(specs)
    lo = np.array([s.low for s in all_specs])
    hi = np.array([s.high for s in all_specs])
    x0 = np.clip([s.start for s in all_specs], lo + 1e-6 * (hi - lo), hi - 1e-6 * (hi - lo))

    def residual(x: FloatArray) -> FloatArray:
        t_ls = x[n_shape] if not data.ls_fixed else data.t_ls
        model.baseline = float(x[-1])
        return model.at(x[:n_shape], float(t_ls), data.t) - data.f

    scale = np.maximum(np.abs(x0), 1e-3 * (hi - lo))
    res = least_squares(residual, x0, bounds=(lo, hi), loss="soft_l1",
                        f_scale=data.loss_scale, x_scale=scale, diff_step=rel_step,
                        max_nfev=400, ftol=1e-6, xtol=1e-6, gtol=1e-6)
    warnings: list[str] = []
    dof = max(data.t.size - len(all_specs), 1)

    def jacobian(x: FloatArray) -> FloatArray:
        jac = _raw_jacobian(residual, x, lo, hi, n_shape, rel_step)
        if not data.ls_fixed:
            jac[:, n_shape] = model.d_line_stretch(x[:n_shape], float(x[n_shape]), data.t)
        jac[:, -1] = 1.0
        return jac

    x = res.x.copy()
    jac = jacobian(x)
    scale_f = data.loss_scale

    def cost(r: FloatArray) -> float:  # soft_l1, as least_squares minimises it
        return float(np.sum(2.0 * (np.sqrt(1.0 + (r / scale_f) ** 2) - 1.0)))

    for _ in range(POLISH_STEPS):  # reweighted Gauss-Newton with the accurate Jacobian
        r = residual(x)
        w = np.sqrt((1.0 + (r / scale_f) ** 2) ** -0.5)
        step = np.linalg.lstsq(jac * w[:, None], -r * w, rcond=None)[0]
        trial = np.clip(x + step, lo, hi)
        if cost(residual(trial)) >= cost(r):
            break
        x = trial
        jac = jacobian(x)
    res.x = x
    r = residual(x)
    rms = float(np.sqrt(np.mean(r * r)))
    s2 = float(np.sum(r * r) / dof)
    try:
        cov = s2 * np.linalg.inv(jac.T @ jac)
        err = np.sqrt(np.clip(np.diag(cov), 0.0, None))
        ok = bool(np.all(np.isfinite(err)))
    except np.linalg.LinAlgError:
        err, ok = np.full(len(all_specs), np.inf), False
        warnings.append("the Jacobian is singular at the solution: the record does not fix "
                        "these parameters together")
    converged = bool(res.success) and ok
    if not res.success:
        warnings.append(f"least_squares did not converge: {res.message}")
    loose = [s.name for s, v, e in zip(all_specs, res.x, err, strict=True)
             if s.name not in ("line_stretch_time", "baseline")
             and not INTERVAL_FACTOR * Z95 * e < max(abs(v), 1e-9)]
    if loose:
        converged = False
        warnings.append(f"the record does not determine {', '.join(loose)}: the 95 % "
                        "interval is wider than the value itself (the opening is not "
                        "resolved, or the model does not describe it)")
    return res.x, err, rms, converged, warnings


def scan_start(specs: list[Spec], index: int, model: _Shifted, data: _Data,
               points: int = 16) -> list[Spec]:
    """``specs`` with parameter ``index`` started at the best of ``points`` values
    spaced geometrically over its bounds' middle decade-and-a-half around the start
    (least squares from a poor start can stop in a wrong valley)."""
    s = specs[index]
    lo, hi = max(s.low, s.start / 6.0), min(s.high, s.start * 6.0)
    best, best_cost = s.start, math.inf
    x = [sp.start for sp in specs]
    for value in np.geomspace(lo, hi, points):
        x[index] = float(value)
        r = model.at(x, data.t_ls, data.t) - data.f
        cost = float(np.sum(np.minimum(r * r, 9.0 * data.loss_scale**2)))
        if cost < best_cost:
            best, best_cost = float(value), cost
    out = list(specs)
    out[index] = Spec(s.name, best, s.low, s.high)
    return out


def _raw_jacobian(fun: Callable[[FloatArray], FloatArray], x: FloatArray, lo: FloatArray,
                  hi: FloatArray, columns: int, step: float = 1e-3) -> FloatArray:
    """Central-difference Jacobian of the unweighted residuals in the first ``columns``
    parameters (for the intervals; steps of ``step`` of each value, 1e-3 well above
    the integration's noise); the other columns are left zero."""
    f0 = fun(x)
    jac = np.zeros((f0.size, x.size))
    for i in range(columns):
        h = step * max(abs(x[i]), 1e-2 * (hi[i] - lo[i]))
        a, b = max(x[i] - h, lo[i]), min(x[i] + h, hi[i])
        xa, xb = x.copy(), x.copy()
        xa[i], xb[i] = a, b
        jac[:, i] = (fun(xb) - fun(xa)) / (b - a)
    return jac


def _param(value: float, err: float, spec: Spec) -> Parameter:
    tol = 1e-3 * (spec.high - spec.low)
    on = value - spec.low < tol or spec.high - value < tol
    sigma = INTERVAL_FACTOR * err if math.isfinite(err) else math.inf
    floor = FLOORS.get(spec.name)
    log_sigma = math.inf
    if floor is None:
        lo, hi = value - Z95 * sigma, value + Z95 * sigma
    elif value > floor:  # the delta method on ln(value - floor) (module doc)
        lo, hi, log_sigma = log_interval(value, floor, sigma / (value - floor))
    else:  # on its floor: ln is not defined there; the interval starts at the floor
        lo, hi = floor, value + Z95 * sigma
    # clipped to the search bounds (a value beyond them was not tried)
    return Parameter(float(value), float(max(lo, spec.low)), float(min(hi, spec.high)),
                     bool(on), floor, log_sigma, (spec.low, spec.high))


def log_interval(value: float, floor: float, log_sigma: float) -> tuple[float, float, float]:
    """(low, high, log_sigma): floor + (value - floor) exp(-+Z95 log_sigma)."""
    d = value - floor
    z = min(Z95 * log_sigma, 700.0) if math.isfinite(log_sigma) else 700.0
    return floor + d * math.exp(-z), floor + d * math.exp(z), log_sigma


def _line_stretch(data: _Data, x: FloatArray, err: FloatArray) -> Parameter:
    if data.ls_fixed:
        return Parameter(data.t_ls, data.t_ls, data.t_ls, False)
    return _param(float(x[-2]), float(err[-2]), Spec("ls", data.t_ls, *data.ls_bounds))


def _curve_on_window(model: _Shifted, shape: Sequence[float], t_ls: float,
                     data: _Data) -> tuple[FloatArray, FloatArray]:
    """The fitted curve (on its fitted baseline) over the window, 600 points."""
    t = np.linspace(float(data.t[0]), float(data.t[-1]), 600)
    return t, model.at(shape, t_ls, t)
