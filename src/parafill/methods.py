"""The method registry: one :class:`Method` record per method parafill runs.

A record says what the method is (``name``, the JSON key; ``title``; ``doc``, its page
in docs/), what it needs from a case (``missing``: the case keys still missing after
the catalogue has filled the case, empty when it can run), how to run it on one case
(``run``) and on arrays of cases (``run_array``, or None: the batch then runs it case
by case), its result type, and ``flags``: the validity notes a careful engineer would
add beside its numbers, which may look at the other methods' results (written once on
arrays, ``array_flags``, which the batch adds to its warnings column).

``predict`` (:mod:`parafill.pipeline`), ``compare``, the batch, sweeps and Monte Carlo,
the CLI's method lists and ``docs/methods.md`` all read :data:`REGISTRY`. Adding a
method is one module (its runner) and one :func:`register` call here. The registry
imports the solvers; no solver imports the registry.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, replace
from typing import Any

from numpy.typing import NDArray

from .case_arrays import ArrayOutput, BoolArray, CaseArrays, Notes
from .errors import InputError
from .inputs import Case
from .method_rules import (
    FILL_CONSTANT_RATIO_WARNING,
    MASS_BALANCE_CAVEAT,
    _one_row,
    always,
    drag_area_growth_flags,
    empirical_flags,
    flags_drag_area_growth,
    flags_empirical,
    flags_mass_balance,
    flags_three_stage,
    knacke_design_check,
    linear_drag_area,
    mass_balance_flags,
    missing_drag_area_growth,
    missing_empirical,
    missing_knacke,
    missing_mass_balance,
    missing_pflanz,
    missing_three_stage,
    missing_two_body,
    never,
    pflanz_drag_area,
    pflanz_fill_time_from_n,
    three_stage_flags,
    two_body_fill_time_from_n,
)
from .results import (
    DragAreaGrowthResult,
    EmpiricalResult,
    KnackeResult,
    MassBalanceResult,
    MethodResult,
    PflanzResult,
    ThreeStageResult,
    TwoBodyResult,
)
from .solve import handbook
from .solve.trajectory import one_case
from .solve.trajectory.arrays import drag_area_growth_arrays
from .solve.two_body import run_two_body as run
from .solve.two_body.arrays import two_body_arrays

__all__ = ["FILL_CONSTANT_RATIO_WARNING", "MASS_BALANCE_CAVEAT", "REGISTRY", "Fit", "Method",
           "check_names", "fits", "get", "markdown_table", "names", "register", "_one_row"]

Runner = Callable[[Case], Any]
ArrayRunner = Callable[[CaseArrays], ArrayOutput]
Flags = Callable[[Case, Any, Mapping[str, Any]], list[str]]
#: The validity flags on arrays: (the cases, the method's output, every method's output
#: by name) -> the flags of each row (a row the method did not run on gets none).
ArrayFlags = Callable[[CaseArrays, ArrayOutput, Mapping[str, ArrayOutput]], Notes]
#: Where a method's peak force is no load to size by although it ran: (rows, every
#: method's result columns "<method>.<key>" on those rows) -> (the rows passed over,
#: why, in words). Read by the design-load rule (parafill.design), on one case (one
#: row) and on the batch's columns alike.
DesignCheck = Callable[[int, Mapping[str, NDArray[Any]]], tuple[BoolArray, str]]
#: A method's drag-area history for ``--histories`` when its result gives it by a law
#: rather than as an array: (result, case) -> (C_D S)(t) [m^2] on the result's time_s
#: grid, or None.
DragAreaHistory = Callable[[Any, Case], NDArray[Any] | None]


def no_flags(case: Case, result: Any, results: Mapping[str, Any]) -> list[str]:
    """No validity notes beyond the method's own warnings."""
    return []


@dataclass(frozen=True)
class Fit:
    """How ``parafill reconstruct`` and ``parafill calibrate`` fit a method to a record.

    run(opening, data, events, options): the fit, a
    :class:`parafill.calibrate.fit.MethodFit` (opening: the case's
    :class:`parafill.calibrate.forward.Opening`; data: the record's samples in the fit
    window, ``parafill.calibrate.fit.window_data``; events: its
    :class:`~parafill.records.events.TraceEvents`; options: the command's fit options
    by name, e.g. ``{"seed_parameter": "inflow_coefficient"}``, and the whole record,
    ``"record"``, and the fit window the command was given, ``"window_s"``, for a fit
    that reads the record beyond the opening's window); raises ParafillError
    when the method cannot be fitted to the case. rank: the fits run, print and are
    written in rising rank; where two fit the same case key the lower rank's value is
    the one written. held: the case keys of the fit (``MethodFit.case_keys``) each test
    keeps from its own fit when the other tests' shared values are tried on it
    (leave-one-out), e.g. the fill time Pflanz's fit was made with. fit_by_default:
    whether ``reconstruct`` and ``calibrate`` fit it when no method is named (False for
    the two-body fit: it runs the two-body solver a few hundred times, about 10-60 s).
    record_signal: its model gives what the record holds (the riser tension, or
    payload.mass times the body's sensed acceleration), so leave-one-out compares the
    peak of that signal, standing on the record's baseline (a drogue's pull before
    line stretch, which the model has not), with the record's peak.
    """

    run: Callable[..., Any]
    rank: int
    held: tuple[str, ...] = ()
    fit_by_default: bool = True
    record_signal: bool = False


def _calibrate_fit(function: str, module: str = "parafill.calibrate.methods",
                   **from_options: str) -> Callable[..., Any]:
    """``<module>.<function>(opening, data, events, **kwargs)``, the kwargs taken from
    the options by name (``argument="option"``), imported when called: calibrate reads
    this registry, so the registry names its fits and does not import them."""
    def run(opening: Any, data: Any, events: Any, options: Mapping[str, Any]) -> Any:
        found = importlib.import_module(module)
        kwargs = {arg: options[opt] for arg, opt in from_options.items() if opt in options}
        return getattr(found, function)(opening, data, events, **kwargs)

    run.__name__ = function
    return run


@dataclass(frozen=True)
class Method:
    """One registered method: everything parafill knows about it is on this record.

    name: JSON key and CLI name; title: one line, with its source; doc: its page
    (docs/...); needs: what it needs from a case, in words (for the docs and help);
    missing(case): what the case still lacks ("canopy.drag_area", ...),
    empty when the method can run; run(case): the result (raises ParafillError on bad
    input or a failed solve); run_array: the vectorised runner or None; result_type:
    the result's class (its fields' metadata carry the labels and units the tables,
    the report and the plots print, :mod:`parafill.labels`); flags(case, result,
    results): validity notes added to the
    result's warnings after every method has run; array_flags: the same flags on arrays
    (what the batch adds to its warnings column), or None; caveat: a statement about
    every result of the method, not a condition of a case (predict adds it to the
    result's warnings before the flags; a batch, sweep or Monte Carlo run states it
    once, in its table's ``attrs["caveats"]`` and the command's summary, rather than on
    every row of its warnings column), or None; opening_load: whether its
    ``peak_force_N`` is an opening load a design may be sized by (False for the seed
    model, whose peak is no opening load: the design-load rule, :mod:`parafill.design`,
    passes it over); design_check: the rows where the rule passes it over although it
    ran (a :data:`DesignCheck`), or None; design_first: the rule picks it before the
    largest peak where it ran (the two-body method: its peak is the riser's tension);
    slow_on_arrays: why a batch, sweep or Monte Carlo run without a method list leaves
    the method out although it runs on arrays (far slower than the others), or None.

    Presentation: short_title: its name in the report's tables and figures ("" = the
    title); label: its short name in plot legends ("" = its name); reference: the
    published sources the report prints for it.

    Validation and calibration: fill_time_from_n(result): True where this result's fill
    time was computed from the canopy's fill constant n, so ``parafill validate`` does
    not credit it as a prediction on an opening whose n was derived from its measured
    fill time; seed_model_basis: ``validate`` notes where an opening's canopy lies
    outside the seed model's basis (a circular canopy without a vent); fit: how
    ``reconstruct`` and ``calibrate`` fit it to a record (:class:`Fit`), or None;
    drag_area_history: its drag-area history for ``--histories`` when its result gives
    it by a law, not as a ``drag_area_m2`` array (a :data:`DragAreaHistory`), or None.
    """

    name: str
    title: str
    doc: str
    needs: str
    missing: Callable[[Case], list[str]]
    run: Runner
    run_array: ArrayRunner | None
    result_type: type[MethodResult]
    flags: Flags = no_flags
    array_flags: ArrayFlags | None = None
    caveat: str | None = None
    opening_load: bool = True
    design_check: DesignCheck | None = None
    design_first: bool = False
    slow_on_arrays: str | None = None
    short_title: str = ""
    label: str = ""
    reference: str = ""
    fill_time_from_n: Callable[[Any], bool] = never
    seed_model_basis: bool = False
    fit: Fit | None = None
    drag_area_history: DragAreaHistory | None = None

    @property
    def display_title(self) -> str:
        """The short title, else the title."""
        return self.short_title or self.title

    @property
    def legend(self) -> str:
        """The legend label, else the name."""
        return self.label or self.name


#: Every method, in the order predict and compare show them.
REGISTRY: dict[str, Method] = {}


def register(method: Method) -> Method:
    """Add ``method`` to :data:`REGISTRY` (replacing one of the same name)."""
    REGISTRY[method.name] = method
    return method


def names() -> tuple[str, ...]:
    """The registered method names, in order."""
    return tuple(REGISTRY)


def get(name: str) -> Method:
    """The record of ``name``; InputError naming the valid methods when unknown."""
    if not isinstance(name, str) or name not in REGISTRY:
        raise InputError("method", name, f"not a method; use one of {', '.join(REGISTRY)}")
    return REGISTRY[name]


def check_names(methods: Iterable[str] | None) -> tuple[str, ...]:
    """The methods to run: every registered one for None, else the given names, checked.

    A bare string, a non-iterable, an empty list or an unknown name is an InputError
    (``predict`` and ``run_batch`` agree: an empty list is not "all").
    """
    if methods is None:
        return names()
    if isinstance(methods, str | bytes):
        raise InputError("methods", methods, "must be a list of method names, e.g. "
                         f"[{methods!r}], or None for every method")
    try:
        given = tuple(methods)
    except TypeError:
        raise InputError("methods", methods, "must be a list of method names or None; "
                         f"methods are {', '.join(REGISTRY)}") from None
    if not given:
        raise InputError("methods", [], "give at least one method, or None for every "
                         f"method ({', '.join(REGISTRY)})")
    for name in given:
        get(name)
    return given


def fits(by_default: bool = False) -> tuple[str, ...]:
    """The methods ``reconstruct`` and ``calibrate`` can fit (a record with a
    :class:`Fit`), in the order of their ranks; with ``by_default`` only those they
    fit when no method is named (:attr:`Fit.fit_by_default`)."""
    fitted = [m for m in REGISTRY.values()
              if m.fit is not None and (m.fit.fit_by_default or not by_default)]
    return tuple(m.name for m in sorted(fitted, key=lambda m: m.fit.rank if m.fit else 0))


def title_of(name: str) -> str:
    """The display title of method ``name`` (:attr:`Method.display_title`; the name
    itself when it is not registered)."""
    return REGISTRY[name].display_title if name in REGISTRY else name


def label_of(name: str) -> str:
    """The legend label of method ``name`` (:attr:`Method.legend`; the name itself
    when it is not registered)."""
    return REGISTRY[name].legend if name in REGISTRY else name


# ---------------------------------------------------------------- one-case runners


def run_mass_balance(case: Case) -> MassBalanceResult:
    """The seed paper's mass-balance model (Eqs 1-21), with the inputs the catalogue gave."""
    from .solve.mass_balance import solve_mass_balance

    result = solve_mass_balance(case)
    sources = tuple((k, "catalogue") for k in ("suspension_line_length", "drag_area")
                    if k in case.catalogue_supplied)
    return replace(result, sources=sources) if sources else result


def mass_balance_arrays(inputs: CaseArrays) -> ArrayOutput:
    """The seed model on arrays (solve.mass_balance.arrays: the batch kernel, imported
    when first called)."""
    from .solve.mass_balance.arrays import mass_balance_arrays as run

    return run(inputs)


def run_drag_area_growth(case: Case) -> DragAreaGrowthResult | None:
    return one_case.run_drag_area_growth(case)


def run_two_body(case: Case) -> TwoBodyResult | None:
    """Body and canopy on an elastic riser (solve.two_body); None without a drag area
    or a fill constant."""
    return run(case)


def markdown_table() -> str:
    """The registry as the Markdown table of docs/methods.md (one row per method)."""
    rows = ["| method | what it is | needs from the case | array runner | result | docs |",
            "|---|---|---|---|---|---|"]
    for m in REGISTRY.values():
        arrays = "yes" if m.run_array is not None else "no (case by case)"
        page = m.doc.removeprefix("docs/")
        rows.append(f"| `{m.name}` | {m.title} | {m.needs} | {arrays} | "
                    f"`{m.result_type.__name__}` | [{page}]({page}) |")
    return "\n".join(rows) + "\n"


# ---------------------------------------------------------------- the records

register(Method(
    name="mass_balance", title="Mass-balance model (seed paper Eqs 1-21)",
    doc="docs/seed-model.md",
    needs="suspension_line_length, drag_area (or type), effective_porosity",
    missing=missing_mass_balance, run=run_mass_balance,
    run_array=mass_balance_arrays,  # the batch kernel (parafill.solve.mass_balance.batch)
    result_type=MassBalanceResult, flags=flags_mass_balance,
    array_flags=mass_balance_flags, caveat=MASS_BALANCE_CAVEAT, opening_load=False,
    short_title="Seed mass balance", label="seed mass balance",
    reference="Jon, Pak, Kim, Ri and Hwang, Study on the Method of Prediction of "
              "Complete Inflation Time of Parachute (the seed paper), Eqs 1-21: mass "
              "balance of the canopy air, motion of payload and added air "
              "(parafill docs/seed-model.md for the corrections to Eqs 16-17).",
    seed_model_basis=True,
    fit=Fit(_calibrate_fit("fit_mass_balance", parameter="seed_parameter"), rank=1),
    drag_area_history=linear_drag_area))
register(Method(
    name="empirical", title="Empirical fill time from the geometric porosity (paper Eq 22)",
    doc="docs/seed-model.md", needs="geometric_porosity",
    missing=missing_empirical, run=handbook.run_empirical,
    run_array=handbook.empirical_arrays, result_type=EmpiricalResult, flags=flags_empirical,
    array_flags=empirical_flags, short_title="Empirical (Eq 22)", label="empirical (Eq 22)",
    reference="The seed paper, Eq 22: fill time from the geometric porosity."))
register(Method(
    name="three_stage", title="Three-stage fill time (paper Eqs 23-24)",
    doc="docs/seed-model.md", needs="drag_area (or type); [three_stage] coefficients optional",
    missing=missing_three_stage, run=handbook.run_three_stage,
    run_array=handbook.three_stage_arrays, result_type=ThreeStageResult,
    flags=flags_three_stage, array_flags=three_stage_flags,
    short_title="Three-stage (Eqs 23-24)", label="three-stage (Eqs 23-24)",
    reference="The seed paper, Eqs 23-24: three-stage fill time (its ringslot "
              "coefficients unless the case gives others)."))
register(Method(
    name="knacke", title="Knacke fill constant, infinite-mass opening force (NWC TP 6575)",
    doc="docs/knacke.md",
    needs="fill_constant (or a type with one); C_x and drag_area for the force",
    missing=missing_knacke, run=handbook.run_knacke, run_array=handbook.knacke_arrays,
    result_type=KnackeResult, design_check=knacke_design_check,
    short_title="Knacke fill constant", label="Knacke",
    reference="T. W. Knacke, Parachute Recovery Systems Design Manual, NWC TP 6575 (Naval "
              "Weapons Center, 1991), printed pp. 5-43 and 5-44 (t_f = n D0/v_L, Table 5-6), "
              "infinite-mass opening force C_x q_L (C_D S).",
    fill_time_from_n=always))
register(Method(
    name="pflanz", title="Pflanz opening force, closed-form X1 (Knacke NWC TP 6575 Fig 5-51)",
    doc="docs/pflanz.md",
    needs="drag_area, opening_force_coefficient, growth_exponent (or type) and a fill time "
          "(model.pflanz_fill_time: Knacke's, the seed model's or a number)",
    missing=missing_pflanz, run=handbook.run_pflanz, run_array=handbook.pflanz_arrays,
    result_type=PflanzResult, short_title="Pflanz opening force", label="Pflanz",
    reference="E. Pflanz (1942), as presented in Knacke, NWC TP 6575 (1991), 'Pflanz "
              "method', Fig 5-51, printed p. 5-59: force-reduction factor X1 of the "
              "ballistic parameter A, here in closed form.",
    fill_time_from_n=pflanz_fill_time_from_n,
    fit=Fit(_calibrate_fit("fit_pflanz"), rank=2, held=("model.pflanz_fill_time",)),
    drag_area_history=pflanz_drag_area))
register(Method(
    name="drag_area_growth", title="Drag-area growth on a 2-D trajectory (CPAS form)",
    doc="docs/drag-area-growth.md",
    needs="drag_area and fill_constant (or type); growth_exponent, overinflation, "
          "[[reefing]] optional",
    missing=missing_drag_area_growth, run=run_drag_area_growth,
    run_array=drag_area_growth_arrays,  # the compiled kernel (solve/trajectory/kernel.py)
    result_type=DragAreaGrowthResult, flags=flags_drag_area_growth,
    array_flags=drag_area_growth_flags, short_title="Drag-area growth",
    label="drag-area growth + motion",
    reference="Drag-area growth (C_D S)(t) = (C_D S)(t/t_f)^j with t_f = n D/v at "
              "each stage's start, on a 2-D trajectory: L. M. Romero and E. S. Ray, "
              "Application of Statistically Derived CPAS Parachute Parameters (NASA "
              "JSC); J. G. Varela and E. S. Ray, Skipped Stage Modeling and Testing "
              "of the CPAS Main Parachutes (NASA NTRS 20130011109); the power law of "
              "Knacke, NWC TP 6575, Fig 5-51.",
    fill_time_from_n=always, fit=Fit(_calibrate_fit("fit_drag_area_growth"), rank=0)))
register(Method(
    name="two_body",
    title="Two bodies on an elastic riser: snatch and opening loads (AFFDL-TR-78-151 snatch "
          "model, CPAS drag-area growth)",
    doc="docs/two-body.md",
    needs="drag_area and fill_constant (or type); [riser], canopy.mass, payload.drag_area, "
          "deployment.snatch_velocity optional (stated defaults)",
    missing=missing_two_body, run=run_two_body,
    run_array=two_body_arrays,  # the compiled kernel (solve/two_body/kernel.py)
    result_type=TwoBodyResult, design_first=True,
    slow_on_arrays="its kernel resolves every riser oscillation, tens of times slower "
                   "than the other methods (benchmarks/bench_two_body.py)",
    short_title="Two bodies on an elastic riser", label="two bodies on an elastic riser",
    reference="Ewing, Bixby and Knacke, Recovery Systems Design Guide, AFFDL-TR-78-151 "
              "(1978), p. 337, eqs 7-4 to 7-7: the riser as Hooke's spring (the "
              "handbook's snatch model), with a dashpot of damping ratio zeta, "
              "parafill's choice (docs/two-body.md); the canopy's drag area by the "
              "drag-area-growth law above (or the seed model's, "
              "model.two_body_inflation).",
    fill_time_from_n=two_body_fill_time_from_n,
    fit=Fit(_calibrate_fit("fit_two_body", module="parafill.calibrate.two_body",
                           record="record", window_s="window_s"),
            rank=3, fit_by_default=False, record_signal=True)))
