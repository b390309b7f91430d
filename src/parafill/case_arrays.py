"""Many cases as SI arrays: what a method's array runner reads, and what it returns.

:class:`CaseArrays` is the array counterpart of :class:`parafill.inputs.Case`: one
float array per numeric case key (dotted path as in the case file, NaN = not given),
one object array per text key, the air density, and which canopy keys the catalogue
filled. Rows are assumed validated (``active`` marks the rows to compute; the others
are left empty). :meth:`CaseArrays.from_case` makes the one-row arrays of a Case, so a
one-case runner and the batch run the same closed form.

:class:`ArrayOutput` is what an array runner returns: result columns under the JSON
keys of the method's result (NaN, or None for text, where a row has no result), the
rows that have a result, and per-row warnings and errors.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .fields import FIELDS
from .filled import FilledArrays
from .inputs import Case
from .notes import Notes

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
ObjectArray = NDArray[np.object_]

__all__ = ["ARRAY_PATHS", "ONE_BY_ONE", "TEXT_PATHS", "ArrayOutput", "CaseArrays", "Notes",
           "nan_columns", "per_distinct_value"]

#: Numeric case keys carried as arrays (the reefing stages are per-stage tables, not
#: columns: a reefed case is marked by ``reefed``).
ARRAY_PATHS: tuple[str, ...] = tuple(p for p in FIELDS if not p.startswith("reefing."))
#: The ``ArrayOutput.extras`` key of the rows an array runner leaves to the method's
#: one-case runner (the batch runs those rows one by one).
ONE_BY_ONE: str = "run_one_by_one"
#: Text keys carried as arrays.
TEXT_PATHS: tuple[str, ...] = ("canopy.type", "model.added_mass", "model.fill_time_search",
                               "model.pflanz_fill_time", "model.fill_constant_convention",
                               "model.two_body_inflation", "riser.material")


@dataclass
class CaseArrays:
    """n cases in SI: the one "many cases" type (the batch's rows, a sweep's grid, a
    case's one row).

    values: dotted path -> float array (NaN = not given; defaults of inputs.py not
    applied); text: dotted path -> object array (None = not given) for TEXT_PATHS,
    where ``model.pflanz_fill_time`` is "knacke", "mass_balance" or "given" (the given
    time [s] is then in ``values["model.pflanz_fill_time"]``); density [kg/m^3] at line
    stretch; catalogue_supplied: canopy key -> rows whose value came from the catalogue;
    reefed: rows with reefing stages; active: rows to compute (validated, without an
    error); case_of: each row's Case, for the rows a method solves one by one
    (:meth:`case`); filled: the catalogue's values that are no case key
    (:class:`parafill.filled.FilledArrays`, filled at the input edge by
    :func:`parafill.catalogue.fill.fill_arrays`); errors: row -> its input errors (a
    row with one is not active); given_text: the text cells as given (None: not given;
    what :meth:`row_dict` writes).
    """

    values: Mapping[str, FloatArray]
    text: Mapping[str, ObjectArray]
    density: FloatArray
    catalogue_supplied: dict[str, BoolArray]
    reefed: BoolArray
    active: BoolArray
    #: Row -> its validated Case (for a method that solves some rows one by one);
    #: None when the arrays were not made from cases (:meth:`case` then raises).
    case_of: Callable[[int], Case] | None = field(default=None, repr=False)
    filled: FilledArrays = field(default=None, repr=False)  # type: ignore[assignment]
    errors: defaultdict[int, list[str]] = field(default_factory=lambda: defaultdict(list),
                                                repr=False)
    given_text: Mapping[str, ObjectArray] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        if self.filled is None:
            self.filled = FilledArrays.empty(self.n)

    @property
    def n(self) -> int:
        return int(self.density.shape[0])

    def given(self, path: str) -> BoolArray:
        """Rows where ``path`` has a value (and that are active)."""
        return self.active & ~np.isnan(self.values[path])

    def supplied(self, key: str) -> BoolArray:
        """Rows whose canopy ``key`` came from the catalogue."""
        found = self.catalogue_supplied.get(key)
        return np.zeros(self.n, dtype=bool) if found is None else found

    def case(self, i: int) -> Case:
        """The validated Case of row ``i`` (raises ParafillError for a row that is not
        one, ValueError when the arrays carry no cases)."""
        if self.case_of is None:
            raise ValueError("these CaseArrays were made without their cases")
        return self.case_of(i)

    def value_or(self, path: str, default: float | FloatArray) -> FloatArray:
        """``values[path]`` with the rows not given set to ``default``."""
        arr = self.values[path]
        return np.where(np.isnan(arr), default, arr)

    def error_rows(self) -> BoolArray:
        """Rows with an input error."""
        bad = np.zeros(self.n, dtype=bool)
        bad[[i for i, e in self.errors.items() if e]] = True
        return bad

    def row_dict(self, i: int) -> dict[str, Any]:
        """Row ``i`` as a nested case dict (what a case file would hold): the values
        given, not those the catalogue filled (the Case built from it is filled again,
        and says so, as a case file naming the type would be)."""
        out: dict[str, Any] = {s: {} for s in ("canopy", "payload", "deployment", "model",
                                                "three_stage")}
        for path, arr in self.values.items():
            if path not in FIELDS or np.isnan(arr[i]):
                continue
            section, key = path.split(".")
            supplied = self.catalogue_supplied.get(key) if section == "canopy" else None
            if supplied is None or not supplied[i]:
                out.setdefault(section, {})[key] = float(arr[i])  # riser, design: if given
        for path, texts in self.given_text.items():
            if texts[i] is not None:
                if "." in path:
                    section, key = path.split(".")
                    out.setdefault(section, {})[key] = texts[i]
                else:
                    out[path] = texts[i]
        return out

    @classmethod
    def from_case(cls, case: Case) -> CaseArrays:
        """The one-row arrays of ``case`` (filled at the input edge, if it was)."""
        values: dict[str, FloatArray] = {}
        for path in ARRAY_PATHS:
            section, key = path.split(".")
            value = getattr(getattr(case, section), key)
            values[path] = np.array([np.nan if value is None else float(value)])
        pflanz = case.model.pflanz_fill_time
        given = not isinstance(pflanz, str)
        values["model.pflanz_fill_time"] = np.array([float(pflanz) if given else np.nan])
        text = {
            "canopy.type": np.array([case.canopy.type], dtype=object),
            "model.added_mass": np.array([case.model.added_mass], dtype=object),
            "model.fill_time_search": np.array([case.model.fill_time_search], dtype=object),
            "model.pflanz_fill_time": np.array(["given" if given else pflanz], dtype=object),
            "model.fill_constant_convention": np.array([case.model.fill_constant_convention],
                                                       dtype=object),
            "model.two_body_inflation": np.array([case.model.two_body_inflation],
                                                 dtype=object),
            "riser.material": np.array([case.riser.material], dtype=object),
        }
        supplied = {k: np.array([True]) for k in case.catalogue_supplied}
        return cls(values, text, np.array([case.deployment.density]), supplied,
                   np.array([bool(case.reefing)]), np.array([True]),
                   case_of=lambda i: case, filled=FilledArrays.of(case.catalogue))


@dataclass
class ArrayOutput:
    """What an array runner returns for n cases.

    columns: JSON key -> array of n (float, NaN where no value; or object, None);
    ran: rows that have a result; warnings: the rows' warnings (:class:`Notes`);
    errors: row -> messages (a row with an error has no result); extras: arrays a
    method's validity flags read that are not result columns (e.g. the trajectory's
    planned fill time).
    """

    columns: dict[str, NDArray[Any]]
    ran: BoolArray
    warnings: Notes = field(init=False)
    errors: defaultdict[int, list[str]] = field(default_factory=lambda: defaultdict(list))
    extras: dict[str, NDArray[Any]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.warnings = Notes(int(np.shape(self.ran)[0]))

    def warn(self, rows: BoolArray, template: str, *values: NDArray[Any] | float) -> None:
        """:meth:`Notes.warn` on this output's warnings."""
        self.warnings.warn(rows, template, *values)

    def row(self, i: int) -> dict[str, Any]:
        """Row ``i`` as plain Python values (NaN -> None)."""
        out: dict[str, Any] = {}
        for key, arr in self.columns.items():
            value = arr[i]
            if isinstance(value, np.generic):
                value = value.item()
            if isinstance(value, float) and np.isnan(value):
                value = None
            out[key] = value
        return out


def per_distinct_value(message: Callable[[float], str | None], values: FloatArray,
                       rows: BoolArray) -> tuple[BoolArray, ObjectArray]:
    """``message(value)`` on the rows of ``rows``, called once per distinct value:
    (the rows it gave a text for, the texts, None elsewhere)."""
    texts = np.full(values.shape, None, dtype=object)
    index = np.flatnonzero(rows)
    unique, inverse = np.unique(values[index], return_inverse=True)
    found = np.array([message(v) for v in unique.tolist()] + [None], dtype=object)
    texts[index] = found[:-1][inverse.ravel()]
    return texts != None, texts  # noqa: E711 (elementwise)


def nan_columns(n: int, keys: tuple[str, ...], text: tuple[str, ...] = ()) -> dict[str, Any]:
    """Empty result columns: NaN for ``keys``, None for the ``text`` keys."""
    out: dict[str, Any] = {k: np.full(n, np.nan) for k in keys}
    out.update({k: np.full(n, None, dtype=object) for k in text})
    return out
