"""Benchmark of the drag-area growth trajectory for arrays of cases
(parafill.solve.trajectory.drag_area_growth_many).

Prints, in one run:
- the compiled kernel's cases/s, median over --repeats (its first call, compile or
  cache load, is reported and not timed), and the time per case, as wall time and
  as CPU time per case (CPU seconds of every thread; on a shared machine the wall
  time moves with the load, the CPU time much less);
- the per-case loop over solve_trajectory (the one-case scipy solver; the fallback
  where numba is absent) on --check of the same cases: its cases/s, the speed ratio,
  and the largest relative difference between the two on the main keys.

Two draws (seeded):
- ``--draw random`` (the default): the kernel test's draw
  (tests/test_trajectory_kernel.py random_cases): D0 0.3-60 m, mass 0.5 kg-1000 t,
  v_L 8-600 m/s, n 1-30, j 0.5-8, C_k 1-2, half at a standard-atmosphere altitude
  (-3 to 40 km, a third with a ground), half at a constant density, flight-path angles
  -20 to 90 deg, every added-mass form, 0-2 reefed stages;
- ``--draw batch``: the rows ``parafill batch`` gives the kernel from a catalogue
  file (benchmarks/bench_cli_batch.py batch_rows(typed=True)): constant density,
  straight down (the default flight-path angle), no reefing, the catalogue's n and j
  for four canopy types, linear added mass; run in chunks of --chunk rows as the
  batch runs them (5,000), so the figure is the one the CLI sees;
- ``--draw realistic``: the rows the batch gives the kernel for --cases rows of
  benchmarks/bench_realistic_rows.py (a catalogue canopy type, the altitude 0-4 km:
  the standard atmosphere), and their constant-density twins (each row's density at
  its altitude): both timed, and the ratio of their times printed (the descent after
  the opening integrated through the atmosphere against its closed form).

    python benchmarks/bench_trajectory.py                    # about a minute
    python benchmarks/bench_trajectory.py --draw batch --cases 100000
    python benchmarks/bench_trajectory.py --threads 1        # CPU cost, one thread
    python benchmarks/bench_trajectory.py --draw realistic --cases 20000 --threads 1
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from test_trajectory_kernel import random_cases  # noqa: E402  (the test's draw)

from parafill.solve.trajectory.many import drag_area_growth_many  # noqa: E402

KEYS = ("fill_time_s", "peak_force_N", "velocity_at_full_inflation_m_s", "fill_distance_m",
        "altitude_loss_m", "time_to_steady_descent_s", "end_time_s", "end_velocity_m_s")


def _kernel_inputs(frame: Any) -> dict[str, np.ndarray]:
    """The arrays the batch's drag-area growth runner (solve.trajectory.arrays) gives
    the kernel for the batch rows ``frame``, captured on their way in."""
    import parafill.solve.trajectory.arrays as runner
    from parafill.many.batch import run_batch

    got: list[dict[str, Any]] = []
    real = runner.drag_area_growth_many

    def capture(arrays: dict[str, Any], **kw: Any) -> dict[str, Any]:
        got.append({k: np.asarray(v).copy() for k, v in arrays.items()})
        return real(arrays, **kw)

    runner.drag_area_growth_many = capture  # type: ignore[assignment]
    try:
        run_batch(frame, ["drag_area_growth"])
    finally:
        runner.drag_area_growth_many = real  # type: ignore[assignment]
    return {k: np.concatenate([g[k] for g in got]) for k in got[0]}


def batch_cases(n: int, seed: int) -> dict[str, np.ndarray]:
    """The kernel's inputs for ``batch_rows(n, seed, typed=True)``: the rows read back
    through the batch's own parsing, so the catalogue values are the ones the CLI uses."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_cli_batch import batch_rows

    return _kernel_inputs(batch_rows(n, seed, typed=True))


def realistic_cases(n: int, seed: int) -> dict[str, np.ndarray]:
    """The kernel's inputs for n rows of bench_realistic_rows.realistic_rows (with
    altitudes), captured as in batch_cases."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_realistic_rows import realistic_rows

    return _kernel_inputs(realistic_rows(n, seed, True))


def constant_density_twin(cases: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The cases at a constant density, each its altitude's (no altitude)."""
    from parafill.atmosphere import density_array

    twin = dict(cases)
    twin["density"] = density_array(cases["altitude"])
    twin["altitude"] = np.full(len(cases["altitude"]), np.nan)
    return twin


def timed(cases: dict[str, np.ndarray], chunk: int, repeats: int) -> tuple[float, float, Any]:
    """(median wall s, median CPU s, the last result) of run_chunked over repeats."""
    walls, cpus = [], []
    fast: Any = None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        fast = run_chunked(cases, chunk)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return statistics.median(walls), statistics.median(cpus), fast


def run_chunked(cases: dict[str, np.ndarray], chunk: int) -> dict[str, np.ndarray]:
    n = len(cases["mass"])
    parts = [drag_area_growth_many({k: v[i:i + chunk] for k, v in cases.items()},
                                   backend="numba") for i in range(0, n, chunk)]
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", type=int, default=20_000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--check", type=int, default=100)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--draw", choices=("random", "batch", "realistic"), default="random")
    ap.add_argument("--chunk", type=int, default=5_000,
                    help="rows per kernel call in the batch draw (the batch's chunk)")
    ap.add_argument("--threads", type=int, default=None,
                    help="numba threads (default: numba's, one per CPU)")
    args = ap.parse_args()
    import numba

    if args.threads:
        numba.set_num_threads(args.threads)
    if args.draw == "batch":
        cases = batch_cases(args.cases, args.seed)
        chunk = args.chunk
    elif args.draw == "realistic":
        cases = realistic_cases(args.cases, args.seed)
        chunk = args.chunk
    else:
        cases = random_cases(args.seed, args.cases)
        chunk = args.cases
    n = len(cases["mass"])
    rows = (f"{args.cases} batch rows, of which {n} have the catalogue constants the "
            "method needs, " if args.draw != "random" else f"{n} cases, ")
    print(f"draw {args.draw}: {rows}seed {args.seed}, chunks of {chunk}, "
          f"{numba.get_num_threads()} numba threads")
    t0 = time.perf_counter()
    drag_area_growth_many({k: v[:8] for k, v in cases.items()}, backend="numba")
    print(f"first call (compile or cache load): {time.perf_counter() - t0:.2f} s")
    med, cpu, fast = timed(cases, chunk, args.repeats)
    ok = float(np.mean(fast["status"] == 0))
    print(f"kernel: {n} cases, median {med:.3f} s over {args.repeats} -> "
          f"{n / med:,.0f} cases/s ({1e6 * med / n:.1f} us/case wall, "
          f"{1e6 * cpu / n:.1f} us/case CPU; {100 * ok:.1f} % status ok)")
    if args.draw == "realistic":
        t_wall, t_cpu, _ = timed(constant_density_twin(cases), chunk, args.repeats)
        print(f"  their constant-density twins: {1e6 * t_wall / n:.1f} us/case wall, "
              f"{1e6 * t_cpu / n:.1f} us/case CPU; altitude/twin time {med / t_wall:.2f} "
              f"wall, {cpu / t_cpu:.2f} CPU")
    if args.draw != "random":
        print(f"  per batch row: {1e6 * med / args.cases:.1f} us wall, "
              f"{1e6 * cpu / args.cases:.1f} us CPU ({args.cases / med:,.0f} rows/s)")

    sub = {k: v[:args.check] for k, v in cases.items()}
    t0 = time.perf_counter()
    slow = drag_area_growth_many(sub, backend="per-case")
    t_slow = time.perf_counter() - t0
    rate_slow = args.check / t_slow
    print(f"per-case solve_trajectory loop: {args.check} cases in {t_slow:.2f} s -> "
          f"{rate_slow:,.1f} cases/s; kernel/per-case speed ratio "
          f"{n / med / rate_slow:,.0f}")
    both = (slow["status"] == 0) & (fast["status"][:args.check] == 0)
    worst = 0.0
    for key in KEYS:
        x, y = fast[key][:args.check][both], slow[key][both]
        keep = ~np.isnan(x) & ~np.isnan(y)
        if keep.any():
            rel = np.abs(x[keep] - y[keep]) / np.maximum(np.abs(y[keep]), 1e-12)
            worst = max(worst, float(rel.max()))
            print(f"  {key:32s} max rel diff {rel.max():.2e}")
    print(f"largest relative difference on {int(both.sum())} cases: {worst:.2e}")


if __name__ == "__main__":
    main()
