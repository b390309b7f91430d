"""What each registered method needs from a case, and the validity flags it adds.

The functions the records of :mod:`parafill.methods` point at: ``missing_<method>``
(the case keys still missing after the catalogue has filled the case),
``<method>_flags`` (the validity notes on arrays, what the batch adds to its warnings
column) and their one-case forms ``flags_<method>`` (the same notes on the case's
one-row arrays, so predict and the batch give the same text), the seed model's
caveat and Knacke's design check. Nothing here imports the registry.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .case_arrays import ArrayOutput, BoolArray, CaseArrays, Notes
from .inputs import Case, ThreeStage
from .solve.handbook import INFINITE_MASS_X1_WARNING

#: The seed model's effective fill constant n_eff = t_f v_L / D0 is flagged when it
#: differs from the handbook n for the canopy by more than this factor either way.
#: parafill's threshold, not a published one: Knacke's Table 5-6 constants for one
#: canopy type span about this much between sources and tests.
FILL_CONSTANT_RATIO_WARNING: float = 1.5


# ---------------------------------------------------------------- what each method needs


def _missing_canopy(case: Case, keys: Iterable[str]) -> list[str]:
    out = []
    for key in keys:
        if getattr(case.canopy, key) is None:
            out.append(f"canopy.{key}")
    return out


def _fill_constant_hint(case: Case) -> str:
    if case.canopy.type is not None:
        return f"canopy.fill_constant (the catalogue gives none for {case.canopy.type})"
    return "canopy.fill_constant (or a canopy.type with a published fill constant)"


def missing_mass_balance(case: Case) -> list[str]:
    return _missing_canopy(case, ("suspension_line_length", "drag_area", "effective_porosity"))


def missing_empirical(case: Case) -> list[str]:
    return _missing_canopy(case, ("geometric_porosity",))


def missing_three_stage(case: Case) -> list[str]:
    return _missing_canopy(case, ("drag_area",))


def missing_knacke(case: Case) -> list[str]:
    return [] if case.canopy.fill_constant is not None else [_fill_constant_hint(case)]


def missing_pflanz(case: Case) -> list[str]:
    out = _missing_canopy(case, ("drag_area", "opening_force_coefficient", "growth_exponent"))
    choice = case.model.pflanz_fill_time
    if choice == "knacke" and case.canopy.fill_constant is None:
        where = (f"the catalogue gives none for {case.canopy.type}"
                 if case.canopy.type is not None else "or a canopy.type with one")
        out.append(f"canopy.fill_constant (for Knacke's fill time, {where}; or set "
                   "model.pflanz_fill_time)")
    elif choice == "mass_balance":
        out += [k for k in missing_mass_balance(case) if k not in out]
    return out


def missing_drag_area_growth(case: Case) -> list[str]:
    out = _missing_canopy(case, ("drag_area",))
    if case.canopy.fill_constant is None:
        out.append(_fill_constant_hint(case))
    return out


def missing_two_body(case: Case) -> list[str]:
    """drag_area_growth's needs; with model.two_body_inflation = "mass_balance" the seed
    model's too (the canopy mass and the riser have stated defaults)."""
    out = missing_drag_area_growth(case)
    if case.model.two_body_inflation == "mass_balance":
        out += [k for k in missing_mass_balance(case) if k not in out]
    return out


# ---------------------------------------------------------------- validity flags
# Each method's flags are written once, on arrays (``<method>_flags``: what the batch adds
# to its warnings column); the one-case ``flags_<method>`` used by predict runs them on
# the case's one-row arrays, so predict and the batch give the same text.


def _one_row(result: Any, keys: tuple[str, ...], **extras: Any) -> ArrayOutput:
    """A one-case result as the one-row output the array flags read (None -> NaN)."""
    def cell(value: Any) -> NDArray[Any]:
        if isinstance(value, str):
            return np.array([value], dtype=object)
        return np.array([np.nan if value is None else float(value)])

    output = ArrayOutput({k: cell(getattr(result, k)) for k in keys}, np.array([True]))
    output.extras.update({k: cell(v) for k, v in extras.items()})
    return output


def _reefed_flags(notes: Notes, inputs: CaseArrays, ran: BoolArray, method: str) -> None:
    notes.warn(ran & inputs.reefed, (
        f"the case is reefed; the {method} fill time is for the unreefed canopy filling "
        "from line stretch, not the reefed opening (see drag_area_growth for the stages)"))


#: The seed model's caveat (Method.caveat): true of every result, so stated once a run.
MASS_BALANCE_CAVEAT = (
    "peak_force_N is the drag of a canopy whose drag area only grows to (C_D S)max, with "
    "no overinflation: it is not an opening load and is below measured ones "
    "(docs/seed-model.md, 'No overinflation'); size hardware by pflanz or "
    "drag_area_growth, which under-predict the published openings too (parafill validate: "
    "median predicted/measured peak force below 1, docs/design-load.md), or by the design "
    "load")


def mass_balance_flags(inputs: CaseArrays, own: ArrayOutput,
                       outputs: Mapping[str, ArrayOutput]) -> Notes:
    """n_eff against the handbook n; reefing. (That the peak force is no opening load is
    the method's caveat, MASS_BALANCE_CAVEAT.)"""
    notes = Notes(inputs.n)
    ran = own.ran
    n_ref = inputs.values["canopy.fill_constant"]
    n_eff = own.columns["effective_fill_constant"]
    limit = FILL_CONSTANT_RATIO_WARNING
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = n_eff / n_ref
        off = (ran & ~np.isnan(n_ref) & np.isfinite(n_eff) & (n_eff > 0)
               & ~((1 / limit <= ratio) & (ratio <= limit)))
    head = "the seed model's effective fill constant n_eff = t_f v_L / D0 = {:.3g} is {:.2g} times "
    tail = (f" (more than a factor of {limit:g} off): its fill time disagrees with the "
            "handbook's for this canopy")
    catalogue = inputs.supplied("fill_constant")
    notes.warn(off & catalogue, head + "the catalogue's n = {:g} for {}" + tail, n_eff, ratio,
               n_ref, inputs.text["canopy.type"])
    notes.warn(off & ~catalogue, head + "the case's fill_constant n = {:g}" + tail, n_eff,
               ratio, n_ref)
    _reefed_flags(notes, inputs, ran, "seed model's")
    return notes


def flags_mass_balance(case: Case, result: Any, results: Mapping[str, Any]) -> list[str]:
    """:func:`mass_balance_flags` of one case."""
    own = _one_row(result, ("effective_fill_constant",))
    return mass_balance_flags(CaseArrays.from_case(case), own, {}).row(0)


def empirical_flags(inputs: CaseArrays, own: ArrayOutput,
                    outputs: Mapping[str, ArrayOutput]) -> Notes:
    """Reefing."""
    notes = Notes(inputs.n)
    _reefed_flags(notes, inputs, own.ran, "Eq 22")
    return notes


def flags_empirical(case: Case, result: Any, results: Mapping[str, Any]) -> list[str]:
    """:func:`empirical_flags` of one case."""
    return empirical_flags(CaseArrays.from_case(case), _one_row(result, ()), {}).row(0)


_RINGSLOT_FIT = tuple(float(ThreeStage.model_fields[k].default) for k in (
    "initial_stage_coefficient", "final_stage_coefficient", "initial_area_fraction"))


def three_stage_flags(inputs: CaseArrays, own: ArrayOutput,
                      outputs: Mapping[str, ArrayOutput]) -> Notes:
    """The paper's coefficients are a ringslot fit; reefing.

    The text depends on the canopy type only (a row is flagged when its coefficients
    equal the defaults, which are not zero, so they are the defaults), so it is
    written once per type."""
    notes = Notes(inputs.n)
    used = [inputs.value_or(f"three_stage.{k}", d) for k, d in zip(
        ("initial_stage_coefficient", "final_stage_coefficient", "initial_area_fraction"),
        _RINGSLOT_FIT, strict=True)]
    types = inputs.text["canopy.type"]
    fit = own.ran & np.logical_and.reduce([u == d for u, d in zip(used, _RINGSLOT_FIT,
                                                                  strict=True)])
    flagged = fit & (types != "ringslot")
    texts = np.full(inputs.n, None, dtype=object)
    for kind in set(types[flagged].tolist()):
        canopy = f"a {kind} canopy" if kind is not None else "a canopy of no given type"
        texts[flagged & (types == kind)] = (
            f"the three-stage coefficients (lambda_m = {_RINGSLOT_FIT[0]:g}, lambda_m3 = "
            f"{_RINGSLOT_FIT[1]:g}, stage 1 to {_RINGSLOT_FIT[2]:g} of the drag area) are the "
            f"seed paper's fit to ringslot canopies; for {canopy} the fill time is an "
            "extrapolation (give three_stage coefficients fitted to this type)")
    notes.warn(flagged, "{}", texts)
    _reefed_flags(notes, inputs, own.ran, "three-stage")
    return notes


def flags_three_stage(case: Case, result: Any, results: Mapping[str, Any]) -> list[str]:
    """:func:`three_stage_flags` of one case."""
    return three_stage_flags(CaseArrays.from_case(case), _one_row(result, ()), {}).row(0)


def drag_area_growth_flags(inputs: CaseArrays, own: ArrayOutput,
                           outputs: Mapping[str, ArrayOutput]) -> Notes:
    """Why its fill time differs from Knacke's row below 150 ft/s (unreefed rows, when
    knacke ran on the row with its low-speed form). Reads own.extras: the full stage's
    planned fill time ``stage_fill_time_s`` and ``stage_fill_constant``, and
    ``stage_count``."""
    notes = Notes(inputs.n)
    knacke = outputs.get("knacke")
    if knacke is None:
        return notes
    extras = own.extras
    low = (own.ran & knacke.ran & (knacke.columns["fill_time_form"] == "low-speed")
           & (extras["stage_count"] == 1))
    # fill_time_s is NaN when the ground came before the opening; the stage's planned
    # t_f (Knacke's linear form, which this note is about) is still defined.
    fill_time = own.columns["fill_time_s"]
    fill_time = np.where(np.isnan(fill_time), extras["stage_fill_time_s"], fill_time)
    notes.warn(low, "its fill time ({:.4g} s) is Knacke's linear form t_f = n D0/v_L with n = "
               "{:g}; the knacke row ({:.4g} s) uses Knacke's low-speed form for solid flat "
               "circular canopies below 150 ft/s (45.72 m/s), hence the two fill times",
               fill_time, extras["stage_fill_constant"], knacke.columns["fill_time_s"])
    return notes


def flags_drag_area_growth(case: Case, result: Any, results: Mapping[str, Any]) -> list[str]:
    """:func:`drag_area_growth_flags` of one case."""
    last = result.stages[-1] if result.stages else None
    own = _one_row(result, ("fill_time_s",),
                   stage_fill_time_s=None if last is None else last.fill_time_s,
                   stage_fill_constant=None if last is None else last.fill_constant,
                   stage_count=len(result.stages))
    knacke = results.get("knacke")
    outputs = {} if knacke is None else {
        "knacke": _one_row(knacke, ("fill_time_s", "fill_time_form"))}
    return drag_area_growth_flags(CaseArrays.from_case(case), own, outputs).row(0)


def knacke_design_check(n: int, columns: Mapping[str, NDArray[Any]]
                        ) -> tuple[BoolArray, str]:
    """Knacke's infinite-mass force C_x q (C_D S) is Pflanz's with X1 = 1: on the rows
    where pflanz ran and its X1 is below INFINITE_MASS_X1_WARNING (the warning knacke
    itself gives), the payload slows during the fill and Knacke's peak is an upper
    bound, not the load; the design-load rule passes it over there."""
    x1 = columns.get("pflanz.reduction_factor_x1")
    if x1 is None:
        return np.zeros(n, dtype=bool), ""
    x1 = np.asarray(x1, dtype=float)
    with np.errstate(invalid="ignore"):
        slow = np.isfinite(x1) & (x1 < INFINITE_MASS_X1_WARNING)
    return slow, (f"knacke's infinite-mass force is an upper bound here (pflanz's X1 < "
                  f"{INFINITE_MASS_X1_WARNING:g}: the payload slows during the fill)")


# ---------------------------------------------------------------- validation and histories


def never(result: Any) -> bool:
    """Method.fill_time_from_n of a method whose fill time never comes from n."""
    return False


def always(result: Any) -> bool:
    """Method.fill_time_from_n of a method whose fill time is t_f = n D0/v_L (Knacke,
    drag-area growth)."""
    return True


def pflanz_fill_time_from_n(result: Any) -> bool:
    """Pflanz's fill time comes from n when it is Knacke's (model.pflanz_fill_time)."""
    return getattr(result, "fill_time_source", "") == "knacke"


def two_body_fill_time_from_n(result: Any) -> bool:
    """The two-body method's fill time is the drag-area-growth law's, t_f = n D0/v_L,
    unless the seed model drove its inflation (model.two_body_inflation)."""
    return getattr(result, "inflation", "") != "mass_balance"


def _fill_fraction(result: Any, case: Case) -> tuple[float, NDArray[Any]] | None:
    """((C_D S)max [m^2], t/t_f on the result's time grid), or None when the case has no
    drag area or the result no fill time."""
    drag_area = case.canopy.drag_area
    if drag_area is None or not getattr(result, "fill_time_s", None):
        return None
    return drag_area, np.asarray(result.time_s, dtype=float) / float(result.fill_time_s)


def linear_drag_area(result: Any, case: Case) -> NDArray[Any] | None:
    """The seed model's drag area, linear in T = t/t_f: (C_D S)max T (paper Eq 19)."""
    found = _fill_fraction(result, case)
    return None if found is None else found[0] * found[1]


def pflanz_drag_area(result: Any, case: Case) -> NDArray[Any] | None:
    """Pflanz's growth law (Knacke NWC TP 6575, Fig 5-51): (C_D S)max (t/t_f)^j."""
    found = _fill_fraction(result, case)
    return None if found is None else found[0] * found[1] ** float(result.growth_exponent)
