"""One generic DOP853 step for the compiled (numba) kernels, for any right-hand side.

The tableau is :mod:`parafill.solve.dop853` (Hairer and Wanner's DOP853 code, the
method of Dormand and Prince); the step, the error norm, the step-size controller, the
first step and the 7th-order dense output follow scipy.integrate's DOP853 (the same
operations as Hairer and Wanner's code with its defaults changed to scipy's: safety
0.9, step factors 0.2-10, no step growth right after a rejected step), so a kernel
steps as ``solve_ivp(method="DOP853")`` does (tests/test_dop853.py: equal to
round-off on test problems).

The right-hand side is a numba-compiled function passed as an argument. The three
functions that call it are inlined into their caller at numba's IR level
(``inline="always"``), so the call is a direct call of a known function, compiled
and cached with the caller (passed as a run-time value, the function would keep the
caller out of numba's disk cache):

    rates(args, t, y, K, s) -> None    # writes dy/dt at (t, y) into K[s, :]

``args`` is whatever the kernel passes through (a tuple of arrays and scalars). A
kernel may integrate only some components of its state: ``comps[:nc]`` are the
indices integrated (the others keep their value, and enter neither the error norm
nor the dense output). K is a (16, n) work array: stages 1-13 of a step (row 12 the
rate at the step's end, the next step's row 0), rows 13-15 the dense output's extra
stages.

The step, the error norm and the dense output are generated from the tableau by
:mod:`parafill.solve.dop853_codegen` (GENERIC_STEPS; each sum written out over the
tableau's nonzero entries), as the steps of the mass-balance kernel
(solve.mass_balance.numba_steps) and the drag-area-growth kernel
(solve.trajectory.kernel_dop853) are. Used by the two-body kernel
(:mod:`parafill.solve.two_body.kernel`); the drag-area-growth kernel takes its first
step and its dense output's evaluation from here.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from .dop853 import dense_tableau, tableau

_A, _B, _C, _E3, _E5 = tableau()
_AX, _CX, _DD = dense_tableau()
#: scipy's DOP853 step-size controller: safety, smallest and largest step factors.
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0


JIT: dict[str, Any] = {"cache": True, "error_model": "numpy"}


# BEGIN GENERATED DOP853 STEPS (parafill.solve.dop853_codegen; do not edit)


@njit(inline="always", **JIT)
def step(rates: Any, args: Any, t: float, y: Any, h: float, K: Any, ynew: Any, tmp: Any,
        comps: Any, nc: int) -> None:
    """One DOP853 step of length h from (t, y), K[0] = rates at (t, y): ynew (the
    8th-order solution) and K[1:13] (K[12]: the rates at (t + h, ynew)); tmp: a work
    vector of the state's size (its entries outside comps[:nc] are left as they are)."""
    for c in range(nc):
        i = comps[c]
        tmp[i] = y[i] + h * (_A[1, 0] * K[0, i])
    rates(args, t + _C[1] * h, tmp, K, 1)
    for c in range(nc):
        i = comps[c]
        tmp[i] = y[i] + h * (_A[2, 0] * K[0, i] + _A[2, 1] * K[1, i])
    rates(args, t + _C[2] * h, tmp, K, 2)
    for c in range(nc):
        i = comps[c]
        tmp[i] = y[i] + h * (_A[3, 0] * K[0, i] + _A[3, 2] * K[2, i])
    rates(args, t + _C[3] * h, tmp, K, 3)
    for c in range(nc):
        i = comps[c]
        tmp[i] = y[i] + h * (_A[4, 0] * K[0, i] + _A[4, 2] * K[2, i] + _A[4, 3] * K[3, i])
    rates(args, t + _C[4] * h, tmp, K, 4)
    for c in range(nc):
        i = comps[c]
        tmp[i] = y[i] + h * (_A[5, 0] * K[0, i] + _A[5, 3] * K[3, i] + _A[5, 4] * K[4, i])
    rates(args, t + _C[5] * h, tmp, K, 5)
    for c in range(nc):
        i = comps[c]
        tmp[i] = y[i] + h * (_A[6, 0] * K[0, i] + _A[6, 3] * K[3, i] + _A[6, 4] * K[4, i] +
                _A[6, 5] * K[5, i])
    rates(args, t + _C[6] * h, tmp, K, 6)
    for c in range(nc):
        i = comps[c]
        tmp[i] = y[i] + h * (_A[7, 0] * K[0, i] + _A[7, 3] * K[3, i] + _A[7, 4] * K[4, i] +
                _A[7, 5] * K[5, i] + _A[7, 6] * K[6, i])
    rates(args, t + _C[7] * h, tmp, K, 7)
    for c in range(nc):
        i = comps[c]
        tmp[i] = y[i] + h * (_A[8, 0] * K[0, i] + _A[8, 3] * K[3, i] + _A[8, 4] * K[4, i] +
                _A[8, 5] * K[5, i] + _A[8, 6] * K[6, i] + _A[8, 7] * K[7, i])
    rates(args, t + _C[8] * h, tmp, K, 8)
    for c in range(nc):
        i = comps[c]
        tmp[i] = y[i] + h * (_A[9, 0] * K[0, i] + _A[9, 3] * K[3, i] + _A[9, 4] * K[4, i] +
                _A[9, 5] * K[5, i] + _A[9, 6] * K[6, i] + _A[9, 7] * K[7, i] +
                _A[9, 8] * K[8, i])
    rates(args, t + _C[9] * h, tmp, K, 9)
    for c in range(nc):
        i = comps[c]
        tmp[i] = y[i] + h * (_A[10, 0] * K[0, i] + _A[10, 3] * K[3, i] + _A[10, 4] * K[4, i] +
                _A[10, 5] * K[5, i] + _A[10, 6] * K[6, i] + _A[10, 7] * K[7, i] +
                _A[10, 8] * K[8, i] + _A[10, 9] * K[9, i])
    rates(args, t + _C[10] * h, tmp, K, 10)
    for c in range(nc):
        i = comps[c]
        tmp[i] = y[i] + h * (_A[11, 0] * K[0, i] + _A[11, 3] * K[3, i] + _A[11, 4] * K[4, i] +
                _A[11, 5] * K[5, i] + _A[11, 6] * K[6, i] + _A[11, 7] * K[7, i] +
                _A[11, 8] * K[8, i] + _A[11, 9] * K[9, i] + _A[11, 10] * K[10, i])
    rates(args, t + _C[11] * h, tmp, K, 11)
    for i in range(y.shape[0]):
        ynew[i] = y[i]
    for c in range(nc):
        i = comps[c]
        ynew[i] = y[i] + h * (_B[0] * K[0, i] + _B[5] * K[5, i] + _B[6] * K[6, i] +
                _B[7] * K[7, i] + _B[8] * K[8, i] + _B[9] * K[9, i] + _B[10] * K[10, i] +
                _B[11] * K[11, i])
    rates(args, t + h, ynew, K, 12)


@njit(inline="always", **JIT)
def error_norm(K: Any, h: float, y: Any, ynew: Any, atol: Any, rtol: float, comps: Any,
        nc: int) -> float:
    """scipy DOP853's error norm of the step (<= 1: accept), over comps[:nc]:
    |h| e5 / sqrt(n (e5 + 0.01 e3)), n the state's size, e5 and e3 the scaled sums of
    squares of the 5th- and 3rd-order estimates, scale atol_i + rtol max(|y_i|, |ynew_i|);
    0 where both estimates are 0, inf where they are not finite."""
    e5n = 0.0
    e3n = 0.0
    for c in range(nc):
        i = comps[c]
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


@njit(inline="always", **JIT)
def make_dense(rates: Any, args: Any, t0: float, y0: Any, h: float, y1: Any, K: Any, D: Any,
        tmp: Any, comps: Any, nc: int) -> None:
    """The dense output of the accepted step (t0, y0) -> (t0 + h, y1), as scipy's
    DOP853 builds it: K gets the 3 extra stages (rows 13-15); D (10, n) the
    interpolant (rows 0-6, zero outside comps[:nc]), y0 (row 7), (t0, h) (row 8)."""
    for c in range(nc):
        i = comps[c]
        tmp[i] = y0[i] + h * (_AX[0, 0] * K[0, i] + _AX[0, 6] * K[6, i] + _AX[0, 7] * K[7, i] +
                _AX[0, 8] * K[8, i] + _AX[0, 9] * K[9, i] + _AX[0, 10] * K[10, i] +
                _AX[0, 11] * K[11, i] + _AX[0, 12] * K[12, i])
    rates(args, t0 + _CX[0] * h, tmp, K, 13)
    for c in range(nc):
        i = comps[c]
        tmp[i] = y0[i] + h * (_AX[1, 0] * K[0, i] + _AX[1, 5] * K[5, i] + _AX[1, 6] * K[6, i] +
                _AX[1, 7] * K[7, i] + _AX[1, 10] * K[10, i] + _AX[1, 11] * K[11, i] +
                _AX[1, 12] * K[12, i] + _AX[1, 13] * K[13, i])
    rates(args, t0 + _CX[1] * h, tmp, K, 14)
    for c in range(nc):
        i = comps[c]
        tmp[i] = y0[i] + h * (_AX[2, 0] * K[0, i] + _AX[2, 5] * K[5, i] + _AX[2, 6] * K[6, i] +
                _AX[2, 7] * K[7, i] + _AX[2, 8] * K[8, i] + _AX[2, 12] * K[12, i] +
                _AX[2, 13] * K[13, i] + _AX[2, 14] * K[14, i])
    rates(args, t0 + _CX[2] * h, tmp, K, 15)
    for i in range(y0.shape[0]):
        for r in range(7):
            D[r, i] = 0.0
        D[7, i] = y0[i]
    for c in range(nc):
        i = comps[c]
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


@njit(**JIT)
def next_step(h: float, err: float, rejected: bool) -> float:
    """scipy DOP853's next step after one of length h with error norm err: accepted
    (err <= 1) h min(10 (1 right after a rejection), max(0.2, 0.9 err^(-1/8))), 10 h at
    err = 0; rejected: h max(0.2, 0.9 err^(-1/8)) (0.2 h where err is not finite)."""
    if err <= 1.0:
        fac = MAX_FACTOR if err == 0.0 else SAFETY * err ** (-1.0 / 8.0)
        return h * min(1.0 if rejected else MAX_FACTOR, max(MIN_FACTOR, fac))
    fac = SAFETY * err ** (-1.0 / 8.0) if math.isfinite(err) else MIN_FACTOR
    return h * min(1.0, max(MIN_FACTOR, fac))


@njit(inline="always", **JIT)
def initial_step(rates: Any, args: Any, t0: float, y0: Any, t1: float, K: Any, atol: Any,
                 rtol: float, tmp: Any, n: int) -> float:
    """The first step from (t0, y0) towards t1, K[0] = rates there, as solve_ivp
    chooses it (scipy.integrate._ivp.common.select_initial_step, after Hairer, Norsett
    and Wanner, Sec. II.4, for order 7) over the first n components: one more
    right-hand side, at t0 + h0, into K[1]."""
    d0 = d1 = 0.0
    for i in range(n):
        sc = atol[i] + abs(y0[i]) * rtol
        d0 += (y0[i] / sc) ** 2
        d1 += (K[0, i] / sc) ** 2
    d0, d1 = math.sqrt(d0 / n), math.sqrt(d1 / n)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, t1 - t0)
    for i in range(n):
        tmp[i] = y0[i] + h0 * K[0, i]
    rates(args, t0 + h0, tmp, K, 1)
    d2 = 0.0
    for i in range(n):
        sc = atol[i] + abs(y0[i]) * rtol
        d2 += ((K[1, i] - K[0, i]) / sc) ** 2
    d2 = math.sqrt(d2 / n) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100.0 * h0, h1, t1 - t0)


@njit(**JIT)
def dense_component(D: Any, x: float, i: int) -> float:
    """Component i of the dense step D at the step fraction x = (t - t0)/h (scipy's
    Dop853DenseOutput: nested products in x and 1 - x)."""
    yi = 0.0
    for j in range(7):
        yi += D[6 - j, i]
        yi *= x if j % 2 == 0 else 1.0 - x
    return yi + D[7, i]


@njit(**JIT)
def dense_state(D: Any, t: float, out: Any) -> Any:
    """The state at t from the dense step D (make_dense), into out (returned)."""
    x = (t - D[8, 0]) / D[8, 1]
    for i in range(out.shape[0]):
        out[i] = dense_component(D, x, i)
    return out


def identity_components(n: int) -> np.ndarray:
    """comps for a kernel that integrates all n components in order."""
    return np.arange(n, dtype=np.int64)
