"""The one table of case keys: dotted path, physical dimension, SI unit, flat name.

Used to parse unit strings, to name CSV columns (``nominal_diameter_m``), and
to resolve the short names used by ``--vary`` and ``[uncertainty]``. It sits below the
input types (:mod:`parafill.inputs` checks ``[uncertainty]`` keys against it) and the
file edges (:mod:`parafill.io`, which gives it as ``parafill.io.fields`` too).
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import InputError


@dataclass(frozen=True)
class FieldSpec:
    path: str  #: dotted case-file path, e.g. "canopy.nominal_diameter"
    dimension: str  #: pint dimensionality or "dimensionless", "angle", "percent"
    unit: str  #: the SI unit values are stored in ("m", "kg", "deg", "" ...)
    column: str  #: flat column name for CSV/DataFrames

    @property
    def short(self) -> str:
        return self.path.rsplit(".", 1)[-1]


_SPECS = [
    ("canopy.nominal_diameter", "[length]", "m", "nominal_diameter_m"),
    ("canopy.suspension_line_length", "[length]", "m", "suspension_line_length_m"),
    ("canopy.drag_area", "[area]", "m^2", "drag_area_m2"),
    ("canopy.drag_coefficient", "dimensionless", "", "drag_coefficient"),
    ("canopy.effective_porosity", "dimensionless", "", "effective_porosity"),
    ("canopy.full_volume", "[volume]", "m^3", "full_volume_m3"),
    ("canopy.geometric_porosity", "percent", "%", "geometric_porosity_percent"),
    ("canopy.fill_constant", "dimensionless", "", "fill_constant"),
    ("canopy.opening_force_coefficient", "dimensionless", "", "opening_force_coefficient"),
    ("canopy.growth_exponent", "dimensionless", "", "growth_exponent"),
    ("canopy.overinflation", "dimensionless", "", "overinflation"),
    ("canopy.overinflation_relaxation", "dimensionless", "", "overinflation_relaxation"),
    ("payload.mass", "[mass]", "kg", "mass_kg"),
    ("payload.drag_area", "[area]", "m^2", "payload_drag_area_m2"),
    # after payload.mass: a table keyed by short name keeps the first ("mass")
    ("canopy.mass", "[mass]", "kg", "canopy_mass_kg"),
    ("deployment.velocity", "[velocity]", "m/s", "velocity_m_s"),
    ("deployment.density_ratio", "dimensionless", "", "density_ratio"),
    ("deployment.altitude", "[length]", "m", "altitude_m"),
    ("deployment.flight_path_angle", "angle", "deg", "flight_path_angle_deg"),
    ("deployment.ground_altitude", "[length]", "m", "ground_altitude_m"),
    ("deployment.snatch_velocity", "[velocity]", "m/s", "snatch_velocity_m_s"),
    ("model.inflow_coefficient", "dimensionless", "", "inflow_coefficient"),
    ("three_stage.initial_stage_coefficient", "dimensionless", "", "initial_stage_coefficient"),
    ("three_stage.final_stage_coefficient", "dimensionless", "", "final_stage_coefficient"),
    ("three_stage.initial_area_fraction", "dimensionless", "", "initial_area_fraction"),
    ("three_stage.final_stage_velocity", "[velocity]", "m/s", "final_stage_velocity_m_s"),
    ("riser.length", "[length]", "m", "riser_length_m"),
    ("riser.stiffness", "[force]", "N", "riser_stiffness_N"),
    ("riser.rated_load", "[force]", "N", "riser_rated_load_N"),
    ("riser.elongation_at_rated_load", "dimensionless", "", "riser_elongation_at_rated_load"),
    ("riser.damping_ratio", "dimensionless", "", "riser_damping_ratio"),
    ("design.safety_factor", "dimensionless", "", "safety_factor"),
    ("reefing.drag_area", "[area]", "m^2", "reefing_drag_area_m2"),
    ("reefing.ratio", "dimensionless", "", "reefing_ratio"),
    ("reefing.fill_constant", "dimensionless", "", "reefing_fill_constant"),
    ("reefing.disreef_time", "[time]", "s", "disreef_time_s"),
]

#: Every numeric case key, by dotted path.
FIELDS: dict[str, FieldSpec] = {p: FieldSpec(p, d, u, c) for p, d, u, c in _SPECS}

#: Numeric case keys read with units in case files but not carried by batch rows
#: (so not in FIELDS): the body's drag area and the release phase's inputs.
CASE_ONLY_FIELDS: dict[str, FieldSpec] = {p: FieldSpec(p, d, u, c) for p, d, u, c in [
    ("payload.drag_area", "[area]", "m^2", "payload_drag_area_m2"),
    ("deployment.release_velocity", "[velocity]", "m/s", "release_velocity_m_s"),
    ("deployment.release_flight_path_angle", "angle", "deg", "release_flight_path_angle_deg"),
    ("deployment.line_stretch_length", "[length]", "m", "line_stretch_length_m"),
    ("deployment.line_stretch_time", "[time]", "s", "line_stretch_time_s"),
    ("deployment.pilot_chute_drag_area", "[area]", "m^2", "pilot_chute_drag_area_m2"),
    ("deployment.pack_mass", "[mass]", "kg", "pack_mass_kg"),
    ("deployment.ejection_velocity", "[velocity]", "m/s", "ejection_velocity_m_s"),
    ("drogue.main_altitude", "[length]", "m", "main_altitude_m"),
    ("drogue.main_time", "[time]", "s", "main_time_s"),
    ("wind.speed", "[velocity]", "m/s", "wind_speed_m_s"),
    ("wind.direction", "angle", "deg", "wind_direction_deg"),
    ("wind.reference_height", "[length]", "m", "wind_reference_height_m"),
]}
#: Every numeric key a case file may give with a unit.
UNIT_FIELDS: dict[str, FieldSpec] = {**FIELDS, **CASE_ONLY_FIELDS}

#: Text (non-numeric) keys, by dotted path, with their CSV column names.
TEXT_FIELDS: dict[str, str] = {
    "name": "name",
    "canopy.type": "canopy_type",
    "model.added_mass": "added_mass",
    "model.fill_time_search": "fill_time_search",
    "model.two_body_inflation": "two_body_inflation",
    "riser.material": "riser_material",
    "model.fill_constant_convention": "fill_constant_convention",
}

#: The key a short name means where several keys share it ("mass" is the payload's,
#: as it was before canopy.mass existed).
PREFERRED_SHORT: dict[str, str] = {"mass": "payload.mass", "drag_area": "canopy.drag_area"}

#: CSV column name -> dotted path (numeric and text keys, not reefing).
COLUMNS: dict[str, str] = {
    **{s.column: p for p, s in FIELDS.items() if not p.startswith("reefing.")},
    **{col: p for p, col in TEXT_FIELDS.items()},
}


def resolve(name: str) -> FieldSpec:
    """A field by dotted path, short name ("velocity") or column name ("velocity_m_s")."""
    if name in FIELDS:
        return FIELDS[name]
    if name in COLUMNS and COLUMNS[name] in FIELDS:
        return FIELDS[COLUMNS[name]]
    if name in PREFERRED_SHORT:
        return FIELDS[PREFERRED_SHORT[name]]
    matches = [s for s in FIELDS.values() if s.short == name and not s.path.startswith("reefing.")]
    if len(matches) == 1:
        return matches[0]
    shorts = {s.short for s in FIELDS.values() if not s.path.startswith("reefing.")}
    valid = ", ".join(sorted(shorts))
    raise InputError("input name", name, f"not a numeric case key; use one of {valid}")

#: Case-only inputs a Monte Carlo run may disperse: they act on the descent only, so
#: the landing pass applies them (parafill.many.landing), not the batch.
LANDING_UNCERTAIN: tuple[str, ...] = ("wind.speed", "wind.direction")
