"""A case reduced to the drag-area growth model's inputs: the set-up of
:mod:`parafill.solve.trajectory`.

:class:`TrajectorySettings` (integrator settings and model choices that are not case
keys), :class:`Stage` (one reefing stage or the full canopy) and
:class:`TrajectoryProblem` (the case in SI floats), built from a case by
:meth:`TrajectoryProblem.from_case`: each canopy value from the case, else the
catalogue, else an assumed default said in the notes (growth exponent j = 1, the
seed paper's Eq 19; overinflation C_k = 1; ramp-down t_k = ramp_down_fraction t_f),
with its source recorded; reefed stages with D_i = D0 ((C_D S)_i/(C_D S)_full)^(1/2)
(models.drag_area_growth.equivalent_diameter) or D0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from ...constants import G0
from ...errors import InputError
from ...inputs import Case
from ...models import drag_area_growth as dag

#: Growth exponent j used when neither the case nor the catalogue gives one: the
#: linear drag-area growth of the seed paper (Eq 19), with a warning.
DEFAULT_GROWTH_EXPONENT: float = 1.0


@dataclass(frozen=True)
class TrajectorySettings:
    """Integrator settings and the model choices that are not case keys.

    rtol, atol_scale: solve_ivp tolerances (atol = atol_scale times each state's size);
    method: solve_ivp method; gravity [m/s^2]; ramp_down_fraction: the overinflation
    ramp-down time as a multiple of the stage's fill time, t_k = fraction * t_f, used
    when the case has no ``canopy.overinflation_relaxation``;
    stage_diameter: "equivalent" (D_i = D0 sqrt((C_D S)_i/(C_D S)_full)) or "nominal"
    (D0 for every stage) in t_f,i = n_i D_i / v_i;
    initial_drag_area_m2: drag area at line stretch; steady_tolerance: the run stops
    when |v - v_q|/v_t and |cos gamma| are both below it (v_q: the quasi-steady
    velocity, models.drag_area_growth.quasi_steady_velocity); max_descent_time_s [s]:
    the longest run after the last stage has fully opened; history_points: samples
    per integration piece in the histories; max_fill_time_s [s]: the longest stage
    fill time t_f = n D / v accepted (a longer one, from a near-zero speed, is a
    SolverError before anything is integrated); max_rhs_evaluations: the integration
    budget of one run (a run that needs more, a very long stiff stage, is a
    SolverError: every run ends within seconds); steady_band: the descent rate is
    "steady" for altitude_loss_m and time_to_steady_descent_s once within this
    fraction of the local steady descent rate.
    """

    rtol: float = 1e-10
    atol_scale: float = 1e-12
    method: str = "DOP853"
    gravity: float = G0
    ramp_down_fraction: float = 1.0
    stage_diameter: Literal["equivalent", "nominal"] = "equivalent"
    initial_drag_area_m2: float = 0.0
    steady_tolerance: float = 1e-3
    max_descent_time_s: float = 600.0
    history_points: int = 201
    max_fill_time_s: float = 1.0e5
    max_rhs_evaluations: int = 60_000
    steady_band: float = 0.05


@dataclass(frozen=True)
class Stage:
    """One stage: drag_area [m^2] steady value, fill_constant [-], diameter [m] for
    t_f = n D / v, disreef_time [s from line stretch] (None for the full canopy)."""

    drag_area: float
    fill_constant: float
    diameter: float
    disreef_time: float | None = None


@dataclass(frozen=True)
class TrajectoryProblem:
    """The case reduced to SI floats: mass [kg], nominal_diameter [m], full_drag_area
    [m^2], stages, growth_exponent j [-], overinflation C_k [-], relaxation t_k/t_f
    [-] (the overinflation ramp-down time over the stage fill time; None: the
    settings' ramp_down_fraction), velocity [m/s] and
    flight_path_angle_deg [deg below horizontal] at line stretch, density [kg/m^3] at
    line stretch, altitude [m] at line stretch (None: constant density), added_mass
    form; ground_altitude [m above sea level] where the run stops (None: no ground;
    needs an altitude); sources: where each value came from; notes: set-up warnings."""

    mass: float
    nominal_diameter: float
    full_drag_area: float
    stages: tuple[Stage, ...]
    growth_exponent: float
    overinflation: float
    velocity: float
    flight_path_angle_deg: float
    density: float
    relaxation: float | None = None
    altitude: float | None = None
    added_mass: str = "linear"
    ground_altitude: float | None = None
    sources: tuple[tuple[str, str], ...] = ()
    notes: tuple[str, ...] = ()

    @classmethod
    def from_case(
        cls, case: Case, settings: TrajectorySettings | None = None
    ) -> TrajectoryProblem | None:
        """The problem, or None when no drag area or no fill constant is available."""
        return _problem_from_case(case, settings or TrajectorySettings())


# ---------------------------------------------------------------- case -> problem


def _resolve(case: Case, name: str) -> tuple[float | None, str]:
    """(value, source) of a canopy key of the case (filled from the catalogue at the
    input edge where the case names a type: the source then says "catalogue")."""
    value = getattr(case.canopy, name)
    if value is None:
        return None, "missing"
    return float(value), ("catalogue" if name in case.catalogue_supplied else "case")


def _problem_from_case(case: Case, st: TrajectorySettings) -> TrajectoryProblem | None:
    full, full_src = _resolve(case, "drag_area")
    n_full, n_src = _resolve(case, "fill_constant")
    if full is None or n_full is None:
        return None
    sources = [("drag_area", full_src), ("fill_constant", n_src)]
    notes: list[str] = []
    j, j_src = _resolve(case, "growth_exponent")
    if j is None:
        j, j_src = DEFAULT_GROWTH_EXPONENT, "assumed"
        notes.append(f"no growth exponent in the case or the catalogue: j = {j:g} assumed "
                     "(linear drag-area growth, as the seed paper's Eq 19)")
    ck, ck_src = _resolve(case, "overinflation")
    if ck is None:
        ck, ck_src = 1.0, "assumed"
        cx, _ = _resolve(case, "opening_force_coefficient")
        hint = (f"; the opening-force coefficient C_x = {cx:g} is what C_k would be to "
                "match it in the infinite-mass limit") if cx is not None else ""
        notes.append("no overinflation factor in the case or the catalogue: C_k = 1 "
                     f"assumed (the drag area does not overshoot){hint}")
    sources += [("growth_exponent", j_src), ("overinflation", ck_src)]
    relax, relax_src = _resolve(case, "overinflation_relaxation")
    if relax is None:
        relax, relax_src = st.ramp_down_fraction, "assumed"
        if ck > 1.0:
            notes.append(f"no overinflation_relaxation in the case: the drag area relaxes "
                         f"from C_k back to the stage value over t_k = {relax:g} t_f "
                         "(assumed; CPAS fits t_k per test)")
    if ck > 1.0:
        sources.append(("overinflation_relaxation", relax_src))
    d0 = case.canopy.nominal_diameter
    stages = _reefed_stages(case, full, n_full, st, sources, notes)
    stages.append(Stage(full, n_full, d0, None))
    if case.model.fill_constant_convention == "cpas":
        stages = _from_cpas(stages, ck, j, notes)
    dep = case.deployment
    _check_ground(dep.altitude, dep.ground_altitude)
    return TrajectoryProblem(
        mass=case.payload.mass, nominal_diameter=d0, full_drag_area=full,
        stages=tuple(stages), growth_exponent=j, overinflation=ck, velocity=dep.velocity,
        flight_path_angle_deg=dep.flight_path_angle, density=dep.density,
        relaxation=relax, altitude=dep.altitude, added_mass=case.model.added_mass,
        ground_altitude=dep.ground_altitude,
        sources=tuple(sources), notes=tuple(notes),
    )


def _from_cpas(stages: list[Stage], ck: float, j: float, notes: list[str]) -> list[Stage]:
    """The stages with each CPAS fill constant (to 100 % of the stage's drag area) turned
    into parafill's (to the overshoot peak): n C_k^(1/j) from line stretch,
    n ((C_k - s)/(1 - s))^(1/j) from a disreef at s = (C_D S)_before / (C_D S)_stage
    (:func:`parafill.models.drag_area_growth.fill_constant_from_cpas`)."""
    out: list[Stage] = []
    before = 0.0
    for i, stage in enumerate(stages):
        frac = before / stage.drag_area
        if frac >= 1.0:
            raise InputError("model.fill_constant_convention", "cpas",
                             f"stage {i} opens to a drag area no larger than the one before "
                             "it; a CPAS fill constant (to 100 % of the stage) is then not "
                             "defined")
        n = float(dag.fill_constant_from_cpas(stage.fill_constant, ck, j, frac))
        out.append(Stage(stage.drag_area, n, stage.diameter, stage.disreef_time))
        before = stage.drag_area
    notes.append("fill constants are CPAS's (to 100 % of each stage's drag area): converted "
                 f"to parafill's (to the overshoot peak) with C_k = {ck:g}, j = {j:g}: "
                 + ", ".join(f"{a.fill_constant:g} -> {b.fill_constant:.4g}"
                             for a, b in zip(stages, out, strict=True)))
    return out


def _check_ground(altitude: float | None, ground: float | None) -> None:
    """The ground needs a sea-level reference (an altitude) and must lie below it."""
    if ground is None:
        return
    if altitude is None:
        raise InputError("deployment.ground_altitude", ground,
                         "needs deployment.altitude (above sea level); with density_ratio "
                         "the heights are relative to line stretch")
    if ground >= altitude:
        raise InputError("deployment.ground_altitude", ground,
                         f"must be below deployment.altitude = {altitude:g} m (both are "
                         "above sea level)")


def _reefed_stages(
    case: Case, full: float, n_full: float, st: TrajectorySettings,
    sources: list[tuple[str, str]], notes: list[str],
) -> list[Stage]:
    d0 = case.canopy.nominal_diameter
    stages: list[Stage] = []
    for i, rs in enumerate(case.reefing):
        area = rs.drag_area if rs.drag_area is not None else float(rs.ratio or 0.0) * full
        if area >= full:
            raise InputError(f"reefing[{i}].drag_area", area,
                             f"must be smaller than the full drag area {full:g} m^2 "
                             "(the last stage is always the full canopy)")
        if rs.fill_constant is not None:
            n, src = float(rs.fill_constant), "case"
        else:
            n, src = n_full, "canopy.fill_constant"
            notes.append(f"reefing[{i}] has no fill_constant: the full canopy's n = {n:g} "
                         "is used for the reefed stage (fill constants of reefed stages "
                         "generally differ)")
        sources.append((f"reefing[{i}].fill_constant", src))
        diameter = d0 if st.stage_diameter == "nominal" else float(
            dag.equivalent_diameter(d0, area, full))
        if stages and area < stages[-1].drag_area:
            notes.append(f"reefing[{i}]: drag area {area:g} m^2 is smaller than the stage "
                         "before: the canopy shrinks at this disreef")
        stages.append(Stage(area, n, diameter, rs.disreef_time))
    return stages
