"""The input side of :mod:`parafill.many.batch`: a chunk of rows read into SI arrays,
validated and filled from the catalogue, vectorised.

:func:`parse_chunk` reads a frame's columns (the case keys' flat names of
:mod:`parafill.io.fields`; SI numbers or unit strings, NaN/None = not given) into
a :class:`~parafill.case_arrays.CaseArrays` with its rows' input errors. The valid
ranges, required keys, text choices and defaults are read from the pydantic field
metadata of :mod:`parafill.inputs` (:func:`field_bounds`, :func:`text_choices`,
:func:`text_default`) and checked with numpy masks (:func:`out_of_range`); the
catalogue fills the valid rows column-wise (:func:`parafill.catalogue.fill.fill_arrays`);
only the rows a mask flags, and rows naming an unknown canopy type or whose filled
values are out of range, are built as :class:`~parafill.inputs.Case` objects, to get
the exact message (or the values their Case gets).
"""

from __future__ import annotations

import datetime as _dt
import functools
from collections import defaultdict
from collections.abc import Mapping
from typing import Any, Literal, get_args, get_origin

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from ..case_arrays import CaseArrays
from ..errors import InputError, ParafillError
from ..inputs import Case
from ..io.fields import COLUMNS, FIELDS, TEXT_FIELDS, FieldSpec

FloatArray = NDArray[np.float64]
#: Numeric case keys a batch row can carry (reefing stages are not columns).
NUMERIC_PATHS: tuple[str, ...] = tuple(p for p in FIELDS if not p.startswith("reefing."))


# ----------------------------------------------------------------------------- field rules
def _field_info(path: str) -> Any:
    section, key = path.split(".")
    model = Case.model_fields[section].annotation
    return model.model_fields[key]  # type: ignore[union-attr]


@functools.cache
def field_bounds(path: str) -> tuple[dict[str, float], bool]:
    """({"gt"|"ge"|"lt"|"le": bound}, required) of a numeric key, from :mod:`parafill.inputs`."""
    info = _field_info(path)
    bounds: dict[str, float] = {}
    for meta in info.metadata:
        for op in ("gt", "ge", "lt", "le"):
            if getattr(meta, op, None) is not None:
                bounds[op] = float(getattr(meta, op))
    return bounds, bool(info.is_required())


@functools.cache
def text_choices(path: str) -> tuple[str, ...] | None:
    """The allowed values of a text key (its Literal), or None when any text goes."""
    if "." not in path:
        return None
    annotation = _field_info(path).annotation
    return tuple(get_args(annotation)) if get_origin(annotation) is Literal else None


def text_default(path: str) -> Any:
    return _field_info(path).default if "." in path else None


def out_of_range(path: str, values: FloatArray) -> NDArray[np.bool_]:
    """Rows whose value breaks the key's range (NaN = not given: bad only if required)."""
    bounds, required = field_bounds(path)
    given = ~np.isnan(values)
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(values)
        for op, bound in bounds.items():
            ok &= {"gt": np.greater, "ge": np.greater_equal,
                   "lt": np.less, "le": np.less_equal}[op](values, bound)
    bad = given & ~ok
    if required:
        bad |= ~given
    return bad


# ----------------------------------------------------------------------------- row cases
def _row_case(arrays: CaseArrays, cases: dict[int, Case], i: int) -> Case:
    """The validated Case of row ``i`` (built once, from :meth:`CaseArrays.row_dict`,
    and filled from the catalogue as a case file is); raises ParafillError."""
    if i not in cases:
        from ..io.case_file import case_from_dict

        cases[i] = case_from_dict(arrays.row_dict(i))
    return cases[i]


def _store_case_values(arrays: CaseArrays, i: int, case: Case) -> None:
    """Write the case's values (e.g. filled from the catalogue) back into row ``i``, and
    mark the canopy keys the catalogue filled."""
    for path in NUMERIC_PATHS:
        section, key = path.split(".")
        value = getattr(getattr(case, section), key)
        arrays.values[path][i] = np.nan if value is None else float(value)
    for key in case.catalogue_supplied:
        arrays.catalogue_supplied.setdefault(key, np.zeros(arrays.n, dtype=bool))[i] = True


def _parse_numeric(column: pd.Series, spec: FieldSpec,
                   errors: defaultdict[int, list[str]]) -> FloatArray:
    from ..io.units import to_si

    if pd.api.types.is_numeric_dtype(column) and not pd.api.types.is_bool_dtype(column):
        return column.to_numpy(dtype=float, na_value=np.nan, copy=True)  # a writable copy
    present = column.notna().to_numpy()
    kinds = _not_number_kinds(column, present)
    if kinds is not None:  # true/false, dates and time spans are not numbers (pandas
        unit = f" [{spec.unit}]" if spec.unit else ""
        for i in np.flatnonzero(kinds != ""):  # would read True as 1, a date as its ns)
            errors[int(i)].append(str(InputError(
                spec.path, _shown(column.iat[int(i)]), f"must be a number{unit}, not "
                + kinds[i])))
        present = present & (kinds == "")
        column = column.where(kinds == "")
    values = np.array(pd.to_numeric(column, errors="coerce").to_numpy(dtype=float,
                                                                       na_value=np.nan))
    for i in np.flatnonzero(np.isnan(values) & present):
        try:
            values[i] = to_si(spec, column.iat[int(i)], spec.path)
        except InputError as exc:
            errors[int(i)].append(str(exc))
    return values


#: What a cell that is not a number holds, by its type (a Parquet or typed column).
_NOT_NUMBER: tuple[tuple[tuple[type, ...], str], ...] = (
    ((bool, np.bool_), "a true/false value"),
    ((_dt.datetime, _dt.date, _dt.time, np.datetime64), "a date or time of day"),
    ((_dt.timedelta, np.timedelta64), "a time span"),
)


def _shown(value: Any) -> Any:
    """A cell as an error message shows it: True, not np.True_; a date as written."""
    return bool(value) if isinstance(value, bool | np.bool_) else str(value)


def _not_number_kinds(column: pd.Series, present: NDArray[np.bool_]
                      ) -> NDArray[np.object_] | None:
    """Per row, what a cell holds that is not a number ("" for anything else); None
    when no cell is such (the common case, checked by the column's dtype first)."""
    types = pd.api.types
    kind = ("a true/false value" if types.is_bool_dtype(column)
            else "a date or time of day" if types.is_datetime64_any_dtype(column)
            else "a time span" if types.is_timedelta64_dtype(column) else None)
    if kind is not None:
        return np.where(present, kind, "").astype(object)
    if column.dtype != object:
        return None
    out = np.full(len(column), "", dtype=object)
    for i, value in enumerate(column.to_numpy(dtype=object)):
        for classes, name in _NOT_NUMBER:
            if isinstance(value, classes):
                out[i] = name
                break
    return out if (out != "").any() else None


def _is_none(arr: NDArray[np.object_]) -> NDArray[np.bool_]:
    return np.asarray(pd.isna(arr), dtype=bool)


def _parse_text(column: pd.Series | None, n: int) -> tuple[NDArray[np.object_],
                                                            NDArray[np.bool_]]:
    """(the cells as str, None where not given; where a cell is given)."""
    out = np.full(n, None, dtype=object)
    if column is None:
        return out, np.zeros(n, dtype=bool)
    present = column.notna().to_numpy()
    values = column.to_numpy(dtype=object)[present]
    if isinstance(column.dtype, pd.StringDtype):  # str already: no conversion to make
        out[present] = values
    else:  # a CSV reader may have typed a column of names such as 1, 2 as numbers
        out[present] = [str(x) for x in values]
    return out, present


def parse_chunk(frame: pd.DataFrame, row_errors: Mapping[int, str] | None = None
                ) -> CaseArrays:
    """Read a chunk's columns into SI arrays, validate every row and fill it from the
    catalogue (:func:`parafill.catalogue.fill.fill_arrays`): the chunk as
    :class:`~parafill.case_arrays.CaseArrays`, its input errors in ``errors`` (a row
    with one is not ``active``), each row's Case by :meth:`CaseArrays.case`, its air
    density left to the caller (NaN). ``row_errors``: messages for rows (by position)
    known to be bad already (malformed in the file); those rows are not validated
    further."""
    n = len(frame)
    by_path = {COLUMNS[c]: c for c in frame.columns}
    errors: defaultdict[int, list[str]] = defaultdict(list)
    for i, message in (row_errors or {}).items():
        errors[i].append(message)
    values: dict[str, FloatArray] = {}
    for path in NUMERIC_PATHS:
        col = by_path.get(path)
        values[path] = (np.full(n, np.nan) if col is None
                        else _parse_numeric(frame[col], FIELDS[path], errors))
    given: dict[str, NDArray[np.bool_]] = {}
    text: dict[str, NDArray[np.object_]] = {}
    raw_text: dict[str, NDArray[np.object_]] = {}
    for path in TEXT_FIELDS:
        col = by_path.get(path)
        raw, given[path] = _parse_text(None if col is None else frame[col], n)
        raw_text[path] = raw
        default = text_default(path)
        text[path] = (np.where(given[path], raw, default) if col is not None
                      else np.full(n, default, dtype=object))
    text["model.pflanz_fill_time"] = np.full(n, "knacke", dtype=object)  # not a column
    values["model.pflanz_fill_time"] = np.full(n, np.nan)
    arrays = CaseArrays(values, text, np.full(n, np.nan), {}, np.zeros(n, dtype=bool),
                        np.ones(n, dtype=bool), errors=errors, given_text=raw_text)
    cases: dict[int, Case] = {}
    arrays.case_of = functools.partial(_row_case, arrays, cases)
    _validate(arrays, {path for path in NUMERIC_PATHS if path in by_path}, given)
    arrays.active = ~arrays.error_rows()
    return arrays


def _flag_rows(chunk: CaseArrays, columns: set[str],
               text_given: Mapping[str, NDArray[np.bool_]]) -> NDArray[np.bool_]:
    """Rows a vectorised check finds invalid (ranges, one density, text choices).
    ``columns``: the numeric keys the frame has a column for (the others are not given
    on any row: bad only if required); ``text_given``: per text key, the rows that give
    it (the others hold the key's default)."""
    flagged = chunk.error_rows()
    for path in NUMERIC_PATHS:
        if path in columns:
            flagged |= out_of_range(path, chunk.values[path])
        elif field_bounds(path)[1]:  # required, and no column for it
            flagged[:] = True
    # Deployment: exactly one of density_ratio and altitude (inputs.Deployment._one_density)
    flagged |= (~np.isnan(chunk.values["deployment.density_ratio"])
                == ~np.isnan(chunk.values["deployment.altitude"]))
    for path in TEXT_FIELDS:
        arr = chunk.text[path]
        choices = text_choices(path)
        given = text_given[path]
        default = text_default(path)
        if choices is not None:
            if given.any():
                flagged |= ~pd.Series(arr, dtype=object).isin(choices).to_numpy()
            elif default not in choices:
                flagged[:] = True
        elif default is not None and not isinstance(default, str):
            flagged |= ~given  # a given cell is str (_parse_text); the others the default
    return flagged


def _validate(chunk: CaseArrays, columns: set[str] | None = None,
              text_given: Mapping[str, NDArray[np.bool_]] | None = None) -> None:
    """Flag rows by masks; fill the catalogue's values into the rows no mask flags
    (vectorised, :func:`parafill.catalogue.fill.fill_arrays`); build Cases only for
    flagged rows and rows whose type is unknown or whose filled values are out of range
    (for the exact message, or the values their Case gets). ``columns``, ``text_given``:
    as :func:`_flag_rows` (default: from the chunk's values)."""
    from ..catalogue.fill import fill_arrays, known_types

    if columns is None:
        columns = {p for p in NUMERIC_PATHS if (~np.isnan(chunk.values[p])).any()}
    if text_given is None:
        text_given = {p: ~_is_none(raw) for p, raw in chunk.given_text.items()}
    flagged = _flag_rows(chunk, columns, text_given)
    # a row giving C_D0 goes through its Case, which derives the drag area
    coefficient = ~np.isnan(chunk.values["canopy.drag_coefficient"])
    flagged |= coefficient
    typed = text_given["canopy.type"]
    known = typed & known_types(chunk.given_text["canopy.type"])
    filled = ~flagged & ~chunk.error_rows()
    fill_arrays(chunk, filled)
    for key in chunk.catalogue_supplied:  # a filled value outside its range: the Case
        flagged |= filled & known & out_of_range(f"canopy.{key}",  # says so
                                                 chunk.values[f"canopy.{key}"])
    flagged |= typed & ~known
    rebuilt = np.zeros(chunk.n, dtype=bool)
    for i in np.flatnonzero(flagged & ~chunk.error_rows()):
        try:
            case = chunk.case(int(i))
        except ParafillError as exc:
            chunk.errors[int(i)].append(str(exc))
            continue
        if typed[i] or coefficient[i]:
            _store_case_values(chunk, int(i), case)
        rebuilt[i] = True
    if rebuilt.any():
        fill_arrays(chunk, rebuilt)
