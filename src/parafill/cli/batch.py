"""``parafill batch``, ``sweep`` and ``montecarlo``. Thin: read, run, write."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console

from ..errors import InputError
from ..inputs import nearest
from ..io import read_case
from ..labels import unit_of
from ..methods import check_names
from ..methods import names as method_names
from ..warning_codes import MEANINGS, meaning
from .core import UnitsOption, check_units
from .output import convert, fmt, print_json, user_text

MethodOption = Annotated[
    list[str] | None,
    typer.Option("--method", "-m", help="Method to run (repeatable; default: every one): "
                 + ", ".join(method_names()) + "."),
]
WorkersOption = Annotated[
    int | None, typer.Option("--workers", help="Local worker processes.", min=1)
]
SchedulerOption = Annotated[
    str | None,
    typer.Option("--scheduler", help="Dask scheduler address, e.g. tcp://10.0.0.5:8786."),
]
ChunkOption = Annotated[int | None, typer.Option(
    "--chunk-size", help="Rows per task (default: 20000, or 50 with a per-row method).",
    min=1)]
#: Blocks the reader may parse ahead of the chunks being solved: while the interpreter
#: loads numba and the kernels (about a second, on one core) the other core reads this
#: many blocks; memory stays bounded by READ_AHEAD blocks of --chunk-size rows.
READ_AHEAD = 8
PlotOption = Annotated[Path | None, typer.Option("--plot", help="Directory for PNG figures.")]



def _summary(table: Any, console: Console, what: str) -> None:
    failed = int(table["error"].notna().sum())
    note = f", [red]{failed} with an error (see the 'error' column)[/red]" if failed else ""
    console.print(f"{len(table)} {what}{note}{_backend_note(table.attrs.get('backend'))}")
    print_caveats(table.attrs.get("caveats", {}), console)
    print_legend(table.attrs.get("warning_legend", {}), console)


def print_legend(legend: Mapping[str, str], console: Console) -> None:
    """The warning codes of a run's ``warnings`` column and their meanings, once each."""
    if not legend:
        return
    console.print("warning codes in the 'warnings' column (parafill warnings CODE; "
                  "parafill predict gives a row's sentences):", highlight=False)
    for code, text in legend.items():
        console.print(f"  {code}: {text}", markup=False, highlight=False)


def print_left_out(method: list[str] | None, console: Console) -> None:
    """With no -m: the methods a many-cases run leaves out by default, and why."""
    from ..many.batch import left_out_by_default

    if method:
        return
    for name, why in left_out_by_default().items():
        console.print(f"[yellow]note ({name}):[/yellow] {why}", markup=True,
                      highlight=False)


def print_caveats(caveats: Mapping[str, str], console: Console) -> None:
    """Each method's caveat (true of every row, so not in the warnings column), once."""
    for method, text in caveats.items():
        console.print(f"[yellow]note ({method}, every row):[/yellow] {user_text(text)}",
                      markup=True, highlight=False)


def _backend_note(backend: str | None) -> str:
    return f" (compiled kernels: {backend})" if backend == "numba" else (
        f" (kernels: {backend}; numba not used)" if backend else "")


def _parallel(workers: int | None, scheduler: str | None, console: Console) -> int | None:
    """--workers capped at the CPUs there are (with a one-line warning); the options and
    a scheduler's address checked (the scheduler itself is reached before any output)."""
    from ..many.distributed import cap_workers, check_parallel

    check_parallel(workers, scheduler)
    capped, note = cap_workers(workers)
    if note:
        console.print(f"[yellow]warning:[/yellow] {note}", markup=True, highlight=False)
    return capped


def check_plot_dir(path: Path | None, field: str = "--plot") -> None:
    """Refuse, before any work, a figure directory that cannot be made or written:
    a file, a directory without write permission, or one under a file."""
    if path is None:
        return
    probe = path
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        why = "it is a file" if probe == path else f"{probe} is a file"
        raise InputError(field, str(path), "must be a directory for the figures", why)
    if not os.access(probe, os.W_OK | os.X_OK):
        raise InputError(field, str(path), "must be a writable directory",
                         f"no permission to write in {probe}")
    from ..io.tables import probe_writable

    probe_writable(probe, str(path), field)


def batch_cmd(
    cases_file: Annotated[Path, typer.Argument(help="Cases, one per row (.csv, .tsv or "
                                               ".parquet).")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Results (.csv, .tsv or "
                                         ".parquet); never one of the inputs.")],
    method: MethodOption = None,
    workers: WorkersOption = None,
    scheduler: SchedulerOption = None,
    chunk_size: ChunkOption = None,
    warning_text: Annotated[bool, typer.Option(
        "--warning-text", help="Write each row's warnings as sentences (default: short "
        "codes, explained once in the summary and by `parafill warnings`).")] = False,
    descent: Annotated[bool, typer.Option(
        "--descent", help="Also every method's height lost, time to steady descent and, "
        "with a ground, to the ground, landing speed and energy, drift (on arrays; "
        "drag-area growth's and two_body's landing row by row).")] = False,
) -> None:
    """Run every case of a table; results appended as <method>.<key> columns.

    With array methods only and a CSV/TSV output the table is streamed block by block,
    in bounded memory; otherwise it is held in memory. Everything is checked before
    any work (input readable and its columns known, output writable and not the input,
    the scheduler reachable); the output appears only when complete."""
    from .kernels_notice import compile_notice

    with _collector_for_a_run() as settled, compile_notice(Console(stderr=True)):
        _batch(cases_file, output, method, workers, scheduler, chunk_size, settled,
               warning_text, descent)


@contextmanager
def _collector_for_a_run() -> Iterator[Callable[[], None]]:
    """Python's cyclic garbage collector, tuned for one long run in this process.

    A batch run imports pandas, pyarrow, numba and the kernels (some 260,000 objects the
    collector tracks, that live as long as the process) and then allocates many
    short-lived ones. Every
    full collection walks all of them, and so does the interpreter's exit: about 1.5 s
    of CPU on 300,000 rows, and 0.3 s even on ten. So: the collector is paused while the
    modules load; ``settled()`` (called once they have, before the first row is
    parsed) freezes what exists (:func:`gc.freeze`: never walked again, freed by
    reference counting as usual) and resumes collecting; at the end the heap is frozen
    again, so the exit does not walk it. Memory stays bounded: the collector runs
    throughout the rows (a row's garbage, e.g. the reference cycles of a failed
    validation, is never frozen); only objects alive at the freeze are skipped. Called in a
    longer-lived process (a test, Python code calling the command), what is alive at
    the end stays frozen: a reference cycle among those objects is then not collected
    until :func:`gc.unfreeze`."""
    import gc

    was_enabled = gc.isenabled()
    done = False

    def settled() -> None:
        nonlocal done
        if not done:
            done = True
            gc.freeze()
            if was_enabled:
                gc.enable()

    gc.disable()
    try:
        yield settled
    finally:
        gc.freeze()
        if was_enabled:
            gc.enable()


def _batch(cases_file: Path, output: Path, method: list[str] | None, workers: int | None,
           scheduler: str | None, chunk_size: int | None, settled: Callable[[], None],
           warning_text: bool = False, descent: bool = False) -> None:
    import pandas as pd

    from ..io.tables import (
        check_table_output,
        iter_table_blocks,
        prefetch,
        read_header,
        read_table,
        table_format,
        write_table,
    )
    from ..many.batch import (
        caveats,
        check_columns,
        check_methods,
        default_chunk_size,
        kernel_backend,
        run_batch,
        streamable,
    )

    console = Console(stderr=True)
    names = check_methods(method)
    table_format(cases_file, "cases file")
    check_columns(pd.DataFrame(columns=read_header(cases_file)))
    check_table_output(output, [cases_file])
    workers = _parallel(workers, scheduler, console)
    stream = table_format(output, "-o") != "parquet" and streamable(names)
    if stream:  # the reading starts now, on its own thread, beside the imports below
        size = chunk_size or default_chunk_size(names)
        blocks = prefetch(iter_table_blocks(cases_file, size), ahead=READ_AHEAD)
    if workers is None and scheduler is None:  # the chunks run here: load what they need
        kernel_backend()  # (numba and the mass-balance kernel) before the collector resumes
    if stream:
        settled()
        try:
            rows, failed, backend, legend = _stream(cases_file, blocks, output, names,
                                                    workers, scheduler, warning_text,
                                                    descent)
        finally:
            blocks.close()
        note = f", [red]{failed} with an error (see the 'error' column)[/red]" if failed else ""
        console.print(f"{rows} cases -> {user_text(output)}{note}{_backend_note(backend)}")
        print_caveats(caveats(names), console)
        print_legend(legend, console)
        print_left_out(method, console)
        return
    if scheduler is not None:
        from ..many.distributed import connect

        connect(scheduler).close()  # reachable, with workers, before reading everything
    cases = read_table(cases_file)
    settled()
    table = run_batch(cases, names, workers=workers, scheduler=scheduler,
                      chunk_size=chunk_size, progress=True, warning_text=warning_text,
                      descent=descent)
    write_table(table, output, [cases_file])
    _summary(table, console, f"cases -> {output}")
    print_left_out(method, console)


def _stream(cases_file: Path, blocks: Iterable[Any], output: Path, methods: tuple[str, ...],
            workers: int | None, scheduler: str | None, warning_text: bool = False,
            descent: bool = False) -> tuple[int, int, str | None, dict[str, str]]:
    """Run and write ``blocks`` (of ``cases_file``) block by block into a temporary file
    renamed onto ``output`` at the end; (rows, rows with an error, kernel backends, the
    legend of the warning codes written)."""
    from ..io.tables import table_writer
    from ..many.batch import BACKEND_ATTR, iter_batch, warning_legend

    total = _count_rows(cases_file)
    results = iter_batch(blocks, methods, workers=workers, scheduler=scheduler,
                         progress=True, total=total, warning_text=warning_text,
                         descent=descent)
    rows = failed = 0
    backends: set[str] = set()
    legend: dict[str, str] = {}
    with table_writer(output, [cases_file]) as append:
        for table in results:
            append(table)
            rows += len(table)
            failed += int(table["error"].notna().sum())
            if table.attrs.get(BACKEND_ATTR):
                backends.add(str(table.attrs[BACKEND_ATTR]))
            if not warning_text:
                for code, text in warning_legend([table]).items():
                    legend.setdefault(code, text)
    return rows, failed, ", ".join(sorted(backends)) or None, legend


def _count_rows(path: Path) -> int | None:
    """Rows of a table (for the progress bar): lines less the header for CSV/TSV (a
    quoted newline counts too), the metadata's count for Parquet."""
    if path.suffix.lower() == ".parquet":
        import pyarrow.parquet as pq

        try:
            return int(pq.ParquetFile(path).metadata.num_rows)
        except (OSError, ValueError):
            return None
    with path.open("rb") as f:
        return max(0, sum(block.count(b"\n") for block in iter(lambda: f.read(1 << 20), b""))
                   - 1)


def sweep_cmd(
    case_file: Annotated[Path, typer.Argument(help="Case file (TOML).")],
    vary: Annotated[list[str], typer.Option(
        "--vary", help="name=start:stop:count, inclusive (repeatable), e.g. velocity=40:120:41 "
        "or velocity=100ft/s:300ft/s:21.")],
    output: Annotated[Path | None, typer.Option(
        "-o", "--output", help="Table (.csv, .tsv or .parquet); default: CSV on stdout.",
    )] = None,
    plot: PlotOption = None,
    method: MethodOption = None,
    workers: WorkersOption = None,
    scheduler: SchedulerOption = None,
    chunk_size: ChunkOption = None,
) -> None:
    """Solve a case over a grid of inputs; line plot (one --vary) or contours (two)."""
    from ..io.tables import check_table_output, write_table
    from ..many.sweep import parse_vary, run_sweep
    from ..plotting.many import plot_sweep
    from .kernels_notice import compile_notice

    console = Console(stderr=True)
    varies = [parse_vary(v) for v in vary]
    if plot is not None and len(varies) not in (1, 2):
        raise InputError("--plot", str(plot), "plots need one --vary (lines) or two (contours)")
    if output is not None:
        check_table_output(output, [case_file])
    check_plot_dir(plot)
    workers = _parallel(workers, scheduler, console)
    with compile_notice(console):
        table = run_sweep(read_case(case_file), varies, method, workers=workers,
                          scheduler=scheduler, chunk_size=chunk_size, progress=True)
    errors = table["error"].dropna()
    if len(errors) == len(table):  # nothing to show or plot: say so, exit 2
        if output is not None:
            write_table(table, output, [case_file])
        raise InputError("--vary", f"{len(table)} grid points",
                         "every grid point failed, so there is no result"
                         + (" and no figure" if plot is not None else ""),
                         f"the first: {errors.iloc[0]}")
    if output is None:
        print(table.to_csv(index=False), end="")
    else:
        write_table(table, output, [case_file])
    _summary(table, console, "grid points" + (f" -> {output}" if output else ""))
    print_left_out(method, console)
    if plot is not None:
        for path in plot_sweep(table, varies, plot):
            console.print(str(path))


def montecarlo_cmd(
    case_file: Annotated[Path, typer.Argument(help="Case file (TOML) with [uncertainty].")],
    samples: Annotated[int | None, typer.Option(
        "--samples", "-n", help="Number of samples (default 1000); with --sensitivity the "
        "base samples N, a power of 2 (default 256), and N (d + 2) cases are run.",
        min=2)] = None,
    seed: Annotated[int | None, typer.Option(
        "--seed", help="Random seed (default: fresh, and printed).", min=0)] = None,
    json_out: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    plot: PlotOption = None,
    samples_out: Annotated[Path | None, typer.Option(
        "--samples-out", help="Every sample's inputs and results (.csv, .tsv or .parquet).",
    )] = None,
    method: MethodOption = None,
    workers: WorkersOption = None,
    scheduler: SchedulerOption = None,
    chunk_size: ChunkOption = None,
    units: UnitsOption = "si",
    sensitivity: Annotated[bool, typer.Option(
        "--sensitivity", help="Sobol' indices (first order and total, SALib) of each "
        "method's fill time and height lost and of the largest peak force, over the "
        "[uncertainty] inputs, instead of the statistics.")] = False,
    landing_method: Annotated[str | None, typer.Option(
        "--landing-method", help="The method whose hand-off each sample descends from to "
        "the landing (default: the sample's design-load method).")] = None,
) -> None:
    """Monte Carlo: mean, std and P1/P5/P50/P95/P99 of fill time and peak force per method;
    with a ground or a dispersed wind, the landing spread (--sensitivity: Sobol' indices
    instead)."""
    from ..io.tables import check_table_output, write_table
    from ..many.montecarlo import run_montecarlo
    from ..plotting.many import plot_histograms
    from .kernels_notice import compile_notice

    check_units(units)
    console = Console(stderr=True)
    if samples_out is not None:
        check_table_output(samples_out, [case_file], "--samples-out")
    check_plot_dir(plot)
    if sensitivity:
        _sensitivity(case_file, 256 if samples is None else samples, seed, json_out, plot,
                     samples_out, method, workers, scheduler, chunk_size, console)
        return
    samples = 1000 if samples is None else samples
    workers = _parallel(workers, scheduler, console)
    with compile_notice(console):
        if landing_method is not None:
            check_names([landing_method])
        result = run_montecarlo(read_case(case_file), samples, seed, method, workers=workers,
                                scheduler=scheduler, chunk_size=chunk_size, progress=True,
                                landing_method=landing_method)
    if samples_out is not None:
        write_table(result.table, samples_out, [case_file], "--samples-out")
    if result.failed == result.samples:
        example = result.error_examples[0] if result.error_examples else "no message"
        raise InputError("[uncertainty]", f"{result.samples} samples",
                         "every sample failed, so there are no statistics",
                         f"the first: {example}")
    if json_out:
        print_json(result.to_dict())
    else:
        print_montecarlo(result, Console(), units)
    print_caveats(result.table.attrs.get("caveats", {}), console)
    print_left_out(method, console)
    if plot is not None:
        for path in plot_histograms(result, plot):
            console.print(str(path))


def _sensitivity(case_file: Path, base: int, seed: int | None, json_out: bool,
                 plot: Path | None, samples_out: Path | None, method: list[str] | None,
                 workers: int | None, scheduler: str | None, chunk_size: int | None,
                 console: Console) -> None:
    """montecarlo --sensitivity: run the Saltelli design, print or write the indices."""
    from ..io.tables import write_table
    from ..many.sensitivity import check_base, run_sensitivity
    from ..plotting.many import plot_sobol

    check_base(base)
    workers = _parallel(workers, scheduler, console)
    result = run_sensitivity(read_case(case_file), base, seed, method, workers=workers,
                             scheduler=scheduler, chunk_size=chunk_size, progress=True)
    if samples_out is not None:
        write_table(result.table, samples_out, [case_file], "--samples-out")
    if not result.indices:
        why = "; ".join(f"{k}: {v}" for k, v in result.not_analysed.items()) or "no outputs"
        raise InputError("[uncertainty]", f"{result.runs} cases",
                         "no output could be analysed", why)
    if json_out:
        print_json(result.to_dict())
    else:
        print_sensitivity(result, Console())
    print_caveats(result.table.attrs.get("caveats", {}), console)
    print_left_out(method, console)
    if plot is not None:
        for path in plot_sobol(result, plot):
            console.print(str(path))


def print_sensitivity(result: Any, console: Console) -> None:
    """The Sobol' indices as one rich table per output, then what was not analysed."""
    from rich.table import Table

    from ..design import RULE
    from ..many.sensitivity import INDICES, LARGEST_PEAK

    console.print(f"[bold]Sobol' indices[/bold]: {result.base_samples} base samples, "
                  f"{result.runs} cases, seed {result.seed}")
    for output, by_input in result.indices.items():
        title = output
        if output == LARGEST_PEAK:
            title += f" ({RULE}: {', '.join(result.peak_force_methods)})"
        table = Table(title=title, title_justify="left")
        for col in ("input", "S1", "+/-", "ST", "+/-"):
            table.add_column(col, justify="left" if col == "input" else "right")
        for name, idx in by_input.items():
            table.add_row(user_text(name), *(f"{idx[k] + 0.0:.3f}" for k in INDICES))
        console.print(table)
    for output, why in result.not_analysed.items():
        console.print(f"[yellow]{output} not analysed:[/yellow] {user_text(why)}")
    if result.failed:
        console.print(f"[yellow]{result.failed} of {result.runs} cases have an error[/yellow]")


def print_montecarlo(result: Any, console: Console, system: str = "si") -> None:
    """The statistics as a rich table (in US units with ``system`` 'us'), then the
    failures."""
    from rich.markup import escape
    from rich.table import Table

    from ..many.stats import PERCENTILES
    from .landing import print_landing

    console.print(f"[bold]Monte Carlo[/bold]: {result.samples} samples, seed {result.seed}")
    for method, keys in result.stats.items():
        table = Table(title=method, title_justify="left")
        table.add_column("statistic")
        units = {k: unit_of(k) for k in keys}
        for key in keys:
            shown = convert(1.0, units[key], system)[1]
            table.add_column(escape(f"{key}\n[{shown}]" if shown else key), justify="right")
        for stat in ("n", "mean", "std", *(f"p{p}" for p in PERCENTILES)):
            cells = []
            for k in keys:
                value = keys[k].get(stat)
                if value is None:
                    cells.append("-")
                elif stat == "n" or not isinstance(value, float):
                    cells.append(fmt(value))
                else:  # a spread converts by the factor alone, as a mean does (no offsets)
                    cells.append(fmt(convert(value, units[k], system)[0]))
            table.add_row(stat.upper() if stat[0] == "p" else stat, *cells)
        console.print(table)
    if result.failed:
        console.print(f"[yellow]{result.failed} of {result.samples} samples have an error "
                      f"(statistics are over the rest):[/yellow]")
        for path, count in result.out_of_range.items():
            if count:
                console.print(f"  {count} outside the valid range of {user_text(path)}")
        for message in result.error_examples:
            console.print(f"  e.g. {user_text(message)}")
    if result.landing is not None:
        print_landing(result.landing, console)


def warnings_cmd(
    code: Annotated[str | None, typer.Argument(
        help="A code as a batch row gives it (knacke.low_speed_form) or without its "
        "method (low_speed_form); default: every code.")] = None,
) -> None:
    """What each warning code of a batch, sweep or Monte Carlo row means."""

    if code is None:
        for name, text in MEANINGS.items():
            print(f"{name}: {text}")
        return
    found = meaning(code)
    if found is None:
        raise InputError("CODE", code, "not a warning code; `parafill warnings` lists them"
                         + nearest(code.rsplit(".", 1)[-1], MEANINGS))
    print(f"{code}: {found}")


def register(app: typer.Typer) -> None:
    """Add this module's commands to ``app``."""
    app.command("batch")(batch_cmd)
    app.command("warnings")(warnings_cmd)
    app.command("sweep")(sweep_cmd)
    app.command("montecarlo")(montecarlo_cmd)
