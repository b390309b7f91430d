"""Names, units and references the report prints (presentation only).

A method's title and reference are on its registry record (:class:`parafill.methods.Method`:
``display_title``, ``reference``).
"""

from __future__ import annotations

from ..labels import label_and_unit, quantity
from ..methods import title_of

ATMOSPHERE_REFERENCE = ("U.S. Standard Atmosphere, 1976 (NOAA/NASA/USAF), density at the "
                        "geometric altitude, computed with the ambiance library.")

#: Result keys compared side by side (their labels and units are their result fields',
#: :mod:`parafill.labels`); the last six are the descent after the fill
#: (parafill.height, :class:`parafill.results.DescentResult`), for the methods that
#: end with a state.
COMPARED: tuple[str, ...] = ("fill_time_s", "fill_distance_m", "velocity_at_full_inflation_m_s",
                             "peak_force_N", "peak_force_time_s", "opening_shock_factor",
                             "altitude_loss_m", "time_to_steady_descent_s",
                             "time_to_ground_s", "landing_speed_m_s",
                             "landing_kinetic_energy_J", "drift_m")

#: Unit suffixes of JSON keys, longest first.
_SUFFIXES: tuple[tuple[str, str], ...] = (
    ("_kg_m3", "kg/m^3"), ("_m_s", "m/s"), ("_m2", "m^2"), ("_m3", "m^3"), ("_kg", "kg"),
    ("_deg", "deg"), ("_s", "s"), ("_m", "m"), ("_N", "N"),
)


def method_title(key: str) -> str:
    """The display title of method ``key``: its record's short title, else its title
    (the key itself when it is not registered)."""
    return title_of(key)


def result_label(key: str) -> str:
    """The label of result key ``key`` (its result field's, :mod:`parafill.labels`; the
    key itself when no result class labels it)."""
    return label_and_unit(key)[0]


def result_unit(key: str) -> str:
    """The SI unit of result key ``key`` as the report's detail tables print it: its
    result field's (none for a number without a unit), else the one its suffix names."""
    q = quantity(key)
    if q is not None:
        return "" if q.unit == "-" else q.unit
    return unit_of_key(key)


def unit_of_key(key: str) -> str:
    """The SI unit a result key's suffix names ("fill_time_s" -> "s"), "" when none."""
    for suffix, unit in _SUFFIXES:
        if key.endswith(suffix):
            return unit
    return ""


def pretty_unit(unit: str) -> str:
    """'m^2' -> 'm²', 'kg/m^3' -> 'kg/m³' for display."""
    return unit.replace("^2", "\u00b2").replace("^3", "\u00b3")
