"""Benchmark of the height lost on arrays (parafill.solve.descent_arrays and
``run_batch(..., descent=True)``).

Prints, in one run (medians over --repeats; the first call, which compiles or loads
the numba kernel, is not timed):
- rows/s of descend_many on rows straight down at constant density (closed form), on
  slanting rows in the US Standard Atmosphere 1976 with a ground (compiled kernel), and
  the one-case LSODA solver's rows/s on a few of the same rows (the numpy path);
- rows/s of a batch of the seed model, Knacke and Pflanz with and without the height
  columns (descent=True), on random rows with altitudes, angles and a ground in half of
  them;
- the CPU time per row (time.process_time) beside each, which a shared machine
  disturbs least.

    python benchmarks/bench_descent.py               # about a minute
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pandas as pd

from parafill.many.batch import run_batch
from parafill.solve.descent_arrays import descend_many


def descent_rows(n: int, seed: int, vertical: bool) -> dict[str, Any]:
    """n descent starts: speeds 5-90 m/s, 5-300 kg under 1-80 m^2, from 300-4000 m."""
    r = np.random.default_rng(seed)
    angle = np.full(n, 90.0) if vertical else r.uniform(0.0, 80.0, n)
    v = r.uniform(5.0, 90.0, n)
    cos = np.where(angle == 90.0, 0.0, np.cos(np.radians(angle)))
    h0 = r.uniform(300.0, 4000.0, n)
    return {"t0": np.zeros(n), "x0": np.zeros(n), "h0": h0, "u0": v * cos,
            "w0": -v * np.sin(np.radians(angle)), "mass": r.uniform(5.0, 300.0, n),
            "drag_area": r.uniform(1.0, 80.0, n), "density": r.uniform(0.5, 1.2, n),
            "geometric": np.full(n, not vertical),
            "ground": np.full(n, np.nan) if vertical else h0 - r.uniform(100.0, 1500.0, n)}


def batch_rows(n: int, seed: int) -> pd.DataFrame:
    r = np.random.default_rng(seed)
    d0 = r.uniform(2.0, 25.0, n)
    alt = r.uniform(500.0, 6000.0, n)
    return pd.DataFrame({
        "nominal_diameter_m": d0, "suspension_line_length_m": d0 * r.uniform(0.8, 1.3, n),
        "drag_area_m2": 0.8 * math.pi / 4 * d0**2, "effective_porosity": r.uniform(0, 0.1, n),
        "fill_constant": r.uniform(5.0, 11.0, n), "opening_force_coefficient": 1.7,
        "growth_exponent": 2.0, "mass_kg": 10 ** r.uniform(1.3, 3.0, n),
        "velocity_m_s": r.uniform(30.0, 120.0, n), "altitude_m": alt,
        "flight_path_angle_deg": r.choice([90.0, 45.0, 10.0], n),
        "ground_altitude_m": np.where(r.random(n) < 0.5, alt - 2000.0, np.nan)})


def timed(fn: Callable[[], Any], repeats: int) -> tuple[float, float]:
    """(median wall s, median CPU s) of fn over repeats."""
    wall, cpu = [], []
    for _ in range(repeats):
        w, c = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - w)
        cpu.append(time.process_time() - c)
    return statistics.median(wall), statistics.median(cpu)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=20_000)
    ap.add_argument("--batch-rows", type=int, default=20_000)
    ap.add_argument("--one-case", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    for name, vertical, backend in (("closed form (straight down, constant density)", True,
                                     "numba"),
                                    ("kernel (slanting, standard atmosphere, ground)", False,
                                     "numba")):
        rows = descent_rows(a.rows, 1, vertical)
        descend_many(**{k: v[:10] for k, v in rows.items()}, backend=backend)  # compile
        w, c = timed(lambda rows=rows, backend=backend: descend_many(**rows, backend=backend),
                     a.repeats)
        print(f"descend_many, {name}: {a.rows / w:,.0f} rows/s "
              f"({1e6 * c / a.rows:.1f} us CPU a row)")
    rows = {k: v[:a.one_case] for k, v in descent_rows(a.one_case, 1, False).items()}
    w, c = timed(lambda: descend_many(**rows, backend="numpy"), 1)
    print(f"one-case LSODA (numpy path), same rows: {a.one_case / w:,.0f} rows/s "
          f"({1e3 * c / a.one_case:.2f} ms CPU a row)")
    frame = batch_rows(a.batch_rows, 2)
    methods = ["mass_balance", "knacke", "pflanz"]
    run_batch(frame.iloc[:50], methods, descent=True)  # compile / load every kernel
    for descent in (False, True):
        w, c = timed(lambda d=descent: run_batch(frame, methods, descent=d), a.repeats)
        print(f"batch of {', '.join(methods)}, descent={descent}: "
              f"{a.batch_rows / w:,.0f} rows/s ({1e6 * c / a.batch_rows:.0f} us CPU a row)")


if __name__ == "__main__":
    main()
