"""Height lost by every method that can give it: each method's state at the end of its
fill handed to one descent integration (:mod:`parafill.solve.descent`).

Where a method's fill ends (:func:`fill_end`), read from its result's fields, so a new
method is covered by what it reports, not by a table of names:

- a method with its own trajectory (a result with ``altitude_m`` and
  ``horizontal_distance_m`` histories, e.g. drag-area growth) ends where that
  trajectory ends, at ``end_velocity_m_s`` along its last flight-path angle; its own
  ``altitude_loss_m`` and ``time_to_steady_descent_s`` are kept when it gives them;
- a method with a fill time and a fill distance (the seed model, Knacke, Pflanz) ends
  its fill ``fill_distance_m`` along the straight line-stretch flight path (these
  models fly straight: the seed model with its weight along the path, vertical at the
  default 90 deg, Knacke and Pflanz without gravity), at ``fill_time_s``, moving
  along it at ``velocity_at_full_inflation_m_s``, or the last of its ``velocity_m_s``
  history, or else ``fill_distance_m / fill_time_s`` (Knacke's constant speed);
- any other method (fill time only) gives no height.

The descent then flies the system under (C_D S)full + ``payload.drag_area`` in the
case's wind.
"""

from __future__ import annotations

import math
from dataclasses import fields, is_dataclass, replace
from typing import Any

import numpy as np

from .errors import InputError
from .inputs import Case
from .models import wind as wind_model
from .results import DescentResult
from .solve.descent import DescentProblem, WindField, descend, still_air
from .solve.fill_end import start_of_descent, straight_fill_end


def wind_field(case: Case) -> WindField:
    """The case's wind as h [m] -> (x, y) [m/s] (:mod:`parafill.models.wind`)."""
    w = case.wind
    if w.calm:
        return still_air
    geometric = case.deployment.altitude is not None
    if (w.exponent is not None or w.altitudes) and not geometric:
        raise InputError("wind.exponent" if w.exponent is not None else "wind.altitudes",
                         w.exponent if w.exponent is not None else list(w.altitudes),
                         "a wind profile needs deployment.altitude (heights above the ground "
                         "and sea level); give a constant wind.speed with a density_ratio")
    if w.altitudes:
        def table(h: float) -> tuple[float, float]:
            return wind_model.components(*wind_model.table_wind(w.altitudes, w.speeds,
                                                                w.directions, h))
        return table
    if w.exponent is not None:
        assert w.reference_height is not None
        ground = case.deployment.ground_altitude or 0.0
        ref, alpha, speed, psi = w.reference_height, w.exponent, w.speed, w.direction

        def power(h: float) -> tuple[float, float]:
            return wind_model.components(
                wind_model.power_law_speed(speed, ref, alpha, h - ground), psi)
        return power
    constant = wind_model.components(w.speed, w.direction)
    return lambda h: constant


def _direction(angle_deg: float) -> tuple[float, float]:
    """(cos, sin) of a flight-path angle [deg below horizontal], exact on a vertical
    path (cos(pi/2) is 6e-17 in floating point, which would give a straight-down case
    a drift of 1e-15 m)."""
    if abs(abs(angle_deg) - 90.0) < 1e-12:
        return 0.0, math.copysign(1.0, angle_deg)
    angle = math.radians(angle_deg)
    return math.cos(angle), math.sin(angle)


def line_stretch_problem(case: Case) -> DescentProblem | None:
    """The descent problem at ``case``'s line stretch (t = 0, the deployment's speed
    along its flight-path angle) under the full drag area plus the body's; None when
    the canopy has no drag area."""
    dep = case.deployment
    full = case.canopy.drag_area
    if full is None:
        return None
    cos_g, sin_g = _direction(dep.flight_path_angle)
    return DescentProblem(t0=0.0, x0=0.0, y0=0.0,
                          h0=float(dep.altitude) if dep.altitude is not None else 0.0,
                          u0=dep.velocity * cos_g, v0=0.0,
                          w0=-dep.velocity * sin_g, mass=case.payload.mass,
                          drag_area=full + case.payload.drag_area,
                          geometric=dep.altitude is not None, density=dep.density,
                          ground_altitude=dep.ground_altitude, wind=wind_field(case))


def fill_end(case: Case, result: Any) -> tuple[DescentProblem, str] | None:
    """The descent problem starting where ``result``'s fill ends, and the fill path
    ("trajectory" or "vertical"); None when the result gives no end state."""
    dep = case.deployment
    h_ls = float(dep.altitude) if dep.altitude is not None else 0.0
    base = line_stretch_problem(case)
    if base is None:
        return None
    altitude = getattr(result, "altitude_m", None)
    horizontal = getattr(result, "horizontal_distance_m", None)
    if altitude is not None and horizontal is not None and len(altitude):
        cos_a, sin_a = _direction(float(result.flight_path_angle_deg[-1]))
        v = float(result.end_velocity_m_s)
        return replace(base, t0=float(result.end_time_s), x0=float(horizontal[-1]),
                       h0=float(altitude[-1]), u0=v * cos_a, w0=-v * sin_a), "trajectory"
    t_f = getattr(result, "fill_time_s", None)
    d_f = getattr(result, "fill_distance_m", None)
    if t_f is None or d_f is None or not t_f > 0:
        return None
    v_f = getattr(result, "velocity_at_full_inflation_m_s", None)
    if v_f is None and getattr(result, "velocity_m_s", None) is not None:
        v_f = float(result.velocity_m_s[-1])
    end = straight_fill_end(np.array([float(t_f)]), np.array([float(d_f)]),
                            np.array([np.nan if v_f is None else float(v_f)]),
                            np.array([float(dep.flight_path_angle)]))
    t0, x0, h0, u0, w0 = (float(a[0]) for a in start_of_descent(end, np.array([h_ls])))
    return replace(base, t0=t0, x0=x0, h0=h0, u0=u0, w0=w0), "straight"


def gives_height(result_type: type) -> bool:
    """True when results of ``result_type`` can give an end state (:func:`fill_end`):
    a trajectory (``altitude_m`` and ``horizontal_distance_m``) or a fill time and a
    fill distance, read from the type's fields as fill_end reads them."""
    names = {f.name for f in fields(result_type)} if is_dataclass(result_type) else set()
    return {"altitude_m", "horizontal_distance_m"} <= names or (
        {"fill_time_s", "fill_distance_m"} <= names)


def descent_after_fill(case: Case, result: Any) -> DescentResult | None:
    """Height lost, time to steady descent and to the ground, landing speed and energy,
    drift, for one method's ``result`` on ``case`` (None: the method gives no end
    state)."""
    start = fill_end(case, result)
    if start is None:
        return None
    problem, path = start
    h_ls = float(case.deployment.altitude) if case.deployment.altitude is not None else 0.0
    mass = case.payload.mass
    if getattr(result, "stopped_at_ground", False):
        v = float(result.end_velocity_m_s)
        return DescentResult(
            altitude_loss_m=result.altitude_loss_m,
            time_to_steady_descent_s=result.time_to_steady_descent_s,
            steady_descent_rate_m_s=float(result.steady_descent_rate_m_s),
            time_to_ground_s=float(result.end_time_s), landing_speed_m_s=v,
            landing_kinetic_energy_J=0.5 * mass * v * v,
            drift_m=abs(float(result.horizontal_distance_m[-1])),
            landing_x_m=float(result.horizontal_distance_m[-1]), landing_y_m=0.0,
            fill_path=path)
    if case.deployment.ground_altitude is not None \
            and problem.h0 <= case.deployment.ground_altitude:
        raise InputError("deployment.ground_altitude", case.deployment.ground_altitude,
                         f"the fill ends {case.deployment.ground_altitude - problem.h0:.4g} m "
                         "below the ground: the system lands before the canopy is open; "
                         "deploy higher")
    run = descend(problem)
    own_loss = getattr(result, "altitude_loss_m", None)
    own_time = getattr(result, "time_to_steady_descent_s", None)
    if path == "trajectory" and own_loss is not None:
        loss, t_steady = own_loss, own_time
    else:
        loss = None if run.steady_altitude_m is None else h_ls - run.steady_altitude_m
        t_steady = run.steady_time_s
    energy = None if run.landing_speed_m_s is None else 0.5 * mass * run.landing_speed_m_s**2
    drift = run.ground_drift_m if case.deployment.ground_altitude is not None \
        else run.steady_drift_m
    return DescentResult(
        altitude_loss_m=loss, time_to_steady_descent_s=t_steady,
        steady_descent_rate_m_s=run.steady_descent_rate_m_s,
        time_to_ground_s=run.ground_time_s, landing_speed_m_s=run.landing_speed_m_s,
        landing_descent_rate_m_s=run.landing_descent_rate_m_s,
        landing_kinetic_energy_J=energy, drift_m=drift, landing_x_m=run.ground_x_m,
        landing_y_m=run.ground_y_m, fill_path=path)
