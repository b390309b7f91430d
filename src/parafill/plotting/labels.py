"""Human axis labels with units, for case keys and result keys (presentation only).

:func:`axis_label` maps a dotted case path ("deployment.velocity"), its short name
("velocity"), its batch column ("velocity_m_s") or a result column
("mass_balance.fill_time_s") to a label such as "Velocity at line stretch v_L [m/s]".
"""

from __future__ import annotations

from ..errors import InputError
from ..io.fields import FIELDS
from ..labels import quantity
from ..methods import label_of

#: Case keys: dotted path -> label with symbol and SI unit.
FIELD_LABELS: dict[str, str] = {
    "canopy.nominal_diameter": "Nominal diameter D0 [m]",
    "canopy.suspension_line_length": "Suspension-line length L_s [m]",
    "canopy.drag_area": "Full drag area (C_D S)max [m^2]",
    "canopy.drag_coefficient": "Drag coefficient C_D0 on S0 [-]",
    "canopy.effective_porosity": "Effective porosity C [-]",
    "canopy.full_volume": "Full canopy volume V_max [m^3]",
    "canopy.geometric_porosity": "Geometric porosity lambda_g [%]",
    "canopy.fill_constant": "Fill constant n [-]",
    "canopy.opening_force_coefficient": "Opening-force coefficient C_x [-]",
    "canopy.growth_exponent": "Drag-area growth exponent j [-]",
    "canopy.overinflation": "Overinflation factor C_k [-]",
    "canopy.overinflation_relaxation": "Overinflation relaxation t_k/t_f [-]",
    "payload.mass": "System mass m [kg]",
    "deployment.velocity": "Velocity at line stretch v_L [m/s]",
    "deployment.density_ratio": "Density ratio sigma = rho/rho0 [-]",
    "deployment.altitude": "Altitude at line stretch h [m]",
    "deployment.ground_altitude": "Ground altitude [m]",
    "deployment.flight_path_angle": "Flight-path angle below horizontal [deg]",
    "three_stage.initial_stage_coefficient": "Initial-stage coefficient lambda_m [-]",
    "three_stage.final_stage_coefficient": "Final-stage coefficient lambda_m3 [-]",
    "three_stage.initial_area_fraction": "Initial-stage drag-area fraction [-]",
    "three_stage.final_stage_velocity": "Final-stage velocity [m/s]",
    "model.inflow_coefficient": "Inflow coefficient [-]",
    "payload.drag_area": "Body drag area below the riser [m^2]",
    "canopy.mass": "Canopy mass (canopy, lines, bag) [kg]",
    "deployment.snatch_velocity": "Snatch velocity at line stretch [m/s]",
    "riser.length": "Riser length [m]",
    "riser.stiffness": "Riser stiffness EA [N]",
    "riser.rated_load": "Riser rated load [N]",
    "riser.elongation_at_rated_load": "Riser elongation at rated load [-]",
    "riser.damping_ratio": "Riser damping ratio [-]",
    "design.safety_factor": "Safety factor [-]",
}

def _by_alias() -> dict[str, str]:
    out: dict[str, str] = {}
    for path, spec in FIELDS.items():
        label = FIELD_LABELS.get(path)
        if label is None:
            continue
        out[spec.column] = label
        out.setdefault(spec.short, label)
    return out


def axis_label(name: str) -> str:
    """A human label with its unit for a case key or result column; unknown names are
    returned as given."""
    if not isinstance(name, str):
        raise InputError("name", name, "must be a case key or result column name (text)")
    if name in FIELD_LABELS:
        return FIELD_LABELS[name]
    aliases = _by_alias()
    if name in aliases:
        return aliases[name]

    method, _, key = name.partition(".")
    q = quantity(key) if key else None
    if q is not None:
        return f"{q.axis_label} ({method_label(method)})"
    q = quantity(name)
    return name if q is None else q.axis_label


def method_label(key: str) -> str:
    """A short legend name for a method key: its registry record's label
    (:attr:`parafill.methods.Method.legend`; the key itself when not registered)."""
    if not isinstance(key, str):
        raise InputError("key", key, "must be a method name (text)")

    return label_of(key)
