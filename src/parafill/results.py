"""Result objects: one shape for every method.

Every field carries its unit in its name or its doc. Each method's result is a frozen
dataclass deriving from :class:`MethodResult`, so it has ``warnings`` (where the case
lies outside what the method assumes) and ``sources`` ((input, where its value came
from) pairs), and a ``to_dict()`` built from its fields: every scalar field (float,
int, str) under its own name, in field order; arrays, tuples and the fields marked
:func:`setting` are left out. A result class may add derived entries
(:meth:`MethodResult._extra`) and may drop ``None`` values (``_drop_none``).
Every scalar field carries its label and unit in its metadata
(:func:`parafill.quantities.of`), read by the tables, the report and the plots
(:mod:`parafill.labels`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from .quantities import (
    ALTITUDE_LOSS,
    DRAG_AREA,
    FILL_CONSTANT,
    FILL_DISTANCE,
    FILL_TIME,
    GROUND_ALTITUDE,
    GROWTH_EXPONENT,
    HORIZONTAL_DISTANCE,
    IN_JSON,
    OPENING_SHOCK_FACTOR,
    PEAK_FORCE,
    PEAK_FORCE_TIME,
    STEADY_DESCENT_RATE,
    TIME_TO_STEADY_DESCENT,
    VELOCITY_AT_FULL_INFLATION,
    Quantity,
    of,
    setting,
)

__all__ = ["IN_JSON", "Quantity", "setting"]  # and the result classes below


def _scalar(value: Any) -> bool:
    return value is None or isinstance(value, bool | int | float | str | np.generic)


def _plain(value: Any) -> Any:
    return value.item() if isinstance(value, np.generic) else value


class ScalarDict:
    """``to_dict()`` from the dataclass fields: the scalars under their own names."""

    #: Leave out the fields whose value is None (rather than writing null).
    _drop_none: ClassVar[bool] = False
    #: Labels and units of the JSON entries that are not fields (added by ``_extra`` or
    #: by the command that prints the result); the fields carry theirs in their metadata
    #: (:mod:`parafill.quantities`).
    extra_quantities: ClassVar[Mapping[str, Quantity]] = {}

    def _extra(self) -> dict[str, Any]:
        """Derived JSON entries, after the fields (none by default)."""
        return {}

    def to_dict(self) -> dict[str, Any]:
        """The scalar outputs under their JSON key names (arrays and settings left out)."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            if not f.metadata.get(IN_JSON, True) or f.name in ("warnings", "sources"):
                continue
            value = getattr(self, f.name)
            if not _scalar(value):
                continue
            if value is None and self._drop_none:
                continue
            out[f.name] = _plain(value)
        out.update(self._extra())
        return out


@dataclass(frozen=True, kw_only=True)
class MethodResult(ScalarDict):
    """What every method's result has besides its own fields.

    warnings: where the case lies outside what the method assumes (one sentence each);
    sources: (input, where its value came from: "case", "catalogue", "reefing[i]",
    "assumed") for the inputs the method took from somewhere other than the case.
    """

    warnings: tuple[str, ...] = ()
    sources: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True)
class MassBalanceResult(MethodResult):
    """The seed paper's mass-balance model solved for one case.

    Scalars: fill_time_s [s], fill_distance_m [m] (integral of v dt over the fill),
    velocity_at_full_inflation_m_s [m/s], peak_force_N [N] (the model's drag,
    (rho/2)(C_D S)max T v^2), peak_force_time_s [s] from line stretch,
    opening_shock_factor [-] (peak force over (rho/2) v_L^2 (C_D S)max),
    full_volume_m3 [m^3] (V_max used), effective_fill_constant [-]: the fill constant
    n_eff = t_f v_L / D0 that Knacke's t_f = n D0/v_L would need to give this fill time.

    Histories (numpy arrays on one grid from line stretch to full inflation):
    time_s [s], velocity_m_s [m/s], volume_m3 [m^3], projected_diameter_m [m],
    inlet_diameter_m [m], force_N [N].
    """

    fill_time_s: float = field(metadata=of(FILL_TIME))
    fill_distance_m: float = field(metadata=of(FILL_DISTANCE))
    velocity_at_full_inflation_m_s: float = field(metadata=of(VELOCITY_AT_FULL_INFLATION))
    peak_force_N: float = field(metadata=of(PEAK_FORCE))
    peak_force_time_s: float = field(metadata=of(PEAK_FORCE_TIME))
    opening_shock_factor: float = field(metadata=of(OPENING_SHOCK_FACTOR))
    full_volume_m3: float = field(metadata=of(Quantity(
        "full volume V_max", "m^3", "Full canopy volume V_max [m^3]")))
    effective_fill_constant: float = field(metadata=of(Quantity(
        "effective fill constant t_f v_L/D0", "-", "Effective fill constant t_f v_L / D0 [-]")))
    time_s: NDArray[np.float64] = field(repr=False)
    velocity_m_s: NDArray[np.float64] = field(repr=False)
    volume_m3: NDArray[np.float64] = field(repr=False)
    projected_diameter_m: NDArray[np.float64] = field(repr=False)
    inlet_diameter_m: NDArray[np.float64] = field(repr=False)
    force_N: NDArray[np.float64] = field(repr=False)
    #: ``parafill predict --paper-steps`` adds the fill time of the paper's own search.
    extra_quantities: ClassVar[Mapping[str, Quantity]] = {
        "paper_steps_fill_time_s": Quantity("t_f by the paper's 0.01 s search", "s")}
    #: "root" or "paper-steps": how t_f was found.
    fill_time_search: str = setting("root")
    #: "linear", "full" or "none".
    added_mass: str = setting("linear")
    #: Number of trial fill times integrated.
    trials: int = setting(0)


@dataclass(frozen=True)
class ThreeStageResult(MethodResult):
    """Paper Eqs 23-24: initial_stage_s [s], final_stage_s [s], fill_time_s [s] (their sum)."""

    initial_stage_s: float = field(metadata=of(Quantity(
        "initial stage t_m1 (Eq 23)", "s", "Initial stage t_m1 [s]")))
    final_stage_s: float = field(metadata=of(Quantity(
        "final stage t_m3 (Eq 24)", "s", "Final stage t_m3 [s]")))
    fill_time_s: float = field(init=False, metadata=of(FILL_TIME))

    def __post_init__(self) -> None:
        object.__setattr__(self, "fill_time_s", self.initial_stage_s + self.final_stage_s)


@dataclass(frozen=True)
class EmpiricalResult(MethodResult):
    """Paper Eq 22: fill_time_s [s] from the geometric porosity."""

    fill_time_s: float = field(metadata=of(FILL_TIME))


@dataclass(frozen=True)
class KnackeResult(MethodResult):
    """Knacke's fill-constant method (NWC TP 6575, printed pp. 5-43/5-44), infinite mass.

    fill_time_s [s]: t_f = n D0 / v_L (or the low-speed form, see fill_time_form);
    fill_distance_m [m]: v_L t_f (= n D0 for the linear form; the speed is taken as
    constant, the infinite-mass assumption); peak_force_N [N]: C_x q_L (C_D S), Knacke's
    infinite-mass opening force (None, and left out of to_dict, when C_x or the drag
    area is unknown); peak_force_time_s [s]: t_f (None likewise): at infinite mass
    the speed does not fall, so the force peaks with the drag area, at the first full
    inflation that ends Knacke's fill time (his definition of t_f, p. 5-43);
    opening_shock_factor [-]: C_x (None likewise); fill_constant [-]: the n used;
    fill_time_form: "linear" (t_f = n D0/v) or "low-speed" (t_f = n D0/v^0.85 in ft, ft/s).
    """

    _drop_none: ClassVar[bool] = True

    fill_time_s: float = field(metadata=of(FILL_TIME))
    fill_distance_m: float = field(metadata=of(FILL_DISTANCE))
    peak_force_N: float | None = field(metadata=of(PEAK_FORCE))
    peak_force_time_s: float | None = field(metadata=of(PEAK_FORCE_TIME))
    opening_shock_factor: float | None = field(metadata=of(OPENING_SHOCK_FACTOR))
    fill_constant: float = field(metadata=of(FILL_CONSTANT))
    fill_time_form: str = field(default="linear", metadata=of(Quantity("fill-time form", "")))


@dataclass(frozen=True)
class PflanzResult(MethodResult):
    """Pflanz's opening force (Knacke NWC TP 6575, Pflanz method, Fig 5-51), no gravity.

    fill_time_s [s] t_f used; fill_distance_m [m]: integral of v dt over the fill with
    the closed-form v(t); peak_force_N [N] = (C_D S) q_L C_x X1; peak_force_time_s [s]
    = tau* t_f; opening_shock_factor [-] = C_x X1; ballistic_parameter [-]
    A = 2m/((C_D S) rho v_L t_f); reduction_factor_x1 [-] X1; growth_exponent [-] j;
    fill_time_source: "knacke", "mass_balance" or "given".

    Histories over the fill (closed form, force including C_x): time_s [s],
    velocity_m_s [m/s], force_N [N].
    """

    fill_time_s: float = field(metadata=of(FILL_TIME))
    fill_distance_m: float = field(metadata=of(FILL_DISTANCE))
    peak_force_N: float = field(metadata=of(PEAK_FORCE))
    peak_force_time_s: float = field(metadata=of(PEAK_FORCE_TIME))
    opening_shock_factor: float = field(metadata=of(OPENING_SHOCK_FACTOR))
    ballistic_parameter: float = field(metadata=of(Quantity(
        "ballistic parameter A", "-", "Ballistic parameter A [-]")))
    reduction_factor_x1: float = field(metadata=of(Quantity(
        "force-reduction factor X1", "-", "Force-reduction factor X1 [-]")))
    growth_exponent: float = field(metadata=of(GROWTH_EXPONENT))
    fill_time_source: str = field(metadata=of(Quantity("fill time taken from", "")))
    time_s: NDArray[np.float64] = field(repr=False)
    velocity_m_s: NDArray[np.float64] = field(repr=False)
    force_N: NDArray[np.float64] = field(repr=False)


@dataclass(frozen=True)
class ReefStageResult(ScalarDict):
    """One stage of the drag area growth model (a reefed stage or the full canopy).

    drag_area_m2 [m^2] steady (C_D S)_i; fill_constant [-] n_i used; diameter_m [m]
    in t_f = n D / v; start_time_s [s] from line stretch (0, or the disreef of the
    stage before); start_velocity_m_s [m/s]; fill_time_s [s] t_f,i counted from the
    stage's start; peak_force_N [N] and peak_force_time_s [s from line stretch]: the
    largest drag force while this stage was the active one; disreef_time_s [s from
    line stretch], None for the last (full) stage.
    """

    drag_area_m2: float = field(metadata=of(DRAG_AREA))
    fill_constant: float = field(metadata=of(FILL_CONSTANT))
    diameter_m: float = field(metadata={IN_JSON: False})
    start_time_s: float = field(metadata=of(Quantity("start", "s", short="start")))
    start_velocity_m_s: float = field(metadata=of(Quantity(
        "speed at start", "m/s", short="v start")))
    fill_time_s: float = field(metadata=of(FILL_TIME))
    peak_force_N: float = field(metadata=of(PEAK_FORCE))
    peak_force_time_s: float = field(metadata=of(PEAK_FORCE_TIME))
    disreef_time_s: float | None = field(default=None, metadata=of(Quantity(
        "disreef time", "s", short="disreef")))


@dataclass(frozen=True)
class DragAreaGrowthResult(MethodResult):
    """The drag-area growth model (CPAS form) on a 2-D trajectory, line stretch to descent.

    Scalars: fill_time_s [s] from line stretch to the end of the last (full) stage's
    fill (t_s,last + t_f,last; t_f for an unreefed canopy); fill_distance_m [m] path
    length over the same time; velocity_at_full_inflation_m_s [m/s] at that time (these
    three are None when the ground came first); opening_end_time_s [s] the end of the
    opening, full inflation plus the overinflation ramp-down t_k (None likewise);
    peak_force_N [N] largest drag force from line stretch to the end of the opening, at
    peak_force_time_s [s]; opening_shock_factor [-] peak force / (q_L (C_D S)_full), q_L
    at line stretch; max_force_after_opening_N [N] and max_force_after_opening_time_s
    [s]: the largest force after the opening when it exceeds the opening peak (the
    payload speeds up under gravity), else None;
    steady_descent_rate_m_s [m/s] sqrt(2 m g/(rho (C_D S)_full)) at the end altitude;
    altitude_loss_m [m] and time_to_steady_descent_s [s]: height lost and time from line
    stretch until the descent rate is first within 5 % of the local steady descent
    rate after the fill (None when not reached in the run);
    end_velocity_m_s [m/s], end_time_s [s], end_altitude_m [m]: where the run stopped;
    steady: True when it stopped because steady descent was reached;
    ground_altitude_m [m above sea level] the case's ground (None: none);
    stopped_at_ground: the run ended at the ground; ground_before_opening: it did so
    before the opening had finished.

    Histories (numpy arrays on one grid, line stretch to the end): time_s [s],
    velocity_m_s [m/s], flight_path_angle_deg [deg below horizontal], altitude_m [m]
    (geometric above sea level when the case gives an altitude, else relative to line
    stretch: see altitude_reference), horizontal_distance_m [m], force_N [N] drag force,
    drag_area_m2 [m^2].
    """

    fill_time_s: float | None = field(metadata=of(FILL_TIME))
    fill_distance_m: float | None = field(metadata=of(FILL_DISTANCE))
    velocity_at_full_inflation_m_s: float | None = field(metadata=of(VELOCITY_AT_FULL_INFLATION))
    peak_force_N: float = field(metadata=of(PEAK_FORCE))
    peak_force_time_s: float = field(metadata=of(PEAK_FORCE_TIME))
    opening_shock_factor: float = field(metadata=of(OPENING_SHOCK_FACTOR))
    steady_descent_rate_m_s: float = field(metadata=of(STEADY_DESCENT_RATE))
    end_velocity_m_s: float = field(metadata=of(Quantity(
        "velocity at the end of the run", "m/s", "Velocity at the end of the run [m/s]")))
    end_time_s: float = field(metadata=of(Quantity("end of the run", "s")))
    end_altitude_m: float = field(metadata={IN_JSON: False})
    steady: bool = field(metadata={IN_JSON: False})
    time_s: NDArray[np.float64] = field(repr=False)
    velocity_m_s: NDArray[np.float64] = field(repr=False)
    flight_path_angle_deg: NDArray[np.float64] = field(repr=False)
    altitude_m: NDArray[np.float64] = field(repr=False)
    horizontal_distance_m: NDArray[np.float64] = field(repr=False)
    force_N: NDArray[np.float64] = field(repr=False)
    drag_area_m2: NDArray[np.float64] = field(repr=False)
    #: Every stage, the last being the full canopy (one entry when not reefed).
    stages: tuple[ReefStageResult, ...] = ()
    #: None values (no fill, no steady descent reached, ...) are left out of to_dict().
    _drop_none: ClassVar[bool] = True
    growth_exponent: float = setting(1.0)
    overinflation: float = setting(1.0)
    added_mass: str = setting("linear")
    #: "geometric" (US Standard Atmosphere 1976) or "line stretch" (constant density).
    altitude_reference: str = setting("geometric")
    opening_end_time_s: float | None = field(default=None, metadata=of(Quantity(
        "end of the opening (fill + overinflation)", "s")))
    max_force_after_opening_N: float | None = field(default=None, metadata=of(Quantity(
        "largest force after the opening", "N")))
    max_force_after_opening_time_s: float | None = field(default=None, metadata=of(Quantity(
        "time of the largest force after the opening", "s")))
    altitude_loss_m: float | None = field(default=None, metadata=of(ALTITUDE_LOSS))
    time_to_steady_descent_s: float | None = field(
        default=None, metadata=of(TIME_TO_STEADY_DESCENT))
    ground_altitude_m: float | None = setting(None, GROUND_ALTITUDE)
    stopped_at_ground: bool = setting(False, Quantity("run stopped at the ground", ""))
    ground_before_opening: bool = setting(False, Quantity(
        "ground reached before the opening ended", ""))

    def _extra(self) -> dict[str, Any]:
        """The ground flags when the case has a ground; ``stages`` (one object per
        stage) when the canopy is reefed."""
        out: dict[str, Any] = {}
        if self.ground_altitude_m is not None:
            out["stopped_at_ground"] = self.stopped_at_ground
            out["ground_before_opening"] = self.ground_before_opening
        if len(self.stages) > 1:
            out["stages"] = [s.to_dict() for s in self.stages]
        return out


@dataclass(frozen=True)
class TwoBodyResult(MethodResult):
    """The two-body method: body and canopy joined by an elastic riser, line stretch
    through the opening (docs/two-body.md).

    Scalars: snatch_force_N [N] the largest riser tension in the snatch window, the
    first half-period pi sqrt(m_eff/k) of the riser after line stretch, at
    snatch_time_s [s]; opening_force_N [N] the largest tension from the end of that
    window to the end of the opening (full inflation plus the overinflation
    ramp-down), at opening_time_s [s] (both None when the window is empty: the riser
    is so soft that snatch and opening are one hump); peak_force_N [N] the largest
    tension of the run, at peak_force_time_s [s]; max_strain [-] the riser's largest
    extension over its length; elongation_at_break [-] of the riser material (None:
    not known for a riser given by its stiffness or rated load);
    passes_elongation_at_break: max_strain below it (None when unknown);
    fill_time_s [s] from line stretch to full inflation (None when the ground came
    first); riser_stiffness_N [N] EA and riser_length_m [m] used; canopy_mass_kg [kg]
    used (given or estimated, see sources); damping_ratio [-] used.

    Histories (numpy arrays on one grid from line stretch): time_s [s], velocity_m_s
    [m/s] the body's speed, canopy_velocity_m_s [m/s], force_N [N] the riser tension,
    body_acceleration_m_s2 [m/s^2] the body's sensed acceleration |T e - D_b|/m_b
    (what an accelerometer on it reads: gravity excluded), drag_area_m2 [m^2] the
    canopy's.
    """

    _drop_none: ClassVar[bool] = True

    snatch_force_N: float = field(metadata=of(Quantity(
        "snatch force (riser, first half-period)", "N")))
    snatch_time_s: float | None = field(metadata=of(Quantity("time of the snatch force",
                                                             "s")))
    opening_force_N: float | None = field(metadata=of(Quantity("opening force (riser)", "N")))
    opening_time_s: float | None = field(metadata=of(Quantity("time of the opening force", "s")))
    peak_force_N: float = field(metadata=of(PEAK_FORCE))
    peak_force_time_s: float = field(metadata=of(PEAK_FORCE_TIME))
    max_strain: float = field(metadata=of(Quantity("largest riser strain", "-")))
    elongation_at_break: float | None = field(metadata=of(Quantity(
        "riser elongation at break", "-")))
    passes_elongation_at_break: bool | None = field(metadata=of(Quantity(
        "strain below the elongation at break", "")))
    fill_time_s: float | None = field(metadata=of(FILL_TIME))
    riser_stiffness_N: float = field(metadata=of(Quantity("riser stiffness EA", "N")))
    riser_length_m: float = field(metadata=of(Quantity("riser length", "m")))
    canopy_mass_kg: float = field(metadata=of(Quantity("canopy mass", "kg")))
    damping_ratio: float = field(metadata=of(Quantity("riser damping ratio", "-")))
    time_s: NDArray[np.float64] = field(repr=False)
    velocity_m_s: NDArray[np.float64] = field(repr=False)
    canopy_velocity_m_s: NDArray[np.float64] = field(repr=False)
    force_N: NDArray[np.float64] = field(repr=False)
    body_acceleration_m_s2: NDArray[np.float64] = field(repr=False)
    drag_area_m2: NDArray[np.float64] = field(repr=False)
    #: "drag_area_growth" or "mass_balance": what drove the canopy's drag area.
    inflation: str = setting("drag_area_growth")
    added_mass: str = setting("linear")
    #: The body's path (histories on the same grid): altitude [m] (above sea level, or
    #: from 0 for a case given by its density ratio), horizontal distance [m] from line
    #: stretch, flight-path angle [deg below horizontal]; the descent after the fill
    #: starts from their last values (parafill.height).
    altitude_m: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0), repr=False)
    horizontal_distance_m: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0),
                                                       repr=False)
    flight_path_angle_deg: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0),
                                                       repr=False)

    @property
    def end_time_s(self) -> float:
        """[s] the end of the run (the last history sample)."""
        return float(self.time_s[-1])

    @property
    def end_velocity_m_s(self) -> float:
        """[m/s] the body's speed at the end of the run."""
        return float(self.velocity_m_s[-1])


@dataclass(frozen=True)
class ReleaseResult(ScalarDict):
    """The phase from release to line stretch: the body flying freely with its own drag
    area while the canopy deploys (docs/descent.md).

    deployment_method: "static_line", "mortar", "pilot_chute" or "drag_drop";
    time_to_line_stretch_s [s] from release; height_lost_m [m] and
    horizontal_distance_m [m] over the phase; line_stretch_velocity_m_s [m/s] and
    line_stretch_flight_path_angle_deg [deg below horizontal]: the body's state at line
    stretch, which every method starts from; line_stretch_altitude_m [m above sea
    level] (None when the case gives a density ratio, not an altitude);
    release_velocity_m_s [m/s], release_flight_path_angle_deg [deg] as given.
    """

    _drop_none: ClassVar[bool] = True

    deployment_method: str = field(metadata=of(Quantity("deployment method", "")))
    time_to_line_stretch_s: float = field(metadata=of(Quantity(
        "time from release to line stretch", "s")))
    height_lost_m: float = field(metadata=of(Quantity("height lost before line stretch", "m")))
    horizontal_distance_m: float = field(metadata=of(HORIZONTAL_DISTANCE))
    line_stretch_velocity_m_s: float = field(metadata=of(Quantity(
        "velocity at line stretch", "m/s")))
    line_stretch_flight_path_angle_deg: float = field(metadata=of(Quantity(
        "flight-path angle at line stretch", "deg")))
    release_velocity_m_s: float = field(metadata=of(Quantity("velocity at release", "m/s")))
    release_flight_path_angle_deg: float = field(metadata=of(Quantity(
        "flight-path angle at release", "deg")))
    line_stretch_altitude_m: float | None = field(default=None, metadata=of(Quantity(
        "altitude at line stretch", "m")))


@dataclass(frozen=True)
class DescentResult(ScalarDict):
    """Height lost and landing, for a method that ends its fill with a state the descent
    integration can start from (docs/descent.md).

    altitude_loss_m [m] and time_to_steady_descent_s [s]: from line stretch until the
    descent rate is first within 5 % of the local steady descent rate (a trajectory
    method's own values when it gives them); steady_descent_rate_m_s [m/s] there (or
    at the end); with a ground (deployment.ground_altitude): time_to_ground_s [s from
    line stretch], landing_speed_m_s [m/s] over the ground, landing_descent_rate_m_s
    [m/s], landing_kinetic_energy_J [J] = m v^2 / 2 with the landing speed; drift_m
    [m]: the horizontal distance from line stretch to the ground (to steady descent
    without a ground); landing_x_m, landing_y_m [m]: the landing point from line
    stretch, along and across its flight direction (with a ground); fill_path:
    "straight" (the fill distance along the straight line-stretch flight path) or
    "trajectory" (the method's own trajectory).
    """

    _drop_none: ClassVar[bool] = True

    altitude_loss_m: float | None = field(metadata=of(ALTITUDE_LOSS))
    time_to_steady_descent_s: float | None = field(metadata=of(TIME_TO_STEADY_DESCENT))
    steady_descent_rate_m_s: float = field(metadata=of(STEADY_DESCENT_RATE))
    time_to_ground_s: float | None = field(default=None, metadata=of(Quantity(
        "time to the ground", "s", short="to ground")))
    landing_speed_m_s: float | None = field(default=None, metadata=of(Quantity(
        "landing speed (over the ground)", "m/s", short="speed")))
    landing_descent_rate_m_s: float | None = field(default=None, metadata=of(Quantity(
        "descent rate at landing", "m/s")))
    landing_kinetic_energy_J: float | None = field(default=None, metadata=of(Quantity(
        "kinetic energy at landing", "J", short="energy")))
    drift_m: float | None = field(default=None, metadata=of(Quantity("horizontal drift", "m",
                                                                  short="drift")))
    #: The landing point [m] from line stretch: x along its flight direction, y across
    #: (anticlockwise seen from above); with a ground only.
    landing_x_m: float | None = field(default=None, metadata=of(Quantity(
        "landing point along the flight direction", "m", short="x")))
    landing_y_m: float | None = field(default=None, metadata=of(Quantity(
        "landing point across the flight direction", "m", short="y")))
    fill_path: str = field(default="straight", metadata=of(Quantity("fill taken along", "")))
