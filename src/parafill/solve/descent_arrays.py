"""The descent after the fill on arrays: many rows' height lost, steady descent and
landing at once, the numbers :func:`parafill.solve.descent.descend` gives row by row.

The hand-off of a method that flies its fill straight along the line-stretch flight
path (the seed model, Knacke, Pflanz) is :mod:`parafill.solve.fill_end` (re-exported
here; :func:`parafill.height.fill_end` calls it on one row). :func:`descend_many` then
gives every row's descent, by one of three paths:

- **closed form** (constant density, still air, a path straight down): the 1-D fall
  m dv/dt = m g - (rho/2)(C_D S) v^2 has v = v_t tanh(g t / v_t + atanh(v0 / v_t))
  from below v_t and v = v_t coth(g t / v_t + acoth(v0 / v_t)) from above, and the
  height fallen (v_t^2 / (2 g)) ln|(1 - x0^2) / (1 - x^2)| between the speed ratios
  x0 = v0/v_t and x (the solutions of the 1-D equation, derived by separating its
  variables; tests/test_descent.py checks the one-case solver against the same ones,
  docs/descent.md). Steady descent is the
  first time x reaches 0.95 or 1.05; the ground is where the fall reaches it
  (the inverses of ln cosh and ln sinh);
- **compiled** (numba, :mod:`parafill.solve.descent_kernel`): every other row with a
  constant wind, in the standard atmosphere or at constant density, any path;
- **one by one** (:func:`parafill.solve.descent.descend`, scipy's LSODA): the rows
  with a wind profile, and every row that is not in closed form when numba is
  unavailable (PARAFILL_NO_NUMBA=1), so the numpy path gives the same numbers.

The three agree to the one-case solver's accuracy (tests/test_descent_arrays.py:
within 1e-6 relative, and 1e-6 m or s absolute, on random rows).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..constants import G0
from .fill_end import FILL_END_KEYS, fill_end, path_direction, start_of_descent, straight_fill_end

FloatArray = NDArray[np.float64]

#: The keys :func:`descend_many` returns (the fields of descent.DescentRun).
RUN_KEYS: tuple[str, ...] = (
    "steady_time_s", "steady_altitude_m", "steady_drift_m", "ground_time_s",
    "landing_speed_m_s", "landing_descent_rate_m_s", "ground_drift_m",
    "steady_descent_rate_m_s", "ground_x_m", "ground_y_m")
#: The compiled kernel's tolerances (tighter than the one-case solver's 1e-9).
RTOL, ATOL = 1e-11, 1e-10
#: Wind: h [m] -> (x, y) [m/s].
WindFn = Callable[[float], tuple[float, float]]


def _closed_form(t0: FloatArray, x0: FloatArray, h0: FloatArray, w0: FloatArray,
                 vt: FloatArray, ground: FloatArray, band: float, g: float
                 ) -> dict[str, FloatArray]:
    """The descent straight down at constant density in still air (module doc), from a
    downward speed -w0 >= 0; ``ground`` NaN where there is none."""
    n = t0.shape[0]
    out = {k: np.full(n, np.nan) for k in RUN_KEYS}
    x = -w0 / vt
    has_ground = ~np.isnan(ground)
    above_ground = ~has_ground | (h0 > ground)
    at_start = np.abs(x - 1.0) <= band
    below = x < 1.0
    target = np.where(below, 1.0 - band, 1.0 + band)
    with np.errstate(divide="ignore", invalid="ignore"):
        f0 = np.where(below, np.arctanh(np.minimum(x, 1.0 - 1e-300)),
                      0.5 * np.log((x + 1.0) / (x - 1.0)))
        f1 = np.where(below, np.arctanh(target), 0.5 * np.log((target + 1.0) / (target - 1.0)))
        t_s = np.where(at_start, t0, t0 + vt / g * (f1 - f0))
        fall = np.where(at_start, 0.0,
                        vt**2 / (2.0 * g) * np.log((1.0 - x**2) / (1.0 - target**2)))
    h_s = h0 - fall
    steady = above_ground & (~has_ground | at_start | (h_s > ground))
    out["steady_time_s"] = np.where(steady, t_s, np.nan)
    out["steady_altitude_m"] = np.where(steady, h_s, np.nan)
    out["steady_drift_m"] = np.where(steady, np.abs(x0), np.nan)
    out["steady_descent_rate_m_s"] = vt
    land = has_ground & above_ground
    if land.any():
        drop = np.where(land, h0 - ground, 0.0)
        k = g * drop / vt**2
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            a0 = np.arctanh(np.minimum(x, 1.0 - 1e-300))
            # ln cosh(a0) + k, and acosh of its exp (ln(2y) once y is large)
            log_y = -0.5 * np.log1p(-x**2) + k
            a1 = np.where(log_y > 20.0, log_y + math.log(2.0),
                          np.arccosh(np.exp(np.minimum(log_y, 20.0))))
            t_below, v_below = vt / g * (a1 - a0), vt * np.tanh(a1)
            b0 = 0.5 * np.log((x + 1.0) / (x - 1.0))
            log_z = np.log(np.sinh(b0)) + k
            b1 = np.where(log_z > 20.0, log_z + math.log(2.0),
                          np.arcsinh(np.exp(np.minimum(log_z, 20.0))))
            t_above, v_above = vt / g * (b1 - b0), vt / np.tanh(b1)
        exact = x == 1.0
        t_g = np.where(exact, drop / vt, np.where(below, t_below, t_above))
        v_g = np.where(exact, vt, np.where(below, v_below, v_above))
        out["ground_time_s"] = np.where(land, t0 + t_g, np.nan)
        out["landing_speed_m_s"] = np.where(land, v_g, np.nan)
        out["landing_descent_rate_m_s"] = out["landing_speed_m_s"]
        out["ground_drift_m"] = np.where(land, np.abs(x0), np.nan)
        out["ground_x_m"] = np.where(land, x0, np.nan)
        out["ground_y_m"] = np.where(land, 0.0, np.nan)
    return out


def numba_enabled() -> bool:
    """True when the compiled kernel runs: numba imports and PARAFILL_NO_NUMBA is not
    set (the switch of the other batch kernels)."""
    from .mass_balance.batch import numba_available

    return numba_available()


def descend_many(t0: FloatArray, x0: FloatArray, h0: FloatArray, u0: FloatArray,
                 w0: FloatArray, mass: FloatArray, drag_area: FloatArray,
                 density: FloatArray, geometric: NDArray[np.bool_], ground: FloatArray, *,
                 y0: FloatArray | None = None, v0: FloatArray | None = None,
                 wind: FloatArray | None = None, winds: Sequence[WindFn | None] | None = None,
                 band: float = 0.05, gravity: float = G0, backend: str = "auto"
                 ) -> dict[str, FloatArray]:
    """The descent of n rows (each as :class:`parafill.solve.descent.DescentProblem`:
    start time, position and velocity over the ground, mass, drag area, density
    [kg/m^3] used where not ``geometric``, ground altitude NaN for none). ``wind``:
    (n, 2) constant winds [m/s] (default calm); ``winds``: per row a wind function of
    the altitude (a profile; None: the constant one), run one by one. backend: "auto",
    "numba" or "numpy" (no compiled kernel: the rows not in closed form one by one).
    Returns RUN_KEYS -> arrays (NaN where not reached)."""
    if backend not in ("auto", "numba", "numpy"):
        raise ValueError(f"backend must be 'auto', 'numba' or 'numpy', got {backend!r}")
    arr = [np.asarray(a, dtype=float) for a in (t0, x0, h0, u0, w0, mass, drag_area, density,
                                                ground)]
    t0, x0, h0, u0, w0, mass, drag_area, density, ground = arr
    n = t0.shape[0]
    geometric = np.asarray(geometric, dtype=bool)
    y0 = np.zeros(n) if y0 is None else np.asarray(y0, dtype=float)
    v0 = np.zeros(n) if v0 is None else np.asarray(v0, dtype=float)
    wind = np.zeros((n, 2)) if wind is None else np.asarray(wind, dtype=float)
    profile = np.zeros(n, dtype=bool) if winds is None else np.array(
        [w is not None for w in winds], dtype=bool)
    out = {k: np.full(n, np.nan) for k in RUN_KEYS}
    calm = (wind[:, 0] == 0.0) & (wind[:, 1] == 0.0) & ~profile
    closed = ~geometric & calm & (u0 == 0.0) & (v0 == 0.0) & (w0 <= 0.0) \
        & (y0 == 0.0)
    if closed.any():
        idx = np.flatnonzero(closed)
        vt = np.sqrt(2.0 * mass[idx] * gravity / (density[idx] * drag_area[idx]))
        got = _closed_form(t0[idx], x0[idx], h0[idx], w0[idx], vt, ground[idx], band, gravity)
        for k in RUN_KEYS:
            out[k][idx] = got[k]
    use_numba = backend == "numba" or (backend == "auto" and numba_enabled())
    compiled = ~closed & ~profile if use_numba else np.zeros(n, dtype=bool)
    if compiled.any():
        idx = np.flatnonzero(compiled)
        got = _kernel(idx, t0, x0, y0, h0, u0, v0, w0, mass, drag_area, density, geometric,
                      ground, wind, band, gravity)
        for k in RUN_KEYS:
            out[k][idx] = got[k]
    rest = np.flatnonzero(~closed & ~compiled)
    for i in rest.tolist():
        _one(out, i, t0, x0, y0, h0, u0, v0, w0, mass, drag_area, density, geometric, ground,
             wind, None if winds is None else winds[i], band, gravity)
    return out


def _kernel(idx: NDArray[np.intp], t0: FloatArray, x0: FloatArray, y0: FloatArray,
            h0: FloatArray, u0: FloatArray, v0: FloatArray, w0: FloatArray,
            mass: FloatArray, cds: FloatArray, rho: FloatArray, geometric: Any,
            ground: FloatArray, wind: FloatArray, band: float, g: float
            ) -> dict[str, FloatArray]:
    from ..atmosphere import ALTITUDE_MIN_M, log_density_spline
    from ..errors import SolverError
    from . import descent_kernel as dk
    from .kernel_lock import parallel_region

    m = idx.size
    P = np.empty((m, dk.NP))
    for col, values in ((dk.T0, t0), (dk.X0, x0), (dk.Y0, y0), (dk.H0, h0), (dk.U0, u0),
                        (dk.V0, v0), (dk.W0, w0), (dk.MASS, mass), (dk.CDS, cds),
                        (dk.RHO, rho), (dk.GEOM, geometric.astype(float)),
                        (dk.GROUND, ground), (dk.WX, wind[:, 0]), (dk.WY, wind[:, 1])):
        P[:, col] = values[idx]
    P[:, dk.BAND] = band
    P[:, dk.GRAV] = g
    S = np.array([RTOL, ATOL, _max_descent_s(), ALTITUDE_MIN_M])
    table = log_density_spline(82)
    with parallel_region(64):
        res = dk.descend_all(P, S, np.ascontiguousarray(table.x), np.ascontiguousarray(table.c))
    if (res[:, dk.O_STATUS] != dk.OK).any():
        raise SolverError("the descent could not be integrated on "
                          f"{int((res[:, dk.O_STATUS] != dk.OK).sum())} rows")
    cols = (dk.O_STEADY_T, dk.O_STEADY_H, dk.O_STEADY_D, dk.O_GROUND_T, dk.O_SPEED, dk.O_RATE,
            dk.O_GDRIFT, dk.O_VT, dk.O_GX, dk.O_GY)
    return {k: res[:, c] for k, c in zip(RUN_KEYS, cols, strict=True)}


def _max_descent_s() -> float:
    from .descent import MAX_DESCENT_S

    return MAX_DESCENT_S


def _one(out: dict[str, FloatArray], i: int, t0: FloatArray, x0: FloatArray, y0: FloatArray,
         h0: FloatArray, u0: FloatArray, v0: FloatArray, w0: FloatArray, mass: FloatArray,
         cds: FloatArray, rho: FloatArray, geometric: Any, ground: FloatArray,
         wind: FloatArray, profile: WindFn | None, band: float, g: float) -> None:
    """Row i by the one-case solver."""
    from .descent import DescentProblem, descend

    wx, wy = float(wind[i, 0]), float(wind[i, 1])
    wind_fn: WindFn = profile if profile is not None else (lambda h: (wx, wy))
    run = descend(DescentProblem(
        t0=float(t0[i]), x0=float(x0[i]), y0=float(y0[i]), h0=float(h0[i]), u0=float(u0[i]),
        v0=float(v0[i]), w0=float(w0[i]), mass=float(mass[i]), drag_area=float(cds[i]),
        geometric=bool(geometric[i]), density=float(rho[i]),
        ground_altitude=None if math.isnan(ground[i]) else float(ground[i]), wind=wind_fn,
        steady_band=band, gravity=g))
    for key in RUN_KEYS:
        value = getattr(run, key)
        out[key][i] = np.nan if value is None else value


__all__ = ["FILL_END_KEYS", "RUN_KEYS", "descend_many", "fill_end", "path_direction",
           "start_of_descent", "straight_fill_end"]
