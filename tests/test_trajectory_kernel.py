"""The compiled drag-area growth kernel against the one-case solver (solve_trajectory):
the same numbers to 1e-6 relative on random cases over the input range (reefed and
unreefed, every added-mass form, constant density and the standard atmosphere,
climbing to vertical deployments, grounds), the same status for the extreme ones, and
the per-case fallback (PARAFILL_NO_NUMBA=1) giving the same keys. The batch's rows
(constant density, straight down, catalogue n and j), whose descent after the opening
the kernel takes in closed form, are checked on every key, the end of the run too.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from parafill.solve.trajectory.kernel_model import VERTICAL_COS
from parafill.solve.trajectory.many import (
    FLAG_KEYS,
    RESULT_KEYS,
    STATUS_BUDGET,
    STATUS_FILL_TOO_LONG,
    STATUS_INPUT,
    STATUS_OK,
    drag_area_growth_many,
    numba_enabled,
)
from parafill.solve.trajectory.setup import TrajectorySettings

numba = pytest.importorskip("numba")

CHUNKS, PER_CHUNK = 5, 40  # 200 random cases, in chunks the test workers share
PEAK_TIMES = ("peak_force_time_s", "max_force_after_opening_time_s")
COMPARED = tuple(k for k in RESULT_KEYS if k not in ("end_time_s", "end_altitude_m",
                                                     "end_velocity_m_s"))


def random_cases(seed: int, n: int) -> dict[str, np.ndarray]:
    """Cases drawn log-uniformly over wide ranges of every input."""
    rng = np.random.default_rng(seed)

    def logu(lo: float, hi: float) -> np.ndarray:
        return np.exp(rng.uniform(math.log(lo), math.log(hi), n))

    d0 = logu(0.3, 60.0)
    full = rng.uniform(0.3, 1.4, n) * math.pi * d0**2 / 4.0
    use_alt = rng.random(n) < 0.5
    altitude = np.where(use_alt, rng.uniform(-3000.0, 40000.0, n), np.nan)
    ground = np.where(use_alt & (rng.random(n) < 0.3), altitude - logu(5.0, 5000.0), np.nan)
    n_fill = logu(1.0, 30.0)
    velocity = logu(8.0, 600.0)
    reefs = rng.integers(0, 3, n)
    k = 2
    ratio = np.sort(rng.uniform(0.03, 0.6, (n, k)), axis=1)
    t_f = n_fill * d0 / velocity
    disreef = np.cumsum(t_f[:, None] * logu(0.3, 6.0)[:, None] * rng.uniform(0.5, 2.0, (n, k)),
                        axis=1)
    mask = np.arange(k)[None, :] < reefs[:, None]
    r_n = np.where(rng.random((n, k)) < 0.7, logu(1.0, 12.0)[:, None] * np.ones((1, k)), np.nan)
    return {
        "mass": logu(0.5, 1e6), "nominal_diameter": d0, "drag_area": full,
        "fill_constant": n_fill, "velocity": velocity, "altitude": altitude,
        "density_ratio": np.where(use_alt, np.nan, logu(0.05, 1.5)),
        "ground_altitude": ground, "growth_exponent": logu(0.5, 8.0),
        "overinflation": np.where(rng.random(n) < 0.3, 1.0, rng.uniform(1.0, 2.0, n)),
        "overinflation_relaxation": np.where(rng.random(n) < 0.5, np.nan,
                                             rng.uniform(0.0, 3.0, n)),
        "flight_path_angle": rng.uniform(-20.0, 90.0, n),
        "added_mass": rng.choice(np.array(["linear", "full", "none"]), n),
        "reefing_drag_area": np.where(mask, ratio * full[:, None], np.nan),
        "reefing_fill_constant": np.where(mask, r_n, np.nan),
        "disreef_time": np.where(mask, disreef, np.nan),
    }


def assert_same(a: dict[str, np.ndarray], b: dict[str, np.ndarray], rtol: float,
                keys: tuple[str, ...] = COMPARED) -> None:
    """Same status (except near the evaluation budget, which the kernel counts in steps
    and the one-case solver in right-side evaluations) and the same numbers."""
    near_budget = (a["status"] == STATUS_BUDGET) | (b["status"] == STATUS_BUDGET)
    np.testing.assert_array_equal(a["status"][~near_budget], b["status"][~near_budget])
    ok = (a["status"] == STATUS_OK) & (b["status"] == STATUS_OK)
    for key in FLAG_KEYS:
        np.testing.assert_array_equal(a[key][ok], b[key][ok], err_msg=key)
    for key in keys:
        x, y = a[key][ok], b[key][ok]
        np.testing.assert_array_equal(np.isnan(x), np.isnan(y), err_msg=key)
        both = ~np.isnan(x)
        scale = np.abs(y[both])
        if key.endswith("_time_s") or key == "fill_time_s":
            scale = np.maximum(scale, 1e-9)  # times at line stretch compare absolutely
        tol = rtol
        if key.endswith("_m"):
            # lengths compare to 1e-9 m at least: a 0.3 kg payload under a 330 m canopy
            # stops within microseconds and "fills" over 5e-5 m, where the integrators'
            # absolute tolerance (1e-12 m a step) is the limit
            scale = np.maximum(scale, 1e-9 / rtol)
        if key in PEAK_TIMES:
            # the time of a maximum is ill-conditioned where the force is flat: a force
            # error e moves it by (2 e F / |F''|)^(1/2); the forces are checked to rtol
            tol = 100.0 * rtol
        np.testing.assert_array_less(np.abs(x[both] - y[both]), tol * scale + 1e-300,
                                     err_msg=key)


@pytest.mark.parametrize("chunk", range(CHUNKS))
def test_kernel_matches_the_one_case_solver_on_random_cases(chunk: int) -> None:
    cases = random_cases(1000 + chunk, PER_CHUNK)
    fast = drag_area_growth_many(cases, backend="numba")
    slow = drag_area_growth_many(cases, backend="per-case")
    assert np.mean(fast["status"] == STATUS_OK) > 0.8  # the draw is mostly valid cases
    assert_same(fast, slow, rtol=1e-6)


def extreme_range_cases(seed: int, n: int) -> dict[str, np.ndarray]:
    """Unreefed cases to the ends of the valid ranges: D0 0.05-1000 m, v_L 1-1000 m/s,
    n 0.1-1000, mass 0.01 kg-1000 t."""
    cases = random_cases(seed, n)
    rng = np.random.default_rng(seed + 99)

    def logu(lo: float, hi: float) -> np.ndarray:
        return np.exp(rng.uniform(math.log(lo), math.log(hi), n))

    d0 = logu(0.05, 1000.0)
    cases.update(nominal_diameter=d0, velocity=logu(1.0, 1000.0),
                 fill_constant=logu(0.1, 1000.0), mass=logu(0.01, 1e6),
                 drag_area=rng.uniform(0.3, 1.4, n) * math.pi * d0**2 / 4.0)
    for key in ("reefing_drag_area", "reefing_fill_constant", "disreef_time"):
        cases[key] = np.full((n, 2), np.nan)
    return cases


def test_kernel_matches_the_one_case_solver_to_the_ends_of_the_ranges() -> None:
    cases = extreme_range_cases(5, PER_CHUNK)
    fast = drag_area_growth_many(cases, backend="numba")
    slow = drag_area_growth_many(cases, backend="per-case")
    assert np.mean(fast["status"] == STATUS_OK) > 0.6
    assert_same(fast, slow, rtol=1e-6)


def test_every_added_mass_form_and_reefing_is_covered() -> None:
    cases = [random_cases(1000 + c, PER_CHUNK) for c in range(CHUNKS)]
    forms = np.concatenate([c["added_mass"] for c in cases])
    reefed = np.concatenate([np.sum(~np.isnan(c["reefing_drag_area"]), axis=1) for c in cases])
    assert set(forms) == {"linear", "full", "none"}
    assert {0, 1, 2} <= set(reefed.tolist())


def extreme_cases() -> dict[str, np.ndarray]:
    """v_L = 1e-9 (fill too long), a 1e5 s reefed stage (budget), D0 = 1e-100 (opens
    at once), a ground above the altitude (input), a plain case."""
    return {
        "mass": np.array([100.0, 100.0, 100.0, 100.0, 100.0]),
        "nominal_diameter": np.array([8.5, 8.5, 1e-100, 8.5, 8.5]),
        "drag_area": np.full(5, 50.0), "fill_constant": np.full(5, 8.0),
        "velocity": np.array([1e-9, 80.0, 80.0, 80.0, 80.0]),
        "density_ratio": np.array([0.8, 0.8, 0.8, np.nan, 0.8]),
        "altitude": np.array([np.nan, np.nan, np.nan, 1000.0, np.nan]),
        "ground_altitude": np.array([np.nan, np.nan, np.nan, 2000.0, np.nan]),
        "reefing_drag_area": np.array([[np.nan], [5.0], [np.nan], [np.nan], [np.nan]]),
        "disreef_time": np.array([[np.nan], [1e5], [np.nan], [np.nan], [np.nan]]),
    }


def test_extreme_inputs_end_in_a_status_on_both_paths() -> None:
    cases = extreme_cases()
    fast = drag_area_growth_many(cases, backend="numba")
    slow = drag_area_growth_many(cases, backend="per-case")
    expected = [STATUS_FILL_TOO_LONG, STATUS_BUDGET, STATUS_OK, STATUS_INPUT, STATUS_OK]
    assert fast["status"].tolist() == expected
    assert slow["status"].tolist() == expected
    assert np.all(np.isnan(fast["peak_force_N"][[0, 1, 3]]))
    assert fast["opening_shock_factor"][2] == pytest.approx(1.0, rel=1e-9)
    assert_same(fast, slow, rtol=1e-6)


def test_no_numba_switch_selects_the_per_case_path() -> None:
    """PARAFILL_NO_NUMBA=1 (the mass-balance batch's switch) turns the kernel off."""
    src = Path(__file__).resolve().parents[1] / "src"
    code = ("from parafill.solve.trajectory.many import numba_enabled, drag_area_growth_many\n"
            "import numpy as np\n"
            "r = drag_area_growth_many({'mass': 100.0, 'nominal_diameter': 8.5,"
            " 'drag_area': 50.0, 'fill_constant': 8.0, 'velocity': 80.0,"
            " 'density_ratio': 0.8})\n"
            "print(numba_enabled(), r['status'][0], repr(float(r['peak_force_N'][0])))\n")
    env = {**os.environ, "PARAFILL_NO_NUMBA": "1", "PYTHONPATH": str(src)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True, timeout=120).stdout.split()
    assert out[0] == "False" and out[1] == "0"
    assert numba_enabled() == (os.environ.get("PARAFILL_NO_NUMBA", "") != "1")
    fast = drag_area_growth_many({"mass": 100.0, "nominal_diameter": 8.5, "drag_area": 50.0,
                                  "fill_constant": 8.0, "velocity": 80.0,
                                  "density_ratio": 0.8}, backend="numba")
    assert float(out[2]) == pytest.approx(float(fast["peak_force_N"][0]), rel=1e-6)


def batch_like_cases(seed: int, n: int) -> dict[str, np.ndarray]:
    """Rows as the batch runs them from a catalogue: constant density, the default
    flight-path angle (90 deg, straight down), no reefing, n 8-14 and j 1 or 2 (the
    catalogue's), D0 0.5-40 m, mass 0.5-5000 kg, v_L 5-150 m/s (benchmarks/
    bench_cli_batch.py's draw); a third with C_k 1-1.8 and a ramp-down, every
    added-mass form."""
    rng = np.random.default_rng(seed)

    def logu(lo: float, hi: float) -> np.ndarray:
        return np.exp(rng.uniform(math.log(lo), math.log(hi), n))

    d0 = logu(0.5, 40.0)
    ck = np.where(rng.random(n) < 0.35, rng.uniform(1.0, 1.8, n), 1.0)
    return {
        "mass": logu(0.5, 5000.0), "nominal_diameter": d0,
        "drag_area": rng.uniform(0.4, 0.9, n) * math.pi * d0**2 / 4.0,
        "fill_constant": rng.choice(np.array([8.0, 10.0, 11.7, 14.0]), n),
        "velocity": rng.uniform(5.0, 150.0, n), "density_ratio": rng.uniform(0.2, 1.0, n),
        "growth_exponent": rng.choice(np.array([1.0, 2.0]), n), "overinflation": ck,
        "overinflation_relaxation": np.where(ck > 1.0, rng.uniform(0.2, 2.0, n), np.nan),
        "added_mass": rng.choice(np.array(["linear", "full", "none"]), n),
    }


EVERY_KEY = (*COMPARED, "end_time_s", "end_altitude_m", "end_velocity_m_s")


@pytest.mark.parametrize("seed", [11, 12])
def test_batch_rows_match_the_one_case_solver_on_every_key(seed: int) -> None:
    """The closed-form descent (kernel_model._descent_closed) and the opening before
    it: every key to 1e-6, the stop time, altitude and speed too; the draw has payloads
    the canopy brakes (v above v_t at full inflation) and ones it cannot (below)."""
    cases = batch_like_cases(seed, 30)
    fast = drag_area_growth_many(cases, backend="numba")
    slow = drag_area_growth_many(cases, backend="per-case")
    assert np.all(fast["status"] == STATUS_OK) and np.all(fast["steady"])
    braked = fast["velocity_at_full_inflation_m_s"] > fast["steady_descent_rate_m_s"]
    assert 0 < braked.sum() < braked.size
    assert np.any(~np.isnan(fast["max_force_after_opening_N"]))
    assert_same(fast, slow, rtol=1e-6, keys=EVERY_KEY)


def test_descent_cut_at_max_descent_time_matches_on_every_key() -> None:
    """A descent limit shorter than the approach to steady descent: the run ends at
    the limit, unsteady, with the same end state and band times on both paths."""
    cases = batch_like_cases(13, 16)
    st = TrajectorySettings(max_descent_time_s=6.0)
    fast = drag_area_growth_many(cases, settings=st, backend="numba")
    slow = drag_area_growth_many(cases, settings=st, backend="per-case")
    assert 0 < np.sum(~fast["steady"]) < fast["steady"].size
    assert_same(fast, slow, rtol=1e-6, keys=EVERY_KEY)


def test_closed_form_descent_matches_the_kernels_own_steps() -> None:
    """Straight down (90 deg) the descent is in closed form; 1e-8 deg off vertical
    (|cos gamma| 1.7e-10 > VERTICAL_COS) the kernel integrates it in steps, and gamma
    moves by less than 1e-9 rad: the two runs agree on every key."""
    cases = batch_like_cases(14, 200)
    off = math.cos(math.radians(90.0 - 1e-8))
    assert off > VERTICAL_COS > abs(math.cos(math.radians(90.0)))
    closed = drag_area_growth_many(cases, backend="numba")
    stepped = drag_area_growth_many({**cases, "flight_path_angle": 90.0 - 1e-8},
                                    backend="numba")
    assert_same(closed, stepped, rtol=1e-7, keys=EVERY_KEY)


OPENING_KEYS = ("fill_time_s", "fill_distance_m", "velocity_at_full_inflation_m_s",
                "peak_force_N", "peak_force_time_s", "opening_shock_factor",
                "opening_end_time_s")


def test_straight_down_in_the_standard_atmosphere_matches() -> None:
    """Straight down the kernel integrates p, h and s only (gamma stays put,
    kernel_steps._ORDER), in the standard atmosphere too, with its density kinks and
    grounds: every key as its own five-component steps 1e-8 deg off vertical, and the
    opening as the one-case solver. (The descent is not compared with the one-case
    solver here: in thin air the steady gap can dip below zero for a few seconds and
    rise again, and solve_ivp, which looks for sign changes between its step ends,
    misses a dip its steps straddle; the kernel tests the gap at every step end.)"""
    cases = batch_like_cases(15, 16)
    rng = np.random.default_rng(15)
    altitude = rng.uniform(-2000.0, 30000.0, 16)
    cases.update(altitude=altitude, density_ratio=np.full(16, np.nan),
                 ground_altitude=np.where(rng.random(16) < 0.4, altitude - 300.0, np.nan))
    fast = drag_area_growth_many(cases, backend="numba")
    slow = drag_area_growth_many(cases, backend="per-case")
    assert np.mean(fast["status"] == STATUS_OK) > 0.8
    assert np.any(fast["stopped_at_ground"])
    assert_same(fast, slow, rtol=1e-6, keys=OPENING_KEYS)
    stepped = drag_area_growth_many({**cases, "flight_path_angle": 90.0 - 1e-8},
                                    backend="numba")
    assert_same(fast, stepped, rtol=1e-7, keys=EVERY_KEY)
