"""Defects of the bad-input probe that had no test of their own: Parquet time columns of
a type a record cannot hold (datetime, timedelta, uint64) in reconstruct, and a canopy of
D0 = 1e-50 m in the seed model (a solve that "failed" and "successfully reached the
end" at once)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from test_bad_input_corpus import check_cli

from parafill.errors import ParafillError
from parafill.solve.mass_balance import MassBalanceProblem, solve_mass_balance


@pytest.mark.parametrize("kind", ["datetime", "timedelta", "uint64"])
def test_a_parquet_record_with_an_odd_time_column_is_one_line(
        kind: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    t = np.arange(0.0, 2.0, 0.01)
    column = {"datetime": lambda: pd.to_datetime(t, unit="s"),
              "timedelta": lambda: pd.to_timedelta(t, unit="s"),
              "uint64": lambda: (t * 1000).astype("uint64")}[kind]()
    pd.DataFrame({"time": column, "force": 1000 * t / (1 + t * t)}).to_parquet(
        tmp_path / "rec.parquet")
    check_cli(["reconstruct", "rec.parquet"], "record", tmp_path, monkeypatch, capsys)


def test_a_vanishing_canopy_never_says_failed_and_successfully() -> None:
    d = 1e-50  # far below what a Case accepts: the solver on its own
    problem = MassBalanceProblem(nominal_diameter=d, suspension_line_length=d,
                                 drag_area=0.6 * math.pi / 4 * d * d, effective_porosity=0.05,
                                 mass=100.0, rho=1.225, line_stretch_velocity=50.0,
                                 full_volume=2 * d**3 / (3 * math.pi**2))
    try:
        result = solve_mass_balance(problem)
    except ParafillError as exc:
        assert "successfully" not in str(exc), str(exc)
    else:
        assert math.isfinite(result.fill_time_s) and result.fill_time_s > 0.0
        assert math.isfinite(result.peak_force_N)
