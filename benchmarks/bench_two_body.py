"""Benchmark of the two-body method (parafill.solve.two_body) in the batch.

Prints, in one run, medians over --repeats:
- ``batch -m two_body`` rows/s: parafill.many.batch.run_batch on --rows rows of a
  seeded draw of rocket mains (D0 1.2-3.6 m, 5-40 kg, 15-40 m/s, EA 10-100 kN on 3-10 m,
  snatch velocity 0-10 m/s, damping 0-0.2, flat-circular n = 8 and j = 2), run by the
  compiled kernel (solve.two_body.kernel; its first call, compile or cache load, is
  reported and not timed);
- the kernel alone (solve.two_body.many.two_body_many) on the same rows: rows/s and
  CPU time per row, and the DOP853 steps and right-hand sides a row takes;
- the one-case solver's wall time per case on --check of the rows (its own
  tolerance, settings.rtol; the kernel runs at settings.kernel_rtol), its right-hand
  sides, and the largest relative difference of the kernel from it on the loads and
  the strain.

    python benchmarks/bench_two_body.py                   # about two minutes
    python benchmarks/bench_two_body.py --rows 200 --repeats 5
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numba
import numpy as np

import parafill
from parafill.many.batch import run_batch
from parafill.solve.two_body import TwoBodyProblem, TwoBodySettings
from parafill.solve.two_body.many import columns_from_problems, two_body_many
from parafill.solve.two_body.one_case import TwoBodyIntegrator, _integrate, build_result


def rows(n: int, seed: int) -> dict[str, np.ndarray]:
    """The seeded draw of the module docstring, as batch columns."""
    rng = np.random.default_rng(seed)
    d0 = rng.uniform(1.2, 3.6, n)
    return {
        "nominal_diameter_m": d0, "drag_area_m2": 0.775 * np.pi / 4 * d0**2,
        "fill_constant": np.full(n, 8.0), "growth_exponent": np.full(n, 2.0),
        "mass_kg": rng.uniform(5.0, 40.0, n), "canopy_mass_kg": 0.02 * d0**2 + 0.1,
        "velocity_m_s": rng.uniform(15.0, 40.0, n), "density_ratio": np.full(n, 0.95),
        "riser_length_m": rng.uniform(3.0, 10.0, n),
        "riser_stiffness_N": rng.uniform(1e4, 1e5, n),
        "snatch_velocity_m_s": rng.uniform(0.0, 10.0, n),
        "riser_damping_ratio": rng.uniform(0.0, 0.2, n),
    }


def _case(frame: dict[str, np.ndarray], i: int) -> parafill.Case:
    f = {k: float(v[i]) for k, v in frame.items()}
    return parafill.Case(
        canopy={"nominal_diameter": f["nominal_diameter_m"], "drag_area": f["drag_area_m2"],
                "fill_constant": 8.0, "growth_exponent": 2.0, "mass": f["canopy_mass_kg"]},
        payload={"mass": f["mass_kg"]},
        deployment={"velocity": f["velocity_m_s"], "density_ratio": 0.95,
                    "snatch_velocity": f["snatch_velocity_m_s"]},
        riser={"length": f["riser_length_m"], "stiffness": f["riser_stiffness_N"],
               "damping_ratio": f["riser_damping_ratio"]})


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=4000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--check", type=int, default=8)
    parser.add_argument("--seed", type=int, default=17)
    args = parser.parse_args()
    frame = rows(args.rows, args.seed)
    start = time.perf_counter()
    run_batch({k: v[:2] for k, v in frame.items()}, ["two_body"])
    print(f"first call (compile or cache load): {time.perf_counter() - start:.1f} s; "
          f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    problems = [TwoBodyProblem.from_case(_case(frame, i)) for i in range(args.rows)]
    cols = columns_from_problems(problems)  # type: ignore[arg-type]
    batch_rates, kernel_rates, cpu = [], [], []
    for _ in range(args.repeats):
        start = time.perf_counter()
        table = run_batch(frame, ["two_body"])
        batch_rates.append(args.rows / (time.perf_counter() - start))
        assert table["error"].isna().all(), table["error"].dropna().tolist()[:3]
        start, c0 = time.perf_counter(), time.process_time()
        got = two_body_many(cols)
        kernel_rates.append(args.rows / (time.perf_counter() - start))
        cpu.append((time.process_time() - c0) / args.rows)
    print(f"batch -m two_body: {statistics.median(batch_rates):,.0f} rows/s median over "
          f"{args.repeats} runs of {args.rows} rows (min {min(batch_rates):,.0f}, max "
          f"{max(batch_rates):,.0f})")
    print(f"kernel alone: {statistics.median(kernel_rates):,.0f} rows/s median, "
          f"{1e6 * statistics.median(cpu):.0f} us CPU per row ({numba.get_num_threads()} "
          f"threads); DOP853 steps a row {np.median(got['steps']):.0f} median (rejected "
          f"included), right-hand sides {np.median(got['evaluations']):.0f}, at kernel_rtol "
          f"{TwoBodySettings().kernel_rtol:g}")
    per_case, worst, evals = [], 0.0, []
    for i in range(min(args.check, args.rows)):
        start = time.perf_counter()
        integ = TwoBodyIntegrator(problems[i], TwoBodySettings())  # type: ignore[arg-type]
        ref = build_result(integ, _integrate(integ))
        per_case.append(time.perf_counter() - start)
        evals.append(integ.evaluations)
        for key in ("snatch_force_N", "opening_force_N", "peak_force_N", "max_strain"):
            a = getattr(ref, key)
            if a is not None:
                worst = max(worst, abs(float(got[key][i]) - a) / abs(a))
    print(f"one-case solver: {statistics.median(per_case):.3g} s per case median over "
          f"{len(per_case)}; kernel/one-case speed ratio "
          f"{statistics.median(kernel_rates) * statistics.median(per_case):,.0f}; "
          f"{statistics.median(evals):,.0f} right-hand sides a case (median)")
    print(f"largest relative difference kernel vs one-case (loads, strain): {worst:.2e}")


if __name__ == "__main__":
    main()
