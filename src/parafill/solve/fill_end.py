"""The end of a fill flown straight along the line-stretch flight path (the seed
model, Knacke, Pflanz): the state each such method hands to the descent
(:mod:`parafill.solve.descent_arrays`, :func:`parafill.height.fill_end`), on arrays.

The fill ends ``fill_distance_m`` along the path, at ``fill_time_s``, moving along it
at the method's speed at full inflation (its ``velocity_at_full_inflation_m_s``, the
end of its velocity history, or else d_f / t_f: Knacke's constant speed).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: The end-of-fill state an array runner of a straight-path method leaves in its
#: ``ArrayOutput.extras`` (:func:`straight_fill_end`): time [s from line stretch],
#: speed along the path [m/s], flight-path angle [deg below horizontal], height lost
#: and horizontal distance during the fill [m].
FILL_END_KEYS: tuple[str, ...] = (
    "fill_end_time_s", "fill_end_speed_m_s", "fill_end_flight_path_angle_deg",
    "fill_end_height_lost_m", "fill_end_horizontal_m")


def path_direction(angle_deg: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(cos, sin) of flight-path angles [deg below horizontal], exact on a vertical path
    (cos(pi/2) is 6e-17 in floating point, which would give a straight-down case a
    drift of 1e-15 m)."""
    angle = np.asarray(angle_deg, dtype=float)
    vertical = np.abs(np.abs(angle) - 90.0) < 1e-12
    cos = np.where(vertical, 0.0, np.cos(np.radians(angle)))
    sin = np.where(vertical, np.copysign(1.0, angle), np.sin(np.radians(angle)))
    return cos, sin


def straight_fill_end(fill_time_s: FloatArray, fill_distance_m: FloatArray,
                      speed_m_s: FloatArray | None, angle_deg: FloatArray
                      ) -> dict[str, FloatArray]:
    """The FILL_END_KEYS of a fill flown straight along the line-stretch path at
    ``angle_deg``: it ends at t_f, d_f along the path (height lost d_f sin gamma,
    horizontal distance d_f cos gamma), at ``speed_m_s`` (NaN or None: d_f / t_f, the
    constant speed of Knacke's infinite mass). NaN where t_f is not > 0 or d_f is NaN."""
    t_f = np.asarray(fill_time_s, dtype=float)
    d_f = np.asarray(fill_distance_m, dtype=float)
    ok = (t_f > 0) & np.isfinite(d_f)
    with np.errstate(divide="ignore", invalid="ignore"):
        constant = d_f / t_f
    v = constant if speed_m_s is None else np.where(np.isnan(speed_m_s), constant,
                                                    np.asarray(speed_m_s, dtype=float))
    cos, sin = path_direction(np.broadcast_to(angle_deg, t_f.shape))
    nan = np.full(t_f.shape, np.nan)
    return {"fill_end_time_s": np.where(ok, t_f, nan),
            "fill_end_speed_m_s": np.where(ok, v, nan),
            "fill_end_flight_path_angle_deg": np.where(ok, angle_deg, nan),
            "fill_end_height_lost_m": np.where(ok, d_f * sin, nan),
            "fill_end_horizontal_m": np.where(ok, d_f * cos, nan)}


def start_of_descent(end: dict[str, FloatArray], line_stretch_altitude: FloatArray
                     ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """(t0, x0, h0, u0, w0) of the descent from a :func:`straight_fill_end` state, the
    fill having started at ``line_stretch_altitude`` [m] (0 for a relative altitude)."""
    cos, sin = path_direction(end["fill_end_flight_path_angle_deg"])
    v = end["fill_end_speed_m_s"]
    return (end["fill_end_time_s"], end["fill_end_horizontal_m"],
            line_stretch_altitude - end["fill_end_height_lost_m"], v * cos, -v * sin)


def fill_end(inputs: Any, fill_time_s: FloatArray, fill_distance_m: FloatArray,
             speed_m_s: FloatArray | None) -> dict[str, FloatArray]:
    """:func:`straight_fill_end` on the rows of ``inputs`` (a
    :class:`parafill.case_arrays.CaseArrays`) at each row's flight-path angle (default
    90 deg): what an array runner of a straight-path method puts in its
    ``ArrayOutput.extras``."""
    angle = inputs.value_or("deployment.flight_path_angle", 90.0)
    return straight_fill_end(fill_time_s, fill_distance_m, speed_m_s, angle)


__all__ = ["FILL_END_KEYS", "fill_end", "path_direction", "start_of_descent",
           "straight_fill_end"]
