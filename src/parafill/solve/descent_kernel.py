"""The compiled (numba) descent after the fill, on many rows at once.

The equations are those of :mod:`parafill.solve.descent` (its docstring): a point mass
m under a constant drag area (C_D S) in three dimensions, x along the line-stretch
flight direction, y across it, h up, in an air mass moving at a constant wind W:

    m dV/dt = m g - (rho(h)/2) (C_D S) |V - W| (V - W)

with rho constant or the US Standard Atmosphere 1976 through the same ln rho table as
the one-case descent (:func:`parafill.atmosphere.log_density_spline`, evaluated here
from its breakpoints and coefficients, so both read the same density). The events are
the one-case solver's: steady descent (the descent rate within ``steady_band`` of the
local steady descent rate v_t(h) = sqrt(2 m g / (rho(h) (C_D S))) and the horizontal
speed through the air below ``steady_band`` v_t; the first downward crossing) and the
ground (or the bottom of the atmosphere table when there is no ground).

It is integrated with the generic DOP853 step (:mod:`parafill.solve.dop853_step`, the
stepping and step-size control of scipy's DOP853) at a tighter tolerance than the
one-case LSODA run (rtol 1e-9), and each event is located on the step's 7th-order
dense output by the Illinois method, as solve_ivp locates events. Constant winds only:
a wind profile is a Python function, which a compiled kernel cannot call
(:mod:`parafill.solve.descent_arrays` sends such rows to the one-case solver).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit, prange

from . import dop853_step as dop

_JIT: dict[str, Any] = {"cache": True, "error_model": "numpy", "nogil": True}

# Columns of the problem array P (one row per case).
T0, X0, Y0, H0, U0, V0, W0, MASS, CDS, RHO, GEOM, GROUND, WX, WY, BAND, GRAV = range(16)
NP = 16
# Columns of the output array.
(O_STEADY_T, O_STEADY_H, O_STEADY_D, O_GROUND_T, O_SPEED, O_RATE, O_GDRIFT, O_VT, O_GX, O_GY,
 O_STATUS) = range(11)
NOUT = 11
# Settings S: rtol, atol, the longest descent [s], the bottom of the atmosphere table [m].
S_RTOL, S_ATOL, S_TMAX, S_FLOOR_GEOM = range(4)
#: Status codes.
OK, FAILED = 0, 1

_ALL = dop.identity_components(6)


@njit(**_JIT)
def _rho(P: Any, h: float, bx: Any, bc: Any) -> float:
    """rho(h): constant, or exp of the ln rho table at h held within its ends."""
    if P[GEOM] == 0.0:
        return P[RHO]
    lo, hi = bx[0], bx[bx.shape[0] - 1]
    z = min(max(h, lo), hi)
    i = np.searchsorted(bx, z, side="right") - 1
    if i > bx.shape[0] - 2:
        i = bx.shape[0] - 2
    if i < 0:
        i = 0
    d = z - bx[i]
    return math.exp(((bc[0, i] * d + bc[1, i]) * d + bc[2, i]) * d + bc[3, i])


@njit(**_JIT)
def _rates(args: Any, t: float, y: Any, K: Any, s: int) -> None:
    P, bx, bc = args
    ur, vr, wr = y[3] - P[WX], y[4] - P[WY], y[5]
    k = 0.5 * _rho(P, y[2], bx, bc) * P[CDS] * math.sqrt(ur * ur + vr * vr + wr * wr) / P[MASS]
    K[s, 0] = y[3]
    K[s, 1] = y[4]
    K[s, 2] = y[5]
    K[s, 3] = -k * ur
    K[s, 4] = -k * vr
    K[s, 5] = -k * wr - P[GRAV]


@njit(**_JIT)
def _vt(P: Any, h: float, bx: Any, bc: Any) -> float:
    return math.sqrt(2.0 * P[MASS] * P[GRAV] / (_rho(P, h, bx, bc) * P[CDS]))


@njit(**_JIT)
def _event(P: Any, kind: int, y: Any, floor: float, bx: Any, bc: Any) -> float:
    """kind 0: the steady-descent gap (<= 0 in steady descent); 1: h - floor."""
    if kind == 1:
        return y[2] - floor
    v = _vt(P, y[2], bx, bc)
    across = math.hypot(y[3] - P[WX], y[4] - P[WY])
    return max(abs(-y[5] - v), across) - P[BAND] * v


@njit(**_JIT)
def _root(P: Any, kind: int, D: Any, a: float, fa: float, b: float, fb: float, ys: Any,
          floor: float, bx: Any, bc: Any) -> float:
    """The event's zero in [a, b] on the dense step D (fa, fb of opposite signs or zero)
    by the Illinois method, to 4 eps of t."""
    if fa == 0.0:
        return a
    side = 0
    for _ in range(200):
        if b - a <= 4.0 * 2.220446049250313e-16 * (1.0 + abs(b)):
            break
        c = (a * fb - b * fa) / (fb - fa)
        if not a < c < b:
            c = 0.5 * (a + b)
        fc = _event(P, kind, dop.dense_state(D, c, ys), floor, bx, bc)
        if fc == 0.0:
            return c
        if (fc > 0.0) == (fa > 0.0):
            a, fa = c, fc
            fb = 0.5 * fb if side == -1 else fb
            side = -1
        else:
            b, fb = c, fc
            fa = 0.5 * fa if side == 1 else fa
            side = 1
    return b


@njit(**_JIT)
def _down(g: float, gn: float) -> bool:
    """solve_ivp's test of a downward crossing over a step."""
    return g >= 0.0 and gn <= 0.0


@njit(**_JIT)
def descend_one(P: Any, S: Any, bx: Any, bc: Any, out: Any) -> None:
    """One row's descent (the logic of parafill.solve.descent.descend) into ``out``."""
    for j in range(NOUT):
        out[j] = math.nan
    out[O_STATUS] = OK
    has_ground = not math.isnan(P[GROUND])
    if has_ground:
        floor = P[GROUND]
    elif P[GEOM] != 0.0:
        floor = S[S_FLOOR_GEOM]
    else:
        floor = -math.inf
    y = np.empty(6)
    y[0], y[1], y[2], y[3], y[4], y[5] = P[X0], P[Y0], P[H0], P[U0], P[V0], P[W0]
    if y[2] <= floor:
        out[O_VT] = _vt(P, y[2], bx, bc)
        return
    g_s = _event(P, 0, y, floor, bx, bc)
    steady = g_s <= 0.0
    if steady:
        out[O_STEADY_T], out[O_STEADY_H], out[O_STEADY_D] = P[T0], y[2], math.hypot(y[0], y[1])
        if not has_ground:
            out[O_VT] = _vt(P, y[2], bx, bc)
            return
    rtol = S[S_RTOL]
    atol = np.full(6, S[S_ATOL])
    K = np.zeros((16, 6))
    D = np.zeros((10, 6))
    ynew = np.empty(6)
    tmp = np.empty(6)
    ys = np.empty(6)
    args = (P, bx, bc)
    t = P[T0]
    t1 = P[T0] + S[S_TMAX]
    _rates(args, t, y, K, 0)
    h_abs = dop.initial_step(_rates, args, t, y, t1, K, atol, rtol, tmp, 6)
    g_f = _event(P, 1, y, floor, bx, bc) if math.isfinite(floor) else 1.0
    while t < t1:
        min_step = 10.0 * (np.nextafter(t, math.inf) - t)
        if h_abs < min_step:
            h_abs = min_step
        rejected = False
        while True:
            if h_abs < min_step:
                out[O_STATUS] = FAILED
                return
            t_new = min(t + h_abs, t1)
            hh = t_new - t
            dop.step(_rates, args, t, y, hh, K, ynew, tmp, _ALL, 6)
            err = dop.error_norm(K, hh, y, ynew, atol, rtol, _ALL, 6)
            if err < 1.0:
                h_abs = dop.next_step(hh, err, rejected)
                break
            h_abs = dop.next_step(hh, err, True)
            rejected = True
        for i in range(6):
            if not math.isfinite(ynew[i]):
                out[O_STATUS] = FAILED
                return
        dop.make_dense(_rates, args, t, y, hh, ynew, K, D, tmp, _ALL, 6)
        gn_f = _event(P, 1, ynew, floor, bx, bc) if math.isfinite(floor) else 1.0
        t_ground = math.inf
        if math.isfinite(floor) and _down(g_f, gn_f):
            t_ground = _root(P, 1, D, t, g_f, t_new, gn_f, ys, floor, bx, bc)
        if not steady:
            gn_s = _event(P, 0, ynew, floor, bx, bc)
            if _down(g_s, gn_s):
                t_s = _root(P, 0, D, t, g_s, t_new, gn_s, ys, floor, bx, bc)
                if t_s <= t_ground:
                    dop.dense_state(D, t_s, ys)
                    steady = True
                    out[O_STEADY_T], out[O_STEADY_H] = t_s, ys[2]
                    out[O_STEADY_D] = math.hypot(ys[0], ys[1])
                    if not has_ground:
                        out[O_VT] = _vt(P, ys[2], bx, bc)
                        return
            g_s = gn_s
        if t_ground < math.inf:
            dop.dense_state(D, t_ground, ys)
            out[O_VT] = _vt(P, ys[2], bx, bc)
            if has_ground and abs(ys[2] - P[GROUND]) < 1e-6:
                out[O_GROUND_T] = t_ground
                out[O_SPEED] = math.sqrt(ys[3] ** 2 + ys[4] ** 2 + ys[5] ** 2)
                out[O_RATE] = -ys[5]
                out[O_GDRIFT] = math.hypot(ys[0], ys[1])
                out[O_GX], out[O_GY] = ys[0], ys[1]
            return
        for i in range(6):
            y[i] = ynew[i]
            K[0, i] = K[12, i]
        g_f = gn_f
        t = t_new
    out[O_VT] = _vt(P, y[2], bx, bc)


@njit(parallel=True, **_JIT)
def descend_all(P: Any, S: Any, bx: Any, bc: Any) -> Any:
    """descend_one on every row of P: the (n, NOUT) outputs."""
    n = P.shape[0]
    out = np.empty((n, NOUT))
    for i in prange(n):
        descend_one(P[i], S, bx, bc, out[i])
    return out
