"""Warnings of many rows: :class:`Notes`, kept as row masks, message templates and value
columns, and formatted only when read (each row's text, or its warning codes of
:mod:`parafill.warning_codes`). An array runner's :class:`parafill.case_arrays.ArrayOutput`
holds one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
from itertools import repeat
from string import Formatter
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .warning_codes import OTHER, code_of

BoolArray = NDArray[np.bool_]
ObjectArray = NDArray[np.object_]

__all__ = ["Notes"]


#: A message template split into literal text (str) and fields (value index, format spec,
#: conversion "r"/"s"/"a" or None), in order.
Piece = str | tuple[int, str, str | None]


@lru_cache(maxsize=1024)
def _pieces(template: str, n_values: int) -> tuple[Piece, ...]:
    """``template`` (str.format: automatic fields "{:.4g}", or all numbered "{1:g}") as
    pieces; a ValueError for a field that is not positional, a mix of the two kinds, or
    a field past the ``n_values`` values."""
    out: list[Piece] = []
    auto = 0
    kinds = set()
    for literal, name, spec, conversion in Formatter().parse(template):
        if literal:
            out.append(literal)
        if name is None:
            continue
        if name == "":
            kinds.add("auto")
            index, auto = auto, auto + 1
        elif name.isdigit():
            kinds.add("numbered")
            index = int(name)
        else:
            raise ValueError(f"warning template {template!r}: field {name!r} is not positional")
        if len(kinds) > 1 or index >= n_values:
            raise ValueError(f"warning template {template!r} does not match its "
                             f"{n_values} values")
        out.append((index, spec or "", conversion))
    return tuple(out)


_CONVERSIONS: dict[str | None, Callable[[Any], Any]] = {None: lambda v: v, "r": repr, "s": str,
                                                        "a": ascii}


def _formatted(values: list[Any], spec: str, conversion: str | None) -> list[str]:
    """format(value, spec) of each value (after the conversion), as str.format does."""
    if conversion is not None:
        values = list(map(_CONVERSIONS[conversion], values))
    return list(map(format, values, repeat(spec, len(values))))


@dataclass(frozen=True)
class _Note:
    """One warning on the rows of ``mask``: ``pieces`` (literal text and fields) with
    each row's entries of ``columns`` in the fields."""

    mask: BoolArray
    pieces: tuple[Piece, ...]
    columns: tuple[NDArray[Any], ...]
    #: Its code (parafill.warning_codes): one for every row, or one per row (an object
    #: array of n, where each row's ready-made text has its own).
    code: str | NDArray[np.object_] = OTHER


@dataclass
class Notes:
    """The warnings of n rows, kept as an ordered list of notes, each a row mask, a
    message template and value columns, and formatted only when read.

    A row's warnings are the notes that cover it, in the order they were added
    (:meth:`row`); :meth:`texts` joins them per row: each (column, format) is formatted
    once for the rows that show it, and each row's text is one join of constant text
    and those strings, so warning many rows costs about as much as formatting their
    numbers.
    """

    n: int
    notes: list[_Note] = field(default_factory=list)

    def warn(self, rows: BoolArray, template: str, *values: NDArray[Any] | float | str
             ) -> None:
        """Add a warning to each row in the mask ``rows``.

        With no ``values``, ``template`` is the message itself (braces are literal).
        Otherwise it is a ``str.format`` template whose fields ("{:.4g}", or all
        numbered: "{1:g} ... {0:g}") take each row's entries of ``values`` (arrays of
        n, or scalars), giving the text an f-string with the same format specs would.
        An object array shown by a bare "{}" must hold text (str) on the rows warned."""
        mask = np.array(rows, dtype=bool)
        if not mask.any():
            return
        if not values:
            self.notes.append(_Note(mask, (template,), (), code_of(template)))
            return
        columns = tuple(_column(v, self.n) for v in values)
        code: str | NDArray[np.object_] = code_of(template)
        if template == "{}" and columns[0].dtype == object:  # ready-made texts
            code = _row_codes(columns[0], mask)
        self.notes.append(_Note(mask, _pieces(template, len(values)), columns, code))

    def add_texts(self, rows: NDArray[np.intp] | list[int],
                  messages: list[list[str]] | list[tuple[str, ...]]) -> None:
        """Add ready-made messages: ``messages[k]`` (a list) to row ``rows[k]``."""
        index = np.asarray(rows, dtype=np.intp)
        longest = max((len(m) for m in messages), default=0)
        for position in range(longest):
            at = [k for k, m in enumerate(messages) if len(m) > position]
            mask = np.zeros(self.n, dtype=bool)
            mask[index[at]] = True
            column = np.full(self.n, None, dtype=object)
            column[index[at]] = np.array([messages[k][position] for k in at], dtype=object)
            self.notes.append(_Note(mask, ((0, "", None),), (column,),
                                    _row_codes(column, mask)))

    def extend(self, other: Notes, prefix: str = "", rows: BoolArray | None = None,
               code_prefix: str = "") -> None:
        """Add ``other``'s warnings after these, each message prefixed by ``prefix``
        (literal text) and each code by ``code_prefix``, on the rows of the mask ``rows``
        only (default: all)."""
        head: tuple[Piece, ...] = (prefix,) if prefix else ()
        for note in other.notes:
            mask = note.mask if rows is None else note.mask & rows
            if mask.any():
                code = note.code
                if code_prefix:
                    code = (code_prefix + code if isinstance(code, str) else np.array(
                        [None if c is None else code_prefix + c for c in code.tolist()],
                        dtype=object))
                self.notes.append(_Note(mask, head + note.pieces, note.columns, code))

    def codes(self, separator: str = " ") -> ObjectArray:
        """One text per row: the codes of its warnings (parafill.warning_codes), in
        order, joined by ``separator``; None where a row has none."""
        out = np.full(self.n, None, dtype=object)
        for note in self.notes:
            index = np.flatnonzero(note.mask)
            code = note.code
            new = (np.full(len(index), code, dtype=object) if isinstance(code, str)
                   else code[index])
            old = out[index]
            fresh = np.array([v is None for v in old], dtype=bool)
            old[fresh] = new[fresh]
            old[~fresh] = old[~fresh] + separator + new[~fresh]
            out[index] = old
        return out

    def __bool__(self) -> bool:
        return bool(self.notes)

    def row(self, i: int) -> list[str]:
        """Row ``i``'s messages, in order."""
        out = []
        for note in self.notes:
            if note.mask[i]:
                out.append("".join(
                    p if isinstance(p, str)
                    else _formatted(note.columns[p[0]][i:i + 1].tolist(), p[1], p[2])[0]
                    for p in note.pieces))
        return out

    def texts(self, separator: str = " | ") -> ObjectArray:
        """One text per row, its messages joined by ``separator``; None where a row has
        none. Equal to ``separator.join(self.row(i))`` for every row i."""
        out = np.full(self.n, None, dtype=object)
        notes = self.notes
        if not notes:
            return out
        masks = np.stack([note.mask for note in notes])
        rows = np.flatnonzero(masks.any(axis=0))
        members, inverse = _groups(masks[:, rows])
        strings = _field_strings(notes)
        order = np.argsort(inverse, kind="stable")
        ends = np.cumsum(np.bincount(inverse, minlength=len(members))).tolist()
        start = 0
        for group_notes, end in zip(members, ends, strict=True):
            group = rows[order[start:end]]
            start = end
            parts: list[Any] = []
            literal: list[str] = []
            for position, k in enumerate(group_notes):
                if position:
                    literal.append(separator)
                for piece in notes[k].pieces:
                    if isinstance(piece, str):
                        literal.append(piece)
                        continue
                    if literal:
                        parts.append(repeat("".join(literal)))
                        literal = []
                    parts.append(strings[_field_key(notes[k], piece)][group].tolist())
            if not parts:
                out[group] = "".join(literal)
                continue
            if literal:
                parts.append(repeat("".join(literal)))
            rows_text = map("".join, zip(*parts, strict=False))  # repeat() is endless
            out[group] = np.array(list(rows_text), dtype=object)
        return out


def _row_codes(texts: NDArray[Any], mask: BoolArray) -> NDArray[np.object_]:
    """Each masked row's code, from its ready-made text (None elsewhere)."""
    out = np.full(texts.shape, None, dtype=object)
    index = np.flatnonzero(mask)
    out[index] = [code_of(str(t)) for t in texts[index].tolist()]
    return out


def _column(values: NDArray[Any] | float | str, n: int) -> NDArray[Any]:
    """``values`` as an array of n (the same object when it is one: the notes that show
    one column then format it once)."""
    arr = np.asarray(values)
    return arr if arr.shape == (n,) else np.broadcast_to(arr, (n,))


def _field_key(note: _Note, piece: tuple[int, str, str | None]) -> tuple[int, str, str | None]:
    return id(note.columns[piece[0]]), piece[1], piece[2]


def _field_strings(notes: list[_Note]) -> dict[tuple[int, str, str | None], ObjectArray]:
    """Each (column, format spec, conversion) the notes show, formatted once on the rows
    of every note that shows it (None elsewhere)."""
    shown: dict[tuple[int, str, str | None], tuple[NDArray[Any], BoolArray]] = {}
    for note in notes:
        for piece in note.pieces:
            if isinstance(piece, str):
                continue
            key = _field_key(note, piece)
            column = note.columns[piece[0]]
            found = shown.get(key)
            shown[key] = (column, note.mask if found is None else found[1] | note.mask)
    out = {}
    for key, (column, mask) in shown.items():
        if column.dtype == object and key[1:] == ("", None):
            out[key] = column  # ready-made text (format(text, "") is the text itself)
            continue
        index = np.flatnonzero(mask)
        strings = np.full(mask.shape, None, dtype=object)
        strings[index] = np.array(_formatted(column[index].tolist(), key[1], key[2]),
                                  dtype=object)
        out[key] = strings
    return out


def _groups(masks: BoolArray) -> tuple[list[list[int]], NDArray[np.intp]]:
    """The distinct columns of the (notes, rows) matrix ``masks``: for each, the notes
    (row indices) it holds; and the group of each column."""
    m = masks.shape[0]
    if m <= 63:
        weights = np.left_shift(np.uint64(1), np.arange(m, dtype=np.uint64))
        keys = np.bitwise_or.reduce(np.where(masks, weights[:, None], np.uint64(0)), axis=0)
        unique, inverse = np.unique(keys, return_inverse=True)
        members = [[k for k in range(m) if (key >> k) & 1] for key in unique.tolist()]
    else:
        packed = np.packbits(masks, axis=0).T
        unique, inverse = np.unique(packed, axis=0, return_inverse=True)
        members = [np.flatnonzero(np.unpackbits(key)[:m]).tolist() for key in unique]
    return members, np.asarray(inverse).ravel()
