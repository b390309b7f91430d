"""Steady descent and what it means for an opening load. Pure physics, SI.

The steady descent rate of a payload under its full canopy, straight down, where
the drag equals the weight:

    v_t = sqrt(2 m g / (rho (C_D S)_full))

An opening shock factor F_max / (q_L (C_D S)_full) compares the opening load with
the drag at line stretch. When the system leaves line stretch slower than v_t the
canopy never brakes it: it speeds up until the drag carries the weight, so the
largest load is about m g and the shock factor grows without bound as v_L -> 0
(a probe of the C-9 at v_L = 1e-3 m/s gave 5.3e7). Every method warns then, with
:func:`below_steady_descent_warning`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

#: The warning for v_L below v_t: a str.format template of (v_L [m/s], v_t [m/s]).
BELOW_STEADY_DESCENT_TEMPLATE: str = (
    "v_L = {:.4g} m/s is below the steady descent rate v_t = {:.4g} m/s of the full canopy "
    "at line stretch: the canopy does not brake the system, which speeds up until the "
    "drag carries the weight, so the load is about m g and a shock factor over q at line "
    "stretch is meaningless")


def steady_descent_rate(mass: float, gravity: float, rho: float, drag_area: float) -> float:
    """v_t = sqrt(2 m g / (rho C_D S)) [m/s]: drag equals weight, straight down.

    mass m [kg]; gravity g [m/s^2]; rho [kg/m^3]; drag_area C_D S [m^2].
    """
    return math.sqrt(2.0 * mass * gravity / (rho * drag_area))


def below_steady_descent_warning(velocity: float, mass: float, gravity: float, rho: float,
                                 drag_area: float) -> str | None:
    """The warning for a line-stretch speed below the steady descent rate, else None.

    velocity v_L [m/s] at line stretch; mass [kg]; gravity [m/s^2]; rho [kg/m^3] at
    line stretch; drag_area (C_D S)_full [m^2]. None when g <= 0 (no steady descent).
    """
    if gravity <= 0.0:
        return None
    vt = steady_descent_rate(mass, gravity, rho, drag_area)
    if velocity >= vt:
        return None
    return BELOW_STEADY_DESCENT_TEMPLATE.format(velocity, vt)


def below_steady_descent(velocity: NDArray[np.float64], mass: NDArray[np.float64],
                         gravity: float, rho: NDArray[np.float64],
                         drag_area: NDArray[np.float64]
                         ) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
    """:func:`below_steady_descent_warning` on arrays: (the rows whose v_L is below v_t,
    v_t [m/s]). Units as there; a row with a NaN input (no drag area) is not below, and
    no row is when g <= 0 (v_t is then NaN)."""
    shape = np.broadcast(velocity, mass, rho, drag_area).shape
    if gravity <= 0.0:
        return np.zeros(shape, dtype=bool), np.full(shape, np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        vt = np.sqrt(2.0 * mass * gravity / (rho * drag_area))
        return ~np.isnan(vt) & (velocity < vt), vt
