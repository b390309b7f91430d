"""Design sweeps: one case, some inputs varied over a grid, every grid point solved.

A :class:`Vary` is one input and its values; :func:`parse_vary` reads the CLI form
``name=start:stop:count`` (inclusive, evenly spaced; ``start``/``stop`` in the key's
SI unit or with a unit, e.g. ``velocity=100ft/s:300ft/s:21``). :func:`run_sweep`
builds the full grid (the first vary changes slowest) and runs it through
:func:`parafill.many.batch.run_batch`. :func:`parafill.plotting.many.plot_sweep` draws
a line plot for one varied input and contour plots for two.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from ..errors import InputError, check_type
from ..inputs import Case
from ..io.case_file import case_from_dict
from ..io.fields import FIELDS, TEXT_FIELDS, FieldSpec, resolve
from ..io.units import to_si
from .batch import as_frame, run_batch
from .batch_input import NUMERIC_PATHS, parse_chunk

#: Result keys plotted, per method, when the table has them.
PLOTTED_KEYS: tuple[str, ...] = ("fill_time_s", "peak_force_N")
#: Density inputs: giving one in a sweep or dispersion drops the other from the case.
_DENSITY_PAIR = {"deployment.altitude": "deployment.density_ratio",
                 "deployment.density_ratio": "deployment.altitude"}


@dataclass(frozen=True)
class Vary:
    """One varied input: its field and its values [SI unit of the field]."""

    spec: FieldSpec
    values: NDArray[np.float64]

    @property
    def column(self) -> str:
        return self.spec.column


def vary(name: str, start: float, stop: float, count: int) -> Vary:
    """``count`` evenly spaced values from ``start`` to ``stop`` inclusive (SI)."""
    spec = _batch_field(name)
    option = f"--vary {name}"
    for end, value in (("start", start), ("stop", stop)):
        if isinstance(value, bool) or not isinstance(value, int | float | np.integer
                                                     | np.floating) \
                or not math.isfinite(value):
            raise InputError(f"{option} {end}", value, f"must be a finite number in SI "
                             f"({spec.unit or 'dimensionless'})")
    if isinstance(count, bool) or not isinstance(count, int | np.integer) or count < 1:
        raise InputError(option, count, "the count must be a whole number >= 1")
    if count > MAX_GRID_POINTS:
        raise InputError(option, count, f"the count must be at most {MAX_GRID_POINTS:,} "
                         "(the points a sweep holds in memory)")
    if count == 1 and start != stop:
        raise InputError(option, count, "a count of 1 needs start = stop")
    return Vary(spec, np.linspace(float(start), float(stop), int(count)))


def parse_vary(text: str) -> Vary:
    """A :class:`Vary` from ``name=start:stop:count`` (``velocity=40:120:41``)."""
    name, sep, grid = text.partition("=")
    parts = grid.split(":")
    if not sep or len(parts) != 3:
        raise InputError("--vary", text, "must be name=start:stop:count, e.g. velocity=40:120:41")
    spec = _batch_field(name.strip())
    start, stop = (to_si(spec, p.strip(), f"--vary {name.strip()}", bare_is_si=True)
                   for p in parts[:2])
    try:
        count = int(parts[2])
    except ValueError:
        raise InputError(f"--vary {name.strip()}", parts[2],
                         "the count must be a whole number >= 1") from None
    return vary(name.strip(), start, stop, count)


def _batch_field(name: str) -> FieldSpec:
    spec = resolve(name)
    if spec.path.startswith("reefing."):
        raise InputError("--vary", name, "reefing stages cannot be varied in a batch run")
    return spec


#: The most grid points a sweep builds (its table is held in memory).
MAX_GRID_POINTS = 1_000_000


def sweep_frame(case: Case, varies: Sequence[Vary]) -> pd.DataFrame:
    """The grid of cases: ``case`` as a row, repeated, with the varied columns set."""
    if not varies:
        raise InputError("--vary", None, "give at least one input to vary")
    paths = [v.spec.path for v in varies]
    duplicate = next((p for p in paths if paths.count(p) > 1), None)
    if duplicate is not None:
        raise InputError("--vary", FIELDS[duplicate].short, "is varied more than once")
    points = math.prod(len(v.values) for v in varies)
    if points > MAX_GRID_POINTS:
        raise InputError("--vary", " x ".join(str(len(v.values)) for v in varies),
                         f"a sweep holds at most {MAX_GRID_POINTS:,} grid points in memory "
                         f"(this one {points:,}); for more, write the cases to a CSV file "
                         f"and stream them through 'parafill batch'")
    row = base_row(case, paths)
    mesh = np.meshgrid(*(v.values for v in varies), indexing="ij")
    n = mesh[0].size
    varied = {v.column: grid.ravel() for v, grid in zip(varies, mesh, strict=True)}
    rest = {col: [value] * n for col, value in row.items() if col not in varied}
    return pd.DataFrame({**varied, **rest})


def base_row(case: Case, changed: Iterable[str]) -> dict[str, Any]:
    """``case`` as a batch row, without the density key that a changed one replaces."""
    row = case_to_row(case)
    for path in changed:
        other = _DENSITY_PAIR.get(path)
        if other is not None and other not in changed:
            row.pop(FIELDS[other].column, None)
    return row


def run_sweep(
    case: Case,
    varies: Sequence[Vary],
    methods: Iterable[str] | None = None,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    chunk_size: int | None = None,
    progress: bool = False,
) -> pd.DataFrame:
    """The sweep table: one row per grid point (see :func:`parafill.many.batch.run_batch`)."""
    check_type(case, Case, "case", "a parafill.Case")
    if not (isinstance(varies, Sequence) and not isinstance(varies, str)
            and all(isinstance(v, Vary) for v in varies)):
        raise InputError("varies", varies, "must be a list of parafill.vary(...) values")
    frame = sweep_frame(case, varies)
    return run_batch(frame, methods, workers=workers, scheduler=scheduler,
                     chunk_size=chunk_size, progress=progress)


def case_to_row(case: Case) -> dict[str, Any]:
    """A Case as one batch row (flat columns, SI). Values the catalogue supplied are left
    out (with ``canopy_type`` kept) so they are recomputed from each row's own inputs.
    Raises InputError if the case holds something a row cannot (reefing, other options)."""
    supplied = set(case.catalogue_supplied)
    row: dict[str, Any] = {}
    for path in NUMERIC_PATHS:
        section, key = path.split(".")
        value = getattr(getattr(case, section), key)
        derived = path == "canopy.drag_area" and case.canopy.drag_coefficient is not None
        if value is not None and key not in supplied and path not in supplied and not derived:
            row[FIELDS[path].column] = float(value)
    for path, column in TEXT_FIELDS.items():
        if path == "name":
            continue
        section, key = path.split(".")
        value = getattr(getattr(case, section), key)
        if value is not None:
            row[column] = value
    _check_row_is_case(case, row)
    return row


def _check_row_is_case(case: Case, row: dict[str, Any]) -> None:
    if case.deployment.starts_at_release:
        raise InputError("deployment.deployment_method", case.deployment.deployment_method,
                         "a case that starts at release cannot be a batch row: batch, sweep "
                         "and Monte Carlo runs take cases that start at line stretch "
                         "(parafill envelope and predict take either)")
    if case.drogue is not None:
        raise InputError("drogue", "a drogue", "batch, sweep and Monte Carlo runs take "
                         "single-canopy cases (predict runs a drogue-then-main sequence)")
    if case.reefing:
        raise InputError("reefing", f"{len(case.reefing)} stage(s)",
                         "batch, sweep and Monte Carlo runs take unreefed cases only")
    frame = as_frame(row)
    rebuilt = case_from_dict(parse_chunk(frame).row_dict(0))
    skip = {"name", "uncertainty", "catalogue_supplied"}
    want, got = case.model_dump(exclude=skip), rebuilt.model_dump(exclude=skip)
    for section, table in want.items():
        for key, value in (table.items() if isinstance(table, dict) else []):
            if got[section].get(key) != value:
                raise InputError(f"{section}.{key}", value,
                                 "cannot be carried by a batch row (not a batch column)")
