"""The descent on arrays (parafill.solve.descent_arrays): the closed form, the compiled
kernel and the numpy path against the one-case solver (parafill.solve.descent.descend)
on random rows, and the batch's descent columns against predict on each row's case."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from case_rows import random_case_frame
from hypothesis import given, settings
from hypothesis import strategies as st

from parafill.io.case_file import case_from_dict
from parafill.many.batch import run_batch
from parafill.many.batch_descent import DESIGN, ERROR, KEYS
from parafill.many.batch_input import parse_chunk
from parafill.pipeline import predict
from parafill.solve.descent import DescentProblem, descend
from parafill.solve.descent_arrays import RUN_KEYS, descend_many, straight_fill_end

#: The agreement stated in docs/descent.md: relative, with 1e-6 m or s absolute.
REL, ABS = 1e-6, 1e-6


def _rows(n: int, seed: int, vertical: bool = False) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    angle = np.full(n, 90.0) if vertical else rng.choice([90.0, 60.0, 30.0, 5.0, 0.0, -20.0], n)
    v = rng.uniform(2.0, 90.0, n)
    cos, sin = np.cos(np.radians(angle)), np.sin(np.radians(angle))
    cos[angle == 90.0] = 0.0
    h0 = rng.uniform(300.0, 4000.0, n)
    return {
        "t0": rng.uniform(0.0, 3.0, n), "x0": rng.uniform(0.0, 60.0, n) * cos, "h0": h0,
        "u0": v * cos, "w0": -v * sin, "mass": rng.uniform(5.0, 300.0, n),
        "drag_area": rng.uniform(0.5, 80.0, n), "density": rng.uniform(0.4, 1.225, n),
        "geometric": np.zeros(n, bool) if vertical else rng.random(n) < 0.5,
        "ground": np.where(rng.random(n) < 0.6, h0 - rng.uniform(20.0, 600.0, n), np.nan),
    }


def _reference(rows: dict[str, np.ndarray], i: int, wind: tuple[float, float] = (0.0, 0.0)
               ) -> dict[str, float | None]:
    g = rows["ground"][i]
    run = descend(DescentProblem(
        t0=rows["t0"][i], x0=rows["x0"][i], y0=0.0, h0=rows["h0"][i], u0=rows["u0"][i],
        v0=0.0, w0=rows["w0"][i], mass=rows["mass"][i], drag_area=rows["drag_area"][i],
        geometric=bool(rows["geometric"][i]), density=rows["density"][i],
        ground_altitude=None if math.isnan(g) else float(g), wind=lambda h: wind))
    return {k: getattr(run, k) for k in RUN_KEYS}


def _agree(got: dict[str, np.ndarray], rows: dict[str, np.ndarray],
           wind: tuple[float, float] = (0.0, 0.0)) -> None:
    for i in range(len(rows["t0"])):
        ref = _reference(rows, i, wind)
        for key, value in ref.items():
            if value is None:
                assert np.isnan(got[key][i]), (i, key, got[key][i])
            else:
                assert got[key][i] == pytest.approx(value, rel=REL, abs=ABS), (i, key)


def test_kernel_equals_the_one_case_solver_on_random_rows():
    rows = _rows(60, seed=3)
    _agree(descend_many(**rows, backend="numba"), rows)


def test_numpy_path_equals_the_one_case_solver():
    rows = _rows(8, seed=4)
    _agree(descend_many(**rows, backend="numpy"), rows)


def test_kernel_in_a_constant_wind():
    rows = _rows(25, seed=5)
    wind = (4.0, -3.0)
    got = descend_many(**rows, wind=np.tile(wind, (25, 1)), backend="numba")
    _agree(got, rows, wind)
    landed = ~np.isnan(got["ground_time_s"])
    assert landed.sum() > 5
    assert np.all(got["ground_y_m"][landed] < 0.0)  # carried across by the wind


def test_closed_form_straight_down_equals_the_one_case_solver():
    """The vertical constant-density rows take the closed form: from below v_t (tanh),
    from above (coth), from rest and inside the band."""
    rows = _rows(60, seed=6, vertical=True)
    rows["w0"][:3] = [0.0, -1e-3, -50.0]
    got = descend_many(**rows, backend="numpy")  # closed form whatever the backend
    _agree(got, rows)


@settings(max_examples=30, deadline=None)
@given(v0=st.floats(0.0, 120.0), mass=st.floats(1.0, 500.0), cds=st.floats(0.5, 100.0),
       drop=st.floats(1.0, 5000.0))
def test_closed_form_fall_is_the_drop(v0, mass, cds, drop):
    """Straight down, the ground is reached after falling exactly the drop, at a speed
    between v0 and v_t (a fall tends monotonically to v_t), and steady descent (if
    reached before the ground) is inside the 5 % band."""
    got = descend_many(np.array([0.0]), np.array([0.0]), np.array([drop]), np.array([0.0]),
                       np.array([-v0]), np.array([mass]), np.array([cds]), np.array([1.0]),
                       np.array([False]), np.array([0.0]))
    vt = math.sqrt(2 * mass * 9.80665 / cds)
    v = got["landing_speed_m_s"][0]
    assert min(v0, vt) * (1 - 1e-9) <= v <= max(v0, vt) * (1 + 1e-9)
    t = got["ground_time_s"][0]
    assert drop / max(v0, vt) * (1 - 1e-9) <= t <= drop / max(min(v0, vt), 1e-300) + 1e-9
    if not np.isnan(got["steady_altitude_m"][0]):
        assert 0.0 <= got["steady_altitude_m"][0] <= drop


def test_straight_fill_end_on_a_vertical_path_is_exact():
    end = straight_fill_end(np.array([1.0, 2.0]), np.array([30.0, 40.0]), None,
                            np.array([90.0, 0.0]))
    assert end["fill_end_horizontal_m"][0] == 0.0
    assert end["fill_end_height_lost_m"].tolist() == [30.0, 0.0]
    assert end["fill_end_speed_m_s"].tolist() == [30.0, 20.0]


METHODS = ["mass_balance", "knacke", "pflanz", "drag_area_growth", "empirical",
           "three_stage"]


def _random_descent_rows(n: int, seed: int) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = random_case_frame(n, seed)
    rows["fill_constant"] = rng.uniform(4.0, 12.0, n)
    rows["opening_force_coefficient"] = rng.uniform(1.2, 2.0, n)
    rows["growth_exponent"] = rng.choice([1.0, 2.0], n)
    rows["flight_path_angle_deg"] = rng.choice([90.0, 45.0, 10.0], n)
    alt = rows["altitude_m"].to_numpy()
    rows["ground_altitude_m"] = np.where(~np.isnan(alt) & (rng.random(n) < 0.7),
                                         alt - rng.uniform(600.0, 2000.0, n), np.nan)
    return rows


def test_batch_descent_columns_equal_predict_on_random_rows():
    """Every method's height columns in a batch with descent=True equal predict --json's
    numbers on each row's case (drag-area growth's drift without a ground excepted:
    module doc of parafill.many.batch_descent)."""
    rows = _random_descent_rows(24, seed=11)
    table = run_batch(rows, METHODS, descent=True)
    chunk = parse_chunk(rows.reset_index(drop=True))
    compared = 0
    for i in range(len(rows)):
        case = case_from_dict(chunk.row_dict(i))
        pred = predict(case, METHODS).to_dict()
        for m in METHODS:
            entry = pred.get(m, {})
            for key in KEYS:
                col = f"{m}.{key}"
                if m in ("empirical", "three_stage"):
                    assert col not in table.columns
                    continue
                value = table[col].iloc[i]
                expected = entry.get(key)
                if m == "drag_area_growth" and key == "drift_m" \
                        and math.isnan(rows["ground_altitude_m"].iloc[i]):
                    assert np.isnan(value)
                    continue
                if expected is None:
                    assert np.isnan(value), (i, m, key, value)
                else:
                    assert value == pytest.approx(expected, rel=REL, abs=ABS), (i, m, key)
                    compared += 1
        chosen = table["design_load.method"].iloc[i]
        if isinstance(chosen, str) and pred[chosen].get("altitude_loss_m") is not None:
            assert table[DESIGN].iloc[i] == pytest.approx(pred[chosen]["altitude_loss_m"],
                                                          rel=REL, abs=ABS)
    assert compared > 200
    assert table[ERROR].isna().all()


def test_fill_ending_below_the_ground_is_a_row_error():
    rows = pd.DataFrame({"nominal_diameter_m": [8.5], "drag_area_m2": [54.0],
                         "fill_constant": [8.0], "mass_kg": [90.0], "velocity_m_s": [80.0],
                         "altitude_m": [1500.0], "ground_altitude_m": [1499.0]})
    table = run_batch(rows, ["knacke"], descent=True)
    assert "below the ground" in table[ERROR].iloc[0]
    assert np.isnan(table["knacke.altitude_loss_m"].iloc[0])
