"""Compiled (numba) backend of :mod:`parafill.solve.mass_balance.batch`.

The same search as the numpy backend, one case per loop iteration, the loop over
cases parallel (numba.prange); compiled on first use and cached on disk
(``cache=True``). The right side and the DOP853 step are in numba_steps. One
difference from the numpy backend, for speed: a trial at the tight tolerance
integrates (p, V, s) only, without the two sensitivity states, and takes Newton's
slope d ln V / d ln t_f from the last trial that had them (docs/performance.md).
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

import numba
import numpy as np
from numba import njit, prange

from ..kernel_lock import parallel_region
from ..numba_views import borrowed as _borrowed
from . import batch_ode as ode
from .numba_steps import (
    _JIT,
    CDS,
    CV,
    D0,
    N_CASE,
    N_INPUTS,
    RHO,
    TF,
    VL,
    VMAX,
    G,
    M,
    added_mass,
    case_constants,
    case_vector,
    force_and_slope,
    inflow_factor,
    inverse_error_squared,
    rates3_at,
    rates5_at,
    step3,
    step5,
)

_KINK_U = math.sqrt(ode.FULL_KINK_T)
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = ode._SAFETY, ode._MIN_FACTOR, ode._MAX_FACTOR
#: Internal status: a trial integration ran out of steps (reported as 2, no scan tried).
_FAILED_INTEGRATION = ode.FAILED_INTEGRATION
#: Where v(1) is below _SLOW v_L (the payload slowed to near its terminal speed), the
#: trials near the root run at _SLOW_RTOL rtol: there p(1) keeps only a few per cent of
#: the momentum and the payload is near its terminal speed, where the relaxation of p
#: is fast (|dp'/dp| h ~ 1-2 per step) and DOP853's error estimate weaker: at rtol
#: v(1) was up to 1.8e-6 off (2e5 random cases; docs/performance.md). Not for the
#: 'none' form, which runs at FastSettings.rtol_none = 1e-11 already.
_SLOW, _SLOW_RTOL = 0.05, 0.1
#: A trial without sensitivities whose Newton step (with the earlier slope) exceeds
#: this is followed by one with them, so that a stale slope cannot mislead the search.
_STALE = 1e-5
#: A trial whose trial_rtol is at most this times rtol (its Newton step from the last
#: trial at most ~3e-3) runs at rtol without sensitivities: Newton's error after such a
#: step is ~0.03 dx^2 (measured median; 0.12 at the 90th percentile), so it is often the
#: last trial, where one at trial_rtol with the sensitivities would need another.
_LITE = 10.0
#: Cases a thread takes at a time in solve_all (solve.kernel_lock.parallel_region): ~1 ms
#: of work at 6-8 us a case, so the hand-out costs nothing measurable.
PARALLEL_BLOCK = 128
__all__ = ["case_vector", "solve_all", "solve_numba", "threads"]


@njit(**_JIT)
def fill_time_estimates(P: Any, nodes: Any, weights: Any,
                        t_max: float) -> tuple[float, float, float]:
    """(t_inf [s], first trial t_f [s], terminal volume rate [m^3/s]):
    mass_balance.batch.infinite_mass_fill_time, first_guess and terminal_volume_rate,
    with inflow_integrals on the same Gauss-Legendre nodes."""
    integral = 0.0
    j_term = 0.0
    for j in range(nodes.size):
        u = 0.5 * (nodes[j] + 1.0)
        T = u * u
        part = 0.5 * weights[j] * (1.0 - T) * inflow_factor(P, u) * 2.0 * u
        integral += part * T
        j_term += part * u
    t_inf = P[VMAX] / (P[CV] * P[VL] * integral) if integral > 0.0 else 10.0 * P[D0] / P[VL]
    v_term = math.sqrt(2.0 * P[M] * max(P[G], 0.0) / (P[RHO] * P[CDS]))
    flux = P[CV] * v_term * j_term if P[G] > 0.0 else 0.0
    t_term = P[VMAX] / flux if flux > 0.0 else 0.0
    t0 = t_term if (P[VL] < v_term and t_term > 0.0) else max(t_inf, t_term)
    return t_inf, min(t0, t_max), flux


@njit(**_JIT)
def integrate(form: int, P: Any, rtol: float, max_steps: int, sens: bool) -> Any:
    """batch_ode.integrate for one case at t_f = P[TF]: (ok, end state, peak),
    peak = (force, fu, slot 1, slot 2), each slot (est, ua, ub, sa, sb, ya, yb), as
    batch_ode._track_peak keeps it. The state is (p, V, s, q, W); without ``sens`` the
    sensitivities q, W are not integrated (step3) and stay zero."""
    y = (P[M] * P[VL], 0.0, 0.0, 0.0, 0.0)
    atol = (1e-3 * rtol * P[M] * P[VL], 1e-3 * rtol * P[VMAX], 1e-3 * rtol * P[D0])
    ubreak = _KINK_U if form == 1 else 0.0
    h = min(max(0.3 * math.sqrt(P[M] / (0.1 * P[RHO] * P[D0] ** 3 + P[M])), 1e-4), 0.05)
    u = 0.0
    best_f, best_u = -1.0, 0.0
    c1 = (-1.0, 0.0, 0.0, 0.0, 0.0, y, y)  # candidate steps: (est, ua, ub, sa, sb, ya, yb)
    c2 = c1
    f_cur, s_cur = force_and_slope(form, P, u, y[0])
    k0 = rates5_at(form, P, u, y) if sens else rates3_at(form, P, u, y)
    for _ in range(max_steps):
        ustop = ubreak if u < ubreak else 1.0
        hh = min(h, ustop - u)
        if sens:
            y_new, k_new, e5, e3 = step5(form, P, u, y, hh, k0)
        else:
            y_new, k_new, e5, e3 = step3(form, P, u, y, hh, k0)
        r = inverse_error_squared(e5, e3, hh, y, y_new, atol, rtol)
        if r >= 1.0:  # error norm <= 1: accept
            u_new = ustop if hh >= ustop - u else u + hh
            f_new, s_new = force_and_slope(form, P, u_new, y_new[0])
            if max(f_new, f_cur) > best_f:
                best_f, best_u = (f_new, u_new) if f_new >= f_cur else (f_cur, u)
            if s_cur > 0.0 and s_new < 0.0:
                est = step_peak_estimate(f_cur, s_cur, f_new, s_new, hh)
                if est > c1[0]:
                    c2 = c1
                    c1 = (est, u, u_new, s_cur, s_new, y, y_new)
                elif est > c2[0]:
                    c2 = (est, u, u_new, s_cur, s_new, y, y_new)
            u, y, k0, f_cur, s_cur = u_new, y_new, k_new, f_new, s_new
            h = hh * min(_MAX_FACTOR, max(_MIN_FACTOR, step_factor(r)))
            if u >= 1.0:
                return True, y, (best_f, best_u, c1, c2)
        else:
            h = hh * min(1.0, max(_MIN_FACTOR, step_factor(r)))
        if not h >= 1e-14:
            break
    return False, y, (best_f, best_u, c1, c2)


@njit(**_JIT)
def step_factor(r: float) -> float:
    """scipy DOP853's step factor 0.9 err^(-1/8) (before its clip to 0.2-10), from
    r = err^-2 (inverse_error_squared) as 0.9 r^(1/16): four square roots, a shorter
    chain of dependent operations between two steps than a power or a division."""
    return _SAFETY * math.sqrt(math.sqrt(math.sqrt(math.sqrt(r))))


@njit(**_JIT)
def trial_rtol(dx_prev: float, rtol: float, rtol_loose: float) -> float:
    """batch_ode.trial_rtol: loose far from the root, rtol near it."""
    return min(rtol_loose, max(rtol, 1e-3 * dx_prev * dx_prev))


@njit(**_JIT)
def _next_trial(t: float, dx: float, lo: float, hi: float, t_max: float) -> tuple[float, bool]:
    """mass_balance.batch._newton_step after dx: (next t, inside the bracket?)."""
    dx = min(2.1, max(-2.1, dx))
    t_new = t * math.exp(dx)
    inside = lo < t_new < hi
    if not inside:
        if lo > 0.0 and hi < math.inf:
            t_new = math.sqrt(lo * hi)
        elif lo > 0.0:
            t_new = 4.0 * lo
        else:
            t_new = 0.25 * hi
    return min(t_new, t_max), inside and abs(dx) < 2.1


@njit(**_JIT)
def newton(form: int, P: Any, t0: float, lo: float, hi: float, S: Any, slope: float) -> Any:
    """mass_balance.batch.newton_search for one case: (status 0/1/2, t_f, t_eval, end
    state, peak) with the end state (p, V, s) and peak of the trial at t_eval.

    Trials near the root (the last one or two, _LITE) run at rtol, integrate (p, V, s)
    only and take the Newton slope g = d ln V / d ln t_f from the last trial with the
    sensitivities (its t_f within ~3e-3 of the root); the error that leaves in the
    step is |dx| times the slope's relative change (~1e-4), so the convergence test
    |dx| < newton_rtol means the same as with the trial's own slope. Not for the
    'none' form (stiff for light payloads: there the sensitivities of a loose trial are
    too poor a slope, and 7 of 3000 random cases converged up to 4.5e-3 off): its
    trials all carry them and the search ends on a trial at rtol, as in the numpy
    backend."""
    rtol, rtol_loose, newton_rtol, t_max = S[0], S[1], S[2], S[3]
    max_newton, max_steps = int(S[4]), int(S[5])
    vmax = P[VMAX]
    y3 = (P[M] * P[VL], 0.0, 0.0, 0.0, 0.0)
    c0 = (-1.0, 0.0, 0.0, 0.0, 0.0, y3, y3)
    none = (-1.0, 0.0, c0, c0)  # peak bookkeeping of no trial (status != 0)
    t = t0
    dx_prev = math.inf
    g = 0.0
    rt_lite = rtol
    p_slow = _SLOW * P[VL] * (P[M] + added_mass(form, P, 1.0)[0])
    for _ in range(max_newton):
        rt = trial_rtol(dx_prev, rtol, rtol_loose)
        P[TF] = t
        lite = rt <= _LITE * rtol and g > 0.0 and form != 2
        if lite:  # near the root: no sensitivities, at rtol
            rt = rt_lite
        ok, y, pk = integrate(form, P, rt, max_steps, not lite)
        if not ok:  # the integration itself failed: a scan would fail the same way
            return _FAILED_INTEGRATION, t, t, y, pk
        v = y[1]
        if lite:
            w = g * v / t
        else:
            w = y[4]
            g = w * t / v if (v > 0.0 and w > 0.0) else 0.0
            rt_lite = _SLOW_RTOL * rtol if (y[0] < p_slow and form != 2) else rtol
        f = v - vmax
        if abs(f) > 100.0 * rt * vmax:  # the sign of f is sure at this tolerance
            if f < 0.0:
                lo = max(lo, t)
            else:
                hi = min(hi, t)
        if t >= t_max and f < 0.0:
            return 1, t, t, y3, none
        good = v > 0.0 and w > 0.0
        dx = -math.log(v / vmax) * v / (w * t) if good else (1.4 if f < 0.0 else -1.4)
        t_new, exact = _next_trial(t, dx, lo, hi, t_max)
        if good and exact and rt <= rt_lite and abs(t_new / t - 1.0) < newton_rtol:
            return 0, t_new, t, y, pk
        if lite and abs(dx) > _STALE:  # far from the predicted root: refresh the slope
            g = 0.0
        if f < 0.0 and w < 0.0 and slope <= 0.0:  # longer fills hold less air: scan
            return 2, t, t, y3, none
        dx_prev = math.log(t_new / t)
        t = t_new
    return 2, t, t, y3, none


@njit(**_JIT)
def scan_bracket(form: int, P: Any, t_inf: float, S: Any,
                 slope: float) -> tuple[int, float, float]:
    """mass_balance.batch.scan_bracket for one case: (status 0/1/2, lo, hi)."""
    rtol, t_max, max_steps = S[0], S[3], int(S[5])
    vmax = P[VMAX]
    t = min(0.25 * t_inf, t_max)
    while True:
        P[TF] = t
        ok, y, _ = integrate(form, P, rtol, max_steps, False)
        if not ok or t < 1e-12:
            return 2, t, t
        if y[1] < vmax:
            break
        t *= 0.125
    v_lo = y[1]
    falls = 0
    while t < t_max:
        t_next = min(1.5 * t, t_max)
        P[TF] = t_next
        ok, y, _ = integrate(form, P, rtol, max_steps, False)
        if not ok:
            return 2, t, t
        if y[1] >= vmax:
            return 0, t, t_next
        falls = falls + 1 if y[1] < v_lo else 0
        t, v_lo = t_next, y[1]
        if slope <= 0.0 and falls >= 3:
            break
    return 1, t, t


@njit(**_JIT)
def _sub_step(form: int, P: Any, u0: float, y0: Any, k0: Any, x: float) -> tuple[float, float]:
    """(F, dF/du) at u0 + x after one DOP853 step of length x from (u0, y0)."""
    y_x = step3(form, P, u0, y0, x, k0)[0]
    return force_and_slope(form, P, u0 + x, y_x[0])


@njit(**_JIT)
def step_peak_estimate(fa: float, sa: float, fb: float, sb: float, h: float) -> float:
    """batch_ode.step_peak_estimate for one step."""
    ends = max(fa, fb)
    if not (sa > 0.0 and sb < 0.0):
        return ends
    x = sa / (sa - sb)
    x2 = x * x
    x3 = x2 * x
    cubic = ((2.0 * x3 - 3.0 * x2 + 1.0) * fa + (x3 - 2.0 * x2 + x) * h * sa
             + (3.0 * x2 - 2.0 * x3) * fb + (x3 - x2) * h * sb)
    return max(cubic, ends)


@njit(**_JIT)
def refine_peak(form: int, P: Any, pk: Any, peak_rtol: float) -> tuple[float, float]:
    """mass_balance.batch.refine_peak for one case: (peak force [N], its u)."""
    best_f, best_u, c1, c2 = pk
    best_f, best_u = _refine_slot(form, P, c1, peak_rtol, best_f, best_u)
    return _refine_slot(form, P, c2, peak_rtol, best_f, best_u)


@njit(**_JIT)
def _refine_slot(form: int, P: Any, c: Any, peak_rtol: float, best_f: float,
                 best_u: float) -> tuple[float, float]:
    """mass_balance.batch._refine_slot for one case and one candidate step."""
    u0, ub, s_lo, s_hi, y0 = c[1], c[2], c[3], c[4], c[5]
    width = ub - u0
    if not (s_lo > 0.0 and s_hi < 0.0 and width > 0.0):
        return best_f, best_u
    k0 = rates3_at(form, P, u0, y0)
    a, b, fa, fb, x_old = 0.0, width, s_lo, s_hi, -1.0
    for _ in range(60):
        x = (a * fb - b * fa) / (fb - fa)
        force, slope = _sub_step(form, P, u0, y0, k0, x)
        if force > best_f:
            best_f, best_u = force, u0 + x
        if slope > 0.0:
            if x_old >= 0.0 and x_old < x:
                fb *= 0.5  # Illinois: a replaced twice running (x moved right again)
            a, fa = x, slope
        else:
            if x_old >= 0.0 and x_old > x:
                fa *= 0.5  # b replaced twice running
            b, fb = x, slope
        if abs(x - x_old) <= peak_rtol * (u0 + x) or b - a <= 0.0:
            break
        x_old = x
    return best_f, best_u


@njit(**_JIT)
def solve_one(form: int, P: Any, S: Any, nodes: Any,
              weights: Any) -> tuple[int, float, float, float, float, float, float]:
    """mass_balance.batch.search_fill_time and the outputs for one case: (status, t_f,
    fill distance, v(t_f), peak force, its time, shock factor), NaN unless status 0."""
    nan = math.nan
    t_inf, t0, slope = fill_time_estimates(P, nodes, weights, S[3])
    status, t_f, t_eval, y, pk = newton(form, P, t0, 0.0, math.inf, S, slope)
    if status == 2:
        status, lo, hi = scan_bracket(form, P, t_inf, S, slope)
        if status == 0:
            status, t_f, t_eval, y, pk = newton(form, P, math.sqrt(lo * hi), lo, hi, S,
                                                slope)
    if status != 0:
        return (2 if status == _FAILED_INTEGRATION else status), nan, nan, nan, nan, nan, nan
    P[TF] = t_eval  # y and pk belong to the trial at t_eval
    f_peak, u_peak = refine_peak(form, P, pk, S[6])
    return (0, t_f, y[2] * t_f / t_eval, y[0] / (P[M] + added_mass(form, P, 1.0)[0]),
            f_peak, u_peak * u_peak * t_f, f_peak / (0.5 * P[RHO] * P[VL] ** 2 * P[CDS]))


@njit(parallel=True, nogil=True, **_JIT)
def solve_all(form: int, params: Any, S: Any, nodes: Any, weights: Any, out: Any,
              status: Any) -> None:
    """solve_one over all cases, in parallel (numba.prange): params (N_INPUTS, n) in,
    out (6, n) and status (n) written, out NaN where the status is not 0. Each case
    works on owner-less views (solve.numba_views: no reference counting)."""
    S_, nodes_, weights_ = _borrowed(S), _borrowed(nodes), _borrowed(weights)
    for i in prange(params.shape[1]):
        owner = np.empty(N_CASE)
        P = _borrowed(owner)
        for j in range(N_INPUTS):
            P[j] = params[j, i]
        case_constants(form, P)
        r = solve_one(form, P, S_, nodes_, weights_)
        status[i] = r[0]
        out[0, i], out[1, i], out[2, i] = r[1], r[2], r[3]
        out[3, i], out[4, i], out[5, i] = r[4], r[5], r[6]


def solve_numba(pr: ode.Params, st: ode.FastSettings) -> dict[str, np.ndarray]:
    """All outputs for one added-mass form by the compiled backend."""
    n = len(pr)
    params = np.empty((N_INPUTS, n))
    for j, a in enumerate((pr.d0, pr.ls, pr.cds, pr.c, pr.m, pr.rho, pr.vl, pr.vmax)):
        params[j] = a
    params[G] = pr.gravity
    S = np.array([st.rtol, st.rtol_loose, st.newton_rtol, st.max_fill_time_s, st.max_newton,
                  st.max_steps, st.peak_rtol])
    nodes, weights = _gauss_nodes()
    res = np.empty((6, n))  # every entry written by the kernel
    status = np.empty(n, dtype=np.int8)

    with parallel_region(PARALLEL_BLOCK):
        solve_all(pr.form, params, S, nodes, weights, res, status)
    out: dict[str, np.ndarray] = dict(zip(ode.RESULT_KEYS[:6], res, strict=True))  # views
    out["full_volume_m3"] = pr.vmax.copy()
    out["status"] = status
    return out


@lru_cache(maxsize=1)
def _gauss_nodes() -> tuple[np.ndarray, np.ndarray]:
    """The GAUSS_NODES Gauss-Legendre nodes and weights on [-1, 1]."""
    return np.polynomial.legendre.leggauss(ode.GAUSS_NODES)


def threads() -> int:
    """numba's thread count."""
    return int(numba.get_num_threads())
