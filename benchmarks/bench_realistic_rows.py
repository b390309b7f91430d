"""Benchmark of the batch on realistic rows: what users give (a canopy type, the
altitude, the suspension-line length and the porosity), every method.

Rows (seeded): canopy_type one of four catalogue types, nominal_diameter 0.5-40 m and
mass 0.5-5000 kg log-uniform (a light corner kept out: mass at least 0.05 D0^2 kg so
the cloth estimate of the two-body method stays below it), L_s/D0 0.7-1.5, porosity
0-0.3, v_L 5-150 m/s, altitude_m 0-4000 m (the standard atmosphere). The same rows
with ``density_ratio`` instead (each row's density at its altitude) are the
constant-density twin.

Printed, medians over --repeats of ``parafill.many.batch.run_batch`` in this process
(reading and writing files excluded; benchmarks/bench_cli_batch.py times the CLI end to
end), after a warm-up run (numba's compile or cache load not timed):
- rows/s with every method, on the altitude rows and on their density-ratio twins;
- beside each rate the CPU time a row (every thread of the process: on a shared
  machine the wall time moves with the load, the CPU time much less), and both ratios;
- rows/s of each method alone, altitude rows against density-ratio rows, and the ratio
  (each method of a run without ``-m``; --methods names others, e.g. two_body);
- with --cli, the same rows end to end: ``python -m parafill batch in.csv -o out.csv``
  in a fresh process each time (start-up, reading, validation, the solve and writing;
  benchmarks/bench_cli_batch.py's cli_run), every method of a run without ``-m``, after
  a warm-up run, median of --repeats, wall and CPU time;
- the load average (a shared machine moves the wall time).

    python benchmarks/bench_realistic_rows.py                 # 100,000 rows
    python benchmarks/bench_realistic_rows.py --rows 20000 --repeats 1
    python benchmarks/bench_realistic_rows.py --cli --methods none   # the CLI only
    python benchmarks/bench_realistic_rows.py --rows 5000 --methods two_body
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

TYPES = ("flat-circular", "conical", "ringslot", "hemispherical")


def realistic_rows(n: int, seed: int, altitude: bool) -> pd.DataFrame:
    """The rows of the module docstring; altitude False: density_ratio instead."""
    from parafill.atmosphere import density_array
    from parafill.constants import RHO0

    r = np.random.default_rng(seed)
    d0 = np.exp(r.uniform(math.log(0.5), math.log(40.0), n))
    mass = np.maximum(np.exp(r.uniform(math.log(0.5), math.log(5000.0), n)), 0.05 * d0**2)
    alt = r.uniform(0.0, 4000.0, n)
    frame = pd.DataFrame({
        "canopy_type": r.choice(np.array(TYPES), n),
        "nominal_diameter_m": d0,
        "suspension_line_length_m": d0 * r.uniform(0.7, 1.5, n),
        "effective_porosity": r.uniform(0.0, 0.3, n),
        "mass_kg": mass,
        "velocity_m_s": r.uniform(5.0, 150.0, n),
    })
    if altitude:
        frame["altitude_m"] = alt
    else:
        frame["density_ratio"] = density_array(alt) / RHO0
    return frame


def rate(frame: pd.DataFrame, methods: list[str] | None, repeats: int
         ) -> tuple[float, float, Any]:
    """(median rows/s, median CPU us a row (every thread of the process), the last
    table) of run_batch over repeats."""
    from parafill.many.batch import run_batch

    rates, cpus = [], []
    table = None
    for _ in range(repeats):
        start, c0 = time.perf_counter(), time.process_time()
        table = run_batch(frame, methods)
        rates.append(len(frame) / (time.perf_counter() - start))
        cpus.append(1e6 * (time.process_time() - c0) / len(frame))
    return statistics.median(rates), statistics.median(cpus), table


def cli(frames: dict[str, pd.DataFrame], repeats: int) -> None:
    """The CLI end to end on each frame (module docstring)."""
    sys.path.insert(0, str(Path(__file__).parent))
    from bench_cli_batch import cli_run

    with tempfile.TemporaryDirectory() as tmp:
        rates = {}
        for name, frame in frames.items():
            src, out = Path(tmp) / f"{name}.csv", Path(tmp) / f"{name}-out.csv"
            frame.to_csv(src, index=False)
            args = ["batch", str(src), "-o", str(out)]
            cli_run(args)  # warm-up: bytecode and numba's cache
            walls, cpus = zip(*(cli_run(args) for _ in range(repeats)), strict=True)
            wall, cpu = statistics.median(walls), statistics.median(cpus)
            rates[name] = len(frame) / wall
            print(f"CLI, every method, {name} rows: {rates[name]:,.0f} rows/s "
                  f"({wall:.2f} s wall, {cpu:.2f} s CPU, median of {repeats}; load average "
                  f"{os.getloadavg()[0]:.2f})")
        if len(rates) == 2:
            ratio = rates["density-ratio"] / rates["altitude"]
            print(f"CLI altitude/density-ratio time {ratio:.2f}")


def main() -> None:
    from parafill.many.batch import check_methods

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=100_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--methods", default="",
                    help="comma-separated (default: each method of a run without -m; "
                         "'none': no method alone)")
    ap.add_argument("--cli", action="store_true", help="also time the CLI end to end")
    args = ap.parse_args()
    alt = realistic_rows(args.rows, args.seed, True)
    flat = realistic_rows(args.rows, args.seed, False)
    for frame in (alt, flat):  # warm-up: compile or load every kernel
        rate(frame.head(50), None, 1)
        if "two_body" in args.methods:
            rate(frame.head(50), ["two_body"], 1)
    print(f"{args.rows:,} realistic rows (canopy_type, altitude_m or density_ratio, "
          f"suspension_line_length_m, effective_porosity), seed {args.seed}; load average "
          f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs; median of {args.repeats}")
    r_alt, c_alt, table = rate(alt, None, args.repeats)
    r_flat, c_flat, _ = rate(flat, None, args.repeats)
    errors = int(table["error"].notna().sum())
    print(f"every method: altitude rows {r_alt:,.0f} rows/s ({c_alt:.1f} us CPU a row), "
          f"density-ratio rows {r_flat:,.0f} rows/s ({c_flat:.1f} us CPU); altitude/"
          f"density-ratio time {r_flat / r_alt:.2f} wall, {c_alt / c_flat:.2f} CPU; "
          f"{errors} rows with an error")
    if args.cli:
        cli({"altitude": alt, "density-ratio": flat}, args.repeats)
    chosen = [m for m in args.methods.split(",") if m] or list(check_methods(None))
    for m in chosen:
        if m == "none":
            continue
        a, ca, _ = rate(alt, [m], args.repeats)
        f, cf, _ = rate(flat, [m], args.repeats)
        print(f"  {m:18s} altitude {a:9,.0f} rows/s {ca:6.1f} us CPU   density ratio "
              f"{f:9,.0f} rows/s {cf:6.1f} us CPU   time ratio {f / a:.2f} wall, "
              f"{ca / cf:.2f} CPU")


if __name__ == "__main__":
    main()
