"""The model chain: run the registered methods on a case and gather the results.

:func:`predict` reads the method registry (:mod:`parafill.methods`): for each method it
asks what the case still lacks (after the catalogue has filled it); a method that lacks
nothing is run, and one that lacks something, or fails, is recorded with the reason.
Then each method's validity flags are added to its result's warnings.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from typing import Any

from .catalogue.fill import fill_case
from .display import prediction_html
from .errors import InputError, ParafillError
from .governing import RULE, governing_method
from .height import descent_after_fill, fill_end, line_stretch_problem
from .inputs import Case
from .methods import REGISTRY, check_names
from .release import release_phase
from .results import DescentResult, ReleaseResult
from .solve.descent import descend_to


@dataclass
class Prediction:
    """The results of the methods run on one case.

    release: the phase from release to line stretch, for a case that starts at release
    (every method then starts from its line-stretch state); descent: method -> height
    lost and landing (merged into the method's entry of to_dict); results: method ->
    result object; not_applicable: method -> what the case lacks
    for it ("needs canopy.drag_area"); failed: method -> the error it raised;
    skipped: both together, for every method not run.
    """

    case: Case
    results: dict[str, Any] = field(default_factory=dict)
    #: The phase from release to line stretch (None: the case starts at line stretch).
    release: ReleaseResult | None = None
    #: method -> its height lost and landing (parafill.height), for the methods that
    #: end their fill with a state.
    descent: dict[str, DescentResult] = field(default_factory=dict)
    #: A drogue-then-main sequence (parafill.staged; None: one canopy). The results
    #: above are then the main stage's, and case is the main stage's case.
    sequence: Any = None
    not_applicable: dict[str, str] = field(default_factory=dict)
    failed: dict[str, str] = field(default_factory=dict)

    @property
    def skipped(self) -> dict[str, str]:
        """Every method that did not run, with why, in registry order."""
        why = {**self.failed, **self.not_applicable}
        order = [k for k in REGISTRY if k in why] + [k for k in why if k not in REGISTRY]
        return {k: why[k] for k in order}

    def warnings(self) -> dict[str, list[str]]:
        return {k: list(getattr(r, "warnings", ())) for k, r in self.results.items()
                if getattr(r, "warnings", ())}

    def _repr_html_(self) -> str:
        """Jupyter's display: the methods side by side (parafill.display.prediction_html)."""
        return prediction_html(self)

    def to_dict(self) -> dict[str, Any]:
        """The JSON object: {"case": inputs in SI, <method>: {...}, ..., "skipped",
        "warnings"}; "skipped" names every method not run and why."""
        out: dict[str, Any] = {"case": case_summary(self.case)}
        if self.release is not None:
            out["release"] = self.release.to_dict()
        if self.sequence is not None:
            out["sequence"] = self.sequence.to_dict()
        for key, res in self.results.items():
            out[key] = res.to_dict()
            if key in self.descent:  # the method's own keys first, then the descent's
                out[key].update({k: v for k, v in self.descent[key].to_dict().items()
                                 if k not in out[key]})
        if self.skipped:
            out["skipped"] = self.skipped
        warn = self.warnings()
        if warn:
            out["warnings"] = warn
        return out


def case_summary(case: Case) -> dict[str, Any]:
    """The case's inputs in SI as a JSON-ready dict, with the density used."""
    data = case.model_dump(exclude_none=True)
    data["deployment"]["density_kg_m3"] = case.deployment.density
    data["deployment"]["density_ratio_used"] = case.deployment.sigma
    if not data.get("uncertainty"):
        data.pop("uncertainty", None)
    if not data.get("reefing"):
        data.pop("reefing", None)
    if case.wind.calm and case.wind.exponent is None:
        data.pop("wind", None)
    if not data.get("catalogue_supplied"):
        data.pop("catalogue_supplied", None)
    else:
        data["catalogue_supplied"] = list(data["catalogue_supplied"])
    return data


def _assumption_notes(case: Case, results: dict[str, Any]) -> dict[str, tuple[str, ...]]:
    """method -> the catalogue's assumption note (``case.catalogue.assumption_note``,
    filled at the input edge), for the methods that ran and use an assumed catalogue
    value: those that could not run without it (their record's ``missing`` on the case
    with those keys unset)."""
    filled = case.catalogue
    if filled is None or filled.assumption_note is None:
        return {}
    bare = case.with_changes(**{f"canopy.{k}": None for k in filled.assumed})
    return {name: (filled.assumption_note,) for name in results
            if REGISTRY[name].missing(bare)}


def predict(case: Case, methods: Iterable[str] | None = None, strict: bool = False
            ) -> Prediction:
    """Run ``methods`` (default None: every registered one) on ``case``.

    Every method that can run does; each one that cannot is in ``not_applicable`` (what
    the case lacks) or ``failed`` (the error it raised: a canopy that cannot fill, a
    failed solve). strict: re-raise a method's error instead of recording it.
    The case is filled from the catalogue first (:func:`parafill.catalogue.fill_case`,
    as the case-file reader does: the canopy keys a typed case left out, the riser
    material, the cord assumed for the lines), so a Case built in Python runs the same
    methods as its TOML file.

    methods must be None or a non-empty list of registered names (see
    :func:`parafill.methods.check_names`); anything else raises InputError, as does a
    ``case`` that is not a :class:`parafill.Case`.
    """
    if not isinstance(case, Case):
        raise InputError("case", type(case).__name__, "must be a parafill.Case (read one "
                         "with parafill.read_case, or build one with parafill.Case(...))")
    names = check_names(methods)
    case = fill_case(case)  # the input edge: every catalogue value the methods may need
    if case.drogue is not None:  # the main stage's results, with the whole sequence
        sequence = run_sequence(case, names)
        main = predict(sequence.main_case, names, strict)
        main.sequence = sequence
        return main
    pred = Prediction(case, release=release_phase(case))
    for name in names:
        method = REGISTRY[name]
        missing = method.missing(case)
        if missing:
            pred.not_applicable[name] = "needs " + ", ".join(missing)
            continue
        try:
            result = method.run(case)
        except ParafillError as exc:
            if strict:
                raise
            pred.failed[name] = " ".join(str(exc).split())
            continue
        if result is None:
            pred.not_applicable[name] = "the case lacks the inputs it needs"
            continue
        pred.results[name] = result
    assumed = _assumption_notes(case, pred.results)
    for name, result in list(pred.results.items()):
        try:
            descent = descent_after_fill(case, result)
        except ParafillError as exc:
            if strict:
                raise
            pred.results[name] = replace(result, warnings=(
                *result.warnings, "height lost not computed: " + " ".join(str(exc).split())))
            continue
        if descent is not None:
            pred.descent[name] = descent
    for name, result in list(pred.results.items()):
        method = REGISTRY[name]
        notes = [*([method.caveat] if method.caveat else []),
                 *assumed.get(name, ()),
                 *method.flags(case, result, pred.results)]
        if notes:
            pred.results[name] = replace(result, warnings=(*result.warnings, *notes))
    return pred


# ---------------------------------------------------------------- staged recovery
# A drogue, then the main (parafill.staged gives these under its name; docs/descent.md).
# Here because predict and the sequence call each other: predict runs a case with a
# [drogue] as the sequence, and the sequence runs each stage through predict.

@dataclass(frozen=True)
class Stage:
    """One canopy of the sequence: name ("drogue" or "main"); line_stretch: time_s
    [s from the drogue's line stretch], altitude_m [m], velocity_m_s [m/s],
    flight_path_angle_deg [deg]; method: the governing method; peak_force_N [N] of it;
    prediction: every method's results on this stage."""

    name: str
    line_stretch: dict[str, float]
    method: str | None
    peak_force_N: float | None
    prediction: Any

    def to_dict(self) -> dict[str, Any]:
        out = self.prediction.to_dict()
        out.pop("case", None)
        return {"canopy": self.name, "line_stretch": dict(self.line_stretch),
                "governing_method": self.method, "peak_force_N": self.peak_force_N,
                "methods": out}


@dataclass(frozen=True)
class SequenceResult:
    """The drogue and main stages; height_lost_m [m] from the drogue's start to steady
    descent under the main (None when not reached), time_to_steady_descent_s [s from
    the drogue's line stretch]; main_case: the main stage's case."""

    stages: tuple[Stage, ...]
    height_lost_m: float | None
    time_to_steady_descent_s: float | None
    main_case: Case
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"stages": [s.to_dict() for s in self.stages],
                               "rule": RULE}
        if self.height_lost_m is not None:
            out["height_lost_m"] = self.height_lost_m
        if self.time_to_steady_descent_s is not None:
            out["time_to_steady_descent_s"] = self.time_to_steady_descent_s
        if self.notes:
            out["notes"] = list(self.notes)
        return out


def _governing(pred: Any) -> tuple[str | None, float | None]:
    return governing_method(pred)


def run_sequence(case: Case, methods: Any = None) -> SequenceResult:
    """The drogue-then-main sequence of ``case`` (which must have a ``[drogue]``)."""
    drogue = case.drogue
    if drogue is None:
        raise InputError("drogue", None, "the case has no [drogue] table")
    dep = case.deployment
    if drogue.main_altitude is not None and dep.altitude is None:
        raise InputError("drogue.main_altitude", drogue.main_altitude, "needs "
                         "deployment.altitude (give main_time with a density_ratio)")
    drogue_canopy = drogue.canopy()
    if drogue.drag_area is None:
        raise InputError("drogue.drag_area", None, "required key is missing (the descent "
                         "under the drogue needs it; or give drogue.drag_coefficient)")
    area = float(drogue.drag_area)
    drogue_case = case.model_copy(update={"canopy": drogue_canopy, "drogue": None})
    first = predict(drogue_case, methods)
    drogue_case = first.case  # filled from the catalogue (predict is the input edge)
    method, peak = _governing(first)
    if method is None:
        raise InputError("drogue", area, "no method gives the drogue's opening "
                         "load: " + "; ".join(f"{k}: {v}" for k, v in first.skipped.items()))
    start = fill_end(drogue_case, first.results[method])
    notes: list[str] = []
    if start is None or _past_trigger(start[0], drogue.main_altitude, drogue.main_time):
        # the fill-time laws do not end the drogue's fill before the main's trigger (a
        # drogue opened near zero speed, at apogee): it is taken as open at once at its
        # line stretch, as OpenRocket does, and the reader is told
        where = ("gives no end state" if start is None else
                 f"ends its fill at {start[0].h0:.4g} m, {start[0].t0:.4g} s, past the "
                 "main's trigger")
        notes.append(f"the governing drogue method ({method}) {where}: the descent under "
                     "the drogue starts at its line stretch with its full drag area (an "
                     "instant opening, OpenRocket's own assumption)")
        at_stretch = line_stretch_problem(drogue_case)
        assert at_stretch is not None  # the drogue's drag area was checked above
        problem = at_stretch
    else:
        problem = start[0]
    problem = replace(problem, drag_area=area + case.payload.drag_area)
    t, y = descend_to(problem, altitude=drogue.main_altitude, time=drogue.main_time)
    speed = math.sqrt(y[3] ** 2 + y[4] ** 2 + y[5] ** 2)
    angle = math.degrees(math.atan2(-y[5], math.hypot(y[3], y[4])))
    main_dep: dict[str, Any] = {"velocity": speed, "flight_path_angle": angle,
                                "ground_altitude": dep.ground_altitude}
    if dep.altitude is not None:
        main_dep["altitude"] = float(y[2])
    else:
        main_dep["density_ratio"] = dep.density_ratio
    data = case.model_dump(exclude={"drogue", "catalogue_supplied"})
    data["deployment"] = main_dep
    if drogue.keep_drogue:
        data["payload"] = {**data["payload"],
                           "drag_area": case.payload.drag_area + area}
    main_case = Case(**data)
    second = predict(main_case, methods)
    main_method, main_peak = _governing(second)
    out = second.to_dict()
    h_start = (dep.release_altitude if dep.release_altitude is not None
               else dep.altitude if dep.altitude is not None else 0.0)
    h_main = float(y[2])
    loss = t_steady = None
    if main_method and out[main_method].get("altitude_loss_m") is not None:
        loss = h_start - h_main + out[main_method]["altitude_loss_m"]
        t_steady = t + out[main_method]["time_to_steady_descent_s"]
    stages = (
        Stage("drogue", {"time_s": 0.0, "altitude_m": dep.altitude if dep.altitude is not None
                         else 0.0, "velocity_m_s": dep.velocity,
                         "flight_path_angle_deg": dep.flight_path_angle}, method, peak, first),
        Stage("main", {"time_s": t, "altitude_m": h_main, "velocity_m_s": speed,
                       "flight_path_angle_deg": angle}, main_method, main_peak, second),
    )
    return SequenceResult(stages, loss, t_steady, main_case, tuple(notes))


def _past_trigger(problem: Any, altitude: float | None, time: float | None) -> bool:
    """Whether a fill that ends at ``problem``'s start is already past the main's
    trigger (below its altitude, or after its time)."""
    return ((altitude is not None and problem.h0 <= altitude)
            or (time is not None and problem.t0 >= time))
