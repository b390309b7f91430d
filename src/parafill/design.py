"""The design load: one load to size the hardware by, from the methods that ran.

The rule (:data:`RULE`, stated in docs/design-load.md):

1. The candidates are the methods that ran on the case and give an opening load: a
   finite ``peak_force_N`` > 0 on a method whose registry record has
   ``opening_load`` (:class:`parafill.methods.Method`); the seed model's peak force is
   the drag of a canopy with no overinflation, not an opening load (its caveat), so it
   is never a candidate.
2. ``two_body`` is picked where it ran (its record's ``design_first``,
   :func:`preferred`): its peak is the largest tension of the riser, the load the
   riser, the bulkhead and the harness see, snatch included. Else the candidate with
   the largest peak force is picked (a method's record may pass it over on a case,
   ``design_check``: Knacke's infinite-mass force
   where Pflanz's X1 shows the payload slowing during the fill): every handbook
   method under-predicts the measured openings that ``parafill validate`` holds (its
   median predicted/measured ratios are below 1), so the largest is the one least
   likely to lie below the real load.
3. ``design_load_N = safety_factor * peak_force_N``; ``safety_factor`` is the case's
   ``[design] safety_factor`` or :data:`DEFAULT_SAFETY_FACTOR`.

Beside it stands the spread of the picked method against the published openings
(:func:`parafill.openings.peak_force_spread`, the ratios of ``parafill
validate``), the load's stated uncertainty, and a note when that spread shows the
method under-predicting. Every candidate's warnings stay on its result; the rule does
not drop a flagged method (docs/design-load.md says why).

:func:`design_load` works on one :class:`~parafill.pipeline.Prediction`;
:func:`design_columns` on the batch's result columns (the same rule, row by row). The
rule's code (:func:`pick`, :func:`candidates`, :func:`design_columns` ...) is in
:mod:`parafill.governing`, below the model chain, which picks a staged recovery's
governing method by it; this module, above the validation against the published
openings (it gives the load's spread), gives them under their names here too.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from .governing import (
    COLUMNS,
    DEFAULT_SAFETY_FACTOR,
    RULE,
    candidates,
    design_columns,
    is_candidate,
    passed_over,
    pick,
    preferred,
)
from .methods import REGISTRY
from .openings import peak_force_spread

if TYPE_CHECKING:
    from .pipeline import Prediction

__all__ = ["COLUMNS", "DEFAULT_SAFETY_FACTOR", "DEFAULT_SAFETY_FACTOR_SOURCE", "RULE",
           "DesignLoad", "candidates", "design_columns", "design_dict", "design_lines",
           "design_load", "gives_a_load", "is_candidate", "passed_over", "pick",
           "preferred", "safety_factor_of", "under_prediction_note"]

#: Where the default's value comes from (printed beside it).
DEFAULT_SAFETY_FACTOR_SOURCE = ("parafill's assumption (no published default found; "
                                "docs/design-load.md)")


@dataclass(frozen=True)
class DesignLoad:
    """The load to size by.

    method: the method the rule picked (None: no method gave an opening load);
    peak_force_N [N] its peak; safety_factor [-] and safety_factor_source ("case" or
    the default's source); design_load_N [N] = safety_factor * peak_force_N; rule:
    :data:`RULE`; candidates: method -> peak force [N] of every candidate;
    uncertainty: the picked method's predicted/measured peak force over the published
    openings (n, median_ratio, worst_ratio, worst_opening, ratios), None when not
    asked for; notes: what the reader must know (under-prediction, methods passed
    over)."""

    method: str | None
    peak_force_N: float | None
    safety_factor: float
    safety_factor_source: str
    design_load_N: float | None
    rule: str = RULE
    candidates: dict[str, float] = field(default_factory=dict)
    uncertainty: dict[str, Any] | None = None
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """The JSON object ``predict --json`` prints as ``"design_load"``."""
        out: dict[str, Any] = {
            "method": self.method, "peak_force_N": self.peak_force_N,
            "safety_factor": self.safety_factor, "design_load_N": self.design_load_N,
            "rule": self.rule, "safety_factor_source": self.safety_factor_source,
            "candidates": dict(self.candidates)}
        if self.uncertainty is not None:
            out["uncertainty"] = dict(self.uncertainty)
        if self.notes:
            out["notes"] = list(self.notes)
        return out


def safety_factor_of(value: float | None) -> tuple[float, str]:
    """(the factor, where it came from): the case's, else the default."""
    if value is None:
        return DEFAULT_SAFETY_FACTOR, DEFAULT_SAFETY_FACTOR_SOURCE
    return float(value), "case"


def under_prediction_note(method: str, spread: Mapping[str, Any],
                          peak_force_N: float | None = None,
                          design_load_N: float | None = None) -> str | None:
    """The note that ``parafill validate`` shows ``method`` under-predicting (median
    predicted/measured peak force below 1), with what the worst ratio means for this
    peak; None when it does not under-predict or has no comparison."""
    median, worst, n = spread.get("median_ratio"), spread.get("worst_ratio"), spread.get("n")
    if not n or median is None or median >= 1.0:
        return None
    text = (f"parafill validate: {method} under-predicts the published openings' peak "
            f"forces (predicted/measured median {median:.3g}, worst {worst:.3g} on "
            f"{spread.get('worst_opening')}, over {n})")
    if peak_force_N is not None and worst is not None and 0 < worst < 1:
        implied = peak_force_N / worst
        where = ("above" if design_load_N is not None and implied > design_load_N
                 else "within")
        text += (f"; at the worst ratio this opening would load {implied:.4g} N, {where} "
                 "the design load")
    return text


def _spread(method: str) -> dict[str, Any]:
    return peak_force_spread(method)


def design_load(pred: Prediction, uncertainty: bool = True) -> DesignLoad:
    """The design load of one prediction by :data:`RULE`.

    uncertainty: also run the picked method on the published openings (``parafill
    validate``'s ratios, cached per process) for the load's spread.
    """
    peaks = candidates(pred.results)
    factor, source = safety_factor_of(pred.case.design.safety_factor)
    method = pick(peaks)
    notes: list[str] = []
    for name in preferred():
        if name in REGISTRY and name not in pred.results and name in pred.skipped:
            notes.append(f"{name} did not run ({' '.join(pred.skipped[name].split())}); "
                         "the largest opening load of the others is taken")
    checked = passed_over(pred.results)
    notes += [f"passed over: {why}" for why in checked.values()]
    passed = [k for k in pred.results if k not in peaks and k not in checked
              and getattr(pred.results[k], "peak_force_N", None) is not None]
    if passed:
        notes.append(f"not design loads: {', '.join(passed)} (the peak force is not an "
                     "opening load: see the method's caveat)")
    if method is None:
        notes.append("no method that ran gives an opening load: there is no design load")
        return DesignLoad(None, None, factor, source, None, candidates=peaks,
                          notes=tuple(notes))
    peak = peaks[method]
    load = factor * peak
    spread = _spread(method) if uncertainty else None
    if spread is not None:
        if not spread.get("n"):
            notes.append(f"parafill validate has no published opening that {method} runs "
                         "on: the load's uncertainty is not known")
        note = under_prediction_note(method, spread, peak, load)
        if note:
            notes.append(note)
    return DesignLoad(method, peak, factor, source, load, candidates=peaks,
                      uncertainty=spread, notes=tuple(notes))


def gives_a_load(pred: Prediction) -> bool:
    """Whether any method that ran gives a peak force (else there is no load to speak
    of, and the commands print no design load)."""
    return any(getattr(r, "peak_force_N", None) is not None for r in pred.results.values())


def design_dict(pred: Prediction, uncertainty: bool = True) -> dict[str, Any] | None:
    """:func:`design_load` as JSON, or None when no method that ran gives a peak force."""
    return design_load(pred, uncertainty).to_dict() if gives_a_load(pred) else None


def design_lines(data: Mapping[str, Any]) -> list[str]:
    """The design load in words (plain text; the commands print these lines): the
    load, the rule, the spread against the published openings, then the notes."""
    factor = f"{data['safety_factor']:g}"
    source = ("the case's" if data.get("safety_factor_source") == "case"
              else "default, " + str(data.get("safety_factor_source")))
    if data.get("method") is None:
        lines = [f"design load: none (rule: {data['rule']})"]
    else:
        lines = [f"design load: {data['design_load_N']:.5g} N = {factor} x "
                 f"{data['peak_force_N']:.5g} N, the peak of {data['method']} (rule: "
                 f"{data['rule']}; safety factor {factor}: {source})"]
    spread = data.get("uncertainty")
    if spread and spread.get("n"):
        lines.append(f"  its uncertainty, {data['method']} against {spread['n']} published "
                     f"openings (parafill validate): predicted/measured peak force median "
                     f"{spread['median_ratio']:.3g}, worst {spread['worst_ratio']:.3g} "
                     f"({spread['worst_opening']})")
    lines += [f"  {note}" for note in data.get("notes", ())]
    return lines
