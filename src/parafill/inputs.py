"""Validated inputs, SI only: :class:`Canopy`, :class:`Payload`, :class:`Deployment`,
:class:`ModelOptions`, :class:`ThreeStage`, :class:`Wind`, :class:`ReefingStage`,
:class:`Riser`, :class:`Design`, :class:`Case`.

Every class is frozen. Construction with a bad value raises
:class:`parafill.errors.InputError` naming the field (dotted, as in the case
file), the value and the valid range. Units are not handled here: every number
is already SI (m, m^2, m^3, kg, m/s, s, degrees for angles). ``parafill.io``
parses unit strings at the edge.
"""

from __future__ import annotations

import difflib
import math
import numbers
import unicodedata
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_serializer,
    model_validator,
)

from .constants import RHO0
from .errors import InputError
from .fields import FIELDS, LANDING_UNCERTAIN
from .filled import CatalogueValues

AddedMass = Literal["linear", "full", "none"]
#: What drives the two-body method's canopy drag area: the drag-area-growth law, or the
#: seed model's projected-diameter history.
TwoBodyInflation = Literal["drag_area_growth", "mass_balance"]
DeploymentMethod = Literal["static_line", "mortar", "pilot_chute", "drag_drop"]
FillTimeSearch = Literal["root", "paper-steps"]

_CONFIG = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False, strict=False)

#: The most reefed stages a case may have (the full canopy follows the last).
MAX_REEFING_STAGES = 10
#: The longest case name [characters].
MAX_NAME_LENGTH = 200
#: Smallest canopy diameter and suspension-line length [m]: 1 cm, thirty times below the
#: smallest canopy in the OpenRocket examples (a 12 in = 0.3048 m drogue, docs/openrocket.md).
#: Below it nothing flies, and the solvers' steps and tolerances, which scale with D0,
#: reach the edge of floating point (D0 = L_s = 5e-324 m ran past 90 s).
SMALLEST_LENGTH_M = 0.01
#: Smallest drag area [m^2]: C_D = 1.3 on a 1 cm disc; a subnormal one gave fill times
#: of 1e-163 s and overflowing descent rates.
SMALLEST_DRAG_AREA_M2 = 1e-4
#: Smallest full volume [m^3]: a 1 cm cube, about the hemisphere of a 1.6 cm canopy.
SMALLEST_VOLUME_M3 = 1e-6
#: Smallest suspended mass [kg]: 1 g (a subnormal mass overflowed the descent rate).
SMALLEST_MASS_KG = 1e-3
#: Bounds of a user-given Pflanz fill time [s].
PFLANZ_FILL_TIME_RANGE = (1e-3, 1e3)

#: Distributions of ``[uncertainty]`` and the parameters each takes (all numbers, SI).
DISTRIBUTIONS: dict[str, tuple[str, ...]] = {
    "normal": ("mean", "std"),
    "uniform": ("low", "high"),
    "lognormal": ("median", "sigma"),
    "triangular": ("low", "mode", "high"),
}


def _real(value: Any) -> Any:
    """A real number as given; booleans, text, dates and other objects are refused
    (pydantic would read True as 1.0 and "90_72" as 9072.0)."""
    if value is None:
        return value
    if isinstance(value, bool) or type(value).__name__ == "bool_" \
            or not isinstance(value, numbers.Real):
        kind = type(value).__name__
        raise ValueError(f"must be a number in SI units, not {_a(kind)}"
                         + (" (unit strings are read by parafill.io.read_case)"
                            if isinstance(value, str) else ""))
    try:
        return float(value)
    except OverflowError:
        raise ValueError("is too large (it overflows a 64-bit float)") from None


def _a(noun: str) -> str:
    return ("an " if noun[:1].lower() in "aeiou" else "a ") + noun


#: A float field that takes real numbers only.
Real = Annotated[float, BeforeValidator(_real)]
#: An optional float field that takes real numbers only.
OptReal = Annotated[float | None, BeforeValidator(_real)]


def nearest(name: str, valid: Any) -> str:
    """"; did you mean X?" for the valid name nearest to ``name``, or ""."""
    close = difflib.get_close_matches(str(name), [str(v) for v in valid], n=1, cutoff=0.6)
    return f"; did you mean {close[0]}?" if close else ""


def check_text(field: str, value: Any, limit: int = MAX_NAME_LENGTH) -> str:
    """``value`` as text without control characters, at most ``limit`` characters."""
    if not isinstance(value, str):
        raise InputError(field, value, f"must be text, not {_a(type(value).__name__)}")
    bad = next((c for c in value if unicodedata.category(c) in ("Cc", "Cf", "Cs")), None)
    if bad is not None:
        raise InputError(field, value, f"contains the control character U+{ord(bad):04X}; "
                         "use printable text")
    if len(value) > limit:
        raise InputError(field, value[:40] + "...", f"is longer than {limit} characters")
    return value


def _input_error(exc: ValidationError, prefix: str, model: type[BaseModel] | None = None
                 ) -> InputError:
    """The first pydantic error as an :class:`InputError` with a dotted field name."""
    errors = exc.errors(include_url=False)
    err = next((e for e in errors if e.get("type") == "extra_forbidden"), errors[0])
    inner = (err.get("ctx") or {}).get("error")
    if isinstance(inner, InputError):
        return inner
    loc = "".join(f"[{p}]" if isinstance(p, int) else f".{p}"
                  for p in err.get("loc", ())).lstrip(".")
    field = f"{prefix}.{loc}" if prefix and loc else (prefix or loc)
    msg = str(err.get("msg", "invalid")).removeprefix("Value error, ")
    if err.get("type") == "extra_forbidden":
        owner = _owner(model, err.get("loc", ()))
        hint = nearest(str(err.get("loc", ("",))[-1]), owner.model_fields) if owner else ""
        msg = "unknown key" + (hint or " (check its spelling against the documented keys)")
    elif err.get("type") == "missing":
        msg = "required key is missing"
    value = err.get("input", None) if err.get("type") != "missing" else None
    parts = err.get("loc", ())
    if model is not None and len(parts) == 1 and str(parts[0]) in model.model_fields:
        note = model.model_fields[str(parts[0])].description
        if note and err.get("type") != "extra_forbidden":
            msg = f"{msg} ({note})"
    return InputError(field, value, msg)


def _owner(model: type[BaseModel] | None, loc: tuple[Any, ...]) -> type[BaseModel] | None:
    """The model class that holds the key at ``loc`` (for its valid key names)."""
    for part in loc[:-1]:
        if model is None or isinstance(part, int):
            continue
        info = model.model_fields.get(str(part))
        ann = getattr(info, "annotation", None)
        args = getattr(ann, "__args__", ())
        model = next((a for a in (ann, *args) if isinstance(a, type)
                      and issubclass(a, BaseModel)), None)
    return model


class _Frozen(BaseModel):
    model_config = _CONFIG

    def __init__(self, *args: Any, **data: Any) -> None:
        if args:
            raise InputError(type(self).__name__, args[0] if len(args) == 1 else args,
                             "takes keyword arguments only, e.g. "
                             f"{type(self).__name__}(**{{...}}) or parafill.io.case_from_dict")
        try:
            super().__init__(**data)
        except ValidationError as exc:
            raise _input_error(exc, type(self)._field_prefix(), type(self)) from None

    @classmethod
    def _field_prefix(cls) -> str:
        return ""


class Canopy(_Frozen):
    """The canopy, SI.

    nominal_diameter [m] D0; suspension_line_length [m] L_s; drag_area [m^2]
    (C_D S)max at full inflation, or instead drag_coefficient [-] C_D0 on the nominal
    area S0 = pi D0^2/4 (then drag_area = C_D0 S0, recomputed when D0 changes, and
    not written back out); effective_porosity [-] C (0 <= C < 0.5);
    full_volume [m^3] V_max (default: hemisphere of diameter 2 D0/pi);
    geometric_porosity [%] lambda_g (for paper Eq 22); type: a catalogue key;
    fill_constant [-] n; opening_force_coefficient [-] C_x; growth_exponent [-] j;
    overinflation [-] C_k >= 1; overinflation_relaxation [-] t_k/t_f, the time the
    drag area takes to relax from C_k back to the stage value, as a multiple of the
    stage's fill time (0: at once; default 1, an assumption, docs/drag-area-growth.md);
    mass [kg] the canopy with its lines and bag (a part of payload.mass; the two-body
    method's upper body).
    """

    nominal_diameter: Real = Field(ge=SMALLEST_LENGTH_M, le=1000)
    suspension_line_length: OptReal = Field(default=None, ge=SMALLEST_LENGTH_M, le=5000)
    drag_area: OptReal = Field(default=None, ge=SMALLEST_DRAG_AREA_M2, le=1e6)
    drag_coefficient: OptReal = Field(
        default=None, gt=0, le=3,
        description="C_D0 on S0 = pi D0^2/4; published canopy values lie between "
        "about 0.3 and 2.5")
    effective_porosity: OptReal = Field(default=None, ge=0, lt=0.5)
    full_volume: OptReal = Field(default=None, ge=SMALLEST_VOLUME_M3, le=1e9)
    geometric_porosity: OptReal = Field(default=None, gt=0, le=100)
    type: str | None = None
    fill_constant: OptReal = Field(default=None, gt=0, le=1000)
    opening_force_coefficient: OptReal = Field(default=None, gt=0, le=10)
    growth_exponent: OptReal = Field(default=None, gt=0, le=20)
    overinflation: OptReal = Field(default=None, ge=1, le=5)
    overinflation_relaxation: OptReal = Field(default=None, ge=0, le=100)
    mass: OptReal = Field(
        default=None, gt=0, le=1e5,
        description="kg: the canopy, its lines and bag (part of payload.mass); default: "
        "estimated from the cloth area by the two-body method")

    @classmethod
    def _field_prefix(cls) -> str:
        return "canopy"

    @field_validator("type", mode="before")
    @classmethod
    def _type_text(cls, value: Any) -> Any:
        return value if value is None else check_text("canopy.type", value, 64)

    @model_validator(mode="after")
    def _drag_from_coefficient(self) -> Canopy:
        if self.drag_coefficient is None:
            return self
        area = self.drag_coefficient * math.pi / 4.0 * self.nominal_diameter**2
        if self.drag_area is not None and self.drag_area != area:  # (equal: derived here)
            raise InputError("canopy.drag_coefficient", self.drag_coefficient,
                             "give canopy.drag_area or canopy.drag_coefficient, not both "
                             f"(drag_area = {self.drag_area!r} was also given)")
        object.__setattr__(self, "drag_area", area)
        return self

    @model_serializer(mode="wrap")
    def _dump(self, handler: Any) -> dict[str, Any]:
        data: dict[str, Any] = handler(self)
        if self.drag_coefficient is not None:  # drag_area is derived: not an input
            data.pop("drag_area", None)
        return data

    def require(self, name: str, model: str) -> float:
        """The value of ``name``, or an InputError saying ``model`` needs it."""
        value = getattr(self, name)
        if value is None:
            raise InputError(
                f"canopy.{name}", None, f"required key is missing (the {model} needs it)"
            )
        return float(value)


class Payload(_Frozen):
    """mass [kg]: the whole suspended system (payload plus parachute);
    drag_area [m^2]: the body's own drag area below the canopy (default 0)."""

    mass: Real = Field(ge=SMALLEST_MASS_KG, le=1e6)
    drag_area: Real = Field(default=0.0, ge=0, le=1e6)

    @classmethod
    def _field_prefix(cls) -> str:
        return "payload"


class Deployment(_Frozen):
    """Conditions at line stretch.

    velocity [m/s] v_L; exactly one of density_ratio [-] sigma = rho/rho0
    (0 < sigma <= 1.5) or altitude [m] (geometric, above sea level; US Standard
    Atmosphere 1976); flight_path_angle [deg] below horizontal (90 = straight down,
    the default); ground_altitude [m] the terrain's elevation above sea level, where
    a trajectory stops (None: no ground, as before); snatch_velocity [m/s] the speed
    of the body relative to the canopy pack when the riser comes taut (default 0: the
    canopy arrives at line stretch with the body's speed).


    A case may start at release instead (docs/descent.md): deployment_method
    ("static_line", "mortar", "pilot_chute" or "drag_drop") with release_velocity
    [m/s], release_flight_path_angle [deg below horizontal, default 0] and the
    method's parameters: line_stretch_length [m] (static_line, mortar, pilot_chute),
    ejection_velocity [m/s] (mortar), pilot_chute_drag_area [m^2] and pack_mass [kg]
    (pilot_chute), line_stretch_time [s] (drag_drop). The altitude or density ratio is
    then the release's. :class:`Case` flies the body to line stretch
    (:mod:`parafill.solve.release`) and sets velocity, flight_path_angle and altitude
    to their values there, which every method starts from; written back out, the case
    holds its release inputs again (release_altitude is that derived bookkeeping).
    """

    velocity: Real = Field(gt=0, le=1000)
    density_ratio: OptReal = Field(default=None, gt=0, le=1.5)
    altitude: OptReal = Field(
        default=None, ge=-5004, le=81020,
        description="metres; the US Standard Atmosphere 1976 covers -5004 m to 81020 m "
        "geometric altitude",
    )
    flight_path_angle: Real = Field(default=90.0, ge=-90, le=90)
    ground_altitude: OptReal = Field(
        default=None, ge=-5004, le=81020,
        description="metres above sea level (the terrain's elevation); needs "
        "deployment.altitude, and must be below it",
    )
    snatch_velocity: Real = Field(default=0.0, ge=0, le=1000)

    deployment_method: DeploymentMethod | None = None
    release_velocity: OptReal = Field(default=None, gt=0, le=1000)
    release_flight_path_angle: OptReal = Field(default=None, ge=-90, le=90)
    line_stretch_length: OptReal = Field(default=None, gt=0, le=1e4)
    line_stretch_time: OptReal = Field(default=None, gt=0, le=1e3)
    pilot_chute_drag_area: OptReal = Field(default=None, gt=0, le=1e4)
    pack_mass: OptReal = Field(default=None, gt=0, le=1e5)
    ejection_velocity: OptReal = Field(default=None, gt=0, le=1000)
    release_altitude: OptReal = Field(default=None, ge=-5004, le=81020)

    @classmethod
    def _field_prefix(cls) -> str:
        return "deployment"

    @property
    def starts_at_release(self) -> bool:
        """True when the case starts at release (a deployment_method is given)."""
        return self.deployment_method is not None

    @model_serializer(mode="wrap")
    def _dump(self, handler: Any) -> dict[str, Any]:
        data: dict[str, Any] = handler(self)
        if self.deployment_method is not None:  # the line-stretch state is derived
            data.pop("velocity", None)
            data.pop("flight_path_angle", None)
            if self.release_altitude is not None:
                data["altitude"] = self.release_altitude
        data.pop("release_altitude", None)
        return data

    @model_validator(mode="after")
    def _one_density(self) -> Deployment:
        if self.density_ratio is not None and self.altitude is not None:
            raise InputError(
                "deployment.altitude",
                self.altitude,
                "give either density_ratio or altitude, not both "
                f"(density_ratio = {self.density_ratio!r} was also given)",
            )
        if self.density_ratio is None and self.altitude is None:
            raise InputError(
                "deployment.density_ratio",
                None,
                "give density_ratio or altitude (neither was given)",
            )
        return self

    @property
    def sigma(self) -> float:
        """Density ratio rho/rho0 [-]."""
        if self.density_ratio is not None:
            return float(self.density_ratio)
        from .atmosphere import density_ratio

        assert self.altitude is not None
        return density_ratio(float(self.altitude))

    @property
    def density(self) -> float:
        """Air density at deployment [kg/m^3] = sigma * 1.225."""
        return self.sigma * RHO0


class ModelOptions(_Frozen):
    """added_mass: 'linear' (paper Eq 20, default), 'full' (Eqs 17-18) or 'none';
    fill_time_search: 'root' (bracketing root finder, default) or 'paper-steps';
    pflanz_fill_time: 'knacke' (default), 'mass_balance' or a time [s];
    inflow_coefficient [-] k: the seed model's mean inlet velocity over the system
    velocity (1.0 = the paper, the default; a calibration factor the paper does not
    have, docs/seed-model.md); two_body_inflation: what drives the two-body method's
    canopy drag area, 'drag_area_growth' (default) or 'mass_balance' (the seed model's
    projected-diameter history); fill_constant_convention: 'parafill' (default) or 'cpas'
    (the drag-area growth fill constant counts to 100 % of the drag area, not to the
    overshoot peak)."""

    added_mass: AddedMass = "linear"
    fill_time_search: FillTimeSearch = "root"
    #: Fill time the Pflanz opening-force method uses: "knacke" (t_f = n D0/v_L),
    #: "mass_balance" (the seed model's t_f), or a number [s] given by the user.
    pflanz_fill_time: Literal["knacke", "mass_balance"] | float = "knacke"
    inflow_coefficient: Real = Field(default=1.0, gt=0, le=10)
    two_body_inflation: TwoBodyInflation = "drag_area_growth"
    #: What canopy.fill_constant (and each reefing stage's) counts to in the drag-area
    #: growth model: "parafill" (to the overshoot peak C_k (C_D S), the default) or
    #: "cpas" (to 100 % of the stage's drag area, NASA CPAS; docs/drag-area-growth.md).
    fill_constant_convention: Literal["parafill", "cpas"] = "parafill"

    @classmethod
    def _field_prefix(cls) -> str:
        return "model"

    @field_validator("pflanz_fill_time", mode="before")
    @classmethod
    def _pflanz_fill_time(cls, value: Any) -> Any:
        lo, hi = PFLANZ_FILL_TIME_RANGE
        valid = f"must be 'knacke', 'mass_balance' or a fill time from {lo:g} s to {hi:g} s"
        if isinstance(value, str):
            if value in ("knacke", "mass_balance"):
                return value
            raise InputError("model.pflanz_fill_time", value,
                             valid + nearest(value, ("knacke", "mass_balance")))
        try:
            number = _real(value)
        except ValueError as exc:
            raise InputError("model.pflanz_fill_time", value, f"{valid}; it {exc}") from None
        if not (math.isfinite(number) and lo <= number <= hi):
            raise InputError("model.pflanz_fill_time", value, valid)
        return number


class ThreeStage(_Frozen):
    """Coefficients of the three-stage fill time (paper Eqs 23-24).

    Defaults are the paper's ringslot values: lambda_m = 23.5, lambda_m3 = 4.3,
    stage 1 ending at 20 % of the full drag area; final_stage_velocity [m/s]
    defaults to the line-stretch velocity.
    """

    initial_stage_coefficient: Real = Field(default=23.5, gt=0, le=1000)
    final_stage_coefficient: Real = Field(default=4.3, gt=0, le=1000)
    initial_area_fraction: Real = Field(default=0.2, gt=0, lt=1)
    final_stage_velocity: OptReal = Field(default=None, gt=0, le=1000)

    @classmethod
    def _field_prefix(cls) -> str:
        return "three_stage"


class ReefingStage(_Frozen):
    """One reefed stage: drag_area [m^2] or ratio [-] (of the full drag area),
    fill_constant [-] n, disreef_time [s] from line stretch."""

    drag_area: OptReal = Field(default=None, gt=0, le=1e6)
    ratio: OptReal = Field(default=None, gt=0, lt=1)
    fill_constant: OptReal = Field(default=None, gt=0, le=1000)
    disreef_time: Real = Field(gt=0, le=1e5)

    @classmethod
    def _field_prefix(cls) -> str:
        return "reefing"

    @model_validator(mode="after")
    def _one_size(self) -> ReefingStage:
        if (self.drag_area is None) == (self.ratio is None):
            raise InputError(
                "reefing.drag_area",
                self.drag_area,
                f"give exactly one of drag_area or ratio (ratio = {self.ratio!r})",
            )
        return self


class Wind(_Frozen):
    """The air mass's horizontal motion (docs/descent.md), SI; default: still air.

    speed [m/s] (constant, or at reference_height for a power law) and direction [deg]
    it blows towards, from the line-stretch flight direction, anticlockwise seen from
    above (0: a tailwind, 180: a headwind); exponent [-] alpha and reference_height [m
    above the ground] of the power law u = speed (z / z_ref)^alpha; or a table:
    altitudes [m above sea level, increasing], speeds [m/s], directions [deg]
    (interpolated linearly, held beyond its ends).
    """

    speed: Real = Field(default=0.0, ge=0, le=200)
    direction: Real = Field(default=0.0, ge=-360, le=360)
    exponent: OptReal = Field(default=None, ge=0, le=1)
    reference_height: OptReal = Field(default=None, gt=0, le=1e4)
    altitudes: tuple[Real, ...] = ()
    speeds: tuple[Real, ...] = ()
    directions: tuple[Real, ...] = ()

    @classmethod
    def _field_prefix(cls) -> str:
        return "wind"

    @model_validator(mode="after")
    def _one_profile(self) -> Wind:
        if (self.exponent is None) != (self.reference_height is None):
            raise InputError("wind.exponent", self.exponent, "a power-law profile needs "
                             "both exponent and reference_height")
        if self.altitudes or self.speeds or self.directions:
            n = len(self.altitudes)
            if n < 2 or len(self.speeds) != n or len(self.directions) not in (0, n):
                raise InputError("wind.speeds", list(self.speeds), "a wind table needs "
                                 "altitudes and speeds (and optionally directions) of the "
                                 "same length, at least 2")
            if any(b <= a for a, b in zip(self.altitudes, self.altitudes[1:], strict=False)):
                raise InputError("wind.altitudes", list(self.altitudes), "must increase")
            if any(v < 0 for v in self.speeds):
                raise InputError("wind.speeds", list(self.speeds), "must be >= 0")
            if self.exponent is not None or self.speed != 0.0:
                raise InputError("wind.speed", self.speed, "give a wind table or a speed "
                                 "(constant or power law), not both")
        return self

    @property
    def calm(self) -> bool:
        """True when there is no wind at any height."""
        return self.speed == 0.0 and not any(self.speeds)


class Drogue(Canopy):
    """A drogue flown before the main (docs/descent.md): the canopy keys of
    :class:`Canopy` for the drogue, and when the main deploys: main_altitude [m above
    sea level] or main_time [s after the drogue's line stretch]; keep_drogue: the
    drogue stays on during the main's descent (default False: released at the main's
    line stretch)."""

    main_altitude: OptReal = Field(default=None, ge=-5004, le=81020)
    main_time: OptReal = Field(default=None, gt=0, le=1e5)
    keep_drogue: bool = False

    @classmethod
    def _field_prefix(cls) -> str:
        return "drogue"

    @model_validator(mode="after")
    def _one_trigger(self) -> Drogue:
        if (self.main_altitude is None) == (self.main_time is None):
            raise InputError("drogue.main_altitude", self.main_altitude, "give exactly one "
                             f"of main_altitude or main_time (main_time = {self.main_time!r})")
        return self

    def canopy(self) -> Canopy:
        """The drogue as a :class:`Canopy` (its canopy keys only)."""
        keys = set(Canopy.model_fields)
        return Canopy(**{k: v for k, v in self.model_dump().items() if k in keys})


def check_distribution(key: str, entry: Any) -> dict[str, float]:
    """One ``[uncertainty]`` entry checked: a table naming a known distribution and
    exactly its parameters, each a finite number (SI), in a valid order; InputError
    names ``uncertainty.<key>.<parameter>``."""
    where = f"uncertainty.{key}"
    if not isinstance(entry, dict):
        raise InputError(where, entry, "must be a table like "
                         "{ distribution = \"normal\", mean = ..., std = ... }")
    name = entry.get("distribution")
    if name not in DISTRIBUTIONS:
        raise InputError(f"{where}.distribution", name, "must be one of "
                         + ", ".join(DISTRIBUTIONS) + nearest(str(name), DISTRIBUTIONS))
    names = DISTRIBUTIONS[name]
    p: dict[str, float] = {}
    for param, value in entry.items():
        if param == "distribution":
            continue
        if param not in names:
            raise InputError(f"{where}.{param}", value, f"unknown key: the {name} "
                             f"distribution takes {', '.join(names)}" + nearest(param, names))
        if isinstance(value, bool) or not isinstance(value, numbers.Real) \
                or not math.isfinite(value):
            raise InputError(f"{where}.{param}", value, "must be a finite number")
        p[param] = float(value)
    missing = [n for n in names if n not in p]
    if missing:
        raise InputError(f"{where}.{missing[0]}", None, f"required key is missing (the "
                         f"{name} distribution needs {', '.join(names)})")
    for param in ("std", "median", "sigma"):
        if param in p and not p[param] > 0:
            raise InputError(f"{where}.{param}", p[param], "must be > 0")
    if "low" in p and not p["low"] < p["high"]:
        raise InputError(f"{where}.high", p["high"], f"must be > low = {p['low']!r}")
    if name == "triangular" and not p["low"] <= p["mode"] <= p["high"]:
        raise InputError(f"{where}.mode", p["mode"],
                         f"must lie in [low, high] = [{p['low']!r}, {p['high']!r}]")
    return p


class Riser(_Frozen):
    """The tension-only elastic connection between the canopy and the body below it.

    length [m] unstretched; its stiffness as one of: stiffness [N] EA, the force per
    unit strain; material (a key of the riser-material catalogue); or rated_load [N]
    with elongation_at_rated_load [-] (a fraction: 0.2 = 20 %), EA = rated_load /
    elongation_at_rated_load; damping_ratio [-] of the riser-mass spring (None: the
    two-body method's stated default).
    """

    length: OptReal = Field(default=None, gt=0, le=1000)
    stiffness: OptReal = Field(default=None, gt=0, le=1e10)
    material: str | None = None
    rated_load: OptReal = Field(default=None, gt=0, le=1e8)
    elongation_at_rated_load: OptReal = Field(default=None, gt=0, le=2)
    damping_ratio: OptReal = Field(default=None, ge=0, le=2)

    @classmethod
    def _field_prefix(cls) -> str:
        return "riser"

    @field_validator("material", mode="before")
    @classmethod
    def _material_text(cls, value: Any) -> Any:
        return value if value is None else check_text("riser.material", value, 64)

    @model_validator(mode="after")
    def _one_stiffness(self) -> Riser:
        rated = (self.rated_load, self.elongation_at_rated_load)
        if (rated[0] is None) != (rated[1] is None):
            given, other = (("riser.rated_load", "elongation_at_rated_load")
                            if rated[1] is None else
                            ("riser.elongation_at_rated_load", "rated_load"))
            raise InputError(given, rated[0] if rated[1] is None else rated[1],
                             f"give riser.{other} with it (EA = rated_load / "
                             "elongation_at_rated_load)")
        ways = [name for name, given in (("stiffness", self.stiffness is not None),
                                         ("material", self.material is not None),
                                         ("rated_load", rated[0] is not None)) if given]
        if len(ways) > 1:
            raise InputError(f"riser.{ways[1]}", getattr(self, ways[1]),
                             "give one of riser.stiffness, riser.material or riser.rated_load"
                             f" with elongation_at_rated_load, not several ({ways[0]} was "
                             "also given)")
        return self


class Design(_Frozen):
    """safety_factor [-]: the design load over the peak load of the method the
    design-load rule picks (None: the rule's stated default)."""

    safety_factor: OptReal = Field(default=None, ge=1, le=100)

    @classmethod
    def _field_prefix(cls) -> str:
        return "design"


class Case(_Frozen):
    """A whole case: what the user wrote, validated, in SI."""

    name: str = "case"
    canopy: Canopy
    payload: Payload
    deployment: Deployment
    model: ModelOptions = ModelOptions()
    three_stage: ThreeStage = ThreeStage()
    wind: Wind = Wind()
    drogue: Drogue | None = None
    reefing: tuple[ReefingStage, ...] = ()
    riser: Riser = Riser()
    design: Design = Design()
    uncertainty: dict[str, dict[str, Any]] = Field(default_factory=dict)
    #: Canopy keys whose values were filled from the catalogue (not by the user).
    catalogue_supplied: tuple[str, ...] = ()
    #: The catalogue's values beyond the canopy keys, filled at the input edge
    #: (parafill.catalogue.fill.fill_case); None: the case was not filled. Not an input:
    #: left out of model_dump (a case file never holds it); with_changes keeps it.
    catalogue: CatalogueValues | None = Field(default=None, exclude=True, repr=False)

    @field_validator("name", mode="before")
    @classmethod
    def _name_text(cls, value: Any) -> Any:
        return check_text("name", value)

    @model_validator(mode="before")
    @classmethod
    def _release_to_line_stretch(cls, data: Any) -> Any:
        """A case that starts at release: fly it to line stretch (parafill.release)."""
        from .release import line_stretch_deployment

        dep = data.get("deployment") if isinstance(data, dict) else None
        if not isinstance(dep, dict) or dep.get("deployment_method") is None:
            return data
        return {**data, "deployment": line_stretch_deployment(dep, data.get("payload"),
                                                              Deployment, Payload)}

    @field_validator("reefing", mode="before")
    @classmethod
    def _reefing_count(cls, value: Any) -> Any:
        if isinstance(value, list | tuple) and len(value) > MAX_REEFING_STAGES:
            raise InputError("reefing", f"{len(value)} stages",
                             f"at most {MAX_REEFING_STAGES} reefed stages are accepted")
        return value

    @field_validator("uncertainty", mode="before")
    @classmethod
    def _uncertainty_table(cls, value: Any) -> Any:
        if not isinstance(value, dict):
            raise InputError("uncertainty", value, "must be a table of distributions")
        numeric = [p for p in FIELDS if not p.startswith("reefing.")]
        for key, entry in value.items():
            if key in LANDING_UNCERTAIN:  # the wind: Monte Carlo's landing pass
                check_distribution(key, entry)
                continue
            if key not in numeric:
                raise InputError(f"uncertainty.{key}", entry, "not a numeric case key of an "
                                 "unreefed case (reefing stages cannot be dispersed)"
                                 + nearest(str(key), [*numeric, *LANDING_UNCERTAIN]))
            check_distribution(FIELDS[key].short, entry)  # named as in the file
        return value

    @model_validator(mode="after")
    def _canopy_lighter_than_system(self) -> Case:
        if self.canopy.mass is not None and not self.canopy.mass < self.payload.mass:
            raise InputError("canopy.mass", self.canopy.mass,
                             f"must be less than payload.mass = {self.payload.mass:g} kg (the "
                             "whole suspended system, of which the canopy is a part)")
        return self

    @model_validator(mode="after")
    def _reefing_order(self) -> Case:
        full = self.canopy.drag_area
        for i, stage in enumerate(self.reefing):
            if full is not None and stage.drag_area is not None and stage.drag_area >= full:
                raise InputError(f"reefing[{i}].drag_area", stage.drag_area,
                                 f"must be smaller than the full drag area {full:g} m^2 "
                                 "(a reefed stage is smaller than the canopy it reefs)")
        times = [s.disreef_time for s in self.reefing]
        if any(b <= a for a, b in zip(times, times[1:], strict=False)):
            raise InputError(
                "reefing.disreef_time", times, "must increase from stage to stage"
            )
        return self

    def with_changes(self, **changes: Any) -> Case:
        """A copy with dotted-path changes, e.g. ``{"payload.mass": 120.0}``; validated."""
        data = self.model_dump()
        # giving one of the two density inputs replaces the other, whatever the order
        for given, other in (("altitude", "density_ratio"), ("density_ratio", "altitude")):
            replaced = changes.get(f"deployment.{given}") is not None
            if replaced and f"deployment.{other}" not in changes:
                data["deployment"][other] = None
        for path, value in changes.items():
            node: Any = data
            parts = str(path).split(".")
            for depth, part in enumerate(parts[:-1]):
                child = node.get(part) if isinstance(node, dict) else None
                if not isinstance(child, dict):
                    where = ".".join(parts[:depth + 1])
                    valid = [k for k, v in node.items() if isinstance(v, dict)] \
                        if isinstance(node, dict) else []
                    raise InputError(str(path), value, f"{where!r} is not a section of a "
                                     f"case (sections: {', '.join(valid)})" + nearest(part, valid))
                node = child
            node[parts[-1]] = value
        # a canopy value given here is the caller's, no longer the catalogue's
        changed = {str(path).split(".", 1)[1] for path in changes
                   if str(path).startswith("canopy.")}
        if changed and data.get("catalogue_supplied"):
            data["catalogue_supplied"] = tuple(k for k in data["catalogue_supplied"]
                                               if k not in changed)
        filled = self.catalogue
        if filled is not None and data["canopy"].get("type") != self.canopy.type:
            filled = None  # filled for another type: the input edge fills it again
        elif filled is not None and data["riser"].get("material") != self.riser.material:
            filled = filled.model_copy(update={"riser_material": None,
                                               "riser_material_error": None})
        if filled is not None and changed:
            filled = filled.keeping(tuple(data.get("catalogue_supplied", ())), data["canopy"])
        return Case(**data, catalogue=filled)

