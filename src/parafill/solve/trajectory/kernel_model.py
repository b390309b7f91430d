"""The model inside the compiled drag-area growth kernel (:mod:`.kernel`), for scalars:
density from the ln rho table, the stage drag-area curve, added mass, the equations of
motion and the event functions. Each mirrors the one-case code it names."""

from __future__ import annotations

import math
from typing import Any

from numba import njit

from .layout import (
    ALT,
    CDSF,
    D0,
    FORM,
    GROUND,
    RHOC,
    S_BAND,
    S_LAG,
    S_STEADY,
    VL,
    G,
    M,
)

_JIT: dict[str, Any] = {"cache": True, "error_model": "numpy"}

_CI = 2.0 / (3.0 * math.pi**2)  # models.added_mass.added_mass_full, Eq 17
_CA = 1.0 / (4.0 * math.pi**2)  # Eq 18
_LIN = 0.09375  # models.added_mass.LINEAR_COEFFICIENT (Eq 20)

_FLOOR_MIN = -5004.0 + 1.0  # atmosphere.ALTITUDE_MIN_M + 1, as one_case


@njit(**_JIT)
def _log_rho(h: float, bx: Any, bc: Any) -> tuple[float, float]:
    """(ln rho, d ln rho/dh) from the PPoly (breakpoints bx, coefficients bc), h
    clipped to the table's range (as one_case._Density).

    The piece is np.searchsorted(bx, h, side="right") - 1 (clipped to the pieces), found
    from the breakpoints' mean spacing and corrected by whole pieces: the table's knots
    are nearly evenly spaced (atmosphere.log_density_spline: DENSITY_GRID_SPACING_M
    within each layer), so the guess is off by at most one piece (the loops make it
    exact for any increasing bx), against 12 halvings for its 3,445 breakpoints."""
    n = bx.size
    h = min(max(h, bx[0]), bx[-1])
    if math.isnan(h):
        i = n - 2
    else:
        i = min(max(int((h - bx[0]) * ((n - 1) / (bx[-1] - bx[0]))), 0), n - 2)
        while i > 0 and bx[i] > h:
            i -= 1
        while i < n - 2 and bx[i + 1] <= h:
            i += 1
    d = h - bx[i]
    c0, c1, c2, c3 = bc[0, i], bc[1, i], bc[2, i], bc[3, i]
    return ((c0 * d + c1) * d + c2) * d + c3, (3.0 * c0 * d + 2.0 * c1) * d + c2


@njit(**_JIT)
def _rho(P: Any, h: float, bx: Any, bc: Any) -> tuple[float, float]:
    """(rho [kg/m^3], d ln rho/dh [1/m]): constant, or the standard atmosphere."""
    if math.isnan(P[ALT]):
        return P[RHOC], 0.0
    lr, dl = _log_rho(h, bx, bc)
    return math.exp(lr), dl


@njit(**_JIT)
def _area(cur: Any, t: float) -> float:
    """models.drag_area_growth.stage_drag_area at t - t_s; cur = (t_s, a_s, a_i, t_f, j,
    C_k, t_k)."""
    e = t - cur[0]
    peak = cur[5] * cur[2]
    if e <= cur[3]:
        tau = min(max(e / cur[3], 0.0), 1.0)
        # j = 1 and 2 (the catalogue's) without pow (tau * tau is within an ulp of it)
        grown = tau if cur[4] == 1.0 else (tau * tau if cur[4] == 2.0 else tau ** cur[4])
        return cur[1] + (peak - cur[1]) * grown
    after = min(max((e - cur[3]) / cur[6], 0.0), 1.0) if cur[6] > 0.0 else 1.0
    return peak - (peak - cur[2]) * after


@njit(**_JIT)
def _added(P: Any, rho: float, area: float) -> float:
    """m_a [kg]: models.added_mass forms 0 linear, 1 full, 2 none, at the area fraction."""
    form = int(P[FORM])
    if form == 2:
        return 0.0
    T = min(max(area / P[CDSF], 0.0), 1.0)
    k = rho * P[D0] ** 3
    if form == 0:
        return _LIN * k * T
    mi = _CI * (1.058 - (T - 1.31) ** 2 / 1.62)
    return k * (max(mi, 0.0) + _CA * T**2.5)


@njit(**_JIT)
def _speed(P: Any, cur: Any, t: float, y: Any, bx: Any, bc: Any) -> tuple[float, float, float]:
    """(v [m/s], rho, drag area) at (t, y)."""
    rho = _rho(P, y[3], bx, bc)[0]
    a = _area(cur, t)
    return y[0] / (P[M] + _added(P, rho, a)), rho, a


@njit(**_JIT)
def _speed_in(P: Any, cur: Any, t: float, p: float, rho: float) -> float:
    """v [m/s] at t, momentum p and density rho (as _speed, the density known)."""
    return p / (P[M] + _added(P, rho, _area(cur, t)))


@njit(**_JIT)
def _sin_cos(cur: Any, gamma: float) -> tuple[float, float]:
    """(sin, cos) gamma: cur[7], cur[8] straight down (gamma stays P[GAM0], whose sine
    and cosine they are), else computed."""
    if math.isnan(cur[7]):
        return math.sin(gamma), math.cos(gamma)
    return cur[7], cur[8]


@njit(**_JIT)
def _force_ph(P: Any, cur: Any, t: float, p: float, h: float, bx: Any, bc: Any) -> float:
    """The drag force rho (C_D S) v^2/2 [N] at t, momentum p and altitude h."""
    rho = _rho(P, h, bx, bc)[0]
    a = _area(cur, t)
    v = p / (P[M] + _added(P, rho, a))
    return 0.5 * rho * a * v * v


@njit(**_JIT)
def _force(P: Any, cur: Any, t: float, y: Any, bx: Any, bc: Any) -> float:
    return _force_ph(P, cur, t, y[0], y[3], bx, bc)


@njit(**_JIT)
def _rates(P: Any, cur: Any, t: float, y: Any, K: Any, row: int, bx: Any, bc: Any) -> None:
    """models.drag_area_growth.trajectory_rates into K[row] (written element by
    element: a row view would cost reference counting at every evaluation); with
    cur[7] not NaN the case is straight down and (sin, cos) gamma are cur[7], cur[8]."""
    v, rho, a = _speed(P, cur, t, y, bx, bc)
    if math.isnan(cur[7]):
        sg, cg = math.sin(y[1]), math.cos(y[1])
        K[row, 1] = P[M] * P[G] * cg / y[0]
    else:  # straight down: gamma fixed, (sin, cos) in cur[7:9]
        sg, cg = cur[7], cur[8]
        K[row, 1] = 0.0
    K[row, 0] = P[M] * P[G] * sg - 0.5 * rho * a * v * v
    K[row, 2] = v * cg
    K[row, 3] = -v * sg
    K[row, 4] = v


@njit(**_JIT)
def _steady_parts(P: Any, cur: Any, t: float, y: Any, S: Any, bx: Any,
                  bc: Any) -> tuple[float, float]:
    """one_case._Integrator._steady_parts: (steady gap, negative at steady descent;
    the signed speed term (v - v_q)/v_t)."""
    rho, dl = _rho(P, y[3], bx, bc)
    v = _speed_in(P, cur, t, y[0], rho)
    sg, cg = _sin_cos(cur, y[1])
    vt = math.sqrt(2.0 * P[M] * P[G] / (rho * P[CDSF]))
    drift = 0.5 * vt * dl * v * sg
    vq = vt - vt / (2.0 * P[G]) * drift
    lag = (v - vq) / vt
    if abs(vq - vt) > S[S_LAG] * vt:
        return 1.0, lag
    return max(abs(lag), abs(cg)) - S[S_STEADY], lag


@njit(**_JIT)
def _gap_steady(P: Any, cur: Any, t: float, y: Any, S: Any, bx: Any, bc: Any) -> float:
    """one_case._Integrator.steady_gap: negative at steady descent."""
    return _steady_parts(P, cur, t, y, S, bx, bc)[0]


@njit(**_JIT)
def _gap_band(P: Any, cur: Any, t: float, y: Any, S: Any, bx: Any, bc: Any) -> float:
    """summary.steady_band_time's gap: |v sin(gamma) - v_t(h)| - band v_t(h)."""
    rho = _rho(P, y[3], bx, bc)[0]
    v = _speed_in(P, cur, t, y[0], rho)
    vt = math.sqrt(2.0 * P[M] * P[G] / (rho * P[CDSF]))
    return abs(v * _sin_cos(cur, y[1])[0] - vt) - S[S_BAND] * vt


@njit(**_JIT)
def _descent_excess(P: Any, cur: Any, t: float, y: Any, bx: Any, bc: Any) -> float:
    """v sin(gamma) - v_t(h): its sign change inside a step means the band was crossed."""
    rho = _rho(P, y[3], bx, bc)[0]
    v = _speed_in(P, cur, t, y[0], rho)
    return v * _sin_cos(cur, y[1])[0] - math.sqrt(2.0 * P[M] * P[G] / (rho * P[CDSF]))


@njit(**_JIT)
def _event(P: Any, cur: Any, kind: int, t: float, y: Any, S: Any, bx: Any, bc: Any) -> float:
    """Event functions: 0 stall, 1 floor/ground, 2 steady descent, 3 steady band,
    4 (sign of) the descent rate's excess over v_t, 5 the steady gap's signed speed
    term (v - v_q)/v_t."""
    if kind == 4:
        return _descent_excess(P, cur, t, y, bx, bc)
    if kind == 5:
        return _steady_parts(P, cur, t, y, S, bx, bc)[1]
    if kind == 0:
        return y[0] - 1e-9 * P[M] * P[VL]
    if kind == 1:
        floor = P[GROUND] if not math.isnan(P[GROUND]) else _FLOOR_MIN
        return y[3] - floor
    if kind == 2:
        return _gap_steady(P, cur, t, y, S, bx, bc)
    return _gap_band(P, cur, t, y, S, bx, bc)


# ---------------------------------------------------------------- closed-form descent

#: |cos gamma| at or below which a constant-density descent is taken as straight down
#: (:func:`_straight_down`): gamma then moves by m g cos(gamma)/p, about 1e-12 rad/s at
#: most, and sin(gamma) by its square; the flight-path angle 90 deg gives 6e-17.
VERTICAL_COS: float = 1e-12


@njit(**_JIT)
def _vertical(gamma: float) -> bool:
    """Straight down: |cos gamma| <= VERTICAL_COS and sin gamma > 0 (gamma stays put)."""
    return abs(math.cos(gamma)) <= VERTICAL_COS and math.sin(gamma) > 0.0


@njit(**_JIT)
def _straight_down(P: Any, gamma: float, S: Any) -> bool:
    """True when the descent after the opening has the closed form of
    :func:`_descent_closed`: constant density, gravity, straight down (_vertical), and
    a steady tolerance above |cos gamma| (else it never stops)."""
    return (math.isnan(P[ALT]) and P[G] > 0.0 and _vertical(gamma)
            and S[S_STEADY] > abs(math.cos(gamma)))


@njit(**_JIT)
def _rapidity(u: float) -> float:
    """x with u = tanh(x) (u < 1) or u = coth(x) (u > 1): atanh(min(u, 1/u))."""
    return math.atanh(u) if u < 1.0 else math.atanh(1.0 / u)


@njit(**_JIT)
def _log_ratio(x: float, x0: float, below: bool) -> float:
    """ln(cosh x/cosh x0) (below) or ln(sinh x/sinh x0), for x >= x0 > 0, without
    overflow: x - x0 + ln((1 +- e^-2x)/(1 +- e^-2x0))."""
    if below:
        return x - x0 + math.log1p(math.exp(-2.0 * x)) - math.log1p(math.exp(-2.0 * x0))
    return x - x0 + math.log(-math.expm1(-2.0 * x)) - math.log(-math.expm1(-2.0 * x0))


@njit(**_JIT)
def _descent_closed(P: Any, cur: Any, t0: float, t1: float, y: Any, S: Any, after: Any,
                    band_t: float, band_h: float) -> tuple[float, bool, float, float]:
    """The descent after the opening, straight down at constant density (_straight_down),
    in closed form instead of steps: (end time, steady, band time, band altitude);
    y advanced to the end, the largest force into after (force, time).

    With the drag area, the density and so the added mass constant after the opening,
    models.drag_area_growth.trajectory_rates with gamma fixed are (m + m_a) dv/dt =
    m g sin(gamma) - rho (C_D S) v^2/2: with u = v/v_inf, v_inf = (2 m g sin(gamma)/(rho
    C_D S))^(1/2) and k = m g sin(gamma)/((m + m_a) v_inf), du/dt = k (1 - u^2), so
    u = tanh(x) from below or coth(x) from above, x = x0 + k (t - t0), and the distance
    s - s0 = (v_inf/k) ln(cosh x/cosh x0) (or sinh), the classical solution of a fall
    with quadratic drag (as calibrate.forward.constant_area_speed). The stop and the
    band are where the one-case run finds them: the first time the steady gap
    (_gap_steady: |v - v_t|/v_t - steady_tolerance, as v_q = v_t at constant density)
    or the band gap (_gap_band) reaches zero, both monotone here; the force rho (C_D
    S) v^2/2 is monotone too, so its largest value is at t0 or at the end. Called with
    both gaps positive at t0 (the caller checked them)."""
    rho = P[RHOC]
    area = _area(cur, t0)
    big = P[M] + _added(P, rho, area)
    sg, cg = math.sin(y[1]), math.cos(y[1])
    weight = P[M] * P[G] * sg
    half = 0.5 * rho * area
    v_inf = math.sqrt(weight / half)
    k = weight / (big * v_inf)
    vt = math.sqrt(2.0 * P[M] * P[G] / (rho * P[CDSF]))
    v0 = y[0] / big
    u0 = v0 / v_inf
    if half * v0 * v0 > after[0]:
        after[0], after[1] = half * v0 * v0, t0
    below = v0 < vt
    x0 = _rapidity(u0)
    sign = -1.0 if below else 1.0
    # the stop: |v - v_t| = tol v_t, on the side v starts from
    u_stop = vt * (1.0 + sign * S[S_STEADY]) / v_inf
    t_stop = t0 + (_rapidity(u_stop) - x0) / k
    steady = t_stop <= t1
    t_end = t_stop if steady else t1
    x = x0 + k * (t_end - t0)
    u = math.tanh(x) if below else 1.0 / math.tanh(x)
    ds = (v_inf / k) * _log_ratio(x, x0, below)
    if math.isnan(band_t):
        # the band: |v sin(gamma) - v_t| = band v_t
        u_band = vt * (1.0 + sign * S[S_BAND]) / (sg * v_inf)
        x_b = _rapidity(u_band)
        t_b = t0 + (x_b - x0) / k
        if t_b <= t_end:
            band_t = t_b
            band_h = y[3] - sg * (v_inf / k) * _log_ratio(x_b, x0, below)
    v = u * v_inf
    if half * v * v > after[0]:
        after[0], after[1] = half * v * v, t_end
    y[0] = big * v
    y[2] += cg * ds
    y[3] -= sg * ds
    y[4] += ds
    return t_end, steady, band_t, band_h
