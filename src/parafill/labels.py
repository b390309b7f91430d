"""The labels and units of result keys, read from the result classes' field metadata.

Each registered method's result type (:attr:`parafill.methods.Method.result_type`), a
reefed stage's, the descent's and the release phase's carry a
:class:`~parafill.quantities.Quantity` on each scalar field (and, for the entries that
are not fields, in ``extra_quantities``). :func:`quantities` gathers them by JSON key,
so the CLI tables, the report and the plots label a new method's outputs from its own
result class. A key shared by several classes has the same quantity in each (the tests
check it); the first class found gives it.
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache

from .methods import REGISTRY
from .quantities import QUANTITY, Quantity
from .results import DescentResult, ReefStageResult, ReleaseResult

#: Result classes read besides the registered methods' result types.
OTHER_RESULTS: tuple[type, ...] = (ReefStageResult, DescentResult, ReleaseResult)


def result_types() -> tuple[type, ...]:
    """The registered methods' result types, in registry order, then
    :data:`OTHER_RESULTS`."""
    found = dict.fromkeys(m.result_type for m in REGISTRY.values())
    found.update(dict.fromkeys(OTHER_RESULTS))
    return tuple(found)


@lru_cache(maxsize=16)
def _gather(types: tuple[type, ...]) -> dict[str, Quantity]:
    out: dict[str, Quantity] = {}
    for cls in types:
        for f in dataclasses.fields(cls):
            q = f.metadata.get(QUANTITY)
            if q is not None:
                out.setdefault(f.name, q)
        for key, q in getattr(cls, "extra_quantities", {}).items():
            out.setdefault(key, q)
    return out


def quantities() -> dict[str, Quantity]:
    """JSON key -> its :class:`~parafill.quantities.Quantity`, from every result class
    (:func:`result_types`)."""
    return _gather(result_types())


def quantity(key: str) -> Quantity | None:
    """The quantity of result key ``key`` ("fill_time_s"), or None for a key no result
    class labels."""
    return quantities().get(key)


def label_and_unit(key: str) -> tuple[str, str]:
    """(label, SI unit) of result key ``key``: (the key itself, "") when unlabelled."""
    q = quantity(key)
    return (key, "") if q is None else (q.label, q.unit)


def unit_of(key: str) -> str:
    """The SI unit of result key ``key`` ("" when unlabelled or without a unit)."""
    return label_and_unit(key)[1]
