"""The model chain: run the registered methods on a case and gather the results.

:func:`predict` reads the method registry (:mod:`parafill.methods`): for each method it
asks what the case still lacks (after the catalogue has filled it); a method that lacks
nothing is run, and one that lacks something, or fails, is recorded with the reason.
Then each method's validity flags are added to its result's warnings.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from typing import Any

from .errors import InputError, ParafillError
from .height import descent_after_fill
from .inputs import Case
from .methods import REGISTRY, check_names
from .release import release_phase
from .results import DescentResult, ReleaseResult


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
        """Jupyter's display: the methods side by side (parafill.report.prediction_html)."""
        from .report import prediction_html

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
    from .catalogue.fill import fill_case

    case = fill_case(case)  # the input edge: every catalogue value the methods may need
    if case.drogue is not None:  # the main stage's results, with the whole sequence
        from .staged import run_sequence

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
