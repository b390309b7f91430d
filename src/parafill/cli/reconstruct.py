"""``parafill reconstruct`` and ``parafill calibrate``: fit the models to measured
openings. Presentation only; the work is in :mod:`parafill.records` and
:mod:`parafill.calibrate`.

- ``parafill reconstruct TRACE [--case CASE.toml] [--format NAME] [--event main|drogue|N]
  [--json] [--plot DIR] [-o FITTED.toml]`` (without a case: accelerations, times and
  the fill time only)
- ``parafill calibrate TESTS.toml [--json] [-o DIR]``
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from ..constants import G0
from ..errors import InputError
from ..io import read_case
from ..io.atomic import check_output
from ..methods import fits
from .output import fmt, print_json

if TYPE_CHECKING:
    from ..calibrate.methods import Reconstruction
    from ..records.events import TraceEvents

_Opt = typer.Option


def method_help() -> str:
    """The ``--method`` help: the registered methods with a fit (their records'
    :attr:`~parafill.methods.Method.fit`), those fitted by default named."""
    every, default = fits(), fits(by_default=True)
    listed = ", ".join(every[:-1]) + f" or {every[-1]}" if len(every) > 1 else "".join(every)
    return f"{listed} (repeat; default {', '.join(default)})."


#: The ``--method`` option; its help is written from the registry each time the
#: command is registered (:func:`register`), so a method added by its record is listed.
_METHOD_OPTION = _Opt("--method", help=method_help())


def _window(text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    try:
        a, b = (float(x) for x in text.split(":"))
    except ValueError:
        raise InputError("--window", text, "must be START:END in seconds, e.g. 150:170"
                         ) from None
    if not a < b:
        raise InputError("--window", text, "START must be before END")
    return a, b


def print_events(ev: TraceEvents, units: dict[str, str], console: Console) -> None:
    """The log's format, units and every event found in it."""
    if ev.format:
        console.print(f"format: {escape(ev.format)}; event: {escape(ev.event or 'largest')}")
    for quantity, how in units.items():
        console.print(f"  {escape(quantity)}: {escape(how)}")
    if not ev.events:
        return
    t = Table(title="Events in the log")
    for col in ("kind", "start [s]", "peak at [s]", "peak [m/s^2]", "peak [g]", "why"):
        t.add_column(col, justify="left" if col in ("kind", "why") else "right")
    for e in ev.events:
        kind = str(e["kind"]) if e["kind"] != "opening" else f"OPENING {e['index']}: {e['name']}"
        parts: Any = e.get("parts", [])
        rows: list[Any] = [e, *parts]
        for row, p in enumerate(rows):
            acc = float(p["peak_acceleration_m_s2"])
            t.add_row(escape(kind if row == 0 else f"  {p['kind']}"), fmt(p["start_s"]),
                      fmt(p["peak_time_s"]), fmt(acc), fmt(acc / G0),
                      escape(str(p.get("reason", p.get("source", "")))))
    console.print(t)


def trace_rows(ev: TraceEvents, fits: dict[str, Any] | None = None) -> list[tuple[str, str]]:
    """The rows of "What the record shows"; an unresolved fill time is not printed as
    a measurement (the fits' values, marked as fitted, where there are fits)."""
    cutoff = "not filtered" if ev.filter_cutoff_hz is None else f"{fmt(ev.filter_cutoff_hz)} Hz"
    ls = f"{fmt(ev.line_stretch_time_s)} s"
    if ev.line_stretch_source != "given":
        ls += f" +- {fmt(ev.line_stretch_uncertainty_s, 2)} s"
    rows = [("sample rate near the opening", f"{fmt(ev.sample_rate_hz)} Hz"),
            ("low-pass cut-off (zero phase)", cutoff),
            (f"line stretch ({ev.line_stretch_source})", ls)]
    acc = ev.peak_acceleration_m_s2
    if ev.force_known:
        rows.append(("peak force (largest sample)",
                     f"{fmt(ev.peak_force_N)} N at {fmt(ev.peak_force_time_s)} s"))
    if acc is not None:
        label = ("peak acceleration (largest sample)" if ev.sample_peak is not None else
                 "peak acceleration (F / m)")
        rows.append((label, f"{fmt(acc)} m/s^2 = {fmt(acc / G0)} g at "
                     f"{fmt(ev.peak_acceleration_time_s)} s"))
    if ev.impulse_average_force_N is not None and ev.impulse_window_s is not None:
        a, b = ev.impulse_window_s
        value = (f"{fmt(ev.impulse_average_force_N)} N" if ev.force_known else
                 f"{fmt(ev.impulse_average_force_N / (ev.mass_kg or 1.0))} m/s^2")
        rows.append(("impulse-averaged, line stretch to half height", f"{value} over "
                     f"{fmt(a)}-{fmt(b)} s"))
    if ev.speed_change_force_N is not None and ev.force_known:
        rows.append(("mean force the speed change allows", f"{fmt(ev.speed_change_force_N)} N"))
    if ev.fill_time_resolved:
        rows += [("end of fill", f"{fmt(ev.fill_end_time_s)} s"),
                 ("measured fill time", f"{fmt(ev.fill_time_s)} +- "
                  f"{fmt(ev.fill_time_uncertainty_s, 2)} s")]
    else:
        fitted = ", ".join(f"{m} {fmt(f.fill_time_s)} s" for m, f in (fits or {}).items())
        rows.append(("measured fill time", "not resolved by the record" +
                     (f"; fitted (model): {fitted}" if fitted else "")))
    unit = "N" if ev.force_known else "m/s^2"
    scale = 1.0 if ev.force_known else 1.0 / (ev.mass_kg or 1.0)
    rows.append(("baseline / noise", f"{fmt(ev.baseline_N * scale)} {unit} / "
                 f"{fmt(ev.noise_N * scale)} {unit}"))
    return rows


def print_reconstruction(rec: Reconstruction, console: Console,
                         units: dict[str, str] | None = None) -> None:
    ev = rec.events
    console.print(f"[bold]{escape(rec.case.name)}[/bold]: record "
                  f"{', '.join(escape(v) for v in rec.record.columns.values())}")
    print_events(ev, units or {}, console)
    t = Table(title="What the record shows")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    for label, value in trace_rows(ev, rec.fits):
        t.add_row(label, value)
    console.print(t)
    f = Table(title="Fitted parameters (95 % intervals)")
    for col in ("method", "parameter", "value", "low", "high", "flags"):
        f.add_column(col, justify="left" if col in ("method", "parameter", "flags")
                     else "right")
    for name, fit in rec.fits.items():
        rows = [*fit.parameters.items(), ("line stretch [s]", fit.line_stretch)]
        for i, (key, p) in enumerate(rows):
            flags = ["at bound"] if p.at_bound else []
            if i == 0 and not fit.converged:
                flags.append("NOT CONVERGED")
            f.add_row(name if i == 0 else "", key, fmt(p.value), fmt(p.low), fmt(p.high),
                      ", ".join(flags))
    console.print(f)
    s = Table(title="Fitted models against the record")
    for col in ("method", "rms [N]", "peak F [N]", "largest sample", "fill time [s]",
                "measured"):
        s.add_column(col, justify="left" if col == "method" else "right")
    measured = fmt(ev.fill_time_s) if ev.fill_time_resolved else "not resolved"
    for name, fit in rec.fits.items():
        s.add_row(name, fmt(fit.rms_residual_N, 4), fmt(fit.peak_force_N),
                  fmt(ev.peak_force_N), f"{fmt(fit.fill_time_s)} (fitted)", measured)
    console.print(s)
    for name, fit in rec.fits.items():
        if fit.outputs:
            console.print(f"{name} (fitted): " + "; ".join(
                f"{k} {fmt(v)}" for k, v in fit.outputs.items() if v is not None))
    for w in ev.warnings:
        console.print(f"[yellow]warning:[/yellow] {escape(w)}")
    for name, fit in rec.fits.items():
        for w in fit.warnings:
            console.print(f"[dim]{name}: {escape(w)}[/dim]")


def reconstruct_cmd(
    trace: Annotated[Path, typer.Argument(help="Test record or flight log: CSV, TSV or "
                                          "Parquet.")],
    case_file: Annotated[Path | None, _Opt(
        "--case", help="Case file (TOML) of the test; without it: accelerations, times "
        "and the fill time only.")] = None,
    log_format: Annotated[str | None, _Opt(
        "--format", help="Force a reader: altos, cats, blueraven, ravenfip, baro, generic "
        "(default: by the header).")] = None,
    event: Annotated[str | None, _Opt(
        "--event", help="main, drogue or N (the N-th opening); default main for a "
        "flight log, the largest force for a generic record.")] = None,
    json_out: Annotated[bool, _Opt("--json", help="Print one JSON object.")] = False,
    plot_dir: Annotated[Path | None, _Opt("--plot", help="Directory for the figure.")] = None,
    output: Annotated[Path | None, _Opt("-o", "--output",
                                        help="Write the fitted case file (TOML).")] = None,
    method: Annotated[list[str] | None, _METHOD_OPTION] = None,
    time_col: Annotated[str | None, _Opt("--time", help="Time column.")] = None,
    force_col: Annotated[str | None, _Opt("--force", help="Riser-force column.")] = None,
    accel_col: Annotated[str | None, _Opt("--acceleration",
                                          help="Payload-acceleration column.")] = None,
    speed_col: Annotated[str | None, _Opt("--speed", help="Speed column.")] = None,
    altitude_col: Annotated[str | None, _Opt("--altitude", help="Altitude column.")] = None,
    time_unit: Annotated[str | None, _Opt("--time-unit", help="e.g. ms.")] = None,
    force_unit: Annotated[str | None, _Opt("--force-unit", help="e.g. kN, lbf.")] = None,
    accel_unit: Annotated[str | None, _Opt("--acceleration-unit", help="e.g. g.")] = None,
    speed_unit: Annotated[str | None, _Opt("--speed-unit", help="e.g. ft/s.")] = None,
    altitude_unit: Annotated[str | None, _Opt("--altitude-unit", help="e.g. ft.")] = None,
    gravity_removed: Annotated[bool, _Opt(
        "--gravity-removed", help="The acceleration reads 0 at rest: add g back.")] = False,
    flip_sign: Annotated[bool, _Opt("--flip-sign", help="Negate the force/acceleration.")
                         ] = False,
    line_stretch: Annotated[float | None, _Opt(
        "--line-stretch", help="Line-stretch time [s] in the record's time.")] = None,
    window: Annotated[str | None, _Opt("--window", help="START:END [s]: where to look.")
                      ] = None,
    seed_parameter: Annotated[str, _Opt(
        "--seed-parameter", help="Seed-model key to fit: inflow_coefficient or "
        "effective_porosity.")] = "inflow_coefficient",
    allow_unconverged: Annotated[bool, _Opt(
        "--allow-unconverged", help="Write -o even from a fit that did not converge "
        "(marked NOT CONVERGED in the file).")] = False,
) -> None:
    """Fit every model to one measured opening: events, parameters, 95 % intervals."""
    from dataclasses import replace

    from ..calibrate.methods import fitted_case, reconstruct
    from ..calibrate.output import case_toml, check_directory, save_figure
    from ..records import RecordColumns, find_events
    from ..records.select import prepare

    inputs = (trace,) if case_file is None else (trace, case_file)
    out_path = None if output is None else check_output(output, inputs, "-o")
    if plot_dir is not None:
        check_directory(plot_dir, "--plot")
    case = None if case_file is None else read_case(case_file)
    cols = RecordColumns(time=time_col, force=force_col, acceleration=accel_col,
                         speed=speed_col, altitude=altitude_col, time_unit=time_unit,
                         force_unit=force_unit, acceleration_unit=accel_unit,
                         speed_unit=speed_unit, altitude_unit=altitude_unit,
                         gravity_removed=gravity_removed, flip_sign=flip_sign)
    mass = None if case is None else case.payload.mass
    from ..records.formats import read_log

    log = read_log(trace, log_format)
    if log is not None and log.accel_m_s2 is None:
        _print_altitude_only(log, json_out)
        return
    prep = prepare(trace, log_format, cols, mass, event, _window(window), log)
    extra = dict(format=prep.format, event=None if prep.opening is None else
                 prep.opening.name, events=tuple(prep.events_list()),
                 mass_kg=mass if mass is not None else (
                     1.0 if prep.record.signal == "acceleration" else None),
                 force_known=case is not None or prep.record.signal == "force",
                 sample_peak=None if prep.opening is None else (
                     prep.opening.peak_time_s, abs(prep.opening.peak_m_s2)),
                 **prep.saturation())
    if case is None:
        if output is not None or method:
            raise InputError("--case", None, "fits and a fitted case file need the case "
                             "(--case CASE.toml)")
        events = find_events(prep.record, _no_case_context(prep.record), line_stretch,
                             prep.window_s, "m/s^2" if extra["mass_kg"] == 1.0 else "N")
        events = replace(events, **extra)  # type: ignore[arg-type]
        events = replace(events, warnings=events.warnings + prep.clip_warning(events))
        if json_out:
            print_json({"trace": events.to_dict()})
        else:
            console = Console()
            print_events(events, prep.units, console)
            t = Table(title="What the record shows (no case: no force, no fit)")
            t.add_column("quantity")
            t.add_column("value", justify="right")
            for label, value in trace_rows(events):
                t.add_row(label, value)
            console.print(t)
            for w in events.warnings:
                console.print(f"[yellow]warning:[/yellow] {escape(w)}")
        return
    rec = reconstruct(prep.record, case, method or None, line_stretch_s=line_stretch,
                      window_s=prep.window_s, seed_parameter=seed_parameter)
    rec = replace(rec, events=replace(rec.events, **extra))  # type: ignore[arg-type]
    rec = replace(rec, events=replace(rec.events, warnings=rec.events.warnings
                                      + prep.clip_warning(rec.events)))
    toml_text = None
    if out_path is not None:
        fitted, notes = fitted_case(rec, allow_unconverged)
        toml_text = case_toml(fitted, notes)
    written = []
    if plot_dir is not None:
        from ..calibrate.plot import plot_reconstruction
        from ..io.atomic import make_directory

        fig = plot_reconstruction(rec)
        make_directory(plot_dir, "--plot")
        path = plot_dir / "reconstruct.png"
        save_figure(fig, path)
        written.append(path)
    if out_path is not None and toml_text is not None:
        from ..calibrate.output import write_atomic

        write_atomic(out_path, toml_text)
        written.append(out_path)
    if json_out:
        print_json(rec.to_dict())
    else:
        print_reconstruction(rec, Console(), prep.units)
        for path in written:
            print(path)


def _print_altitude_only(log: Any, json_out: bool) -> None:
    """An altitude-only log: apogee, the deployment, the descent rates; no force."""
    from ..records.formats.baro import descent_summary

    summary = descent_summary(log.time_s, log.altitude_m)
    if json_out:
        print_json({"trace": {"format": log.format, "event": None, "events": [],
                              "descent": summary.to_dict(), "units": log.units,
                              "warnings": list(log.notes)}})
        return
    console = Console()
    console.print(f"format: {escape(log.format)}")
    for quantity, how in log.units.items():
        console.print(f"  {escape(quantity)}: {escape(how)}")
    t = Table(title="What the altitude record shows (no accelerometer: no force, peak or "
                    "fill time)")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    t.add_row("apogee", f"{fmt(summary.apogee_m)} m at {fmt(summary.apogee_s)} s")
    if summary.deploy_s is not None:
        t.add_row("deployment (descent-rate knee)", f"{fmt(summary.deploy_s)} s at "
                  f"{fmt(summary.deploy_altitude_m)} m")
        t.add_row("speed at deployment (descent rate before)",
                  f"{fmt(summary.descent_before_m_s)} m/s")
        t.add_row("descent rate after", f"{fmt(summary.descent_after_m_s)} m/s")
    console.print(t)
    for w in log.notes:
        console.print(f"[yellow]note:[/yellow] {escape(w)}")


def _no_case_context(record: Any) -> Any:
    """What find_events needs without a case: no drag area (the fill ends at the
    peak), 1 kg (the signal is the specific force)."""
    from ..records.events import OpeningContext

    speed = 1.0 if record.speed_m_s is None else max(float(np.median(np.abs(
        record.speed_m_s))), 1.0)
    return OpeningContext(mass=1.0, density=1.2, line_stretch_velocity=speed,
                          gravity_along_path=G0)


def calibrate_cmd(
    tests_file: Annotated[Path, typer.Argument(help="Tests file (TOML): [[test]] record, "
                                               "case.")],
    json_out: Annotated[bool, _Opt("--json", help="Print one JSON object.")] = False,
    output: Annotated[Path | None, _Opt(
        "-o", "--output", help="Directory for one calibrated case file per group, with "
        "its [uncertainty] table.")] = None,
) -> None:
    """Fit shared parameters per canopy type over several tests; leave-one-out errors."""
    from ..calibrate.multi import calibrate_tests, read_tests
    from ..calibrate.output import case_toml, check_directory, write_atomic

    if output is not None:
        check_directory(output, "-o")
    tests, options = read_tests(tests_file)
    result = calibrate_tests(tests, options.get("methods"),
                             options.get("seed_parameter", "inflow_coefficient"))
    texts = {g: case_toml(c, [f"calibrated by parafill calibrate from {tests_file.name}: "
                              f"{len(result.groups[g])} tests", *result.warnings[g]])
             for g, c in result.cases.items()}
    written = []
    if output is not None:
        from ..io.atomic import make_directory

        make_directory(output, "-o")
        inputs = {p.resolve() for t in tests for p in (t.record, t.case)}
        names = group_file_names(list(texts))
        for group, text in texts.items():
            path = output / names[group]
            if path.resolve() in inputs:
                raise InputError("-o", str(path), "is one of the tests' inputs")
            write_atomic(path, text)
            written.append(path)
    if json_out:
        print_json(result.to_dict())
        return
    console = Console()
    for group, shared in result.shared.items():
        t = Table(title=f"{escape(group)}: shared parameters over "
                        f"{len(result.groups[group])} tests")
        for col in ("method", "parameter", "shared", "95 % interval", "per test"):
            t.add_column(col)
        for m, params in shared.items():
            for k, p in params.items():
                per = ", ".join(fmt(r.fits[m].parameters[k].value, 4)
                                for _, r in result.groups[group])
                t.add_row(m, k, fmt(p.value), f"{fmt(p.low)} .. {fmt(p.high)}", per)
        console.print(t)
        loo = result.leave_one_out[group]
        if any(loo.values()):
            lt = Table(title="leave-one-out: predicted / measured - 1")
            for col in ("method", "test", "peak force", "fill time"):
                lt.add_column(col)
            for m, rows in loo.items():
                for name, row in rows.items():
                    if "error" in row:
                        lt.add_row(m, name, str(row["error"]), "")
                    else:
                        lt.add_row(m, name, _percent(row["peak_force_error"]),
                                   _percent(row["fill_time_error"]))
            console.print(lt)
        for w in result.warnings[group]:
            console.print(f"[yellow]warning:[/yellow] {escape(w)}")
    for path in written:
        print(path)


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name) or "group"


def group_file_names(groups: list[str]) -> dict[str, str]:
    """A case file name per group: its name with the characters a file name may not hold
    replaced; groups whose names then meet (``a b`` and ``a/b``, or differ only in case,
    which some file systems do not tell apart) get a short digest of their own name
    appended, so no group's file replaces another's."""
    import hashlib
    from collections import Counter

    stems = {g: _safe(g) for g in groups}
    seen = Counter(stem.lower() for stem in stems.values())
    out = {}
    for group, stem in stems.items():
        if seen[stem.lower()] > 1:
            stem += "-" + hashlib.sha256(group.encode("utf-8", "surrogatepass")).hexdigest()[:8]
        out[group] = f"{stem}.toml"
    return out


def register(app: typer.Typer) -> None:
    """Add this module's commands to ``app`` (the ``--method`` help from the registry
    as it is now)."""
    _METHOD_OPTION.help = method_help()
    app.command("reconstruct")(reconstruct_cmd)
    app.command("calibrate")(calibrate_cmd)


__all__: list[Any] = ["register"]


def _percent(value: float | None) -> str:
    """A relative error as a signed percentage, '-' where there is none."""
    return "-" if value is None else f"{100 * value:+.1f} %"
