"""The batch ODE layer of solve.mass_balance.batch: the right side and its integration.

Per-case inputs (Params) and tolerances (FastSettings); the seed mass-balance
equations (paper Eq 16 corrected, seed-model errata; Eqs 13, 15, 21; added mass Eq 20 or
Eqs 17-18) in u = T^(1/2) for arrays of cases, with the forward sensitivities
to t_f (rates, force_and_slope); and scipy's DOP853 (its tableau, error norm and
step control), per-case adaptive and vectorised over cases (dop853_step,
integrate), keeping the bracket of the largest drag force between accepted
steps (Trial). The fill-time search and the public API are in
solve.mass_balance.batch; docs/performance.md gives the method in full.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...constants import G0
from ...models.added_mass import added_mass_linear, added_mass_none
from ...models.mass_balance import drag_force, momentum_rate, volume_rate
from ..dop853 import tableau

FloatArray = NDArray[np.float64]
IndexArray = NDArray[np.intp]

#: T below which Eq 17 is negative and clipped to zero (models.added_mass.added_mass_full):
#: the smaller root of 1.058 - (T - 1.31)^2 / 1.62.
FULL_KINK_T: float = 1.31 - math.sqrt(1.058 * 1.62)

#: Internal: a trial integration ran out of steps, so the scan fallback is not tried.
#: (Here, with RESULT_KEYS and GAUSS_NODES, so that both the numpy solver in .batch and
#: the compiled one in .numba_kernel read them without importing each other.)
FAILED_INTEGRATION = 3

RESULT_KEYS: tuple[str, ...] = (
    "fill_time_s",
    "fill_distance_m",
    "velocity_at_full_inflation_m_s",
    "peak_force_N",
    "peak_force_time_s",
    "opening_shock_factor",
    "full_volume_m3",
    "effective_fill_constant",
)

#: Gauss-Legendre nodes of inflow_integrals: their integrands in u are polynomials times
#: a rational function with its pole at u >= 2.4, so 24 nodes are exact to ~1e-15.
GAUSS_NODES = 24



@dataclass(frozen=True)
class FastSettings:
    """Tolerances of the batch solver.

    rtol: DOP853 relative tolerance (on p, V, s) of the trials near the root;
    rtol_none: the same for added_mass = 'none', which is stiff for light payloads: at
    rtol = 1e-9 DOP853's steps there are limited by stability, its error estimate is
    unreliable and the fill time was up to 1.3e-3 off; at 1e-11 the steps stay inside
    the stability region, and the search is also faster (docs/performance.md);
    rtol_loose: the tolerance of trials far from it (see trial_rtol);
    newton_rtol: relative Newton step on t_f that ends the search (taken only
    after a trial at rtol; the other outputs come from that trial);
    max_newton: Newton iterations before the scan fallback;
    max_fill_time_s: longest trial t_f, as MassBalanceSettings.max_fill_time_s;
    max_steps: DOP853 steps (accepted or rejected) per integration;
    peak_rtol: relative width in u that ends the peak-force search.
    """

    rtol: float = 1e-9
    rtol_none: float = 1e-11
    rtol_loose: float = 1e-3
    newton_rtol: float = 1e-7
    max_newton: int = 40
    max_fill_time_s: float = 1.0e5
    max_steps: int = 20_000
    peak_rtol: float = 1e-7


# ----------------------------------------------------------------------- parameters


@dataclass(frozen=True)
class Params:
    """Per-case SI inputs (equal-length 1-D arrays), one added-mass form code."""

    d0: FloatArray
    ls: FloatArray
    cds: FloatArray
    c: FloatArray
    m: FloatArray
    rho: FloatArray
    vl: FloatArray
    vmax: FloatArray
    form: int = 0
    gravity: float = G0

    def take(self, idx: IndexArray) -> Params:
        """The cases at positions ``idx``."""
        arrays = {f.name: getattr(self, f.name)[idx] for f in fields(self)
                  if f.name not in ("form", "gravity")}
        return replace(self, **arrays)

    def __len__(self) -> int:
        return int(self.d0.shape[0])


# ------------------------------------------------------------------ physics in u


def added_mass_many(form: int, rho: Any, d0: Any, T: Any) -> tuple[Any, Any]:
    """(m_i + m_a, d(m_i + m_a)/dT) [kg] for arrays of one added-mass form.

    'linear' and 'none' are models.added_mass's own functions. 'full' restates
    models.added_mass.added_mass_full (paper Eqs 17-18 with 3 pi^2, Eq 17
    clipped at zero) with np.where, since that function branches on a scalar;
    tests/test_fast_mass_balance.py checks that the two agree.
    """
    if form == 0:
        return added_mass_linear(rho, d0, T)
    if form == 2:
        return added_mass_none(rho, d0, T)
    k = rho * d0**3
    ci = 2.0 / (3.0 * math.pi**2)
    ca = 1.0 / (4.0 * math.pi**2)
    mi = ci * (1.058 - (T - 1.31) ** 2 / 1.62)
    dmi = ci * (-2.0 * (T - 1.31) / 1.62)
    neg = mi < 0.0
    tt = np.maximum(T, 0.0)
    m_add = k * (np.where(neg, 0.0, mi) + ca * tt**2.5)
    dm_add = k * (np.where(neg, 0.0, dmi) + 2.5 * ca * tt**1.5)
    return m_add, dm_add


def rates(pr: Params, t_f: FloatArray, u: FloatArray, y: FloatArray) -> FloatArray:
    """d/du of the state (p, V, s, q, W) [per unit u] for the cases ``pr``.

    p, V, s: models.mass_balance.momentum_rate, volume_rate and ds/dT = t_f v,
    each times dT/du = 2u. q = dp/dt_f and W = dV/dt_f (forward sensitivities):
    dq/dT = momentum_rate(t_f = 1) - t_f rho (C_D S) T v q / M (the drag
    (rho/2)(C_D S) T p^2/M^2 differentiated by p), dW/dT = volume_rate at
    velocity v + t_f q / M and t_f = 1.
    """
    T = u * u
    mass = pr.m + added_mass_many(pr.form, pr.rho, pr.d0, T)[0]
    v = y[0] / mass
    two_u = 2.0 * u
    out = np.empty_like(y)
    out[0] = two_u * momentum_rate(T, v, t_f, pr.m, pr.rho, pr.cds, pr.gravity)
    out[1] = two_u * volume_rate(T, v, t_f, pr.d0, pr.ls, pr.c)
    out[2] = two_u * t_f * v
    out[3] = two_u * (momentum_rate(T, v, 1.0, pr.m, pr.rho, pr.cds, pr.gravity)
                      - t_f * pr.rho * pr.cds * T * v * y[3] / mass)
    out[4] = two_u * volume_rate(T, v + t_f * y[3] / mass, 1.0, pr.d0, pr.ls, pr.c)
    return out


def force_and_slope(pr: Params, t_f: FloatArray, u: FloatArray,
                    y: FloatArray) -> tuple[FloatArray, FloatArray]:
    """F = models.mass_balance.drag_force [N] and dF/du [N] at state y.

    dF/dT = (rho/2)(C_D S)(v^2 + 2 T v dv/dT), dv/dT = (dp/dT - v dM/dT) / M.
    """
    T = u * u
    m_add, dm_add = added_mass_many(pr.form, pr.rho, pr.d0, T)
    mass = pr.m + m_add
    v = y[0] / mass
    dv = (momentum_rate(T, v, t_f, pr.m, pr.rho, pr.cds, pr.gravity) - v * dm_add) / mass
    force = drag_force(pr.rho, pr.cds, T, v)
    slope = 0.5 * pr.rho * pr.cds * (v * v + 2.0 * T * v * dv) * 2.0 * u
    return force, slope


# ---------------------------------------------------- DOP853, vectorised over cases

def _tableau() -> tuple[FloatArray, ...]:
    """scipy.integrate.DOP853's Butcher tableau and error weights (Hairer, Norsett and
    Wanner, Solving ODEs I, 2nd ed., Sec. II.10; scipy's own coefficients, loaded by
    :mod:`parafill.solve.dop853` without importing scipy.integrate)."""
    return tableau()


_A, _B, _C, _E3, _E5 = _tableau()
#: DOP853 step-size controller: error exponent 1/(7 + 1), safety 0.9, factors 0.2..10
#: (as scipy.integrate.DOP853).
_SAFETY, _MIN_FACTOR, _MAX_FACTOR, _ERR_EXP = 0.9, 0.2, 10.0, -1.0 / 8.0
_N_ERR = 3  # p, V, s enter the error norm; the sensitivities q, W do not


def dop853_step(pr: Params, t_f: FloatArray, u: FloatArray, y: FloatArray, h: FloatArray,
                f0: FloatArray) -> tuple[FloatArray, FloatArray]:
    """One DOP853 step of length h per case: (y(u + h), the 13 stage rates)."""
    K = np.empty((13,) + y.shape)
    K[0] = f0
    for s in range(1, 12):
        dy = np.tensordot(_A[s, :s], K[:s], axes=1)
        K[s] = rates(pr, t_f, u + _C[s] * h, y + h * dy)
    y_new = y + h * np.tensordot(_B, K[:12], axes=1)
    K[12] = rates(pr, t_f, u + h, y_new)
    return y_new, K


def error_norm(K: FloatArray, h: FloatArray, scale: FloatArray) -> FloatArray:
    """scipy DOP853's combined 5th/3rd-order error norm (<= 1: accept)."""
    e5 = np.tensordot(_E5, K[:, :_N_ERR], axes=1) / scale
    e3 = np.tensordot(_E3, K[:, :_N_ERR], axes=1) / scale
    e5n, e3n = np.sum(e5 * e5, axis=0), np.sum(e3 * e3, axis=0)
    denom = e5n + 0.01 * e3n
    with np.errstate(invalid="ignore", divide="ignore"):
        norm = np.abs(h) * e5n / np.sqrt(denom * _N_ERR)
    return np.where(denom > 0.0, norm, np.where(np.isfinite(denom), 0.0, np.inf))


#: Peak bookkeeping per case: the largest force at an accepted step end and its u
#: (force, fu); and two candidate steps (slots 1 and 2) inside which dF/du falls
#: through zero, those with the largest step_peak_estimate so far (est): their ends
#: ua < ub, states ya, yb, slopes dF/du sa > 0 > sb. refine_peak refines both: two
#: slots, because the estimate can rank two close humps the wrong way round.
PEAK_SLOTS: tuple[str, ...] = ("1", "2")
_PEAK_FIELDS = ("force", "fu") + tuple(f + k for k in PEAK_SLOTS
                                       for f in ("est", "ua", "ub", "sa", "sb"))
_PEAK_STATES = tuple(f + k for k in PEAK_SLOTS for f in ("ya", "yb"))


def new_peak(n: int, fill: float) -> dict[str, FloatArray]:
    """Peak bookkeeping for n cases, every entry ``fill`` (states of shape (5, n))."""
    peak = {k: np.full(n, fill) for k in _PEAK_FIELDS}
    peak.update({k: np.full((5, n), fill) for k in _PEAK_STATES})
    return peak


def step_peak_estimate(fa: Any, sa: Any, fb: Any, sb: Any, h: Any) -> Any:
    """Estimate of the largest drag force on an accepted step of length h in u, from
    the force F and its slope dF/du at both ends: where the slope falls through zero
    (sa > 0 > sb) the cubic Hermite interpolant of F at the zero of the linearly
    interpolated slope, else the larger end value. Used only to rank the steps, so
    that a narrow peak inside a long step is not lost to a larger end value elsewhere
    (the peak itself is then refined on the candidate steps, refine_peak)."""
    ends = np.maximum(fa, fb)
    inner = (sa > 0.0) & (sb < 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        x = np.where(inner, sa / np.where(inner, sa - sb, 1.0), 0.0)
    x2, x3 = x * x, x * x * x
    cubic = ((2.0 * x3 - 3.0 * x2 + 1.0) * fa + (x3 - 2.0 * x2 + x) * h * sa
             + (3.0 * x2 - 2.0 * x3) * fb + (x3 - x2) * h * sb)
    return np.where(inner, np.maximum(cubic, ends), ends)


@dataclass
class Trial:
    """End values of a trial integration per case, and the accepted step that holds its
    peak force (``peak``: the bookkeeping of new_peak)."""

    volume: FloatArray
    dvolume: FloatArray
    distance: FloatArray
    velocity: FloatArray
    ok: NDArray[np.bool_]
    peak: dict[str, FloatArray]

    def take(self, idx: IndexArray) -> Trial:
        peak = {k: v[..., idx] for k, v in self.peak.items()}
        return Trial(self.volume[idx], self.dvolume[idx], self.distance[idx],
                     self.velocity[idx], self.ok[idx], peak)


def _initial_step(pr: Params) -> FloatArray:
    """A first step in u: a fraction of u ~ (m / (0.1 rho D0^3))^(1/2), where the
    added mass overtakes the payload (the light-payload layer)."""
    return np.clip(0.3 * np.sqrt(pr.m / (0.1 * pr.rho * pr.d0**3 + pr.m)), 1e-4, 0.05)


def trial_rtol(dx_prev: Any, st: FastSettings) -> Any:
    """DOP853 tolerance of a Newton trial after a step dx_prev in ln t_f: Newton's
    error after the step is O(dx_prev^2), so a tighter integration is wasted."""
    return np.minimum(st.rtol_loose, np.maximum(st.rtol, 1e-3 * dx_prev * dx_prev))


def integrate(pr: Params, t_f: FloatArray, st: FastSettings,
              rtol: FloatArray | None = None) -> Trial:
    """p, V, s, q, W from u = 0 to 1 at trial fill times t_f, per-case DOP853 steps
    at relative tolerance rtol (default st.rtol)."""
    n = len(pr)
    rtol = np.full(n, st.rtol) if rtol is None else np.asarray(rtol, dtype=float)
    y = np.zeros((5, n))
    y[0] = pr.m * pr.vl
    end_y, ok = np.full((5, n), np.nan), np.zeros(n, dtype=bool)
    peak_all = new_peak(n, 0.0)
    ubreak = math.sqrt(FULL_KINK_T) if pr.form == 1 else 0.0
    idx = np.arange(n)
    cur, tf = pr, np.asarray(t_f, dtype=float)
    scale = np.stack([pr.m * pr.vl, pr.vmax, pr.d0]) * (1e-3 * rtol)
    u, h = np.zeros(n), _initial_step(pr)
    f0 = rates(cur, tf, u, y)
    pk: dict[str, FloatArray] = {k: v.copy() for k, v in peak_all.items()}
    for key in ("force", "est1", "est2"):
        pk[key][:] = -1.0
    f_cur, s_cur = force_and_slope(cur, tf, u, y)
    for _ in range(st.max_steps):
        if idx.size == 0:
            break
        ustop = np.where(u < ubreak, ubreak, 1.0)
        hh = np.minimum(h, ustop - u)
        y_new, K = dop853_step(cur, tf, u, y, hh, f0)
        err = error_norm(K, hh, scale + rtol * np.maximum(np.abs(y[:_N_ERR]),
                                                             np.abs(y_new[:_N_ERR])))
        acc = err <= 1.0
        with np.errstate(divide="ignore"):
            factor = np.clip(_SAFETY * err**_ERR_EXP, _MIN_FACTOR, _MAX_FACTOR)
        factor = np.where(acc, factor, np.minimum(factor, 1.0))
        u_new = np.where(hh >= ustop - u, ustop, u + hh)
        f_new, s_new = force_and_slope(cur, tf, u_new, y_new)
        _track_peak(pk, acc, (u, y, f_cur, s_cur), (u_new, y_new, f_new, s_new), hh)
        f_cur, s_cur = np.where(acc, f_new, f_cur), np.where(acc, s_new, s_cur)
        u = np.where(acc, u_new, u)
        y = np.where(acc, y_new, y)
        f0 = np.where(acc, K[12], f0)
        h = hh * factor
        done = acc & (u >= 1.0)
        bad = ~(h >= 1e-14)  # also NaN
        if done.any() or bad.any():
            fin = done | bad
            gid = idx[fin]
            end_y[:, gid], ok[gid] = y[:, fin], done[fin]
            for k, v in pk.items():
                peak_all[k][..., gid] = v[..., fin]
            keep = ~fin
            idx, u, y, h, f0, tf = idx[keep], u[keep], y[:, keep], h[keep], f0[:, keep], tf[keep]
            f_cur, s_cur = f_cur[keep], s_cur[keep]
            scale, rtol = scale[:, keep], rtol[keep]
            pk = {k: v[..., keep] for k, v in pk.items()}
            cur = pr.take(idx)
    mass_end = pr.m + added_mass_many(pr.form, pr.rho, pr.d0, np.ones(n))[0]
    return Trial(end_y[1], end_y[4], end_y[2], end_y[0] / mass_end, ok, peak_all)


def _track_peak(pk: dict[str, FloatArray], acc: NDArray[np.bool_],
                start: tuple[FloatArray, ...], end: tuple[FloatArray, ...],
                h: FloatArray) -> None:
    """Update the peak bookkeeping (new_peak) with the accepted steps, in place.
    start and end: (u, state, force, slope) at the step's two ends."""
    u, y, fa, sa = start
    u_new, y_new, fb, sb = end
    end_b = fb >= fa
    f_end = np.where(end_b, fb, fa)
    top = acc & (f_end > pk["force"])
    pk["force"] = np.where(top, f_end, pk["force"])
    pk["fu"] = np.where(top, np.where(end_b, u_new, u), pk["fu"])
    est = step_peak_estimate(fa, sa, fb, sb, h)
    inner = acc & (sa > 0.0) & (sb < 0.0)
    first = inner & (est > pk["est1"])
    second = inner & ~first & (est > pk["est2"])
    new = {"est": est, "ua": u, "ub": u_new, "sa": sa, "sb": sb, "ya": y, "yb": y_new}
    for f, value in new.items():
        pk[f + "2"] = np.where(first, pk[f + "1"], np.where(second, value, pk[f + "2"]))
        pk[f + "1"] = np.where(first, value, pk[f + "1"])
