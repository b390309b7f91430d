"""parafill batch --descent: every method's height lost and landing on each row equal
predict's on that row's case (the straight-path methods on arrays, drag-area growth's
and two_body's landing row by row); the design-load method's height lost beside them."""

from __future__ import annotations

import pandas as pd
import pytest
from cli_run import run_cli

from parafill.io.case_file import case_from_dict
from parafill.many.batch import run_batch
from parafill.pipeline import predict

ROWS = pd.DataFrame({
    "nominal_diameter_m": [8.5344, 8.5344], "drag_area_m2": [54.4412, 54.4412],
    "suspension_line_length_m": [8.5344, 8.5344], "fill_constant": [8.0, 8.0],
    "opening_force_coefficient": [1.8, 1.8], "mass_kg": [90.72, 120.0],
    "velocity_m_s": [80.0, 60.0], "altitude_m": [1500.0, 1500.0],
    "ground_altitude_m": [200.0, 200.0], "flight_path_angle_deg": [90.0, 45.0]})


def test_descent_columns_equal_predict_row_by_row():
    """mass_balance cannot run (no porosity): the row's error names it, and the
    other methods still get their columns."""
    names = ["mass_balance", "knacke", "drag_area_growth", "two_body"]
    out = run_batch(ROWS, names, descent=True)
    for i in range(2):
        r = ROWS.iloc[i]
        case = case_from_dict({
            "canopy": {"nominal_diameter": r.nominal_diameter_m, "drag_area": r.drag_area_m2,
                       "suspension_line_length": r.suspension_line_length_m,
                       "fill_constant": r.fill_constant,
                       "opening_force_coefficient": r.opening_force_coefficient},
            "payload": {"mass": r.mass_kg},
            "deployment": {"velocity": r.velocity_m_s, "altitude": r.altitude_m,
                           "ground_altitude": r.ground_altitude_m,
                           "flight_path_angle": r.flight_path_angle_deg}})
        pred = predict(case, ["knacke", "drag_area_growth", "two_body"]).to_dict()
        for m in ("knacke", "drag_area_growth", "two_body"):
            for key in ("altitude_loss_m", "time_to_ground_s", "landing_speed_m_s",
                        "landing_kinetic_energy_J", "drift_m"):
                assert out[f"{m}.{key}"].iloc[i] == pytest.approx(pred[m][key], rel=1e-9), \
                    (m, key)
        chosen = out["design_load.method"].iloc[i]
        assert out["design_load.altitude_loss_m"].iloc[i] == pytest.approx(
            pred[chosen]["altitude_loss_m"], rel=1e-9)
    assert out["mass_balance.altitude_loss_m"].isna().all()


def test_cli_batch_descent(tmp_path, capsys, monkeypatch):
    src, dst = tmp_path / "in.csv", tmp_path / "out.csv"
    ROWS.to_csv(src, index=False)
    code, out, err = run_cli(["batch", str(src), "-o", str(dst), "--descent", "-m", "knacke"],
                             capsys, monkeypatch)
    assert code == 0, err
    table = pd.read_csv(dst)
    assert table["knacke.time_to_ground_s"].notna().all()
    assert table["knacke.altitude_loss_m"].iloc[0] > table["knacke.fill_distance_m"].iloc[0]
