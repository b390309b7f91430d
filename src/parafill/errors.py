"""Typed errors. Every error a user can cause is a ValueError subclass.

- :class:`ParafillError` is the root; the CLI turns any of them into one line
  and exit code 2.
- :class:`InputError` names the field, the value and the valid range.
- :class:`NoFillError` says why a canopy cannot fill.
- :class:`SolverError` says what was tried.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

#: The longest value an error message repeats [characters].
MAX_SHOWN = 120


class ParafillError(ValueError):
    """Root of every error parafill raises on purpose."""


class InputError(ParafillError):
    """A user input is missing, malformed or out of its valid range."""

    def __init__(self, field: str, value: Any, valid: str, fix: str | None = None) -> None:
        self.field = field
        self.value = value
        self.valid = valid
        self.fix = fix
        shown = repr(value)
        if len(shown) > MAX_SHOWN:  # a 400-digit number or a pasted file: the start of it
            shown = shown[:MAX_SHOWN - 3] + "..."
        msg = f"{field} = {shown} is invalid: {valid}"
        if fix:
            msg += f"; {fix}"
        super().__init__(msg)

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle by the constructor's arguments (for process pools and Dask)."""
        return (type(self), (self.field, self.value, self.valid, self.fix))


def check_path(value: Any, field: str) -> Path:
    """``value`` (a str or os.PathLike) as a Path; InputError naming ``field`` for
    anything else (a number, None, bytes), so public functions never raise TypeError."""
    if isinstance(value, str | os.PathLike) and not isinstance(value, bytes):
        try:
            return Path(value)
        except TypeError:  # a PathLike whose __fspath__ returns bytes
            pass
    raise InputError(field, value, f"must be a file path (str or pathlib.Path), not "
                     f"{type(value).__name__}")


def check_type(value: Any, kind: type | tuple[type, ...], field: str, what: str) -> Any:
    """``value`` if it is an instance of ``kind``; InputError naming ``field`` and
    ``what`` it must be otherwise (not a TypeError or AttributeError further down)."""
    if not isinstance(value, kind):
        raise InputError(field, value, f"must be {what}, not {type(value).__name__}")
    return value


def check_attributes(value: Any, attributes: tuple[str, ...], field: str, what: str) -> Any:
    """:func:`check_type` by what ``value`` has (its ``attributes``), for a type that
    lives in a layer above the caller and so is not imported there."""
    if not all(hasattr(value, a) for a in attributes):
        raise InputError(field, value, f"must be {what}, not {type(value).__name__}")
    return value


class NoFillError(ParafillError):
    """The canopy cannot reach its full volume under the given conditions."""


class SolverError(ParafillError):
    """A numerical solve failed; the message says what was tried."""
