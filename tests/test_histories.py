"""Histories out: ``parafill predict CASE --histories OUT.csv|.parquet`` and the library
functions behind it (layout, units in the header, exact round trip, atomic write,
never over the case file)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from parafill import InputError, Prediction, example_case, predict
from parafill.cli import main
from parafill.examples import example_text
from parafill.report import histories_table, method_histories, write_histories

#: The seed paper's C-9 with its catalogue type, so that the handbook methods run too.
C9_TYPED = example_text("c9").replace("[canopy]\n", '[canopy]\ntype = "flat-circular"\n', 1)

WITH_HISTORIES = ("mass_balance", "pflanz", "drag_area_growth", "two_body")


@pytest.fixture(scope="module")
def pred() -> Prediction:
    case = example_case("c9").with_changes(**{"canopy.type": "flat-circular"})
    return predict(case)


def run_main(args: list[str], monkeypatch: pytest.MonkeyPatch,
             capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    monkeypatch.setattr(sys, "argv", ["parafill", *args])
    with pytest.raises(SystemExit) as info:
        main()
    out, err = capsys.readouterr()
    return (0 if info.value.code is None else int(info.value.code)), out, err


def test_every_method_with_histories_is_there(pred: Prediction) -> None:
    hist = method_histories(pred)
    assert tuple(hist) == WITH_HISTORIES
    assert set(hist["mass_balance"]) == {"time_s", "velocity_m_s", "force_N", "drag_area_m2",
                                         "volume_m3"}
    assert set(hist["drag_area_growth"]) == {"time_s", "velocity_m_s", "force_N",
                                             "drag_area_m2"}
    assert set(hist["pflanz"]) == {"time_s", "velocity_m_s", "force_N", "drag_area_m2"}
    assert set(hist["two_body"]) == {"time_s", "velocity_m_s", "force_N", "drag_area_m2",
                                     "canopy_velocity_m_s", "body_acceleration_m_s2"}


def test_mass_balance_drag_area_is_eq19(pred: Prediction) -> None:
    """The mass-balance drag area is (C_D S)max t/t_f (paper Eq 19), so its force history
    must equal (rho/2) (C_D S)(t) v^2 sample by sample, and the area end at (C_D S)max."""
    mb = pred.results["mass_balance"]
    arrays = method_histories(pred)["mass_balance"]
    cds = arrays["drag_area_m2"]
    rho = pred.case.deployment.density
    np.testing.assert_allclose(arrays["force_N"], 0.5 * rho * cds * mb.velocity_m_s**2,
                               rtol=1e-12, atol=1e-12)
    assert cds[0] == 0.0
    assert cds[-1] == pytest.approx(pred.case.canopy.drag_area, rel=1e-12)
    # Pflanz's law (C_D S) (t/t_f)^j with j = 2 for the flat circular canopy
    pf = method_histories(pred)["pflanz"]
    tau = pf["time_s"] / pred.results["pflanz"].fill_time_s
    np.testing.assert_allclose(pf["drag_area_m2"], pred.case.canopy.drag_area * tau**2)


def test_wide_layout(pred: Prediction) -> None:
    table = histories_table(pred)
    assert list(table.columns[:5]) == [
        "mass_balance.time [s]", "mass_balance.velocity [m/s]", "mass_balance.force [N]",
        "mass_balance.drag area [m^2]", "mass_balance.volume [m^3]"]
    assert "drag_area_growth.volume [m^3]" not in table.columns
    lengths = {k: pred.results[k].time_s.size for k in WITH_HISTORIES}
    assert len(table) == max(lengths.values())
    for key, n in lengths.items():
        col = table[f"{key}.time [s]"]
        assert col.notna().sum() == n  # its own grid, padded below
        np.testing.assert_array_equal(col.iloc[:n].to_numpy(), pred.results[key].time_s)
    np.testing.assert_array_equal(table["drag_area_growth.drag area [m^2]"].dropna(),
                                  pred.results["drag_area_growth"].drag_area_m2)


def test_long_layout(pred: Prediction) -> None:
    table = histories_table(pred, layout="long")
    assert list(table.columns) == ["method", "time [s]", "velocity [m/s]", "force [N]",
                                   "drag area [m^2]", "volume [m^3]",
                                   "canopy velocity [m/s]", "body acceleration [m/s^2]"]
    assert len(table) == sum(pred.results[k].time_s.size for k in WITH_HISTORIES)
    dag = table[table["method"] == "drag_area_growth"]
    assert dag["volume [m^3]"].isna().all()
    np.testing.assert_array_equal(dag["velocity [m/s]"],
                                  pred.results["drag_area_growth"].velocity_m_s)
    with pytest.raises(InputError, match="layout"):
        histories_table(pred, layout="tall")


def test_no_histories_is_an_input_error() -> None:
    pred = predict(example_case("c9"), methods=["three_stage"])
    with pytest.raises(InputError, match="no method with histories"):
        histories_table(pred)


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_file_round_trip_is_exact(pred: Prediction, tmp_path: Path, suffix: str) -> None:
    path = write_histories(pred, tmp_path / f"h{suffix}")
    back = (pd.read_csv(path) if suffix == ".csv"  # exact in pandas 3
            else pd.read_parquet(path))
    expected = histories_table(pred)
    assert list(back.columns) == list(expected.columns)
    # full precision: every value comes back bit for bit, the padding as missing
    np.testing.assert_array_equal(back.to_numpy(dtype=float), expected.to_numpy(dtype=float))
    assert back["mass_balance.time [s]"].isna().sum() == len(back) - pred.results[
        "mass_balance"].time_s.size
    assert not list(tmp_path.glob(".*.tmp"))


def test_csv_padding_is_empty_cells(pred: Prediction, tmp_path: Path) -> None:
    path = write_histories(pred, tmp_path / "h.csv")
    lines = path.read_text().splitlines()
    assert lines[0].startswith("mass_balance.time [s],mass_balance.velocity [m/s],")
    last = lines[-1].split(",")
    assert last[:5] == ["", "", "", "", ""]  # mass balance ended earlier
    assert "nan" not in path.read_text().lower()


def test_failed_write_leaves_old_file(pred: Prediction, tmp_path: Path,
                                      monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "h.csv"
    target.write_text("old\n")

    def broken(self: pd.DataFrame, path: Path, **kwargs: object) -> None:
        Path(path).write_text("half a fi")
        raise OSError("disk full")

    monkeypatch.setattr(pd.DataFrame, "to_csv", broken)
    with pytest.raises(InputError, match="writing failed: disk full"):
        write_histories(pred, target)
    assert target.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["h.csv"]  # no temp file left


def test_cli_writes_histories(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                              capsys: pytest.CaptureFixture[str]) -> None:
    case = tmp_path / "c9.toml"
    case.write_text(C9_TYPED)
    out = tmp_path / "hist.csv"
    code, stdout, err = run_main(["predict", str(case), "--histories", str(out)],
                                 monkeypatch, capsys)
    assert code == 0, err
    assert "0.37837" in stdout  # the table still prints
    table = pd.read_csv(out)
    assert table["mass_balance.time [s]"].max() == pytest.approx(0.37837, abs=5e-6)
    assert {c.split(".")[0] for c in table.columns} == set(WITH_HISTORIES)


@pytest.mark.parametrize("target", ["case", "link", "bad-suffix", "no-dir"])
def test_cli_refuses(target: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                     capsys: pytest.CaptureFixture[str]) -> None:
    case = tmp_path / "c9.toml"
    case.write_text(C9_TYPED)
    before = case.read_bytes()
    out = {"case": case, "link": tmp_path / "link.csv", "bad-suffix": tmp_path / "h.txt",
           "no-dir": tmp_path / "missing" / "h.csv"}[target]
    if target == "link":
        os.symlink(case, out)
    code, stdout, err = run_main(["predict", str(case), "--histories", str(out)],
                                 monkeypatch, capsys)
    assert code == 2
    assert err.startswith("parafill: error: --histories") and err.count("\n") == 1
    assert "Traceback" not in err
    assert case.read_bytes() == before
    assert not (tmp_path / "h.txt").exists()
