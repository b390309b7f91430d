"""Batch runs: many cases in one call, one row per case.

:func:`run_batch` takes a :class:`pandas.DataFrame` (or a dict of arrays) whose
columns are the case keys' flat names from :mod:`parafill.io.fields`
(``nominal_diameter_m``, ``suspension_line_length_m``, ``drag_area_m2``,
``effective_porosity``, ``mass_kg``, ``velocity_m_s``, ``density_ratio`` or
``altitude_m``, ``added_mass``, ``canopy_type`` ...), values in the SI unit the
name carries (a cell may also be a unit string such as ``"28 ft"``). An empty
cell, None or NaN means "not given". It returns the input columns followed by
``<method>.<json key>`` result columns (``mass_balance.fill_time_s``,
``three_stage.final_stage_s``, ...), a ``warnings`` column and an ``error``
column. A row whose inputs are invalid gets the validation message of
:class:`parafill.inputs.Case` in ``error`` and no results; a method that fails
on a row adds ``"<method>: <message>"`` to ``error`` and leaves that method's
columns empty; the other rows and methods are unaffected.

The validation (in :mod:`parafill.many.batch_input`) is vectorised: the valid
ranges are read from the pydantic field metadata of :mod:`parafill.inputs` and
checked with numpy masks; only the rows a mask flags are built as
:class:`~parafill.inputs.Case` objects, to get the exact message. Every method of the
registry (:data:`parafill.methods.REGISTRY`) runs by its record's array runner on
the chunk's :class:`parafill.case_arrays.CaseArrays` where it has one (the seed
model's batch kernel, Eq 22, the three-stage model, Knacke, Pflanz, drag-area
growth), else row by row on the row's :class:`~parafill.inputs.Case`.
"""

from __future__ import annotations

import functools
import json
from collections import defaultdict
from collections.abc import Callable, Iterable, Iterator, Mapping
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from ..case_arrays import ONE_BY_ONE, ArrayOutput, CaseArrays, Notes
from ..constants import RHO0
from ..errors import InputError, ParafillError
from ..io.fields import COLUMNS, resolve

# The parsing, validation and catalogue fill of a chunk are in batch_input.
from .batch_input import FloatArray, parse_chunk

#: Rows per chunk when every method runs on arrays. Chunks are the unit of work for
#: progress, worker processes and Dask tasks; a local and a distributed run use the
#: same chunks (they depend on the rows, the methods and chunk_size only). 20,000 rows
#: cost less CPU a row than 5,000, for up to ~100 MB more memory (docs/performance.md).
DEFAULT_CHUNK_SIZE: int = 20_000
#: Rows per chunk when a method runs row by row (ms to s a row): progress and
#: workers then see many small tasks.
PER_ROW_CHUNK_SIZE: int = 50
ERROR_COLUMN = "error"
WARNINGS_COLUMN = "warnings"


# ----------------------------------------------------------------------------- input frame
def as_frame(cases: pd.DataFrame | Mapping[str, Any]) -> pd.DataFrame:
    """``cases`` as a DataFrame; a dict of arrays (or of scalars: one case) is accepted."""
    if isinstance(cases, pd.DataFrame):
        return cases
    if not isinstance(cases, Mapping):
        raise InputError("cases", type(cases).__name__, "must be a pandas DataFrame or a dict "
                         "of arrays keyed by column name (e.g. 'mass_kg')")
    if cases and all(np.ndim(v) == 0 for v in cases.values()):
        return pd.DataFrame({k: [v] for k, v in cases.items()})
    try:
        return pd.DataFrame(dict(cases))
    except ValueError as exc:
        raise InputError("cases", "dict of arrays", f"cannot be made a table ({exc})") from None


def check_columns(frame: pd.DataFrame) -> None:
    """Raise :class:`InputError` for a column that is not a case key's flat name."""
    for col in frame.columns:
        if col in COLUMNS or col == ERROR_COLUMN:
            continue
        hint = ""
        try:
            hint = f"; did you mean {resolve(str(col)).column!r}?"
        except InputError:
            pass
        valid = ", ".join(COLUMNS)
        raise InputError("column", col, f"not a case key; columns are {valid}{hint}")


def check_methods(methods: Iterable[str] | None) -> tuple[str, ...]:
    """The method keys to run, checked by the registry
    (:func:`parafill.methods.check_names`: an empty list is an InputError). Default:
    every registered method that runs on whole arrays; a method that runs row by row,
    or is far slower than the others (:func:`left_out_by_default`), only when named."""
    from ..methods import check_names

    if methods is None:
        left_out = left_out_by_default()
        return tuple(m for m in check_names(None) if m not in left_out)
    return check_names(methods)


def left_out_by_default() -> dict[str, str]:
    """method -> why a batch, sweep or Monte Carlo run without a method list leaves it
    out: it has no array runner, so it runs one Case at a time, which would set the
    pace of every row; or its record says it is far slower on arrays than the others
    (``Method.slow_on_arrays``)."""
    from ..methods import REGISTRY

    out: dict[str, str] = {}
    for m, record in REGISTRY.items():
        if not _on_arrays_method(m):
            out[m] = (f"not run: it runs row by row, one case at a time (far slower than the "
                      f"array methods); name it (-m {m}) to include it")
        elif record.slow_on_arrays:
            out[m] = f"not run: {record.slow_on_arrays}; name it (-m {m}) to include it"
    return out


# ----------------------------------------------------------------------------- derived inputs
def _density_ratio_many(altitude_m: FloatArray) -> FloatArray:
    """sigma(h) = rho(h)/rho0 for many altitudes at once (US Standard Atmosphere 1976,
    :func:`parafill.atmosphere.density_array`, as :func:`parafill.atmosphere.density_ratio`)."""
    from ..atmosphere import density_array

    sigma = np.full(np.shape(altitude_m), np.nan)
    given = ~np.isnan(altitude_m)  # NaN stays NaN, as ambiance gave it
    sigma[given] = density_array(altitude_m[given]) / RHO0
    return sigma


def air_density(chunk: CaseArrays, rows: NDArray[np.intp]) -> FloatArray:
    """rho [kg/m^3] = sigma * rho0 for ``rows`` (as :attr:`Deployment.density`)."""
    sigma = chunk.values["deployment.density_ratio"][rows].copy()
    from_altitude = np.isnan(sigma)
    if from_altitude.any():
        sigma[from_altitude] = _density_ratio_many(
            chunk.values["deployment.altitude"][rows][from_altitude])
    return sigma * RHO0


# ----------------------------------------------------------------------------- methods
ArrayRunner = Callable[[CaseArrays], ArrayOutput]


#: Row -> errors of single methods on a valid row ("<method>: <message>").
MethodErrors = defaultdict[int, list[str]]


def _with_density(chunk: CaseArrays) -> CaseArrays:
    """The chunk with the air density of its valid rows (looked up once a chunk)."""
    rows = np.flatnonzero(chunk.active)
    chunk.density[rows] = air_density(chunk, rows)
    return chunk


def _registry_arrays(chunk: CaseArrays, method: str, runner: ArrayRunner,
                     method_errors: MethodErrors) -> ArrayOutput:
    """A registered method's array runner on the chunk; its per-row errors go to
    ``method_errors`` as ``"<method>: <message>"`` (its warnings stay in the output)."""
    output = runner(chunk)
    for i, messages in output.errors.items():
        method_errors[i].extend(f"{method}: {m}" for m in messages)
    return output


def _on_arrays_method(method: str) -> bool:
    """True when ``method`` runs on whole arrays in the batch (no per-row Case)."""
    from ..methods import REGISTRY

    return REGISTRY[method].run_array is not None


def _scalar_columns(result: Any) -> dict[str, Any]:
    """A result's to_dict(): scalars as they are, lists and tables as JSON text."""
    out: dict[str, Any] = {}
    for key, value in result.to_dict().items():
        if isinstance(value, list | tuple | dict):
            out[key] = json.dumps(value, default=float)
        else:
            out[key] = value
    return out


def _rows_one_by_one(chunk: CaseArrays, method: str, rows: Iterable[int],
                     output: ArrayOutput, method_errors: MethodErrors) -> None:
    """Run the registry's one-case runner of ``method`` on each row's Case; fill
    ``output`` (columns by key, the rows that ran, their warnings)."""
    from ..methods import REGISTRY

    runner = REGISTRY[method].run
    out = output.columns
    warned: list[int] = []
    messages: list[tuple[str, ...]] = []
    for i in rows:
        try:
            result = runner(chunk.case(int(i)))
        except ParafillError as exc:
            method_errors[int(i)].append(f"{method}: {exc}")
            continue
        if result is None:
            continue
        output.ran[i] = True
        for key, value in _scalar_columns(result).items():
            if key not in out:
                out[key] = np.full(chunk.n, np.nan, dtype=object if isinstance(value, str)
                                   else float)
            out[key][i] = value
        if getattr(result, "warnings", ()):
            warned.append(int(i))
            messages.append(tuple(result.warnings))
    output.warnings.add_texts(warned, messages)


def _run_method(chunk: CaseArrays, method: str, method_errors: MethodErrors) -> ArrayOutput:
    from ..methods import REGISTRY

    array_runner = REGISTRY[method].run_array
    if array_runner is not None:
        output = _registry_arrays(chunk, method, array_runner, method_errors)
        # rows the array runner leaves to the one-case runner (e.g. two_body's reefed rows)
        rest = output.extras.pop(ONE_BY_ONE, None)
        if rest is not None and np.any(rest):
            _rows_one_by_one(chunk, method, np.flatnonzero(rest), output, method_errors)
        return output
    output = ArrayOutput({}, np.zeros(chunk.n, dtype=bool))
    _rows_one_by_one(chunk, method, np.flatnonzero(chunk.active), output, method_errors)
    return output


def _assumed_notes(chunk: CaseArrays, method: str, ran: NDArray[np.bool_]) -> Notes:
    """The catalogue's assumption note (filled at the input edge,
    ``chunk.filled.assumption_note``) on the rows that ran whose canopy type's catalogue
    values are parafill's assumptions, when ``method`` uses them (it could not run
    without them), as predict adds it (parafill.pipeline); one Case is built per note
    and set of assumed keys filled, not per row."""
    from ..methods import REGISTRY

    notes = Notes(chunk.n)
    filled = chunk.filled
    noted = ran & (filled.assumption_note != None)  # noqa: E711 (elementwise)
    if not noted.any():
        return notes
    groups = pd.factorize(pd.Series(filled.assumption_note[noted], dtype=object)
                          + "\0" + pd.Series(filled.assumed[noted], dtype=object))[0]
    index = np.flatnonzero(noted)
    for g in range(int(groups.max()) + 1):
        rows = np.zeros(chunk.n, dtype=bool)
        rows[index[groups == g]] = True
        first = int(index[groups == g][0])
        keys = str(filled.assumed[first]).split(",")
        bare = chunk.case(first).with_changes(**{f"canopy.{k}": None for k in keys})
        if REGISTRY[method].missing(bare):
            notes.warn(rows, str(filled.assumption_note[first]))
    return notes


def _warnings_column(chunk: CaseArrays, outputs: list[tuple[str, ArrayOutput]],
                     warning_text: bool = False) -> NDArray[np.object_]:
    """Each row's warnings: per method (in the order run), its own warnings and then its
    registry validity flags (as ``predict`` adds them). As codes
    (``"<method>.<code>"``, :mod:`parafill.warning_codes`, joined by spaces), or with
    ``warning_text`` as the sentences (``"<method>: <message>"``, joined by " | ");
    None where a row has none."""
    from ..methods import REGISTRY

    notes = Notes(chunk.n)
    by_name = dict(outputs)
    for method, output in outputs:
        notes.extend(output.warnings, prefix=f"{method}: ", code_prefix=f"{method}.")
        if output.ran.any():
            notes.extend(_assumed_notes(chunk, method, output.ran), prefix=f"{method}: ",
                         code_prefix=f"{method}.")
        flags = REGISTRY[method].array_flags
        if flags is not None and output.ran.any():
            notes.extend(flags(chunk, output, by_name), prefix=f"{method}: ",
                         rows=output.ran, code_prefix=f"{method}.")
    return notes.texts() if warning_text else notes.codes()


def warning_legend(tables: Iterable[pd.DataFrame]) -> dict[str, str]:
    """code -> its meaning, for every warning code in the ``warnings`` columns of
    ``tables`` (results of a run with codes), in the order first met."""
    from ..warning_codes import meaning

    legend: dict[str, str] = {}
    for table in tables:
        if WARNINGS_COLUMN not in table.columns:
            continue
        for text in pd.unique(table[WARNINGS_COLUMN].dropna()).tolist():
            for code in str(text).split():
                if code not in legend:
                    legend[code] = meaning(code) or ""
    return legend


def _design_columns(chunk: CaseArrays, results: Mapping[str, Any], methods: tuple[str, ...]
                    ) -> dict[str, Any]:
    """design_load.method, design_load.peak_force_N, design_load.design_load_N
    (parafill.design.design_columns: the rule of predict's design load, row by row),
    when a method that ran gives a peak force; a row with an input error gets none."""
    from ..design import design_columns

    if not any(f"{m}.peak_force_N" in results for m in methods):
        return {}
    columns = design_columns(results, methods, chunk.values["design.safety_factor"])
    bad = ~chunk.active
    columns["design_load.method"][bad] = None
    for key in ("design_load.peak_force_N", "design_load.design_load_N"):
        columns[key][bad] = np.nan
    return columns


# ----------------------------------------------------------------------------- front door
def run_chunk(frame: pd.DataFrame, methods: tuple[str, ...], warning_text: bool = False,
              descent: bool | tuple[str, ...] = False) -> pd.DataFrame:
    """One chunk: the input columns, then ``<method>.<key>`` results, warnings (codes, or
    with ``warning_text`` the sentences), error. ``descent``: also every method's height
    lost and landing (:mod:`parafill.many.batch_descent`; a tuple: only those keys).

    An input ``error`` column (the table reader's message for a malformed row) is not
    an input: a row with a message there is not run, and keeps it as its error."""
    given_errors: dict[int, str] = {}
    if ERROR_COLUMN in frame.columns:
        carried = frame[ERROR_COLUMN].to_numpy(dtype=object)
        given_errors = {int(i): str(carried[i]) for i in np.flatnonzero(pd.notna(carried))}
        frame = frame.drop(columns=ERROR_COLUMN)
    chunk = _with_density(parse_chunk(frame, given_errors))
    results: dict[str, Any] = {}
    outputs: list[tuple[str, ArrayOutput]] = []
    method_errors: MethodErrors = defaultdict(list)
    for method in methods:
        output = _run_method(chunk, method, method_errors)
        outputs.append((method, output))
        for key, arr in output.columns.items():
            results[f"{method}.{key}"] = arr
    results.update(_design_columns(chunk, results, methods))
    if descent:
        from .batch_descent import descent_columns

        keys = descent if isinstance(descent, tuple) else None
        results.update(descent_columns(chunk, outputs, results, keys))
    results[WARNINGS_COLUMN] = _warnings_column(chunk, outputs, warning_text)
    errors = defaultdict(list, {i: list(e) for i, e in chunk.errors.items()})
    for i, messages in method_errors.items():
        errors[i].extend(messages)
    results[ERROR_COLUMN] = _messages(chunk.n, errors)
    added = pd.DataFrame(results, index=frame.index)
    out = pd.concat([frame, added], axis=1)
    out.attrs[BACKEND_ATTR] = kernel_backend()
    out.attrs[CAVEATS_ATTR] = caveats(methods)
    return out


#: Key of a result table's ``attrs``: the backend of the compiled kernels that ran it.
BACKEND_ATTR = "backend"
#: Key of a result table's ``attrs``: warning code -> its meaning, for the codes in its
#: ``warnings`` column (warning_legend).
LEGEND_ATTR = "warning_legend"
#: Key of a result table's ``attrs``: method -> its caveat (methods.Method.caveat), for
#: the methods that ran and have one; true of every row, so not in the warnings column.
CAVEATS_ATTR = "caveats"


def caveats(methods: Iterable[str]) -> dict[str, str]:
    """method -> its caveat (Method.caveat), for those of ``methods`` that have one."""
    from ..methods import REGISTRY

    return {m: c for m in methods if (c := REGISTRY[m].caveat)}


def kernel_backend() -> str:
    """'numba' or 'numpy': the backend the batch kernels run here (numba unless it
    does not import or PARAFILL_NO_NUMBA is set; see
    parafill.solve.mass_balance.batch.numba_available)."""
    from ..solve.mass_balance.batch import resolve_backend

    return resolve_backend("auto")


def _joined(parts: Iterable[pd.DataFrame]) -> pd.DataFrame:
    """Chunks' results as one table; attrs[BACKEND_ATTR] the backends that ran them
    (workers of a cluster may differ from this process)."""
    parts = list(parts)
    backends = sorted({str(p.attrs.get(BACKEND_ATTR)) for p in parts
                       if p.attrs.get(BACKEND_ATTR)})
    notes: dict[str, str] = {}
    for p in parts:
        notes.update(p.attrs.get(CAVEATS_ATTR, {}))
    table = pd.concat(parts, axis=0)
    table.attrs = {BACKEND_ATTR: ", ".join(backends) or kernel_backend(), CAVEATS_ATTR: notes}
    return table


def default_chunk_size(methods: Iterable[str]) -> int:
    """DEFAULT_CHUNK_SIZE if every method runs on arrays, else PER_ROW_CHUNK_SIZE."""
    per_row = not all(_on_arrays_method(m) for m in methods)
    return PER_ROW_CHUNK_SIZE if per_row else DEFAULT_CHUNK_SIZE


def _messages(n: int, by_row: Mapping[int, list[str]]) -> NDArray[np.object_]:
    """One text per row ("a | b"), None where a row has none."""
    out = np.full(n, None, dtype=object)
    for i, messages in by_row.items():
        if messages:
            out[i] = " | ".join(messages)
    return out


def run_batch(
    cases: pd.DataFrame | Mapping[str, Any],
    methods: Iterable[str] | None = None,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    chunk_size: int | None = None,
    progress: bool = False,
    warning_text: bool = False,
    descent: bool | tuple[str, ...] = False,
) -> pd.DataFrame:
    """Run ``methods`` (default: every registered one) on every row of ``cases``.

    cases: DataFrame or dict of arrays, columns named as in :mod:`parafill.io.fields`
    (SI values or unit strings; NaN/None/empty = not given). workers: local worker
    processes; scheduler: a Dask scheduler address (``tcp://host:port``); both give
    the same numbers as a local run. chunk_size: rows per task (default
    :func:`default_chunk_size`). progress: show a rich
    progress bar once the run has taken more than a second.

    Returns the input rows (same index) with ``<method>.<json key>`` columns appended,
    then ``warnings`` and ``error`` (None where the row had none). ``warnings`` holds
    each row's warning codes (``"knacke.low_speed_form pflanz.gravity"``, their meanings
    in ``attrs["warning_legend"]`` and :mod:`parafill.warning_codes`; ``predict`` gives
    the sentences), or with ``warning_text=True`` the sentences. ``attrs["backend"]``
    names the backend of the compiled kernels ('numba' or 'numpy'), ``attrs["caveats"]``
    each method's caveat (true of every row, so stated there once rather than in each
    row's warnings: e.g. that the seed model's peak force is no opening load). An
    ``error`` column
    in ``cases`` (the table reader's message for a malformed row) is carried over:
    such rows are not run. ``workers`` above the CPUs there are is capped, with a
    RuntimeWarning. ``descent``: also every method's height lost, steady descent and
    landing columns (:mod:`parafill.many.batch_descent`); a tuple of its KEYS: only
    those (``("altitude_loss_m",)`` skips the row-by-row landing of drag-area growth).
    """
    from .distributed import check_parallel, map_chunks

    frame = as_frame(cases)
    check_columns(frame)
    names = check_methods(methods)
    check_parallel(workers, scheduler)
    if chunk_size is None:
        chunk_size = default_chunk_size(names)
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1:
        raise InputError("chunk_size", chunk_size, "must be a whole number >= 1")
    if not isinstance(warning_text, bool):
        raise InputError("warning_text", warning_text, "must be True or False")
    from .batch_descent import check_descent

    check_descent(descent)
    task = functools.partial(run_chunk, methods=names, warning_text=warning_text,
                             descent=descent)
    if len(frame) == 0:
        return task(frame)
    chunks = [frame.iloc[i:i + chunk_size] for i in range(0, len(frame), chunk_size)]
    parts = map_chunks(task, chunks, workers=workers, scheduler=scheduler, progress=progress)
    table = _joined(parts)
    if not warning_text:
        table.attrs[LEGEND_ATTR] = warning_legend([table])
    return table


def streamable(methods: Iterable[str]) -> bool:
    """True when every method runs on arrays: the result columns are then the same for
    every chunk, so chunks can be written out one after another."""
    return all(_on_arrays_method(m) for m in methods)


def iter_batch(
    blocks: Iterable[pd.DataFrame],
    methods: Iterable[str] | None = None,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = False,
    total: int | None = None,
    warning_text: bool = False,
    descent: bool | tuple[str, ...] = False,
) -> Iterator[pd.DataFrame]:
    """:func:`run_batch` on a stream of blocks (e.g. ``pd.read_csv(..., chunksize=n)``):
    each block is one task, its results are yielded in order, and only a few blocks are
    in memory at once. The same blocks give the same numbers as :func:`run_batch` with
    ``chunk_size`` equal to the block size. total: rows, for the progress bar.

    The methods, the parallel options and a scheduler (reachable, with workers) are
    checked at the call, before any block is read; each block's columns as it comes."""
    from .distributed import check_parallel, imap_chunks

    names = check_methods(methods)
    check_parallel(workers, scheduler)

    def checked() -> Iterator[pd.DataFrame]:
        for block in blocks:
            check_columns(block)
            yield block

    task = functools.partial(run_chunk, methods=names, warning_text=warning_text,
                             descent=descent)
    return imap_chunks(task, checked(), workers=workers, scheduler=scheduler,
                       progress=progress, total=total)
