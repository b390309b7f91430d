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
norm, step control and 7th-order dense output (the step generated from the tableau,
:mod:`.kernel_dop853`); inside a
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

from ..numba_views import borrowed as _borrowed
from ..numba_views import slab as _slab
from .kernel_dop853 import _components, _err, _make_dense, _step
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
    _vertical,
)
from .kernel_steps import (
    _JIT,
    _edge_peak,
    _first_steady,
    _initial_step,
    _kink_crossing,
    _kink_crossing_possible,
    _root,
    _state_in,
    _track,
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


@njit(**_JIT)
def solve_case(P0: Any, ST0: Any, S0: Any, bx0: Any, bc0: Any, kinks0: Any, out0: Any,
               stage_tf0: Any, work: Any) -> None:
    """One case: P parameters, ST stages (area, fill constant, diameter, disreef), S
    settings; writes out[NOUT] and stage_tf[stages] (one_case._integrate, then
    summary.build_result, for the scalars); work: a zeroed vector of WORK floats, the
    case's state and scratch (every array is used through an owner-less view,
    solve.numba_views)."""
    P, ST, S = _borrowed(P0), _borrowed(ST0), _borrowed(S0)
    bx, bc, kinks = _borrowed(bx0), _borrowed(bc0), _borrowed(kinks0)
    out, stage_tf = _borrowed(out0), _borrowed(stage_tf0)
    nst = int(P[NST])
    y = _slab(work, 0, (5,))
    y[0], y[1], y[2], y[4] = P[M] * P[VL], P[GAM0], 0.0, 0.0
    y[3] = 0.0 if math.isnan(P[ALT]) else P[ALT]
    h0, p0 = y[3], y[0]
    constant = math.isnan(P[ALT])
    ynew, yp0, ys = _slab(work, 5, (5,)), _slab(work, 10, (5,)), _slab(work, 15, (5,))
    tmp, atol = _slab(work, 20, (5,)), _slab(work, 25, (5,))
    peak, after = _slab(work, 30, (2,)), _slab(work, 32, (2,))
    peak[0] = after[0] = -1.0
    cur = _slab(work, 34, (9,))
    K, Kp = _slab(work, 43, (16, 5)), _slab(work, 123, (16, 5))
    Dw, Dp = _slab(work, 203, (10, 5)), _slab(work, 253, (10, 5))
    ya = _slab(work, 303, (5,))
    # straight down, gamma stays put: (sin, cos) gamma fixed, 3 components integrated
    cur[7] = cur[8] = math.nan
    if _vertical(P[GAM0]):
        cur[7], cur[8] = math.sin(P[GAM0]), math.cos(P[GAM0])
    nc = _components(cur)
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
        bounds = (min(filled, end), min(opened, end), end)  # sorted: t_k >= 0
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
            _rates(P, cur, t_a, y, K, 0, bx, bc)
            f_a = _force(P, cur, t_a, y, bx, bc)
            _track(best, f_a, t_a)
            # the force is sampled at the piece's start and every step end; every
            # interior local maximum of the samples is refined over the two steps around
            # it (summary.max_force refines its highest local maxima), one at either end
            # of the piece over the step next to it (_edge_peak); a step's dense output
            # is built when that needs it (or an event, a kink or the band)
            nstep = 0
            f_pp, f_p = -math.inf, f_a
            tp0 = hp = t_a
            dense_p = False
            hstep = _initial_step(P, cur, t_a, y, t_b, K, atol, S[S_RTOL], tmp, bx, bc)
            rejected = False
            tc = t_a
            while tc < t_b:
                if steps_left <= 0:
                    out[O_STATUS] = BUDGET
                    return
                steps_left -= 1
                hh = min(hstep, t_b - tc)
                _step(P, cur, tc, y, hh, K, ynew, tmp, bx, bc)
                e = _err(K, hh, y, ynew, atol, S[S_RTOL], nc)
                if not e <= 1.0:
                    fac = 0.9 * e ** (-1.0 / 8.0) if math.isfinite(e) else 0.2
                    hstep = hh * min(1.0, max(0.2, fac))
                    rejected = True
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
                if ev0 or ev1 or steady_on:
                    _make_dense(P, cur, tc, y, hh, ynew, K, Dw, tmp, bx, bc)
                    dense = True
                # steady descent: the first zero of the gap, sampled inside the step
                # (one_case._Integrator.first_steady_time)
                ev2, t2 = (_first_steady(P, cur, tc, y, tn, S, Dw, ys, ya, bx, bc)
                           if steady_on else (False, tn))
                if ev0:
                    fired, t_ev = 0, _root(P, cur, 0, tc, y, tn, S, Dw, ys, bx, bc)
                if ev1:
                    t1 = _root(P, cur, 1, tc, y, tn, S, Dw, ys, bx, bc)
                    if fired < 0 or t1 < t_ev:
                        fired, t_ev = 1, t1
                if ev2:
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
                    _state_in(Dw, tn, ynew)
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
                            inside = _root(P, cur, 4, tc, y, tn, S, Dw, ys, bx, bc)
                        else:
                            inside = math.nan
                    if not math.isnan(inside):
                        if not dense:
                            _make_dense(P, cur, tc, y, hh, ynew, K, Dw, tmp, bx, bc)
                            dense = True
                        band_t = _root(P, cur, 3, tc, y, inside, S, Dw, ys, bx, bc)
                        band_h = _state_in(Dw, band_t, ys)[3]
                fn = _force(P, cur, tn, ynew, bx, bc)
                _track(best, fn, tn)
                nstep += 1
                if nstep >= 2 and f_p > f_pp and f_p >= fn:
                    if not dense_p:
                        _make_dense(P, cur, tp0, yp0, hp, y, Kp, Dp, tmp, bx, bc)
                        dense_p = True
                    if not dense:
                        _make_dense(P, cur, tc, y, hh, ynew, K, Dw, tmp, bx, bc)
                        dense = True
                    _edge_peak(P, cur, Dp, tp0, tc, f_p, False, best, bx, bc)
                    _edge_peak(P, cur, Dw, tc, tn, f_p, True, best, bx, bc)
                first = nstep == 1 and f_a >= fn
                final = (fired >= 1 or tn >= t_b) and fn > f_p
                if (first or final) and tn > tc:
                    if not dense:
                        _make_dense(P, cur, tc, y, hh, ynew, K, Dw, tmp, bx, bc)
                        dense = True
                    if first:
                        _edge_peak(P, cur, Dw, tc, tn, f_a, True, best, bx, bc)
                    else:
                        _edge_peak(P, cur, Dw, tc, tn, fn, False, best, bx, bc)
                f_pp, f_p = f_p, fn
                # scipy's controller: no growth right after a rejected step
                fac = 10.0 if e == 0.0 else 0.9 * e ** (-1.0 / 8.0)
                hstep = hh * min(1.0 if rejected else 10.0, max(0.2, fac))
                rejected = False
                # this step becomes the previous one: its start, stages and dense output
                for c in range(5):
                    yp0[c] = y[c]
                    y[c] = ynew[c]
                tp0, hp, dense_p = tc, hh, dense
                K, Kp = Kp, K
                Dw, Dp = Dp, Dw
                if kinked:
                    _rates(P, cur, tn, y, K, 0, bx, bc)
                else:
                    for c in range(5):
                        K[0, c] = Kp[12, c]
                tc = tn
                if fired >= 1:
                    break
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


#: Floats of a case's work vector (solve_case): state, scratch, stage matrices.
WORK = 308


@njit(parallel=True, nogil=True, **_JIT)
def solve_all(P: Any, ST: Any, S: Any, bx: Any, bc: Any, kinks: Any) -> tuple[Any, Any]:
    """Every case (rows of P and ST), in parallel: (out (n, NOUT), stage fill times).
    Every argument is a C-contiguous float64 array (solve_case works on views of their
    memory)."""
    n = P.shape[0]
    out = np.full((n, NOUT), np.nan)
    stage_tf = np.full((n, ST.shape[1]), np.nan)
    for c in prange(n):
        work = np.zeros(WORK)
        solve_case(P[c], ST[c], S, bx, bc, kinks, out[c], stage_tf[c], work)
    return out, stage_tf
