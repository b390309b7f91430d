"""Compiled (numba) kernel of the two-body method: one case per loop iteration, the
loop over cases parallel (numba.prange), compiled on first use and cached on disk.

The model of :mod:`.one_case` (scipy's ``solve_ivp``, the reference): the equations
of motion of :func:`parafill.models.two_body.two_body_rates`, the canopy's drag area
by its stage curve (models.drag_area_growth.stage_drag_area, one unreefed stage from
zero area), its added mass and the air density by the drag-area-growth kernel's
functions (solve.trajectory.kernel_model: the same forms and the same ln rho table);
the state (p_c, r_c - r_b, v_b, r_b) and the absolute tolerance of
setup.TwoBodyProblem.error_scales at settings.kernel_rtol. Its own run
(docs/two-body.md, "Speed and tolerances"): pieces split at the end of the fill, of
the overinflation ramp-down and of the run, and wherever the riser goes slack or
comes taut, damped or not (the switching function min(x, T/k), located by the
Illinois method on the dense output), each piece's right side smooth (taut: the
unclipped k x + c dx/dt; slack: none); a piece starts with the last step size; the
run stops at the floor. The integrator is the generic DOP853 step
(:mod:`parafill.solve.dop853_step`) with solve_ivp's step control.

The loads are found as :func:`.one_case.build_result` finds them on its histories: on
each taut step the riser tension sampled ``subdivisions`` times on the 7th-order dense
output (a slack riser carries nothing, and its extension has no maximum while slack),
the largest sample of each window (snatch, opening, whole run) refined by a bounded
search (golden section, to 1e-12 of the time) between its neighbouring samples on the
stored dense steps; the largest strain likewise. No snatch velocity: no snatch (0, no
time), the opening window from line stretch.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit, prange

from .. import dop853_step as dop
from ..numba_views import borrowed as _borrowed
from ..numba_views import slab as _slab
from ..trajectory.kernel_model import _added, _rho
from .layout import (
    BUDGET,
    CDSB,
    CDSF,
    CK,
    CONSTANT,
    CR,
    FAILED,
    FLOOR,
    HALF,
    KR,
    LR,
    MB,
    MC,
    NOUT,
    O_EVALS,
    O_FILL,
    O_GROUND,
    O_OPEN,
    O_PEAK,
    O_SNATCH,
    O_STATUS,
    O_STEPS,
    O_STRAIN,
    O_TEND,
    O_TOPEN,
    O_TPEAK,
    O_TSNATCH,
    OK,
    PIECES,
    RHOC,
    S_ATOL,
    S_MAXEV,
    S_MAXPIECES,
    S_RTOL,
    S_SUB,
    T_END,
    TF,
    TK,
    VL,
    VS,
    G,
    J,
)

_JIT: dict[str, Any] = dict(dop.JIT)
_ALL = np.arange(8, dtype=np.int64)
#: Golden-section ratio of the peak refinement.
_GOLD = 0.3819660112501051


@njit(**_JIT)
def _ulp(t: float) -> float:
    """np.nextafter(t, inf) - t for t >= 0 (solve_ivp's spacing; np.nextafter would
    keep the kernel out of numba's disk cache)."""
    if t == 0.0:
        return 5e-324
    e = math.frexp(t)[1]
    return math.ldexp(1.0, e - 53)


@njit(**_JIT)
def _area(P: Any, t: float) -> float:
    """models.drag_area_growth.stage_drag_area at t for the one stage from zero area
    (kernel_model._area with t_s = 0, a_s = 0)."""
    peak = P[CK] * P[CDSF]
    if t <= P[TF]:
        tau = min(max(t / P[TF], 0.0), 1.0)
        grown = tau if P[J] == 1.0 else (tau * tau if P[J] == 2.0 else tau ** P[J])
        return 0.0 + (peak - 0.0) * grown
    after = min(max((t - P[TF]) / P[TK], 0.0), 1.0) if P[TK] > 0.0 else 1.0
    return peak - (peak - P[CDSF]) * after


@njit(**_JIT)
def _m_cal(P: Any, t: float, y: Any, bx: Any, bc: Any) -> float:
    """m_c + m_a [kg] at (t, y): the canopy's mass with its apparent air mass."""
    return P[MC] + _added(P, _rho(P, y[7] + y[3], bx, bc)[0], _area(P, t))


@njit(**_JIT)
def _tension(P: Any, t: float, y: Any, bx: Any, bc: Any) -> tuple[float, float]:
    """(riser tension T [N], extension d - L [m]) at (t, y): models.two_body.riser_tension
    with the relative speed along the riser."""
    dx, dh = y[2], y[3]
    d = math.sqrt(dx * dx + dh * dh)
    if not d > P[LR]:
        return 0.0, d - P[LR]
    m_cal = _m_cal(P, t, y, bx, bc)
    rate = ((y[0] / m_cal - y[4]) * dx + (y[1] / m_cal - y[5]) * dh) / d
    return max(0.0, P[KR] * (d - P[LR]) + P[CR] * rate), d - P[LR]


@njit(**_JIT)
def _rates(args: Any, t: float, y: Any, K: Any, s: int) -> None:
    """models.two_body.two_body_rates into K[s] (args = (P, bx, bc, taut)), on the
    state (p_c, r_c - r_b, v_b, r_b); taut: the taut riser's smooth tension k x + c dx/dt
    (not clipped at zero: a piece ends where it reaches zero), else slack (T = 0). Every
    input is read before K is written (K might alias them, which would reload them)."""
    P, bx, bc, taut = args
    cds = _area(P, t)
    rho_c = _rho(P, y[7] + y[3], bx, bc)[0]
    inv = 1.0 / (P[MC] + _added(P, rho_c, cds))
    v_cx, v_ch = y[0] * inv, y[1] * inv
    v_bx, v_bh = y[4], y[5]
    g, m_c, m_b = P[G], P[MC], P[MB]
    tx = th = 0.0
    if taut:
        dx, dh = y[2], y[3]
        d = math.sqrt(dx * dx + dh * dh)
        di = 1.0 / d
        rate = ((v_cx - v_bx) * dx + (v_ch - v_bh) * dh) * di
        tension = (P[KR] * (d - P[LR]) + P[CR] * rate) * di
        tx, th = tension * dx, tension * dh
    k_c = 0.5 * rho_c * cds * math.sqrt(v_cx * v_cx + v_ch * v_ch)
    k_b = 0.0
    if P[CDSB] > 0.0:
        k_b = 0.5 * _rho(P, y[7], bx, bc)[0] * P[CDSB] * math.sqrt(v_bx * v_bx + v_bh * v_bh)
    K[s, 0] = -k_c * v_cx - tx
    K[s, 1] = -m_c * g - k_c * v_ch - th
    K[s, 2] = v_cx - v_bx
    K[s, 3] = v_ch - v_bh
    K[s, 4] = (tx - k_b * v_bx) / m_b
    K[s, 5] = (th - k_b * v_bh) / m_b - g
    K[s, 6] = v_bx
    K[s, 7] = v_bh


@njit(**_JIT)
def _phi(P: Any, t: float, y: Any, rate: float, bx: Any, bc: Any) -> float:
    """The riser's switching function [m], min(x, x + (c/k) dx/dt) = min(x, T/k) with
    x = d - L its extension (rate: dx/dt, or NaN to compute it): positive where it is
    taut, continuous (so that the Illinois method converges on it)."""
    d = math.sqrt(y[2] * y[2] + y[3] * y[3])
    x = d - P[LR]
    if P[CR] == 0.0:
        return x
    if math.isnan(rate):
        m_cal = _m_cal(P, t, y, bx, bc)
        rate = ((y[0] / m_cal - y[4]) * y[2] + (y[1] / m_cal - y[5]) * y[3]) / d
    return x + min(0.0, P[CR] / P[KR] * rate)


@njit(**_JIT)
def _event(P: Any, kind: int, t: float, y: Any, bx: Any, bc: Any) -> float:
    """The riser's switching function (kind 0) or the height above the floor (kind 1)."""
    if kind == 0:
        return _phi(P, t, y, math.nan, bx, bc)
    return y[7] - P[FLOOR]


@njit(**_JIT)
def _root(P: Any, kind: int, D: Any, a: float, fa: float, b: float, fb: float,
          old: float, ys: Any, bx: Any, bc: Any) -> float:
    """The event's zero in [a, b] on the dense step D, by the Illinois method, to
    4 eps of t: fa on the old side (of sign old; zero counts as the old side), fb on
    the new side; returns the end of the final bracket on the new side."""
    if fa == 0.0:
        fa = old * 1e-300
    side = 0
    for _ in range(200):
        if b - a <= 4.0 * 2.220446049250313e-16 * (1.0 + abs(b)):
            break
        c = (a * fb - b * fa) / (fb - fa)
        if not a < c < b:
            c = 0.5 * (a + b)
        fc = _event(P, kind, c, dop.dense_state(D, c, ys), bx, bc)
        if fc == 0.0 or (fc > 0.0) == (old > 0.0):
            a, fa = c, (fc if fc != 0.0 else old * 1e-300)
            fb = 0.5 * fb if side == -1 else fb
            side = -1
        else:
            b, fb = c, fc
            fa = 0.5 * fa if side == 1 else fa
            side = 1
    return b


@njit(**_JIT)
def _tension_at(P: Any, W: Any, DA: Any, DB: Any, w: int, x: float, ys: Any, bx: Any,
                bc: Any) -> float:
    """The tension at x on window w's stored dense steps (DA up to its best sample,
    DB after it); window 3 tracks the extension d - L instead."""
    D = DA[w] if (x <= W[w, 1] or W[w, 5] == 0.0) else DB[w]
    return _tension(P, x, dop.dense_state(D, x, ys), bx, bc)[1 if w == 3 else 0]

@njit(**_JIT)
def _refine(P: Any, W: Any, DA: Any, DB: Any, w: int, ys: Any, bx: Any,
            bc: Any) -> tuple[float, float]:
    """(largest tension, its time) of window w: its best sample, or the maximum of a
    golden-section search on [left, right] (its neighbouring samples) if higher."""
    best_f, best_t = W[w, 0], W[w, 1]
    a, b = W[w, 2], W[w, 3]
    if not b > a:
        return best_f, best_t
    tol = 1e-12 * max(b, 1e-300)
    x1 = a + _GOLD * (b - a)
    x2 = b - _GOLD * (b - a)
    f1 = _tension_at(P, W, DA, DB, w, x1, ys, bx, bc)
    f2 = _tension_at(P, W, DA, DB, w, x2, ys, bx, bc)
    for _ in range(200):
        if b - a <= tol:
            break
        if f1 >= f2:
            b, x2, f2 = x2, x1, f1
            x1 = a + _GOLD * (b - a)
            f1 = _tension_at(P, W, DA, DB, w, x1, ys, bx, bc)
        else:
            a, x1, f1 = x1, x2, f2
            x2 = b - _GOLD * (b - a)
            f2 = _tension_at(P, W, DA, DB, w, x2, ys, bx, bc)
    f, x = (f1, x1) if f1 >= f2 else (f2, x2)
    if f > best_f or (f == best_f and x > best_t):
        return f, x
    return best_f, best_t


@njit(**_JIT)
def _sample(P: Any, W: Any, lo: Any, hi: Any, D: Any, ts: float, prev: float,
            at_end: bool, ys: Any, bx: Any, bc: Any) -> None:
    """One history sample at ts (previous sample at prev) on the dense step D: the
    windows' best samples and their neighbours updated. W[w] = (best tension, its
    time, left, right, right still open, DB holds the step after the best, the best
    is in this step, the right neighbour is in this step); window 3 holds the largest
    extension instead. :func:`_keep` stores the steps afterwards."""
    f, ext = _tension(P, ts, dop.dense_state(D, ts, ys), bx, bc)
    for w in range(4):
        if W[w, 4] == 1.0:  # the best's right neighbour: this sample, in the same piece
            W[w, 3] = min(ts, hi[w])
            W[w, 4] = 0.0
            if W[w, 6] == 0.0:
                W[w, 5] = W[w, 7] = 1.0
        value = ext if w == 3 else f
        if lo[w] <= ts <= hi[w] and value > W[w, 0]:
            W[w, 0], W[w, 1] = value, ts
            W[w, 2] = max(prev, lo[w])
            W[w, 3] = ts
            W[w, 4] = 0.0 if at_end else 1.0
            W[w, 5] = W[w, 7] = 0.0
            W[w, 6] = 1.0


@njit(**_JIT)
def _keep(W: Any, DA: Any, DB: Any, D: Any) -> None:
    """After a step's samples: its dense output D into DA[w] where it holds window w's
    best sample, into DB[w] where it holds the best's right neighbour."""
    for w in range(4):
        if W[w, 6] == 1.0:
            for r in range(10):
                for i in range(8):
                    DA[w, r, i] = D[r, i]
            W[w, 6] = 0.0
        if W[w, 7] == 1.0:
            for r in range(10):
                for i in range(8):
                    DB[w, r, i] = D[r, i]
            W[w, 7] = 0.0


@njit(**_JIT)
def solve_case(P0: Any, S0: Any, bx0: Any, bc0: Any, y00: Any, out0: Any, work: Any) -> None:
    """One case: P parameters (layout), S settings, (bx, bc) the ln rho table, y0 the
    state at line stretch (p_c, r_c - r_b, v_b, r_b); writes out[NOUT] (work: a
    zeroed vector of WORK floats)."""
    P, S, bx, bc = _borrowed(P0), _borrowed(S0), _borrowed(bx0), _borrowed(bc0)
    y0, out = _borrowed(y00), _borrowed(out0)
    y, ynew, tmp = _slab(work, 0, (8,)), _slab(work, 8, (8,)), _slab(work, 16, (8,))
    ys, atol = _slab(work, 24, (8,)), _slab(work, 32, (8,))
    K = _slab(work, 40, (16, 8))
    D = _slab(work, 168, (10, 8))
    W = _slab(work, 248, (4, 8))
    DA = _slab(work, 280, (4, 10, 8))
    DB = _slab(work, 600, (4, 10, 8))
    lo, hi = _slab(work, 920, (4,)), _slab(work, 924, (4,))
    for i in range(8):
        y[i] = y0[i]
    opened = P[TF] + P[TK]
    snatch = P[VS] > 0.0
    split = min(P[HALF], opened) if snatch else 0.0
    lo[0], hi[0] = 0.0, split
    lo[1], hi[1] = split, opened
    lo[2], hi[2] = 0.0, math.inf
    lo[3], hi[3] = 0.0, math.inf
    for w in range(4):
        W[w, 0] = -math.inf
    sub = int(S[S_SUB])
    m = P[MC] + P[MB]
    v0 = P[VL]
    damped = P[CR] > 0.0
    floor = P[CONSTANT] == 0.0
    # the tolerance: rtol times each component's size (setup.TwoBodyProblem.error_scales)
    drag = 0.5 * P[RHOC] * v0 * v0 * P[CDSF]
    x_ref = min(drag, max(P[VS] * math.sqrt(P[KR] * P[MC] * P[MB] / m), 0.05 * drag)) / P[KR]
    tol = S[S_RTOL] + S[S_ATOL]
    atol[0] = atol[1] = tol * P[MC] * v0
    atol[2] = atol[3] = tol * x_ref
    atol[4] = atol[5] = tol * v0
    atol[6] = atol[7] = tol * max(P[LR], 1.0)
    # taut at line stretch (one_case.TwoBodyIntegrator.taut): the extension, else its rate
    ext0 = math.sqrt(y[2] * y[2] + y[3] * y[3]) - P[LR]
    if abs(ext0) > 1e-9 * P[LR]:
        taut = ext0 > 0.0
    else:
        m_cal = _m_cal(P, 0.0, y, bx, bc)
        taut = (y[0] / m_cal - y[4]) * y[2] + (y[1] / m_cal - y[5]) * y[3] >= 0.0
    args = (P, bx, bc, taut)
    _rates(args, 0.0, y, K, 0)
    h_abs = dop.initial_step(_rates, args, 0.0, y, P[T_END], K, atol, 0.0, tmp, 8)
    evals = 2
    bounds = (min(P[TF], P[T_END]), min(opened, P[T_END]), P[T_END])
    t = 0.0
    prev = 0.0
    pieces = 0
    steps = 0
    ground = False
    sampled = False
    out[O_STATUS] = OK
    for t1 in bounds:
        if t < t1:
            pieces += 1
        while t < t1 and not ground:
            if pieces > S[S_MAXPIECES]:
                out[O_STATUS] = PIECES
                return
            old = 1.0 if taut else -1.0
            d = math.sqrt(y[2] * y[2] + y[3] * y[3])
            g_r = _phi(P, t, y, (K[0, 2] * y[2] + K[0, 3] * y[3]) / d, bx, bc)
            g_f = y[7] - P[FLOOR]
            tc = t
            fired = -1
            while True:
                min_step = 10.0 * _ulp(tc)
                if h_abs < min_step:
                    h_abs = min_step
                rejected = False
                while True:
                    if h_abs < min_step:
                        out[O_STATUS] = FAILED
                        return
                    t_new = tc + h_abs
                    if t_new > t1:
                        t_new = t1
                    hh = t_new - tc
                    h_abs = hh
                    dop.step(_rates, args, tc, y, hh, K, ynew, tmp, _ALL, 8)
                    evals += 12
                    if evals > S[S_MAXEV]:
                        out[O_STATUS] = BUDGET
                        return
                    err = dop.error_norm(K, hh, y, ynew, atol, 0.0, _ALL, 8)  # atol only
                    steps += 1
                    if err < 1.0:
                        fac = dop.MAX_FACTOR if err == 0.0 else min(
                            dop.MAX_FACTOR, dop.SAFETY * err ** (-1.0 / 8.0))
                        if rejected:
                            fac = min(1.0, fac)
                        h_abs *= fac
                        break
                    fac = dop.SAFETY * err ** (-1.0 / 8.0) if math.isfinite(err) else 0.0
                    h_abs *= max(dop.MIN_FACTOR, fac)
                    rejected = True
                t_end = t_new
                d = math.sqrt(ynew[2] * ynew[2] + ynew[3] * ynew[3])
                gn_r = _phi(P, t_new, ynew, (K[12, 2] * ynew[2] + K[12, 3] * ynew[3]) / d,
                            bx, bc)
                switch = gn_r < 0.0 if taut else gn_r > 0.0
                gn_f = ynew[7] - P[FLOOR]
                down = floor and gn_f <= 0.0
                if taut or switch or down:
                    dop.make_dense(_rates, args, tc, y, hh, ynew, K, D, tmp, _ALL, 8)
                    evals += 3
                if switch:
                    t_end = _root(P, 0, D, tc, g_r, t_new, gn_r, old, ys, bx, bc)
                    fired = 0
                if down:
                    t_g = _root(P, 1, D, tc, g_f, t_new, gn_f, 1.0, ys, bx, bc)
                    if fired < 0 or t_g < t_end:
                        t_end, fired = t_g, 1
                if fired >= 0:
                    dop.dense_state(D, t_end, ynew)
                last = fired >= 0 or t_end >= t1
                if taut:
                    step_len = (t_end - tc) / sub
                    for k in range(1 if sampled else 0, sub + 1):
                        ts = t_end if k == sub else k * step_len + tc
                        # a piece's end closes the windows' right neighbours only where
                        # the riser goes slack or the body lands: across a piece boundary
                        # it stays taut, the next piece's first sample is the neighbour
                        _sample(P, W, lo, hi, D, ts, prev if k else ts,
                                last and k == sub and fired >= 0, ys, bx, bc)
                        prev = ts
                    _keep(W, DA, DB, D)
                sampled = taut
                for i in range(8):
                    y[i] = ynew[i]
                    K[0, i] = K[12, i]
                tc = t_end
                g_r, g_f = gn_r, gn_f
                if last:
                    break
            for i in range(8):
                if not math.isfinite(y[i]):
                    out[O_STATUS] = FAILED
                    return
            if fired == 1:
                ground = True
            elif fired == 0:
                taut = not taut
                args = (P, bx, bc, taut)
                sampled = False
                if damped:
                    pieces += 1
            if fired >= 0:
                _rates(args, tc, y, K, 0)
                evals += 1
            t = tc
        if ground:
            break
    run_end = t
    if snatch:
        f, x = _refine(P, W, DA, DB, 0, ys, bx, bc)
        out[O_SNATCH], out[O_TSNATCH] = f, x
    else:
        out[O_SNATCH], out[O_TSNATCH] = 0.0, math.nan
    out[O_OPEN] = out[O_TOPEN] = math.nan
    if min(split, run_end) < min(opened, run_end):
        f, x = _refine(P, W, DA, DB, 1, ys, bx, bc)
        out[O_OPEN], out[O_TOPEN] = f, x
    f, x = _refine(P, W, DA, DB, 2, ys, bx, bc)
    out[O_PEAK], out[O_TPEAK] = f, x
    out[O_STRAIN] = max(_refine(P, W, DA, DB, 3, ys, bx, bc)[0], 0.0) / P[LR]
    out[O_FILL] = P[TF] if P[TF] <= run_end else math.nan
    out[O_TEND] = run_end
    out[O_GROUND] = 1.0 if ground else 0.0
    out[O_EVALS], out[O_STEPS] = evals, steps


#: Floats of a case's work vector (solve_case).
WORK = 928


@njit(parallel=True, nogil=True, **_JIT)
def solve_all(P: Any, S: Any, bx: Any, bc: Any, Y0: Any) -> Any:
    """Every case (rows of P and Y0), in parallel: out (n, NOUT)."""
    n = P.shape[0]
    out = np.full((n, NOUT), np.nan)
    for c in prange(n):
        work = np.zeros(WORK)
        solve_case(P[c], S, bx, bc, Y0[c], out[c], work)
    return out


__all__ = ["WORK", "solve_all", "solve_case"]
