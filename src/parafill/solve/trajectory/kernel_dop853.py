"""The DOP853 step of the compiled drag-area growth kernel (:mod:`.kernel`): the step,
its error norm and its 7th-order dense output, as scipy's DOP853 takes them, for the
kernel's five-component state. Generated from the tableau of
:mod:`parafill.solve.dop853` (Dormand and Prince's method, Hairer and Wanner's
coefficients) by :mod:`parafill.solve.dop853_codegen` (its TRAJECTORY_STEPS), as every
DOP853 step of the compiled kernels is: each sum written out over the tableau's
nonzero entries, with this module's constant component order (``_ORDER``) and the
kernel's right-hand side (kernel_model._rates) called directly."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from ..dop853 import dense_tableau, tableau
from .kernel_model import _rates

_A, _B, _C, _E3, _E5 = tableau()
#: The dense output's three extra stages and its 7th-order interpolant's weights.
_AX, _CX, _DD = dense_tableau()
_JIT: dict[str, Any] = {"cache": True, "error_model": "numpy"}

#: The state's components in the order they are integrated: a straight-down case
#: (cur[7] not NaN, kernel_model._rates) integrates only the first three, p, h and s:
#: gamma stays put, and x (never an output) moves by v cos(gamma) with |cos gamma| <=
#: VERTICAL_COS; their terms in the error norm are below 1e-8 of it.
_ORDER = np.array([0, 3, 4, 1, 2])


@njit(**_JIT)
def _components(cur: Any) -> int:
    """How many of _ORDER's components the case integrates: 5, or 3 straight down."""
    return 5 if math.isnan(cur[7]) else 3


# BEGIN GENERATED DOP853 STEPS (parafill.solve.dop853_codegen; do not edit)


@njit(**_JIT)
def _step(P: Any, cur: Any, t: float, y: Any, h: float, K: Any, ynew: Any, tmp: Any, bx: Any,
        bc: Any) -> None:
    """One DOP853 step from (t, y), K[0] = rates at (t, y): ynew, K[1:13] (tmp: a
    work vector; the components outside _ORDER[:nc] keep their value)."""
    nc = _components(cur)
    for c in range(nc):
        i = _ORDER[c]
        tmp[i] = y[i] + h * (_A[1, 0] * K[0, i])
    _rates(P, cur, t + _C[1] * h, tmp, K, 1, bx, bc)
    for c in range(nc):
        i = _ORDER[c]
        tmp[i] = y[i] + h * (_A[2, 0] * K[0, i] + _A[2, 1] * K[1, i])
    _rates(P, cur, t + _C[2] * h, tmp, K, 2, bx, bc)
    for c in range(nc):
        i = _ORDER[c]
        tmp[i] = y[i] + h * (_A[3, 0] * K[0, i] + _A[3, 2] * K[2, i])
    _rates(P, cur, t + _C[3] * h, tmp, K, 3, bx, bc)
    for c in range(nc):
        i = _ORDER[c]
        tmp[i] = y[i] + h * (_A[4, 0] * K[0, i] + _A[4, 2] * K[2, i] + _A[4, 3] * K[3, i])
    _rates(P, cur, t + _C[4] * h, tmp, K, 4, bx, bc)
    for c in range(nc):
        i = _ORDER[c]
        tmp[i] = y[i] + h * (_A[5, 0] * K[0, i] + _A[5, 3] * K[3, i] + _A[5, 4] * K[4, i])
    _rates(P, cur, t + _C[5] * h, tmp, K, 5, bx, bc)
    for c in range(nc):
        i = _ORDER[c]
        tmp[i] = y[i] + h * (_A[6, 0] * K[0, i] + _A[6, 3] * K[3, i] + _A[6, 4] * K[4, i] +
                _A[6, 5] * K[5, i])
    _rates(P, cur, t + _C[6] * h, tmp, K, 6, bx, bc)
    for c in range(nc):
        i = _ORDER[c]
        tmp[i] = y[i] + h * (_A[7, 0] * K[0, i] + _A[7, 3] * K[3, i] + _A[7, 4] * K[4, i] +
                _A[7, 5] * K[5, i] + _A[7, 6] * K[6, i])
    _rates(P, cur, t + _C[7] * h, tmp, K, 7, bx, bc)
    for c in range(nc):
        i = _ORDER[c]
        tmp[i] = y[i] + h * (_A[8, 0] * K[0, i] + _A[8, 3] * K[3, i] + _A[8, 4] * K[4, i] +
                _A[8, 5] * K[5, i] + _A[8, 6] * K[6, i] + _A[8, 7] * K[7, i])
    _rates(P, cur, t + _C[8] * h, tmp, K, 8, bx, bc)
    for c in range(nc):
        i = _ORDER[c]
        tmp[i] = y[i] + h * (_A[9, 0] * K[0, i] + _A[9, 3] * K[3, i] + _A[9, 4] * K[4, i] +
                _A[9, 5] * K[5, i] + _A[9, 6] * K[6, i] + _A[9, 7] * K[7, i] +
                _A[9, 8] * K[8, i])
    _rates(P, cur, t + _C[9] * h, tmp, K, 9, bx, bc)
    for c in range(nc):
        i = _ORDER[c]
        tmp[i] = y[i] + h * (_A[10, 0] * K[0, i] + _A[10, 3] * K[3, i] + _A[10, 4] * K[4, i] +
                _A[10, 5] * K[5, i] + _A[10, 6] * K[6, i] + _A[10, 7] * K[7, i] +
                _A[10, 8] * K[8, i] + _A[10, 9] * K[9, i])
    _rates(P, cur, t + _C[10] * h, tmp, K, 10, bx, bc)
    for c in range(nc):
        i = _ORDER[c]
        tmp[i] = y[i] + h * (_A[11, 0] * K[0, i] + _A[11, 3] * K[3, i] + _A[11, 4] * K[4, i] +
                _A[11, 5] * K[5, i] + _A[11, 6] * K[6, i] + _A[11, 7] * K[7, i] +
                _A[11, 8] * K[8, i] + _A[11, 9] * K[9, i] + _A[11, 10] * K[10, i])
    _rates(P, cur, t + _C[11] * h, tmp, K, 11, bx, bc)
    for i in range(y.shape[0]):
        ynew[i] = y[i]
    for c in range(nc):
        i = _ORDER[c]
        ynew[i] = y[i] + h * (_B[0] * K[0, i] + _B[5] * K[5, i] + _B[6] * K[6, i] +
                _B[7] * K[7, i] + _B[8] * K[8, i] + _B[9] * K[9, i] + _B[10] * K[10, i] +
                _B[11] * K[11, i])
    _rates(P, cur, t + h, ynew, K, 12, bx, bc)


@njit(**_JIT)
def _err(K: Any, h: float, y: Any, ynew: Any, atol: Any, rtol: float, nc: int) -> float:
    """scipy DOP853's error norm of the step (<= 1: accept), over _ORDER[:nc]
    (dop853_step.error_norm)."""
    e5n = 0.0
    e3n = 0.0
    for c in range(nc):
        i = _ORDER[c]
        a5 = (_E5[0] * K[0, i] + _E5[5] * K[5, i] + _E5[6] * K[6, i] + _E5[7] * K[7, i] +
                _E5[8] * K[8, i] + _E5[9] * K[9, i] + _E5[10] * K[10, i] + _E5[11] * K[11, i])
        a3 = (_E3[0] * K[0, i] + _E3[5] * K[5, i] + _E3[6] * K[6, i] + _E3[7] * K[7, i] +
                _E3[8] * K[8, i] + _E3[9] * K[9, i] + _E3[10] * K[10, i] + _E3[11] * K[11, i])
        sc = atol[i] + rtol * max(abs(y[i]), abs(ynew[i]))
        e5n += (a5 / sc) ** 2
        e3n += (a3 / sc) ** 2
    if e5n == 0.0 and e3n == 0.0:
        return 0.0
    d = e5n + 0.01 * e3n
    if not math.isfinite(d):
        return math.inf
    return abs(h) * e5n / math.sqrt(d * y.shape[0])


@njit(**_JIT)
def _make_dense(P: Any, cur: Any, t0: float, y0: Any, h: float, y1: Any, K: Any, D: Any,
        tmp: Any, bx: Any, bc: Any) -> None:
    """The dense output of the accepted step (t0, y0) -> (t0 + h, y1), as scipy's
    DOP853 builds it: K (16, 5) holds the step's 13 stage rates and gets the 3 extra
    ones; D (10, 5) gets the interpolant (rows 0-6), y0 (row 7), (t0, h) (row 8)."""
    nc = _components(cur)
    for c in range(nc):
        i = _ORDER[c]
        tmp[i] = y0[i] + h * (_AX[0, 0] * K[0, i] + _AX[0, 6] * K[6, i] + _AX[0, 7] * K[7, i] +
                _AX[0, 8] * K[8, i] + _AX[0, 9] * K[9, i] + _AX[0, 10] * K[10, i] +
                _AX[0, 11] * K[11, i] + _AX[0, 12] * K[12, i])
    _rates(P, cur, t0 + _CX[0] * h, tmp, K, 13, bx, bc)
    for c in range(nc):
        i = _ORDER[c]
        tmp[i] = y0[i] + h * (_AX[1, 0] * K[0, i] + _AX[1, 5] * K[5, i] + _AX[1, 6] * K[6, i] +
                _AX[1, 7] * K[7, i] + _AX[1, 10] * K[10, i] + _AX[1, 11] * K[11, i] +
                _AX[1, 12] * K[12, i] + _AX[1, 13] * K[13, i])
    _rates(P, cur, t0 + _CX[1] * h, tmp, K, 14, bx, bc)
    for c in range(nc):
        i = _ORDER[c]
        tmp[i] = y0[i] + h * (_AX[2, 0] * K[0, i] + _AX[2, 5] * K[5, i] + _AX[2, 6] * K[6, i] +
                _AX[2, 7] * K[7, i] + _AX[2, 8] * K[8, i] + _AX[2, 12] * K[12, i] +
                _AX[2, 13] * K[13, i] + _AX[2, 14] * K[14, i])
    _rates(P, cur, t0 + _CX[2] * h, tmp, K, 15, bx, bc)
    for i in range(y0.shape[0]):
        for r in range(7):
            D[r, i] = 0.0
        D[7, i] = y0[i]
    for c in range(nc):
        i = _ORDER[c]
        dy = y1[i] - y0[i]
        D[0, i] = dy
        D[1, i] = h * K[0, i] - dy
        D[2, i] = 2.0 * dy - h * (K[12, i] + K[0, i])
        D[3, i] = h * (_DD[0, 0] * K[0, i] + _DD[0, 5] * K[5, i] + _DD[0, 6] * K[6, i] +
                _DD[0, 7] * K[7, i] + _DD[0, 8] * K[8, i] + _DD[0, 9] * K[9, i] +
                _DD[0, 10] * K[10, i] + _DD[0, 11] * K[11, i] + _DD[0, 12] * K[12, i] +
                _DD[0, 13] * K[13, i] + _DD[0, 14] * K[14, i] + _DD[0, 15] * K[15, i])
        D[4, i] = h * (_DD[1, 0] * K[0, i] + _DD[1, 5] * K[5, i] + _DD[1, 6] * K[6, i] +
                _DD[1, 7] * K[7, i] + _DD[1, 8] * K[8, i] + _DD[1, 9] * K[9, i] +
                _DD[1, 10] * K[10, i] + _DD[1, 11] * K[11, i] + _DD[1, 12] * K[12, i] +
                _DD[1, 13] * K[13, i] + _DD[1, 14] * K[14, i] + _DD[1, 15] * K[15, i])
        D[5, i] = h * (_DD[2, 0] * K[0, i] + _DD[2, 5] * K[5, i] + _DD[2, 6] * K[6, i] +
                _DD[2, 7] * K[7, i] + _DD[2, 8] * K[8, i] + _DD[2, 9] * K[9, i] +
                _DD[2, 10] * K[10, i] + _DD[2, 11] * K[11, i] + _DD[2, 12] * K[12, i] +
                _DD[2, 13] * K[13, i] + _DD[2, 14] * K[14, i] + _DD[2, 15] * K[15, i])
        D[6, i] = h * (_DD[3, 0] * K[0, i] + _DD[3, 5] * K[5, i] + _DD[3, 6] * K[6, i] +
                _DD[3, 7] * K[7, i] + _DD[3, 8] * K[8, i] + _DD[3, 9] * K[9, i] +
                _DD[3, 10] * K[10, i] + _DD[3, 11] * K[11, i] + _DD[3, 12] * K[12, i] +
                _DD[3, 13] * K[13, i] + _DD[3, 14] * K[14, i] + _DD[3, 15] * K[15, i])
    D[8, 0] = t0
    D[8, 1] = h


# END GENERATED DOP853 STEPS
