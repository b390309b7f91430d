"""Altitude -> air density, by the US Standard Atmosphere 1976.

The ``ambiance`` package gives the standard (Pearson, ambiance: a full
implementation of the ICAO standard atmosphere 1993, identical to the US
Standard Atmosphere 1976 up to 81 km geometric altitude): its layer table and
constants, and the order of its operations, which :func:`density_array` repeats on
whole arrays (the same doubles as ``ambiance.Atmosphere(h).density``, about four times
faster, tests/test_atmosphere_fast.py).
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .constants import RHO0
from .errors import InputError

#: Geometric altitude range of the atmosphere model [m] (ambiance's bounds).
ALTITUDE_MIN_M: float = -5004.0
ALTITUDE_MAX_M: float = 81020.0


def density(altitude_m: float) -> float:
    """Air density [kg/m^3] at geometric altitude ``altitude_m`` [m].

    US Standard Atmosphere 1976 (NOAA-S/T 76-1562), via ``ambiance``.
    Raises :class:`InputError` outside -5004 m .. 81020 m.
    """
    return float(density_array(np.asarray([altitude_m], dtype=float))[0])


def density_array(altitude_m: NDArray[np.float64]) -> NDArray[np.float64]:
    """Air density [kg/m^3] at each geometric altitude [m] of a 1-D array (one ambiance call).

    Raises :class:`InputError` naming the first altitude outside -5004 m .. 81020 m.
    """
    h = np.asarray(altitude_m, dtype=float)
    bad = ~((h >= ALTITUDE_MIN_M) & (h <= ALTITUDE_MAX_M))
    if np.any(bad):
        raise InputError(
            "deployment.altitude",
            float(h[np.argmax(bad)]),
            f"the US Standard Atmosphere 1976 covers {ALTITUDE_MIN_M:g} m to "
            f"{ALTITUDE_MAX_M:g} m geometric altitude",
        )
    return _standard_density(h)


def _standard_density(h: NDArray[np.float64]) -> NDArray[np.float64]:
    """ambiance's density at the geometric altitudes h [m] (in range), the same
    operations on the same doubles: the geopotential altitude H = r0 h/(r0 + h), the
    layer whose base H_b is the last at or below H (the first and last layers
    extended beyond the table), T = T_b + beta (H - H_b), the pressure of an
    isothermal layer p_b exp(-g0 (H - H_b)/(R T)) or of a layer with lapse rate beta
    p_b (1 + beta (H - H_b)/T_b)^(-g0/(R beta)), and rho = p/(R T). ambiance computes
    every layer's terms for every altitude and sums them under masks; here each
    altitude's layer is indexed once and each formula runs only where it applies."""
    from ambiance.ambiance import CONST  # lazy: keeps the CLI start-up fast

    layers = [CONST.LAYER_DICTS[i] for i in sorted(CONST.LAYER_DICTS)]
    base = np.array([layer["H_base"] for layer in layers])
    H = CONST.r * h / (CONST.r + h)
    k = np.clip(np.searchsorted(base, H, side="right") - 1, 0, len(layers) - 1)
    H_b = base[k]
    T_b = np.array([layer["T"] for layer in layers])[k]
    beta = np.array([layer["beta"] for layer in layers])[k]
    p_b = np.array([layer["p"] for layer in layers])[k]
    T = T_b + beta * (H - H_b)
    p = np.empty_like(H)
    flat = beta == 0
    p[flat] = p_b[flat] * np.exp((-CONST.g_0 / (CONST.R * T[flat])) * (H[flat] - H_b[flat]))
    lapse = ~flat
    p[lapse] = p_b[lapse] * (1 + (beta[lapse] / T_b[lapse]) * (H[lapse] - H_b[lapse])) ** (
        (1 / beta[lapse]) * (-CONST.g_0 / CONST.R))
    return np.asarray(p / (CONST.R * T), dtype=float)


def density_ratio(altitude_m: float) -> float:
    """sigma = rho(h) / rho0 [-], rho0 = 1.225 kg/m^3."""
    return density(altitude_m) / RHO0


#: Spacing of the tabulated US Standard Atmosphere 1976 density [m] (a cubic spline
#: in ln rho per layer, within 3e-7 of ambiance; ambiance's own density jumps at the
#: layer bases, by 2.6e-7 at 0 m and up to 4.1e-6 at 47.35 km, and so does the table,
#: exactly there; see log_density_spline and the tests).
DENSITY_GRID_SPACING_M: float = 25.0

#: Layer bases of the US Standard Atmosphere 1976 [m geometric], where dT/dh jumps
#: and ln rho has a kink: geopotential 11, 20, 32, 47, 51, 71 km (NOAA-S/T 76-1562,
#: Table 4) converted by z = r0 H/(r0 - H), r0 = 6 356 766 m (its Eq 18).
LAYER_BASES_M: tuple[float, ...] = tuple(
    6356766.0 * hb / (6356766.0 - hb) for hb in (11e3, 20e3, 32e3, 47e3, 51e3, 71e3))


@lru_cache(maxsize=16)
def log_density_spline(top_km: int) -> Any:
    """ln rho(h) from the US Standard Atmosphere 1976 (parafill.atmosphere), from its
    lower bound up to ``top_km`` km: a cubic spline per layer (knots every
    DENSITY_GRID_SPACING_M and 1 mm inside each layer base), joined into one scipy
    PPoly whose breakpoints between layers are the layer bases themselves.

    ambiance's ln rho jumps at each layer base (by 2.6e-7 at 0 m, up to 4.1e-6 at
    47.35 km: its formulas meet there only to the digits of the standard's tabulated
    base pressures), so the table has one jump per base. Each layer's spline is
    therefore extended to its bases (its end polynomials re-expanded there), and the
    jump is exactly at a base, where the integrators end a piece; between bases ln rho
    is a C2 cubic spline."""
    from scipy.interpolate import CubicSpline, PPoly

    top = min(ALTITUDE_MAX_M, 1000.0 * top_km)
    bases = (0.0, *LAYER_BASES_M)  # ambiance also joins two formulas at sea level
    cuts = [ALTITUDE_MIN_M, *(z for z in bases if ALTITUDE_MIN_M < z < top), top]
    xs, cs = [], []
    for k, (lo, hi) in enumerate(zip(cuts, cuts[1:], strict=False)):
        h = np.linspace(lo, hi, max(int(math.ceil((hi - lo) / DENSITY_GRID_SPACING_M)), 3) + 1)
        # keep the knots 1 mm inside each layer: exactly at a base ambiance still
        # evaluates the layer below, whose formula differs there by ~1e-6
        h[0] += 1e-3 if k else 0.0
        h[-1] -= 1e-3 if hi < top else 0.0
        layer = CubicSpline(h, np.log(density_array(h)))
        x, c = layer.x[:-1].copy(), layer.c.copy()
        if k:  # the first polynomial re-expanded about the base, 1 mm below its knot
            x[0] = lo
            c[:, 0] = [float(layer(lo, nu)) / math.factorial(nu) for nu in (3, 2, 1, 0)]
        # the last polynomial already runs to the next layer's first breakpoint (its base)
        xs.append(x)
        cs.append(c)
    return PPoly(np.hstack(cs), np.concatenate([*xs, [top]]))
