"""A case that starts at release: its inputs checked, its body flown to line stretch.

:class:`parafill.inputs.Case` calls :func:`line_stretch_deployment` on the
``[deployment]`` table of a case with a ``deployment_method``: the release inputs are
checked (each method takes exactly the parameters it needs), the release phase is
integrated (:func:`fly_to_line_stretch`) and the table gets the line-stretch velocity,
flight-path angle and altitude, from which every method runs. :func:`release_phase`
gives the phase's result for such a case (None for a case that starts at line
stretch). The module sits below the input types, which call it (they pass it their
classes), and the solvers, which import the integration from here
(:mod:`parafill.solve.release`).

The integration: from release to line stretch, the free flight of the body (and, for a
pilot chute, of the pack it pulls) until the canopy's lines are stretched.

The physics is :mod:`parafill.models.free_flight`. How line stretch is reached depends
on ``deployment.deployment_method``; no published relation for the deployment time was
found for these cases, so each is a stated kinematic assumption (docs/descent.md):

- ``static_line``: the static line is fixed to the aircraft, which flies on at the
  release velocity; line stretch is when the body is ``line_stretch_length`` from it
  (the static line plus the deployed lines and canopy).
- ``mortar``: the pack leaves the body at ``ejection_velocity`` relative to it and
  keeps that relative speed (its drag and the pay-out resistance are neglected over
  the stroke), so line stretch is at t = ``line_stretch_length`` / ``ejection_velocity``.
- ``pilot_chute``: the pilot chute (``pilot_chute_drag_area``) and the pack it pulls
  (``pack_mass``) fly freely from the body's release state; line stretch is when
  they are ``line_stretch_length`` apart. The lines' pay-out resistance is neglected.
- ``drag_drop``: the canopy is dropped into the airstream and the time it takes to
  stretch its lines is given (``line_stretch_time``, measured or assumed).

The body's own drag area is ``payload.drag_area`` (0: a vacuum fall, the closed form
``h = v0 t + g t^2/2``). The density follows the US Standard Atmosphere 1976 when the
case gives an altitude, else stays at the case's density.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .atmosphere import ALTITUDE_MAX_M, ALTITUDE_MIN_M, density
from .constants import G0
from .errors import InputError, SolverError
from .models.free_flight import point_mass_acceleration
from .results import ReleaseResult

if TYPE_CHECKING:
    from .inputs import Case, Deployment, Payload

#: Each deployment method's parameters (all required, no other one accepted).
METHOD_PARAMETERS: dict[str, tuple[str, ...]] = {
    "static_line": ("line_stretch_length",),
    "mortar": ("line_stretch_length", "ejection_velocity"),
    "pilot_chute": ("line_stretch_length", "pilot_chute_drag_area", "pack_mass"),
    "drag_drop": ("line_stretch_time",),
}
#: Keys of the release phase (with the method's parameters).
RELEASE_KEYS = ("deployment_method", "release_velocity", "release_flight_path_angle")
#: The release's flight-path angle when none is given [deg below horizontal]: level.
DEFAULT_RELEASE_ANGLE = 0.0


def line_stretch_deployment(dep: dict[str, Any], payload: Any,
                            deployment_type: type[Deployment],
                            payload_type: type[Payload]) -> dict[str, Any]:
    """The ``[deployment]`` table ``dep`` (release inputs, SI) with the line-stretch
    state filled in: velocity, flight_path_angle, altitude (and release_altitude).
    deployment_type, payload_type: :class:`parafill.inputs.Deployment` and
    :class:`~parafill.inputs.Payload`, which check the release inputs and the body (the
    input types pass them: this module sits below them)."""
    for key, hint in (("velocity", "release_velocity"),
                      ("flight_path_angle", "release_flight_path_angle"),
                      ("release_altitude", "altitude")):
        if dep.get(key) is not None:
            raise InputError(f"deployment.{key}", dep[key], "a case that starts at release "
                             f"(deployment_method is given) takes {hint} instead; the state "
                             "at line stretch is computed")
    if dep.get("release_velocity") is None:
        raise InputError("deployment.release_velocity", None, "required key is missing (a "
                         "case that starts at release needs the speed at release)")
    checked = deployment_type(**{**dep, "velocity": dep["release_velocity"]})
    method = str(checked.deployment_method)
    needs = METHOD_PARAMETERS[method]
    for name in {p for params in METHOD_PARAMETERS.values() for p in params}:
        given = getattr(checked, name) is not None
        if name in needs and not given:
            raise InputError(f"deployment.{name}", None, f"required key is missing "
                             f"(deployment_method = {method!r} needs {', '.join(needs)})")
        if given and name not in needs:
            raise InputError(f"deployment.{name}", getattr(checked, name),
                             f"is not used by deployment_method = {method!r} (it takes "
                             f"{', '.join(needs)})")
    body = payload if isinstance(payload, payload_type) else payload_type(**(payload or {}))
    result = _fly(checked, body)
    out = {**dep, "velocity": result.line_stretch_velocity_m_s,
           "flight_path_angle": result.line_stretch_flight_path_angle_deg,
           "release_flight_path_angle": checked.release_flight_path_angle
           if checked.release_flight_path_angle is not None else DEFAULT_RELEASE_ANGLE}
    if checked.altitude is not None:
        out["altitude"] = result.line_stretch_altitude_m
        out["release_altitude"] = checked.altitude
    return out


def _fly(dep: Deployment, body: Payload, altitude: float | None = None) -> ReleaseResult:
    assert dep.deployment_method is not None and dep.release_velocity is not None
    angle = dep.release_flight_path_angle
    return fly_to_line_stretch(ReleaseProblem(
        velocity=dep.release_velocity,
        flight_path_angle=DEFAULT_RELEASE_ANGLE if angle is None else angle,
        altitude=dep.altitude if altitude is None else altitude, density=dep.density,
        mass=body.mass, drag_area=body.drag_area, method=dep.deployment_method,
        line_stretch_length=dep.line_stretch_length, line_stretch_time=dep.line_stretch_time,
        pilot_chute_drag_area=dep.pilot_chute_drag_area, pack_mass=dep.pack_mass,
        ejection_velocity=dep.ejection_velocity, ground_altitude=dep.ground_altitude))


def release_phase(case: Case) -> ReleaseResult | None:
    """The release phase of ``case`` (None when it starts at line stretch)."""
    dep = case.deployment
    if not dep.starts_at_release:
        return None
    return _fly(dep, case.payload, dep.release_altitude)


#: The longest phase before line stretch integrated [s].
MAX_PHASE_S = 3600.0
#: Relative and absolute tolerances of the integration.
RTOL, ATOL = 1e-10, 1e-9
#: solve_ivp method: LSODA, which turns stiff (BDF) for a light pack under a large
#: pilot chute, whose drag time scale is far below the phase's.
METHOD = "LSODA"


@dataclass(frozen=True)
class ReleaseProblem:
    """The release phase's inputs, SI: release speed [m/s] and flight-path angle [deg
    below horizontal]; altitude [m] (None: constant density ``density`` [kg/m^3]);
    mass [kg] and drag_area [m^2] of the body; the deployment method and its parameters;
    ground_altitude [m] (None: no ground)."""

    velocity: float
    flight_path_angle: float
    altitude: float | None
    density: float
    mass: float
    drag_area: float
    method: str
    line_stretch_length: float | None = None
    line_stretch_time: float | None = None
    pilot_chute_drag_area: float | None = None
    pack_mass: float | None = None
    ejection_velocity: float | None = None
    ground_altitude: float | None = None


def _rho(problem: ReleaseProblem, h: float) -> float:
    if problem.altitude is None:
        return problem.density
    return density(min(max(h, ALTITUDE_MIN_M), ALTITUDE_MAX_M))


def fly_to_line_stretch(problem: ReleaseProblem) -> ReleaseResult:
    """Integrate the release phase of ``problem`` to line stretch (see the module text).
    InputError when the ground, or the edge of the atmosphere table, comes first, or
    when a pilot chute cannot pull away from the body."""
    from scipy.integrate import solve_ivp  # scipy when a release is flown, not on import

    p = problem
    gamma = math.radians(p.flight_path_angle)
    u0, w0 = p.velocity * math.cos(gamma), -p.velocity * math.sin(gamma)
    h0 = p.altitude if p.altitude is not None else 0.0
    body0 = [0.0, h0, u0, w0]

    def body_rhs(y: NDArray[np.float64], mass: float, area: float) -> list[float]:
        du, dw = point_mass_acceleration(y[2], y[3], _rho(p, y[1]), mass, area, G0)
        return [y[2], y[3], du, dw]

    if p.method == "pilot_chute":
        assert p.pilot_chute_drag_area is not None and p.pack_mass is not None
        if p.pilot_chute_drag_area / p.pack_mass <= p.drag_area / p.mass:
            raise InputError("deployment.pilot_chute_drag_area", p.pilot_chute_drag_area,
                             "the pilot chute cannot pull the pack away from the body: its "
                             "drag area per pack mass must exceed the body's "
                             f"({p.drag_area:g} m^2 / {p.mass:g} kg)")
        mp, ap = p.pack_mass, p.pilot_chute_drag_area

        def rhs(t: float, y: NDArray[np.float64]) -> list[float]:
            return body_rhs(y[:4], p.mass, p.drag_area) + body_rhs(y[4:], mp, ap)

        y0 = body0 + body0
        length = p.line_stretch_length

        def separation(t: float, y: NDArray[np.float64]) -> float:
            return math.hypot(y[4] - y[0], y[5] - y[1]) - float(length)  # type: ignore[arg-type]

        t_end = MAX_PHASE_S
    else:
        def rhs(t: float, y: NDArray[np.float64]) -> list[float]:
            return body_rhs(y, p.mass, p.drag_area)

        y0 = body0
        if p.method == "static_line":
            length = p.line_stretch_length

            def separation(t: float, y: NDArray[np.float64]) -> float:
                return math.hypot(y[0] - u0 * t, y[1] - h0 - w0 * t) - float(length)  # type: ignore[arg-type]

            t_end = MAX_PHASE_S
        else:
            if p.method == "mortar":
                assert p.line_stretch_length is not None and p.ejection_velocity is not None
                t_end = p.line_stretch_length / p.ejection_velocity
            else:  # drag_drop
                assert p.line_stretch_time is not None
                t_end = p.line_stretch_time

            def separation(t: float, y: NDArray[np.float64]) -> float:
                return -1.0

    def ground(t: float, y: NDArray[np.float64]) -> float:
        floor = p.ground_altitude if p.ground_altitude is not None else -math.inf
        if p.altitude is not None:
            floor = max(floor, ALTITUDE_MIN_M)
        return y[1] - floor if math.isfinite(floor) else 1.0

    separation.terminal = True  # type: ignore[attr-defined]
    separation.direction = 1.0  # type: ignore[attr-defined]
    ground.terminal = True  # type: ignore[attr-defined]
    ground.direction = -1.0  # type: ignore[attr-defined]
    sol = solve_ivp(rhs, (0.0, t_end), y0, method=METHOD, rtol=RTOL, atol=ATOL,
                    events=(separation, ground))
    if sol.status < 0 or not np.isfinite(sol.y).all():
        raise SolverError(f"the release phase could not be integrated: {sol.message}")
    if sol.t_events[1].size:
        raise InputError("deployment.deployment_method", p.method,
                         "the body reaches the ground (or the bottom of the atmosphere "
                         f"table) {sol.t_events[1][0]:.4g} s after release, before line "
                         "stretch; release higher")
    if p.method in ("static_line", "pilot_chute") and not sol.t_events[0].size:
        raise InputError("deployment.line_stretch_length", p.line_stretch_length,
                         f"is not reached within {MAX_PHASE_S:g} s of release")
    t = float(sol.t[-1])
    x, h, u, w = (float(v) for v in sol.y[:4, -1])
    speed = math.hypot(u, w)
    angle = math.degrees(math.atan2(-w, u)) if speed > 0 else 90.0
    if speed <= 0.0:
        raise InputError("deployment.release_velocity", p.velocity,
                         "the body is at rest at line stretch (no line-stretch velocity)")
    return ReleaseResult(
        deployment_method=p.method, time_to_line_stretch_s=t, height_lost_m=h0 - h,
        horizontal_distance_m=x, line_stretch_velocity_m_s=speed,
        line_stretch_flight_path_angle_deg=angle, release_velocity_m_s=p.velocity,
        release_flight_path_angle_deg=p.flight_path_angle,
        line_stretch_altitude_m=h if p.altitude is not None else None)
