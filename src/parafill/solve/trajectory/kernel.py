"""Compiled (numba) kernel of the drag-area growth trajectory: one case per loop
iteration, the loop over cases parallel (numba.prange), compiled on first use and
cached on disk.

The same model and the same run as :mod:`.one_case` (which integrates with
``scipy.integrate.solve_ivp``): the stage curves of models.drag_area_growth, the
equations of motion of models.drag_area_growth.trajectory_rates in momentum form,
added mass by models.added_mass (T = C_D S/(C_D S)_full clipped to [0, 1]), the US
Standard Atmosphere 1976 through the same ln rho table (atmosphere.log_density_spline,
its PPoly breakpoints and coefficients), pieces split at every kink of the drag-area
curve, the same stall / floor / ground / steady-descent stops, the opening window
and the 5 % steady band of :mod:`.summary`. The integrator is scipy's DOP853
tableau (Hairer, Norsett & Wanner, Solving ODEs I, Sec. II.10) with scipy's error
norm, step control and 7th-order dense output, written here for scalars; inside a
step, a force peak is found by Brent's method and an event by the Illinois method on
the dense output (scipy's solve_ivp locates events on its dense output too).

The model's scalar functions are in :mod:`.kernel_model`; the array layouts in
:mod:`.layout`; the front door is
:func:`parafill.solve.trajectory.many.drag_area_growth_many`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit, prange

from ..mass_balance.batch_ode import _tableau
from .kernel_model import (
    _area,
    _descent_closed,
    _descent_excess,
    _event,
    _force,
    _rates,
    _rho,
    _speed,
    _straight_down,
)
from .layout import (
    ALT,
    BUDGET,
    CDSF,
    CK,
    FAILED,
    FILL_TOO_LONG,
    FLOOR,
    GAM0,
    GROUND,
    NOUT,
    NST,
    O_AFTER,
    O_DIST,
    O_FILL,
    O_GBEFORE,
    O_GROUND,
    O_HEND,
    O_LOSS,
    O_OPEN,
    O_PEAK,
    O_SHOCK,
    O_STATUS,
    O_STEADY,
    O_TAFTER,
    O_TEND,
    O_TPEAK,
    O_TSTEADY,
    O_VEND,
    O_VFULL,
    O_VT,
    OK,
    RELAX,
    RHOC,
    S_AREA0,
    S_ATOL,
    S_DESCENT,
    S_MAXFILL,
    S_MAXSTEPS,
    S_RTOL,
    STALL,
    VL,
    G,
    J,
    M,
)

_A, _B, _C, _E3, _E5 = (np.ascontiguousarray(a, dtype=np.float64) for a in _tableau())


def _dense_tableau() -> tuple[Any, ...]:
    """scipy DOP853's dense-output stages and interpolation weights (its A_EXTRA,
    C_EXTRA and D: three extra stages, a 7th-order interpolant)."""
    from scipy.integrate import DOP853

    return DOP853.A_EXTRA, DOP853.C_EXTRA, DOP853.D


_AX, _CX, _DD = (np.ascontiguousarray(a, dtype=np.float64) for a in _dense_tableau())
_JIT: dict[str, Any] = {"cache": True, "error_model": "numpy"}


@njit(**_JIT)
def _step(P: Any, cur: Any, t: float, y: Any, h: float, K: Any, ynew: Any, tmp: Any,
          bx: Any, bc: Any) -> None:
    """One DOP853 step from (t, y), K[0] = rates at (t, y): ynew, K[1:13] (tmp: a
    work vector)."""
    for s in range(1, 12):
        for i in range(5):
            acc = 0.0
            for k in range(s):
                acc += _A[s, k] * K[k, i]
            tmp[i] = y[i] + h * acc
        _rates(P, cur, t + _C[s] * h, tmp, K[s], bx, bc)
    for i in range(5):
        acc = 0.0
        for k in range(12):
            acc += _B[k] * K[k, i]
        ynew[i] = y[i] + h * acc
    _rates(P, cur, t + h, ynew, K[12], bx, bc)


@njit(**_JIT)
def _err(K: Any, h: float, y: Any, ynew: Any, atol: Any, rtol: float) -> float:
    """scipy DOP853's error norm."""
    e5n = 0.0
    e3n = 0.0
    for i in range(5):
        a5 = 0.0
        a3 = 0.0
        for k in range(13):
            a5 += _E5[k] * K[k, i]
            a3 += _E3[k] * K[k, i]
        sc = atol[i] + rtol * max(abs(y[i]), abs(ynew[i]))
        e5n += (a5 / sc) ** 2
        e3n += (a3 / sc) ** 2
    if e5n == 0.0 and e3n == 0.0:
        return 0.0
    d = e5n + 0.01 * e3n
    if not math.isfinite(d):
        return math.inf
    return abs(h) * e5n / math.sqrt(d * 5.0)


@njit(**_JIT)
def _make_dense(P: Any, cur: Any, t0: float, y0: Any, h: float, y1: Any, K: Any, D: Any,
                tmp: Any, bx: Any, bc: Any) -> None:
    """The dense output of the accepted step (t0, y0) -> (t0 + h, y1), as scipy's
    DOP853 builds it: K (16, 5) holds the step's 13 stage rates and gets the 3 extra
    ones; D (10, 5) gets the interpolant (rows 0-6), y0 (row 7), (t0, h) (row 8)."""
    for r in range(3):
        st = 13 + r
        for i in range(5):
            acc = 0.0
            for k in range(st):
                acc += _AX[r, k] * K[k, i]
            tmp[i] = y0[i] + h * acc
        _rates(P, cur, t0 + _CX[r] * h, tmp, K[st], bx, bc)
    for i in range(5):
        dy = y1[i] - y0[i]
        D[0, i] = dy
        D[1, i] = h * K[0, i] - dy
        D[2, i] = 2.0 * dy - h * (K[12, i] + K[0, i])
        for r in range(4):
            acc = 0.0
            for k in range(16):
                acc += _DD[r, k] * K[k, i]
            D[3 + r, i] = h * acc
        D[7, i] = y0[i]
    D[8, 0] = t0
    D[8, 1] = h


@njit(**_JIT)
def _state_in(D: Any, t: float) -> Any:
    """The state at t from a dense step D (_make_dense), in D's row 9 (valid until the
    next call): scipy's Dop853DenseOutput."""
    out = D[9]
    x = (t - D[8, 0]) / D[8, 1]
    for i in range(5):
        yi = 0.0
        for j in range(7):
            yi += D[6 - j, i]
            yi *= x if j % 2 == 0 else 1.0 - x
        out[i] = yi + D[7, i]
    return out


@njit(**_JIT)
def _force_in(P: Any, cur: Any, D: Any, t: float, bx: Any, bc: Any) -> float:
    return _force(P, cur, t, _state_in(D, t), bx, bc)


@njit(**_JIT)
def _golden_peak(P: Any, cur: Any, D: Any, lo: float, hi: float, bx: Any,
                 bc: Any) -> tuple[float, float]:
    """(max F, its t) on [lo, hi] within the dense step D: Brent's method
    (golden section with parabolic steps; R. P. Brent, Algorithms for Minimization
    without Derivatives, 1973, ch. 5), to 1e-10 of t."""
    gold = 0.3819660112501051
    a, b = lo, hi
    x = w = v = a + gold * (b - a)
    fx = fw = fv = -_force_in(P, cur, D, x, bx, bc)
    d = e = 0.0
    for _ in range(100):
        xm = 0.5 * (a + b)
        tol1 = 1e-10 * abs(x) + 1e-300
        tol2 = 2.0 * tol1
        if abs(x - xm) <= tol2 - 0.5 * (b - a):
            break
        golden_step = True
        if abs(e) > tol1:
            r = (x - w) * (fx - fv)
            q = (x - v) * (fx - fw)
            p = (x - v) * q - (x - w) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            e_old = e
            e = d
            if abs(p) < abs(0.5 * q * e_old) and q * (a - x) < p < q * (b - x):
                d = p / q
                u = x + d
                if u - a < tol2 or b - u < tol2:
                    d = tol1 if xm >= x else -tol1
                golden_step = False
        if golden_step:
            e = (a - x) if x >= xm else (b - x)
            d = gold * e
        u = x + d if abs(d) >= tol1 else x + (tol1 if d > 0.0 else -tol1)
        fu = -_force_in(P, cur, D, u, bx, bc)
        if fu <= fx:
            if u >= x:
                a = x
            else:
                b = x
            v, w, x = w, x, u
            fv, fw, fx = fw, fx, fu
        else:
            if u < x:
                a = u
            else:
                b = u
            if fu <= fw or w == x:
                v, w = w, u
                fv, fw = fw, fu
            elif fu <= fv or v == x or v == w:
                v, fv = u, fu
    return -fx, x


@njit(**_JIT)
def _root(P: Any, cur: Any, kind: int, t0: float, y0: Any, t1: float, S: Any, D: Any,
          bx: Any, bc: Any) -> float:
    """A zero of an event function inside the dense step D, (t0, y0) -> t1, where it changes
    sign, by the Illinois method (regula falsi with halving); the end of the final
    bracket on t1's side."""
    a, b = t0, t1
    fa = _event(P, cur, kind, a, y0, S, bx, bc)
    fb = _event(P, cur, kind, b, _state_in(D, b), S, bx, bc)
    if (fa > 0.0) == (fb > 0.0):
        return t1
    side = 0
    for _ in range(100):
        if b - a <= 1e-13 * max(abs(b), 1.0):
            break
        c = (a * fb - b * fa) / (fb - fa)
        if not a < c < b:
            c = 0.5 * (a + b)
        fc = _event(P, cur, kind, c, _state_in(D, c), S, bx, bc)
        if fc == 0.0:
            return c
        if (fc > 0.0) == (fa > 0.0):
            a, fa = c, fc
            if side == -1:
                fb *= 0.5
            side = -1
        else:
            b, fb = c, fc
            if side == 1:
                fa *= 0.5
            side = 1
    return b


@njit(**_JIT)
def _kink_crossing_possible(h0: float, h1: float, kinks: Any) -> bool:
    for kb in kinks:
        if abs(h0 - kb) > 1e-6 and (h0 - kb) * (h1 - kb) <= 0.0:
            return True
    return False


@njit(**_JIT)
def _kink_crossing(D: Any, t0: float, h0: float, t1: float, h1: float,
                   kinks: Any) -> float:
    """The first time in (t0, t1] at which the altitude crosses a density kink
    (one_case.DENSITY_KINKS_M), by the Illinois method on the dense step D; NaN if none.
    A kink within 1e-6 m of h0 is the one the step starts on (one_case.KINK_CLEARANCE_M)."""
    best = math.nan
    for kb in kinks:
        if abs(h0 - kb) <= 1e-6 or (h0 - kb) * (h1 - kb) > 0.0:
            continue
        a, b = t0, t1
        fa, fb = h0 - kb, h1 - kb
        side = 0
        for _ in range(100):
            if b - a <= 1e-13 * max(abs(b), 1.0):
                break
            c = (a * fb - b * fa) / (fb - fa)
            if not a < c < b:
                c = 0.5 * (a + b)
            fc = _state_in(D, c)[3] - kb
            if fc == 0.0:
                a = b = c
                break
            if (fc > 0.0) == (fa > 0.0):
                a, fa = c, fc
                if side == -1:
                    fb *= 0.5
                side = -1
            else:
                b, fb = c, fc
                if side == 1:
                    fa *= 0.5
                side = 1
        if math.isnan(best) or b < best:
            best = b
    return best


@njit(**_JIT)
def _track(best: Any, f: float, t: float) -> None:
    if f > best[0]:
        best[0] = f
        best[1] = t


@njit(**_JIT)
def _refine(P: Any, cur: Any, R: Any, Da: Any, Db: Any, best: Any, bx: Any,
            bc: Any) -> None:
    """Refinement of a piece's best step-end sample: over the step that ended there
    (dense Da, R[0] to R[1]) and the step after it (dense Db, R[1] to R[2]); the larger
    into best (force, time)."""
    if R[1] > R[0]:
        f, t = _golden_peak(P, cur, Da, R[0], R[1], bx, bc)
        _track(best, f, t)
    if R[2] > R[1]:
        f, t = _golden_peak(P, cur, Db, R[1], R[2], bx, bc)
        _track(best, f, t)


@njit(**_JIT)
def solve_case(P: Any, ST: Any, S: Any, bx: Any, bc: Any, kinks: Any, out: Any,
               stage_tf: Any) -> None:
    """One case: P parameters, ST stages (area, fill constant, diameter, disreef), S
    settings; writes out[NOUT] and stage_tf[stages] (one_case._integrate, then
    summary.build_result, for the scalars)."""
    nst = int(P[NST])
    y = np.array([P[M] * P[VL], P[GAM0], 0.0, 0.0 if math.isnan(P[ALT]) else P[ALT], 0.0])
    h0, p0 = y[3], y[0]
    constant = math.isnan(P[ALT])
    cur = np.zeros(7)
    ynew = np.empty(5)
    K = np.empty((16, 5))
    Dw = np.empty((10, 5))
    Da = np.zeros((10, 5))
    Db = np.zeros((10, 5))
    Dp = np.zeros((10, 5))
    tmp = np.empty(5)
    atol = np.empty(5)
    peak = np.array([-1.0, 0.0])
    after = np.array([-1.0, 0.0])
    R = np.zeros(3)
    steps_left = int(S[S_MAXSTEPS])
    t, area = 0.0, S[S_AREA0]
    full_t = open_t = band_t = band_h = v_full = s_full = math.nan
    steady = stopped = ground = gbefore = False
    out[O_STATUS] = OK
    tc = 0.0
    for i in range(nst):
        last = i == nst - 1
        cur[0], cur[1], cur[2] = t, area, ST[i, 0]
        cur[3], cur[4], cur[5], cur[6] = 1.0, 1.0, 1.0, 0.0
        v_s = _speed(P, cur, t, y, bx, bc)[0]
        tf = ST[i, 1] * ST[i, 2] / v_s
        if not tf <= S[S_MAXFILL]:
            out[O_STATUS] = FILL_TOO_LONG
            return
        tk = P[RELAX] * tf if P[CK] > 1.0 else 0.0
        cur[3], cur[4], cur[5], cur[6] = tf, P[J], P[CK], tk
        stage_tf[i] = tf
        filled, opened = t + tf, t + tf + tk
        if last:
            end = opened + (S[S_DESCENT] if P[G] > 0.0 else 0.0)
            full_t, open_t = filled, opened
        else:
            end = ST[i, 3]
        bounds = np.unique(np.array([min(filled, end), min(opened, end), end]))
        t_a = t
        tc = t
        fired = -1
        for t_b in bounds:
            if last and math.isnan(v_full) and t_a >= full_t:
                v_full, s_full = _speed(P, cur, t_a, y, bx, bc)[0], y[4]
            if last and math.isnan(band_t) and P[G] > 0.0 and t_a >= full_t:
                if _event(P, cur, 3, t_a, y, S, bx, bc) <= 0.0:
                    band_t, band_h = t_a, y[3]
            if t_b <= t_a:
                continue
            steady_on = last and t_a >= opened and P[G] > 0.0
            if steady_on and _event(P, cur, 2, t_a, y, S, bx, bc) <= 0.0:
                steady = True
                break
            if steady_on and _straight_down(P, y[1], S):
                tc, reached, band_t, band_h = _descent_closed(P, cur, t_a, t_b, y, S, after,
                                                              band_t, band_h)
                if reached:
                    fired = 2
                    break
                t_a = tc
                continue
            in_window = (t_a < open_t) if last else True
            best = peak if in_window else after
            length = max(P[VL] * (t_b - t_a), 1.0)
            atol[0] = S[S_ATOL] * p0
            atol[1] = S[S_ATOL]
            atol[2] = S[S_ATOL] * length
            atol[3] = S[S_ATOL] * max(length, abs(y[3]))
            atol[4] = S[S_ATOL] * length
            _rates(P, cur, t_a, y, K[0], bx, bc)
            best_f = _force(P, cur, t_a, y, bx, bc)
            _track(best, best_f, t_a)
            R[0] = R[1] = R[2] = t_a
            need_next = True
            # every local maximum of the step-end forces inside the opening window is
            # refined over the two steps around it (one_case._peak refines its highest
            # local maxima), not only the piece's largest sample: two close humps
            have_prev = False
            f_pp, f_p, tp0 = -math.inf, best_f, t_a
            hstep = max(min(0.01 * (t_b - t_a), 1e-3), 1e-12 * max(t_b, 1.0))
            tc = t_a
            while tc < t_b:
                if steps_left <= 0:
                    out[O_STATUS] = BUDGET
                    return
                steps_left -= 1
                hh = min(hstep, t_b - tc)
                _step(P, cur, tc, y, hh, K, ynew, tmp, bx, bc)
                e = _err(K, hh, y, ynew, atol, S[S_RTOL])
                if not e <= 1.0:
                    fac = 0.9 * e ** (-1.0 / 8.0) if math.isfinite(e) else 0.2
                    hstep = hh * min(1.0, max(0.2, fac))
                    if not hstep >= 1e-15 * max(abs(tc), 1.0):
                        out[O_STATUS] = FAILED
                        return
                    continue
                tn = t_b if hh >= t_b - tc else tc + hh
                dense = False
                # terminal events, the earliest wins (one_case._events)
                t_ev = tn
                ev0 = _event(P, cur, 0, tn, ynew, S, bx, bc) <= 0.0
                ev1 = (not constant) and _event(P, cur, 1, tn, ynew, S, bx, bc) <= 0.0
                ev2 = steady_on and _event(P, cur, 2, tn, ynew, S, bx, bc) <= 0.0
                if ev0 or ev1 or ev2:
                    _make_dense(P, cur, tc, y, hh, ynew, K, Dw, tmp, bx, bc)
                    dense = True
                if ev0:
                    fired, t_ev = 0, _root(P, cur, 0, tc, y, tn, S, Dw, bx, bc)
                if ev1:
                    t1 = _root(P, cur, 1, tc, y, tn, S, Dw, bx, bc)
                    if fired < 0 or t1 < t_ev:
                        fired, t_ev = 1, t1
                if ev2:
                    t2 = _root(P, cur, 2, tc, y, tn, S, Dw, bx, bc)
                    if fired < 0 or t2 < t_ev:
                        fired, t_ev = 2, t2
                # a density kink crossed first ends the step there (one_case "layer")
                kinked = False
                if not constant and (
                        _kink_crossing_possible(y[3], ynew[3], kinks)):
                    if not dense:
                        _make_dense(P, cur, tc, y, hh, ynew, K, Dw, tmp, bx, bc)
                        dense = True
                    t_k = _kink_crossing(Dw, tc, y[3], tn, ynew[3], kinks)
                    if not math.isnan(t_k) and (fired < 0 or t_k < t_ev):
                        fired, t_ev, kinked = -1, t_k, True
                if fired >= 0 or kinked:
                    tn = t_ev
                    ynew[:] = _state_in(Dw, tn)
                if fired == 0:
                    out[O_STATUS] = STALL
                    return
                # the 5 % steady band, first after full inflation
                if last and math.isnan(band_t) and P[G] > 0.0 and tc >= full_t:
                    inside = tn
                    if _event(P, cur, 3, tn, ynew, S, bx, bc) > 0.0:
                        # passed through the band inside the step: the excess changed sign
                        if (_descent_excess(P, cur, tc, y, bx, bc) > 0.0) != (
                                _descent_excess(P, cur, tn, ynew, bx, bc) > 0.0):
                            if not dense:
                                _make_dense(P, cur, tc, y, hh, ynew, K, Dw, tmp, bx, bc)
                                dense = True
                            inside = _root(P, cur, 4, tc, y, tn, S, Dw, bx, bc)
                        else:
                            inside = math.nan
                    if not math.isnan(inside):
                        if not dense:
                            _make_dense(P, cur, tc, y, hh, ynew, K, Dw, tmp, bx, bc)
                            dense = True
                        band_t = _root(P, cur, 3, tc, y, inside, S, Dw, bx, bc)
                        band_h = _state_in(Dw, band_t)[3]
                fn = _force(P, cur, tn, ynew, bx, bc)
                _track(best, fn, tn)
                if in_window:
                    if not dense:
                        _make_dense(P, cur, tc, y, hh, ynew, K, Dw, tmp, bx, bc)
                        dense = True
                    if have_prev and f_p > f_pp and f_p >= fn:
                        f_1, t_1 = _golden_peak(P, cur, Dp, tp0, tc, bx, bc)
                        _track(best, f_1, t_1)
                        f_2, t_2 = _golden_peak(P, cur, Dw, tc, tn, bx, bc)
                        _track(best, f_2, t_2)
                    Dp[:, :] = Dw
                    have_prev = True
                    f_pp, f_p, tp0 = f_p, fn, tc
                if need_next or fn > best_f:
                    if not dense:
                        _make_dense(P, cur, tc, y, hh, ynew, K, Dw, tmp, bx, bc)
                        dense = True
                if need_next:
                    R[2] = tn
                    Db[:, :] = Dw
                    need_next = False
                if fn > best_f:
                    best_f = fn
                    R[0], R[1], R[2] = tc, tn, tn
                    Da[:, :] = Dw
                    need_next = True
                fac = 10.0 if e == 0.0 else 0.9 * e ** (-1.0 / 8.0)
                hstep = hh * min(10.0, max(0.2, fac))
                y[:] = ynew
                if kinked:
                    _rates(P, cur, tn, y, K[0], bx, bc)
                else:
                    K[0, :] = K[12, :]
                tc = tn
                if fired >= 1:
                    break
            _refine(P, cur, R, Da, Db, best, bx, bc)
            if fired >= 1:
                break
            t_a = tc
        if last and math.isnan(v_full) and tc >= full_t and not steady and fired < 1:
            v_full, s_full = _speed(P, cur, tc, y, bx, bc)[0], y[4]
        if fired == 1:
            stopped = True
            if not math.isnan(P[GROUND]):
                ground = True
                gbefore = (not last) or tc < opened
            elif (not last) or tc < filled:
                out[O_STATUS] = FLOOR
                return
        if stopped or steady or fired == 2:
            steady = steady or fired == 2
            t = tc
            break
        t = end
        area = _area(cur, end)
    t_end = t
    rho_end = _rho(P, y[3], bx, bc)[0]
    out[O_VT] = math.sqrt(2.0 * P[M] * P[G] / (rho_end * P[CDSF])) if P[G] > 0.0 else 0.0
    out[O_VEND] = _speed(P, cur, t_end, y, bx, bc)[0]
    out[O_TEND] = t_end
    out[O_HEND] = y[3]
    out[O_STEADY] = 1.0 if steady else 0.0
    out[O_GROUND] = 1.0 if ground else 0.0
    out[O_GBEFORE] = 1.0 if gbefore else 0.0
    out[O_PEAK] = peak[0]
    out[O_TPEAK] = peak[1]
    out[O_SHOCK] = peak[0] / (0.5 * P[RHOC] * P[VL] ** 2 * P[CDSF])
    has_full = full_t <= t_end
    out[O_FILL] = full_t if has_full else math.nan
    out[O_DIST] = s_full if has_full else math.nan
    out[O_VFULL] = v_full if has_full else math.nan
    out[O_OPEN] = open_t if open_t <= t_end else math.nan
    larger = open_t < t_end and after[0] > peak[0]
    out[O_AFTER] = after[0] if larger else math.nan
    out[O_TAFTER] = after[1] if larger else math.nan
    out[O_TSTEADY] = band_t
    out[O_LOSS] = h0 - band_h if not math.isnan(band_t) else math.nan


@njit(parallel=True, **_JIT)
def solve_all(P: Any, ST: Any, S: Any, bx: Any, bc: Any, kinks: Any) -> tuple[Any, Any]:
    """Every case (rows of P and ST), in parallel: (out (n, NOUT), stage fill times)."""
    n = P.shape[0]
    out = np.full((n, NOUT), np.nan)
    stage_tf = np.full((n, ST.shape[1]), np.nan)
    for c in prange(n):
        solve_case(P[c], ST[c], S, bx, bc, kinks, out[c], stage_tf[c])
    return out, stage_tf
