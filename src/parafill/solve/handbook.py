"""Runners of the closed-form methods: ``knacke``, ``pflanz``, ``empirical`` (paper Eq 22)
and ``three_stage`` (paper Eqs 23-24).

Each method is written once, on arrays: ``<method>_arrays(inputs)`` takes a
:class:`parafill.case_arrays.CaseArrays` (any number of validated cases) and returns an
:class:`parafill.case_arrays.ArrayOutput` (result columns, the rows that have a result,
per-row warnings). The one-case runner ``run_<method>(case)`` calls it on the case's
one-row arrays and builds the result object, so ``predict`` and the batch compute the
same numbers. The physics is in :mod:`parafill.models.knacke`,
:mod:`parafill.models.pflanz` and :mod:`parafill.models.empirical`; this module chooses
inputs, collects validity warnings and builds results. The method registry
(:mod:`parafill.methods`) imports these runners; nothing here imports it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from ..case_arrays import (
    ArrayOutput,
    BoolArray,
    CaseArrays,
    FloatArray,
    Notes,
    nan_columns,
    per_distinct_value,
)
from ..constants import G0
from ..errors import InputError, check_type
from ..inputs import Case, ThreeStage
from ..models import empirical as em
from ..models import knacke as kn
from ..models import pflanz as pf
from ..models.descent import BELOW_STEADY_DESCENT_TEMPLATE, below_steady_descent
from ..results import EmpiricalResult, KnackeResult, PflanzResult, ThreeStageResult
from .fill_end import fill_end

#: Growth exponents Knacke charts X1 for (NWC TP 6575 Fig 5-51, printed p. 5-59).
CHARTED_EXPONENTS: tuple[float, float] = (0.5, 2.0)

#: Gravity is negligible in Pflanz's closed form when g t_f / v_L (the speed gravity
#: adds over the fill, over v_L) is below this; above it, a warning. parafill's
#: threshold (5 % of v_L), not a published one.
GRAVITY_WARNING_RATIO: float = 0.05

#: Knacke's infinite-mass force is flagged when Pflanz's X1 for the case is below this:
#: the payload then slows enough during the fill to cut the force by more than 10 %.
#: parafill's threshold, not a published one.
INFINITE_MASS_X1_WARNING: float = 0.9

#: Points on the closed-form histories of the Pflanz result.
HISTORY_POINTS: int = 201

KNACKE_KEYS = ("fill_time_s", "fill_distance_m", "peak_force_N", "peak_force_time_s",
               "opening_shock_factor", "fill_constant")
PFLANZ_KEYS = ("fill_time_s", "fill_distance_m", "peak_force_N", "peak_force_time_s",
               "opening_shock_factor", "ballistic_parameter", "reduction_factor_x1",
               "growth_exponent")


def _float(values: Any) -> FloatArray:
    return np.asarray(values, dtype=float)


# ---------------------------------------------------------------- Knacke fill time


@dataclass
class KnackeFill:
    """Knacke fill times for n cases: t_f [s] (NaN where no fill constant), the rows
    using the low-speed form, the n used, and their warnings."""

    fill_time_s: FloatArray
    low_speed: BoolArray
    fill_constant: FloatArray
    warnings: Notes


def _low_speed_constants(inputs: CaseArrays) -> FloatArray:
    """The catalogue's low-speed n per row (filled at the input edge), where the fill
    constant itself came from the catalogue (NaN elsewhere)."""
    from_catalogue = inputs.active & inputs.supplied("fill_constant")
    return np.where(from_catalogue, inputs.filled.low_speed_fill_constant, np.nan)


def _low_speed_note() -> str:
    """The template of the low-speed form's warning, of (v_L [m/s], the low-speed n)."""
    lo = kn.LINEAR_FORM_RANGE_M_S[0]
    return ("v_L = {:.4g} m/s is below " + f"{lo:.4g}" + " m/s (150 ft/s): Knacke's low-speed "
            "form for solid flat circular canopies, t_f = {:g} D0/v^0.85 "
            "(D0 in ft, v in ft/s; NWC TP 6575 p. 5-44), was used instead of n D0/v; "
            "its constant is transcribed from a secondary source and not yet checked "
            "against the printed page (other codes use 2.5 to 10): treat this fill "
            "time as uncertain, or give canopy.fill_constant")


def knacke_fill_times(inputs: CaseArrays) -> KnackeFill:
    """Knacke's t_f (NWC TP 6575 pp. 5-43/5-44) for every active row with a fill constant.

    The linear form t_f = n D0/v_L is used unless v_L is below its stated range, the
    canopy type has a published low-speed constant and the user did not give n
    (then the low-speed form t_f = n D0/v^0.85 in ft, ft/s). Outside the range of the
    form used, a warning.
    """
    v = inputs.values
    n = v["canopy.fill_constant"]
    rows = inputs.given("canopy.fill_constant")
    d0, vel = v["canopy.nominal_diameter"], v["deployment.velocity"]
    lo = kn.LINEAR_FORM_RANGE_M_S[0]
    low_n = _low_speed_constants(inputs)
    low = rows & (vel < lo) & ~np.isnan(low_n)
    linear = rows & ~low
    t_f = np.full(inputs.n, np.nan)
    used = np.full(inputs.n, np.nan)
    t_f[linear] = _float(kn.fill_time_fill_constant(n[linear], d0[linear], vel[linear]))
    used[linear] = n[linear]
    t_f[low] = _float(kn.fill_time_low_speed_solid(low_n[low], d0[low], vel[low]))
    used[low] = low_n[low]
    fill = KnackeFill(t_f, low, used, Notes(inputs.n))
    fill.warnings.warn(low, _low_speed_note(), vel, low_n)
    hi = kn.LINEAR_FORM_RANGE_M_S[1]
    outside, texts = per_distinct_value(kn.linear_form_range_warning, vel,
                                        linear & ((vel < lo) | (vel > hi)))
    fill.warnings.warn(outside, "{}", texts)
    return fill


@dataclass(frozen=True)
class KnackeFillTime:
    """One case's Knacke fill time: t_f [s], the form used, the n used, and its warnings."""

    fill_time_s: float
    form: str
    fill_constant: float
    warnings: tuple[str, ...]


def knacke_fill_time(case: Case) -> KnackeFillTime | None:
    """Knacke's t_f for one case (:func:`knacke_fill_times` on its one-row arrays), or
    None without a fill constant."""
    check_type(case, Case, "case", "a parafill.Case")
    fill = knacke_fill_times(CaseArrays.from_case(case))
    if np.isnan(fill.fill_time_s[0]):
        return None
    return KnackeFillTime(float(fill.fill_time_s[0]),
                          "low-speed" if bool(fill.low_speed[0]) else "linear",
                          float(fill.fill_constant[0]), tuple(fill.warnings.row(0)))


def _dynamic_pressure(inputs: CaseArrays) -> FloatArray:
    return 0.5 * inputs.density * inputs.values["deployment.velocity"] ** 2


def _reefed_note(method: str) -> str:
    return (f"the case is reefed; the {method} result is for the unreefed canopy "
            "filling from line stretch")


def steady_descent_warnings(notes: Notes, rows: BoolArray, velocity: FloatArray,
                            mass: FloatArray, gravity: float, rho: FloatArray,
                            drag_area: FloatArray) -> None:
    """Add the below-steady-descent warning (the text of
    :func:`parafill.models.descent.below_steady_descent_warning`) to the rows of ``rows``
    whose v_L is below v_t (arrays of ``notes.n``)."""
    slow, vt = below_steady_descent(velocity, mass, gravity, rho, drag_area)
    notes.warn(rows & slow, BELOW_STEADY_DESCENT_TEMPLATE, velocity, vt)


def _slow_deployment_warnings(inputs: CaseArrays, ran: BoolArray, out: ArrayOutput) -> None:
    """The below-steady-descent warning on the rows that ran and give the drag area."""
    v = inputs.values
    steady_descent_warnings(out.warnings, ran, v["deployment.velocity"], v["payload.mass"], G0,
                            inputs.density, v["canopy.drag_area"])


# ---------------------------------------------------------------- Knacke


def knacke_arrays(inputs: CaseArrays) -> ArrayOutput:
    """Knacke's fill-constant method at infinite mass, on arrays (rows with a fill constant)."""
    fill = knacke_fill_times(inputs)
    ran = ~np.isnan(fill.fill_time_s)
    out = ArrayOutput(nan_columns(inputs.n, KNACKE_KEYS, ("fill_time_form",)), ran)
    v = inputs.values
    cols = out.columns
    cols["fill_time_s"] = fill.fill_time_s
    cols["fill_distance_m"] = _float(kn.fill_distance_infinite_mass(
        fill.fill_time_s, v["deployment.velocity"]))
    cols["fill_constant"] = fill.fill_constant
    cols["fill_time_form"][ran] = np.where(fill.low_speed[ran], "low-speed", "linear")
    cx, cds = v["canopy.opening_force_coefficient"], v["canopy.drag_area"]
    force = ran & ~np.isnan(cx) & ~np.isnan(cds)
    cols["peak_force_N"][force] = _float(kn.opening_force_infinite_mass(
        cx[force], _dynamic_pressure(inputs)[force], cds[force]))
    cols["peak_force_time_s"][force] = fill.fill_time_s[force]
    cols["opening_shock_factor"][force] = cx[force]
    out.extras.update(fill_end(inputs, cols["fill_time_s"], cols["fill_distance_m"], None))
    out.warnings.extend(fill.warnings)
    _infinite_mass_warnings(inputs, ran, fill.fill_time_s, out)
    _slow_deployment_warnings(inputs, ran, out)
    out.warn(ran & inputs.reefed, _reefed_note("Knacke"))
    return out


def _infinite_mass_warnings(inputs: CaseArrays, ran: BoolArray, t_f: FloatArray,
                            out: ArrayOutput) -> None:
    """A warning when the payload is too light for the infinite-mass assumption.

    Measured by Pflanz's X1 (needs the drag area and the growth exponent): below
    :data:`INFINITE_MASS_X1_WARNING` the speed drops enough over the fill that
    C_x q (C_D S) overstates the force.
    """
    v = inputs.values
    rows = ran & ~np.isnan(v["canopy.drag_area"]) & ~np.isnan(v["canopy.growth_exponent"])
    a = np.full(inputs.n, np.nan)
    x1 = np.full(inputs.n, np.nan)
    a[rows] = _float(pf.ballistic_parameter(
        v["payload.mass"][rows], v["canopy.drag_area"][rows], inputs.density[rows],
        v["deployment.velocity"][rows], t_f[rows]))
    x1[rows] = _float(pf.reduction_factor_x1(a[rows], v["canopy.growth_exponent"][rows]))
    with np.errstate(invalid="ignore"):
        flagged = rows & (x1 < INFINITE_MASS_X1_WARNING)
    out.warn(flagged, (
        "infinite mass assumed, but the ballistic parameter A = {:.3g} gives Pflanz's "
        "X1 = {:.3g} < " + f"{INFINITE_MASS_X1_WARNING}" + ": the payload slows during the "
        "fill and the force and fill distance are upper bounds (see pflanz)"), a, x1)


# ---------------------------------------------------------------- Pflanz


def pflanz_arrays(inputs: CaseArrays, fill_time: FloatArray | None = None,
                  source: str | None = None) -> ArrayOutput:
    """Pflanz's opening force on arrays, rows with drag area, C_x, j and a fill time.

    The fill time is ``fill_time`` [s] (labelled ``source``) where given, else by each
    row's ``model.pflanz_fill_time``: "knacke" (Knacke's t_f, with its warnings) or
    "given" (the time in ``values["model.pflanz_fill_time"]``). Rows asking for the
    seed model's t_f ("mass_balance") need ``fill_time``; without it they get an error.
    """
    v = inputs.values
    n = inputs.n
    choice = inputs.text["model.pflanz_fill_time"]
    t_f = np.full(n, np.nan)
    labels = np.full(n, None, dtype=object)
    notes = Notes(n)
    if fill_time is not None:
        t_f[:] = fill_time
        labels[:] = source
    else:
        knacke = (choice == "knacke") | (choice == None)  # noqa: E711 (elementwise)
        if knacke.any():
            fill = knacke_fill_times(inputs)
            t_f[knacke] = fill.fill_time_s[knacke]
            labels[knacke] = "knacke"
            notes.extend(fill.warnings, rows=knacke)
        given = choice == "given"
        t_f[given] = v["model.pflanz_fill_time"][given]
        labels[given] = "given"
    cds, cx, j = (v["canopy.drag_area"], v["canopy.opening_force_coefficient"],
                  v["canopy.growth_exponent"])
    ran = inputs.active & ~np.isnan(cds) & ~np.isnan(cx) & ~np.isnan(j) & ~np.isnan(t_f)
    out = ArrayOutput(nan_columns(n, PFLANZ_KEYS, ("fill_time_source",)), ran)
    seed_rows = inputs.active & (choice == "mass_balance") & np.isnan(t_f)
    for i in np.flatnonzero(seed_rows).tolist():
        out.errors[i].append("model.pflanz_fill_time = 'mass_balance' needs the seed "
                             "model's fill time, which this runner was not given")
    r = ran
    vel, rho = v["deployment.velocity"][r], inputs.density[r]
    a = _float(pf.ballistic_parameter(v["payload.mass"][r], cds[r], rho, vel, t_f[r]))
    x1 = _float(pf.reduction_factor_x1(a, j[r]))
    q = _dynamic_pressure(inputs)[r]
    cols = out.columns
    cols["fill_time_s"][r] = t_f[r]
    cols["fill_distance_m"][r] = vel * t_f[r] * _float(pf.fill_distance_ratio(a, j[r]))
    cols["peak_force_N"][r] = _float(pf.opening_force(cds[r], q, cx[r], x1))
    cols["peak_force_time_s"][r] = _float(pf.peak_time_ratio(a, j[r])) * t_f[r]
    cols["opening_shock_factor"][r] = cx[r] * x1
    cols["ballistic_parameter"][r] = a
    cols["reduction_factor_x1"][r] = x1
    cols["growth_exponent"][r] = j[r]
    cols["fill_time_source"][r] = labels[r]
    end_speed = np.full(n, np.nan)  # the speed at tau = 1 of run_pflanz's velocity history
    end_speed[r] = vel * _float(pf.velocity_ratio(np.ones(vel.shape), a, j[r]))
    out.extras.update(fill_end(inputs, cols["fill_time_s"], cols["fill_distance_m"], end_speed))
    out.warnings.extend(notes, rows=ran)
    _pflanz_warnings(inputs, ran, t_f, out)
    return out


def _pflanz_warnings(inputs: CaseArrays, ran: BoolArray, t_f: FloatArray,
                     out: ArrayOutput) -> None:
    vel = inputs.values["deployment.velocity"]
    j = inputs.values["canopy.growth_exponent"]
    with np.errstate(invalid="ignore"):
        ratio = G0 * t_f / vel
        gravity = ran & (ratio > GRAVITY_WARNING_RATIO)
        lo, hi = CHARTED_EXPONENTS
        charted = ran & ((j < lo) | (j > hi))
    out.warn(gravity, (
        "g t_f / v_L = {:.3g} > " + f"{GRAVITY_WARNING_RATIO}" + ": gravity, which "
        "Pflanz's closed form leaves out, changes the speed over the fill"), ratio)
    out.warn(charted, (
        "growth exponent j = {:g} is outside the " + f"j = {lo:g}..{hi:g}" + " that Knacke "
        "charts X1 for (Fig 5-51); the closed form is extrapolated"), j)
    out.warn(ran & inputs.reefed, _reefed_note("Pflanz"))
    _slow_deployment_warnings(inputs, ran, out)


# ---------------------------------------------------------------- paper Eqs 22-24


def empirical_arrays(inputs: CaseArrays) -> ArrayOutput:
    """Paper Eq 22 on the rows that give the geometric porosity."""
    rows = inputs.given("canopy.geometric_porosity")
    out = ArrayOutput(nan_columns(inputs.n, ("fill_time_s",)), rows)
    v = inputs.values
    out.columns["fill_time_s"][rows] = _float(em.fill_time_geometric_porosity(
        v["canopy.geometric_porosity"][rows], v["canopy.nominal_diameter"][rows],
        v["deployment.velocity"][rows]))
    _slow_deployment_warnings(inputs, rows, out)
    return out


def _three_stage_default(name: str) -> float:
    return float(ThreeStage.model_fields[name].default)


def three_stage_arrays(inputs: CaseArrays) -> ArrayOutput:
    """Paper Eqs 23-24 on the rows that give the drag area (defaults from inputs.ThreeStage)."""
    rows = inputs.given("canopy.drag_area")
    out = ArrayOutput(nan_columns(inputs.n, ("initial_stage_s", "final_stage_s",
                                             "fill_time_s")), rows)
    v = inputs.values
    vel = v["deployment.velocity"][rows]

    def coefficient(name: str) -> FloatArray:
        return inputs.value_or(f"three_stage.{name}", _three_stage_default(name))[rows]

    t1, t3 = em.three_stage_fill_time(
        v["canopy.drag_area"][rows], vel, coefficient("initial_stage_coefficient"),
        coefficient("final_stage_coefficient"), coefficient("initial_area_fraction"),
        inputs.value_or("three_stage.final_stage_velocity", v["deployment.velocity"])[rows])
    out.columns["initial_stage_s"][rows] = t1
    out.columns["final_stage_s"][rows] = t3
    out.columns["fill_time_s"][rows] = _float(t1) + _float(t3)
    _slow_deployment_warnings(inputs, rows, out)
    return out


# ---------------------------------------------------------------- one-case runners


def _one(output: ArrayOutput) -> tuple[dict[str, Any], tuple[str, ...]] | None:
    """Row 0 of a one-row output, with its warnings; None when it has no result."""
    if output.errors.get(0):
        raise InputError("model.pflanz_fill_time", "mass_balance", output.errors[0][0])
    if not bool(output.ran[0]):
        return None
    return output.row(0), tuple(output.warnings.row(0))


def _catalogue_sources(case: Case, keys: tuple[str, ...]) -> tuple[tuple[str, str], ...]:
    return tuple((k, "catalogue") for k in keys if k in case.catalogue_supplied)


def run_knacke(case: Case) -> KnackeResult | None:
    """Knacke's fill-constant method at infinite mass; None without a fill constant."""
    check_type(case, Case, "case", "a parafill.Case")
    got = _one(knacke_arrays(CaseArrays.from_case(case)))
    if got is None:
        return None
    row, warnings = got
    sources = _catalogue_sources(case, ("fill_constant", "opening_force_coefficient",
                                        "drag_area", "growth_exponent"))
    return KnackeResult(**row, warnings=warnings, sources=sources)


def run_pflanz(case: Case) -> PflanzResult | None:
    """Pflanz's opening force with the fill time chosen by ``model.pflanz_fill_time``.

    None when the drag area, C_x, the growth exponent or the fill time is unavailable.
    """
    check_type(case, Case, "case", "a parafill.Case")
    inputs = CaseArrays.from_case(case)
    fill_time = source = None
    if case.model.pflanz_fill_time == "mass_balance":
        from .mass_balance import solve_mass_balance

        c = case.canopy
        if c.drag_area is None or c.opening_force_coefficient is None or (
                c.growth_exponent is None):
            return None
        fill_time, source = np.array([solve_mass_balance(case).fill_time_s]), "mass_balance"
    got = _one(pflanz_arrays(inputs, fill_time, source))
    if got is None:
        return None
    row, warnings = got
    c = case.canopy
    a, j, t_f = row["ballistic_parameter"], row["growth_exponent"], row["fill_time_s"]
    tau = np.linspace(0.0, 1.0, HISTORY_POINTS)
    cds, cx = cast(float, c.drag_area), cast(float, c.opening_force_coefficient)
    q = 0.5 * case.deployment.density * case.deployment.velocity**2
    sources = _catalogue_sources(case, ("fill_constant", "opening_force_coefficient",
                                        "drag_area", "growth_exponent"))
    return PflanzResult(
        **row,
        time_s=tau * t_f,
        velocity_m_s=case.deployment.velocity * _float(pf.velocity_ratio(tau, a, j)),
        force_N=q * cds * cx * _float(pf.force_ratio(tau, a, j)),
        warnings=warnings, sources=sources,
    )


def run_empirical(case: Case) -> EmpiricalResult | None:
    """Paper Eq 22, when the geometric porosity is given."""
    check_type(case, Case, "case", "a parafill.Case")
    got = _one(empirical_arrays(CaseArrays.from_case(case)))
    return None if got is None else EmpiricalResult(**got[0], warnings=got[1])


def run_three_stage(case: Case) -> ThreeStageResult | None:
    """Paper Eqs 23-24, when the drag area is known."""
    check_type(case, Case, "case", "a parafill.Case")
    got = _one(three_stage_arrays(CaseArrays.from_case(case)))
    if got is None:
        return None
    row = got[0]
    return ThreeStageResult(row["initial_stage_s"], row["final_stage_s"], warnings=got[1],
                            sources=_catalogue_sources(case, ("drag_area",)))


__all__ = [
    "CHARTED_EXPONENTS", "GRAVITY_WARNING_RATIO", "HISTORY_POINTS", "INFINITE_MASS_X1_WARNING",
    "KnackeFill", "KnackeFillTime", "empirical_arrays",
    "knacke_arrays", "knacke_fill_time", "knacke_fill_times", "pflanz_arrays", "run_empirical",
    "run_knacke", "run_pflanz", "run_three_stage", "steady_descent_warnings",
    "three_stage_arrays",
]
