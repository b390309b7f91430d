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
from functools import lru_cache
from string import Formatter
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .inputs import Case
from .io.fields import FIELDS

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
ObjectArray = NDArray[np.object_]

#: Numeric case keys carried as arrays (the reefing stages are per-stage tables, not
#: columns: a reefed case is marked by ``reefed``).
ARRAY_PATHS: tuple[str, ...] = tuple(p for p in FIELDS if not p.startswith("reefing."))
#: Text keys carried as arrays.
TEXT_PATHS: tuple[str, ...] = ("canopy.type", "model.added_mass", "model.fill_time_search",
                               "model.pflanz_fill_time")


@dataclass
class CaseArrays:
    """n validated cases in SI.

    values: dotted path -> float array (NaN = not given; defaults of inputs.py not
    applied); text: dotted path -> object array (None = not given) for TEXT_PATHS,
    where ``model.pflanz_fill_time`` is "knacke", "mass_balance" or "given" (the given
    time [s] is then in ``values["model.pflanz_fill_time"]``); density [kg/m^3] at line
    stretch; catalogue_supplied: canopy key -> rows whose value came from the catalogue;
    reefed: rows with reefing stages; active: rows to compute.
    """

    values: Mapping[str, FloatArray]
    text: Mapping[str, ObjectArray]
    density: FloatArray
    catalogue_supplied: Mapping[str, BoolArray]
    reefed: BoolArray
    active: BoolArray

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

    def value_or(self, path: str, default: float | FloatArray) -> FloatArray:
        """``values[path]`` with the rows not given set to ``default``."""
        arr = self.values[path]
        return np.where(np.isnan(arr), default, arr)

    @classmethod
    def from_case(cls, case: Case) -> CaseArrays:
        """The one-row arrays of ``case`` (already filled from the catalogue, if typed)."""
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
        }
        supplied = {k: np.array([True]) for k in case.catalogue_supplied}
        return cls(values, text, np.array([case.deployment.density]), supplied,
                   np.array([bool(case.reefing)]), np.array([True]))


@lru_cache(maxsize=1024)
def _template_fields(template: str) -> tuple[str, tuple[int, ...]]:
    """``template`` with its fields renumbered as automatic ("{:g}"), and the value index
    each field reads (in order); a template mixing "{}" with "{0}" is a ValueError."""
    parts: list[str] = []
    order: list[int] = []
    auto = 0
    kinds = set()
    for literal, name, spec, conversion in Formatter().parse(template):
        parts.append(literal.replace("{", "{{").replace("}", "}}"))
        if name is None:
            continue
        if name == "":
            kinds.add("auto")
            order.append(auto)
            auto += 1
        elif name.isdigit():
            kinds.add("numbered")
            order.append(int(name))
        else:
            raise ValueError(f"warning template {template!r}: field {name!r} is not positional")
        if len(kinds) > 1:
            raise ValueError(f"warning template {template!r} mixes '{{}}' and '{{0}}' fields")
        parts.append("{" + (f"!{conversion}" if conversion else "") + (f":{spec}" if spec else "")
                     + "}")
    return "".join(parts), tuple(order)


def _escaped(text: str) -> str:
    return text.replace("{", "{{").replace("}", "}}")


@dataclass(frozen=True)
class _Note:
    """One warning on the rows of ``mask``: ``template`` (str.format, automatic fields,
    literal braces doubled) filled with each row's entries of ``columns``."""

    mask: BoolArray
    template: str
    columns: tuple[NDArray[Any], ...]


@dataclass
class Notes:
    """The warnings of n rows, kept as an ordered list of notes, each a row mask, a
    message template and value columns, and formatted only when read.

    A row's warnings are the notes that cover it, in the order they were added
    (:meth:`row`); :meth:`texts` joins them per row, formatting each template once per
    group of rows that share the same notes (one ``str.format`` call a row, no per-row
    lists), so warning many rows costs little more than formatting their numbers.
    """

    n: int
    notes: list[_Note] = field(default_factory=list)

    def warn(self, rows: BoolArray, template: str, *values: NDArray[Any] | float) -> None:
        """Add a warning to each row in the mask ``rows``.

        With no ``values``, ``template`` is the message itself (braces are literal).
        Otherwise it is a ``str.format`` template whose fields ("{:.4g}", or all
        numbered: "{1:g} ... {0:g}") take each row's entries of ``values`` (arrays of
        n, or scalars), as an f-string with the same format specs would."""
        rows = np.asarray(rows, dtype=bool)
        if not rows.any():
            return
        if not values:
            self.notes.append(_Note(rows, _escaped(template), ()))
            return
        auto, order = _template_fields(template)
        columns = [np.broadcast_to(np.asarray(v), (self.n,)) for v in values]
        self.notes.append(_Note(rows, auto, tuple(columns[k] for k in order)))

    def add_texts(self, rows: NDArray[np.intp] | list[int],
                  messages: list[list[str]] | list[tuple[str, ...]]) -> None:
        """Add ready-made messages: ``messages[k]`` (a list) to row ``rows[k]``."""
        index = np.asarray(rows, dtype=np.intp)
        longest = max((len(m) for m in messages), default=0)
        for position in range(longest):
            mask = np.zeros(self.n, dtype=bool)
            column = np.full(self.n, None, dtype=object)
            at = [k for k, m in enumerate(messages) if len(m) > position]
            mask[index[at]] = True
            column[index[at]] = [messages[k][position] for k in at]
            self.notes.append(_Note(mask, "{}", (column,)))

    def extend(self, other: Notes, prefix: str = "", rows: BoolArray | None = None) -> None:
        """Add ``other``'s warnings after these, each message prefixed by ``prefix``
        (literal text), on the rows of the mask ``rows`` only (default: all)."""
        head = _escaped(prefix)
        for note in other.notes:
            mask = note.mask if rows is None else note.mask & rows
            if mask.any():
                self.notes.append(_Note(mask, head + note.template, note.columns))

    def __bool__(self) -> bool:
        return bool(self.notes)

    def row(self, i: int) -> list[str]:
        """Row ``i``'s messages, in order."""
        return [note.template.format(*(c[i:i + 1].tolist()[0] for c in note.columns))
                for note in self.notes if note.mask[i]]

    def texts(self, separator: str = " | ") -> ObjectArray:
        """One text per row, its messages joined by ``separator``; None where a row has
        none. Equal to ``separator.join(self.row(i))`` for every row i."""
        out = np.full(self.n, None, dtype=object)
        if not self.notes:
            return out
        masks = np.stack([note.mask for note in self.notes])
        rows = np.flatnonzero(masks.any(axis=0))
        keys, inverse = np.unique(np.packbits(masks[:, rows], axis=0).T, axis=0,
                                  return_inverse=True)
        inverse = inverse.ravel()
        order = np.argsort(inverse, kind="stable")
        ends = np.cumsum(np.bincount(inverse, minlength=len(keys))).tolist()
        sep = _escaped(separator)
        start = 0
        for key, end in zip(keys, ends, strict=True):
            members = np.flatnonzero(np.unpackbits(key)[:len(self.notes)]).tolist()
            group = rows[order[start:end]]
            start = end
            template = sep.join(self.notes[k].template for k in members)
            args = [c[group].tolist() for k in members for c in self.notes[k].columns]
            found = (list(map(template.format, *args)) if args
                     else [template.format()] * len(group))
            out[group] = np.array(found, dtype=object)
        return out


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
