"""The integrator inside the compiled drag-area growth kernel (:mod:`.kernel`) around
its DOP853 step (:mod:`.kernel_dop853`, generated from the tableau of
:mod:`parafill.solve.dop853`): the first step and the dense output's evaluation of the
generic DOP853 (:mod:`parafill.solve.dop853_step`), and on the dense output a force
maximum by Brent's method and an event or a density kink by the Illinois method.
"""

from __future__ import annotations

import math
from typing import Any

from numba import njit

from .. import dop853_step as dop
from .kernel_model import _event, _force_ph, _rates, _steady_parts

_JIT: dict[str, Any] = {"cache": True, "error_model": "numpy"}


@njit(**_JIT)
def _rhs(args: Any, t: float, y: Any, K: Any, s: int) -> None:
    """kernel_model._rates in the generic step's form (args = (P, cur, bx, bc))."""
    _rates(args[0], args[1], t, y, K, s, args[2], args[3])


@njit(**_JIT)
def _initial_step(P: Any, cur: Any, t0: float, y0: Any, t1: float, K: Any, atol: Any,
                  rtol: float, tmp: Any, bx: Any, bc: Any) -> float:
    """The first step of a piece from (t0, y0), K[0] = rates there, as scipy's
    solve_ivp chooses it (dop853_step.initial_step, over the five components): one
    more right-hand side, at t0 + h0, into K[1]."""
    return dop.initial_step(_rhs, (P, cur, bx, bc), t0, y0, t1, K, atol, rtol, tmp, 5)


#: Component i of a dense step D at the step fraction x; the state at t from D.
_component = dop.dense_component
_state_in = dop.dense_state


@njit(**_JIT)
def _force_in(P: Any, cur: Any, D: Any, t: float, bx: Any, bc: Any) -> float:
    """The drag force at t from a dense step D: only p and h are interpolated."""
    x = (t - D[8, 0]) / D[8, 1]
    return _force_ph(P, cur, t, _component(D, x, 0), _component(D, x, 3), bx, bc)


@njit(**_JIT)
def _peak_search(P: Any, cur: Any, D: Any, lo: float, hi: float, x: float, fx: float,
                 bx: Any, bc: Any) -> tuple[float, float]:
    """(max F, its t) on [lo, hi] within the dense step D, to 1e-10 of t: Brent's method
    (golden section with parabolic steps; R. P. Brent, Algorithms for Minimization
    without Derivatives, 1973, ch. 5), started from a point x inside (force fx) that
    brackets the maximum (fx above the force at both ends)."""
    gold = 0.3819660112501051
    a, b = lo, hi
    w = v = x
    fx = fw = fv = -fx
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


#: Beside a sample that is a maximum of the samples, the force is probed this fraction
#: of the step inside it: only if it rises there is a higher maximum inside the step
#: to search for (a smooth maximum, or a hump next to a corner at a density kink).
HUMP_PROBE: float = 1e-6


@njit(**_JIT)
def _edge_peak(P: Any, cur: Any, D: Any, lo: float, hi: float, f_edge: float,
               at_lo: bool, best: Any, bx: Any, bc: Any) -> None:
    """The sample at lo (at_lo) or at hi of the dense step D is a maximum of the
    samples, force f_edge (already tracked): the step is searched (_peak_search) if
    the force rises from that end into it (probed HUMP_PROBE of the step in), the
    maximum found into best (force, time)."""
    probe = lo + HUMP_PROBE * (hi - lo) if at_lo else hi - HUMP_PROBE * (hi - lo)
    f = _force_in(P, cur, D, probe, bx, bc)
    if f > f_edge:
        f, t = _peak_search(P, cur, D, lo, hi, probe, f, bx, bc)
        _track(best, f, t)


@njit(**_JIT)
def _root(P: Any, cur: Any, kind: int, t0: float, y0: Any, t1: float, S: Any, D: Any,
          ys: Any, bx: Any, bc: Any) -> float:
    """A zero of an event function inside the dense step D, (t0, y0) -> t1, where it changes
    sign, by the Illinois method (regula falsi with halving); the end of the final
    bracket on t1's side (ys: a work vector)."""
    a, b = t0, t1
    fa = _event(P, cur, kind, a, y0, S, bx, bc)
    fb = _event(P, cur, kind, b, _state_in(D, b, ys), S, bx, bc)
    if (fa > 0.0) == (fb > 0.0):
        return t1
    side = 0
    for _ in range(100):
        if b - a <= 1e-13 * max(abs(b), 1.0):
            break
        c = _illinois_point(a, fa, b, fb)
        fc = _event(P, cur, kind, c, _state_in(D, c, ys), S, bx, bc)
        if fc == 0.0:
            return c
        a, fa, b, fb, side = _illinois_keep(a, fa, b, fb, side, c, fc)
    return b


@njit(**_JIT)
def _illinois_point(a: float, fa: float, b: float, fb: float) -> float:
    """The Illinois method's next point: regula falsi in the bracket (a, b), or its
    midpoint where that falls outside (or is NaN)."""
    c = (a * fb - b * fa) / (fb - fa)
    return c if a < c < b else 0.5 * (a + b)


@njit(**_JIT)
def _illinois_keep(a: float, fa: float, b: float, fb: float, side: int, c: float,
                   fc: float) -> tuple[float, float, float, float, int]:
    """The bracket (a, fa, b, fb) and the side last replaced (-1 a, 1 b, 0 none) after
    the point (c, fc), fc != 0: c replaces the end of fc's sign, and the other end's
    value is halved when the same end is replaced twice running (Illinois)."""
    if (fc > 0.0) == (fa > 0.0):
        return c, fc, b, (0.5 * fb if side == -1 else fb), -1
    return a, (0.5 * fa if side == 1 else fa), c, fc, 1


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
            c = _illinois_point(a, fa, b, fb)
            fc = _component(D, (c - D[8, 0]) / D[8, 1], 3) - kb
            if fc == 0.0:
                a = b = c
                break
            a, fa, b, fb, side = _illinois_keep(a, fa, b, fb, side, c, fc)
        if math.isnan(best) or b < best:
            best = b
    return best


@njit(**_JIT)
def _track(best: Any, f: float, t: float) -> None:
    if f > best[0]:
        best[0] = f
        best[1] = t


#: Subintervals of each descent step where the steady gap is sampled (as
#: one_case.STEADY_SAMPLES).
STEADY_SAMPLES: int = 4


@njit(**_JIT)
def _first_steady(P: Any, cur: Any, t0: float, y0: Any, t1: float, S: Any, D: Any,
                  ys: Any, ya: Any, bx: Any, bc: Any) -> tuple[bool, float]:
    """one_case._Integrator.first_steady_time inside one dense step D, (t0, y0) -> t1:
    (found, the first time the steady gap reaches zero). The gap is sampled at
    STEADY_SAMPLES subintervals; a bracket is a sample pair whose gap goes from positive
    to <= 0, or whose signed speed term (v - v_q)/v_t changes sign with the gap <= 0
    where that term is zero (a dip narrower than the samples). ys, ya: work vectors."""
    for i in range(5):
        ya[i] = y0[i]
    ta = t0
    ga, la = _steady_parts(P, cur, ta, ya, S, bx, bc)
    if ga <= 0.0:
        return True, ta
    for k in range(1, STEADY_SAMPLES + 1):
        tb = t1 if k == STEADY_SAMPLES else t0 + (t1 - t0) * k / STEADY_SAMPLES
        gb, lb = _steady_parts(P, cur, tb, _state_in(D, tb, ys), S, bx, bc)
        top = math.nan
        if gb <= 0.0:
            top = tb
        elif (la > 0.0) != (lb > 0.0) and max(ga, gb) < 1.0:
            tz = _root(P, cur, 5, ta, ya, tb, S, D, ys, bx, bc)
            if _steady_parts(P, cur, tz, _state_in(D, tz, ys), S, bx, bc)[0] <= 0.0:
                top = tz
        if not math.isnan(top):
            if top > ta:
                return True, _root(P, cur, 2, ta, ya, top, S, D, ys, bx, bc)
            return True, top
        _state_in(D, tb, ya)
        ta, ga, la = tb, gb, lb
    return False, t1
