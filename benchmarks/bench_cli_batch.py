"""End-to-end benchmark of ``parafill batch``: CSV in, CSV out, through the CLI.

Each timed run is a fresh ``python -m parafill batch`` subprocess, so process start,
imports, reading, validation, the solve and writing are all included. Printed, in
one run, as medians over --repeats:

- rows/s with the mass-balance model only (``-m mass_balance``);
- rows/s with every applicable method: no ``-m``, and a ``canopy_type`` column
  (catalogue rows) so the handbook methods have what they need;
- the kernel alone (``fill_time_many`` in this process, numba and numpy);
- the per-case scipy loop (``solve_mass_balance``) on --scipy cases, and the ratio of
  each figure above to it;
- the CPU time (user + sys) of each CLI run beside its wall time: on a machine shared
  with other work the wall time moves with the load, the CPU time much less;
- each timed child runs without PYTHONDONTWRITEBYTECODE (:func:`child_env`), after a
  warm-up run of each command, so parafill's bytecode and numba's machine code are
  cached as on a user's machine;
- the CPU time of each phase of a run (``--phases``, on by default), in a fresh
  process with one kernel thread, the phases one after another rather than
  overlapped: start-up (interpreter and imports), importing the kernels' modules
  (numba), reading the CSV, the kernels' first call (numba loading the cached machine
  code), parsing and validating the rows, the kernels, the rest of the methods
  (their array code and warnings), writing the CSV; and the process's exit. Their
  sum is about the CLI's CPU time (the CLI overlaps reading and writing with the
  solve on threads).

Rows are drawn (seeded) as in bench_batch.py: D0 0.5-40 m and mass 0.5-5000 kg
log-uniform, L_s/D0 0.7-1.5, C 0-0.3, v_L 5-150 m/s, sigma 0.2-1, C_D S =
(0.4..0.9) pi/4 D0^2, linear added mass.

    python benchmarks/bench_cli_batch.py               # 300,000 rows, about 5 minutes
    python benchmarks/bench_cli_batch.py --rows 30000 --repeats 1
    python benchmarks/bench_cli_batch.py --phases-only /tmp/perf/plain.csv -m mass_balance
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

# numpy, pandas and parafill are imported where they are used: the phase timing's
# fresh process must load only what the command line loads.
sys.path.insert(0, str(Path(__file__).parent))
if TYPE_CHECKING:
    import pandas as pd

TYPES = ("flat-circular", "conical", "ringslot", "hemispherical")


def batch_rows(n: int, seed: int, typed: bool) -> pd.DataFrame:
    """n random rows with the batch's column names; typed: a canopy_type column, and
    the keys the catalogue supplies left out on those rows' canopies."""
    import numpy as np
    import pandas as pd
    from bench_batch import sample_cases

    c = sample_cases(n, seed, ("linear",))
    frame = pd.DataFrame({
        "nominal_diameter_m": c["nominal_diameter"],
        "suspension_line_length_m": c["suspension_line_length"],
        "drag_area_m2": c["drag_area"],
        "effective_porosity": c["effective_porosity"],
        "mass_kg": c["mass"],
        "density_ratio": c["rho"] / 1.225,
        "velocity_m_s": c["line_stretch_velocity"],
    })
    if typed:
        r = np.random.default_rng(seed + 1)
        frame["canopy_type"] = r.choice(np.array(TYPES), n)
        frame = frame.drop(columns=["suspension_line_length_m", "drag_area_m2"])
    return frame


def child_env(**extra: str) -> dict[str, str]:
    """The environment of a timed child: this one without PYTHONDONTWRITEBYTECODE, so
    that, as on a machine where it is not set (or after ``pip install``, which compiles
    the bytecode), Python caches parafill's bytecode on the warm-up run instead of
    compiling every module again in each timed run (about 0.1 s a run, measured)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    return {**env, **extra}


def cli_run(args: list[str]) -> tuple[float, float]:
    """(wall s, CPU s of the child) of one ``python -m parafill`` run."""
    before = os.times()
    t = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "parafill", *args], capture_output=True,
                          text=True, env=child_env())
    wall = time.perf_counter() - t
    after = os.times()
    if done.returncode != 0:
        raise SystemExit(f"parafill {' '.join(args)} failed:\n{done.stderr}")
    cpu = (after.children_user - before.children_user) + (after.children_system
                                                          - before.children_system)
    return wall, cpu


def time_cli(name: str, args: list[str], rows: int, repeats: int) -> float:
    walls, cpus = zip(*(cli_run(args) for _ in range(repeats)), strict=True)
    wall, cpu = statistics.median(walls), statistics.median(cpus)
    print(f"CLI {name}: median {rows / wall:,.0f} rows/s ({wall:.2f} s wall, {cpu:.2f} s CPU, "
          f"{rows / cpu:,.0f} rows per CPU-second) over {repeats} runs of {rows} rows")
    return rows / wall


#: The compiled kernels timed as their own phase: (module, function).
KERNELS = (("parafill.solve.mass_balance.numba_kernel", "solve_all"),
           ("parafill.solve.trajectory.kernel", "solve_all"))


def _phases_child(path: str, methods: list[str], chunk_size: int | None) -> None:
    """In a fresh process (one kernel thread): each phase of a batch run, one after
    another, as CPU seconds; printed as one line of key=value."""
    import contextlib
    import json

    cpu = time.process_time
    out: dict[str, float] = {"start-up": cpu()}  # the interpreter's own start
    t = cpu()
    import parafill.cli  # noqa: F401  (what the command line loads before a command)
    from parafill.cli import batch as cli_batch

    collector = getattr(cli_batch, "_collector_for_a_run", None)  # the command's GC
    gc_run = collector() if collector is not None else contextlib.nullcontext(None)
    settled = gc_run.__enter__()
    from parafill.io import tables
    from parafill.many import batch as many_batch
    from parafill.many.batch_input import parse_chunk

    names = many_batch.check_methods(methods or None)
    out["start-up"] += cpu() - t
    size = chunk_size or many_batch.default_chunk_size(names)
    t = cpu()
    many_batch.kernel_backend()  # imports numba and the mass-balance kernel's module
    if settled is not None:  # the command resumes the collector here
        settled()
    out["kernel modules' import"] = cpu() - t
    t = cpu()
    cli_batch._count_rows(Path(path))
    blocks = list(tables.iter_table_blocks(path, size))
    out["read CSV"] = cpu() - t
    t = cpu()
    many_batch.run_chunk(blocks[0].iloc[:8], names)  # numba loads the kernels' machine
    out["kernels' first call"] = cpu() - t  # code (and the trajectory kernel's module)
    kernel_cpu = [0.0]
    for module_name, attr in KERNELS:  # the kernels that ran, their time kept apart
        module = sys.modules.get(module_name)
        real = getattr(module, attr, None)
        if real is None:
            continue

        def timed(*args: object, _real: Any = real, **kw: object) -> object:
            t0 = cpu()
            try:
                return _real(*args, **kw)
            finally:
                kernel_cpu[0] += cpu() - t0

        setattr(module, attr, timed)
    t = cpu()
    for block in blocks:
        parse_chunk(block)
    out["parse + validate"] = cpu() - t
    t = cpu()
    results = [many_batch.run_chunk(block, names) for block in blocks]
    run = cpu() - t
    out["kernels"] = kernel_cpu[0]
    out["methods' arrays + warnings"] = max(0.0, run - kernel_cpu[0] - out["parse + validate"])
    t = cpu()
    with open(os.devnull, "wb") as sink:
        columns = list(results[0].columns)
        for k, table in enumerate(results):
            tables._append(table.reindex(columns=columns), sink, "csv", header=k == 0)
    out["write CSV"] = cpu() - t
    gc_run.__exit__(None, None, None)
    print("PHASES " + json.dumps(out))


def phase_times(path: Path, methods: list[str], chunk_size: int | None = None) -> None:
    """Print the CPU time of each phase of a batch run (see the module docstring)."""
    import json

    env = child_env(NUMBA_NUM_THREADS="1")
    args = [sys.executable, __file__, "--phases-child", str(path), *methods]
    if chunk_size:
        args += ["--chunk-size", str(chunk_size)]
    before = os.times()
    done = subprocess.run(args, capture_output=True, text=True, env=env)
    after = os.times()
    if done.returncode != 0:
        raise SystemExit(f"phase timing failed:\n{done.stderr}")
    line = next(ln for ln in done.stdout.splitlines() if ln.startswith("PHASES "))
    phases = json.loads(line.removeprefix("PHASES "))
    total = (after.children_user - before.children_user) + (after.children_system
                                                            - before.children_system)
    phases["exit (interpreter shut-down) and the rest"] = max(0.0, total - sum(phases.values()))
    what = ", ".join(methods) if methods else "every method"
    print(f"phases of a batch run, CPU s ({path.name}, {what}, one kernel thread, "
          f"phases in sequence; total {total:.2f} s):")
    for name, seconds in phases.items():
        print(f"  {name:<44} {seconds:6.2f}")
    kernel = phases["kernels"]
    print(f"  {'not kernel (every phase but the kernels)':<44} {total - kernel:6.2f}")


def kernel_rate(n: int, seed: int, backend: str, repeats: int) -> float:
    from bench_batch import sample_cases

    from parafill.solve.mass_balance import batch as fmb

    cases = sample_cases(n, seed, ("linear",))
    fmb.fill_time_many(**{k: v[:16] for k, v in cases.items()}, backend=backend)  # compile
    rates = []
    for _ in range(repeats):
        t = time.perf_counter()
        fmb.fill_time_many(**cases, backend=backend)
        rates.append(n / (time.perf_counter() - t))
    med = statistics.median(rates)
    print(f"kernel {backend}: median {med:,.0f} cases/s over {repeats} runs of {n}")
    return med


def scipy_rate(n: int, seed: int) -> float:
    from bench_batch import sample_cases

    from parafill.models.geometry import hemisphere_volume
    from parafill.solve.mass_balance import MassBalanceProblem, solve_mass_balance

    c = sample_cases(n, seed, ("linear",))
    t = time.perf_counter()
    for i in range(n):
        d0, vmax = float(c["nominal_diameter"][i]), float(c["full_volume"][i])
        pb = MassBalanceProblem(
            d0, float(c["suspension_line_length"][i]), float(c["drag_area"][i]),
            float(c["effective_porosity"][i]), float(c["mass"][i]), float(c["rho"][i]),
            float(c["line_stretch_velocity"][i]),
            hemisphere_volume(d0) if math.isnan(vmax) else vmax, "linear")
        try:
            solve_mass_balance(pb)
        except ValueError:
            pass
    rate = n / (time.perf_counter() - t)
    print(f"per-case scipy loop: {rate:,.1f} cases/s on {n} cases")
    return rate


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rows", type=int, default=300_000)
    ap.add_argument("--typed-rows", type=int, default=None,
                    help="rows of the every-method run (default: --rows)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--scipy", type=int, default=100, help="cases of the scipy loop")
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--phases", action=argparse.BooleanOptionalAction, default=True,
                    help="print the CPU time of each phase (default: on)")
    ap.add_argument("--phases-only", metavar="CSV", type=Path, default=None,
                    help="only the phase timing, of this cases file (-m as for the CLI)")
    ap.add_argument("-m", "--method", action="append", default=[],
                    help="with --phases-only: a method (repeatable; default: every one)")
    ap.add_argument("--chunk-size", type=int, default=None)
    ap.add_argument("--phases-child", nargs="+", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.phases_child:
        _phases_child(args.phases_child[0], args.phases_child[1:], args.chunk_size)
        return
    if args.phases_only is not None:
        phase_times(args.phases_only, args.method, args.chunk_size)
        return
    from parafill.solve.mass_balance import batch as fmb

    print(f"parafill batch CLI benchmark: {args.rows} rows, seed {args.seed}, "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}, kernels "
          f"{fmb.resolve_backend()}")
    results: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        plain, typed, out = Path(tmp, "plain.csv"), Path(tmp, "typed.csv"), Path(tmp, "o.csv")
        batch_rows(args.rows, args.seed, typed=False).to_csv(plain, index=False)
        typed_rows = args.typed_rows or args.rows
        batch_rows(typed_rows, args.seed, typed=True).to_csv(typed, index=False)
        cli_run(["batch", str(plain), "-o", str(out), "-m", "mass_balance"])  # warm caches
        cli_run(["batch", str(typed), "-o", str(out)])  # (bytecode, numba) of both runs
        results["CLI mass_balance"] = time_cli(
            "mass_balance only", ["batch", str(plain), "-o", str(out), "-m", "mass_balance"],
            args.rows, args.repeats)
        results["CLI every method"] = time_cli(
            "every method (canopy_type column)", ["batch", str(typed), "-o", str(out)],
            typed_rows, args.repeats)
        if args.phases:
            phase_times(plain, ["mass_balance"])
            phase_times(typed, [])
    if fmb.numba_available():
        results["kernel numba"] = kernel_rate(args.rows, args.seed, "numba", args.repeats)
    results["kernel numpy"] = kernel_rate(min(args.rows, 5000), args.seed, "numpy",
                                          args.repeats)
    base = scipy_rate(args.scipy, args.seed + 7)
    for name, rate in results.items():
        print(f"ratio {name} / per-case scipy loop: {rate / base:,.0f}x")


if __name__ == "__main__":
    main()
