"""Validation openings (catalogue/openings.toml) and ``parafill validate``.

Every value of every published opening carries a citation and a status; every
entry builds a Case; the derived inputs re-derive from the printed values; the
ratios are predicted over measured, checked by hand on the PEPP 30 ft DGB;
the CLI exits 0 with the documented JSON keys and 2 on a bad --plot directory.
"""

from __future__ import annotations

import copy
import json
import math
import os
from pathlib import Path

import pytest
from cli_run import run_cli as run  # tests/ is on sys.path under pytest
from scipy.optimize import brentq

from parafill import openings as op
from parafill.atmosphere import density_ratio
from parafill.catalogue import lookup as canopy_lookup
from parafill.constants import RHO0
from parafill.inputs import Case

LBF = 4.4482216152605  # N per lbf (exact)
FT = 0.3048  # m per ft (exact)




@pytest.fixture(scope="module")
def table():  # noqa: ANN201 - a pandas DataFrame
    return op.validate()


# ------------------------------------------------------------------ the data


def test_every_value_has_a_citation_and_a_status() -> None:
    assert op.problems() == []
    assert len(op.all_openings()) >= 5
    assert any(o.regime.startswith("subsonic") for o in op.all_openings())
    for opening in op.all_openings():
        for values in (opening.inputs, opening.measured, opening.conditions):
            for name, val in values.items():
                assert val.source in op.sources(), (opening.key, name)
                assert val.status in op.STATUSES, (opening.key, name)
                assert val.note.strip(), (opening.key, name)


@pytest.mark.parametrize("section, name, field, bad, expect", [
    ("inputs", "payload.mass", "source", None, "not in [sources]"),
    ("inputs", "payload.mass", "source", "nowhere", "not in [sources]"),
    ("measured", "peak_force", "status", None, "status None not one of"),
    ("measured", "peak_force", "status", "guessed", "status 'guessed' not one of"),
    ("inputs", "deployment.velocity", "note", "", "no note"),
    ("measured", "fill_time", "value", "fast", "is not a quantity"),
])
def test_a_missing_citation_or_status_is_found(section, name, field, bad, expect) -> None:
    raw = copy.deepcopy(op._raw())
    entry = raw["openings"]["pepp-dgb-30ft-1967"][section][name]
    if bad is None:
        del entry[field]
    else:
        entry[field] = bad
    found = op.problems(raw)
    assert len(found) == 1 and expect in found[0], found
    assert found[0].startswith(f"pepp-dgb-30ft-1967.{section}.{name}")


def test_an_entry_without_measured_outputs_is_found() -> None:
    raw = copy.deepcopy(op._raw())
    raw["openings"]["aspire-sr01-2017"]["measured"] = {}
    assert op.problems(raw) == ["aspire-sr01-2017: neither a measured fill_time nor a "
                                "peak_force"]


@pytest.mark.parametrize("key", op.opening_keys())
def test_every_entry_builds_a_valid_case(key: str) -> None:
    opening = op.lookup(key)
    case = opening.case()
    assert isinstance(case, Case)
    assert case.canopy.nominal_diameter == pytest.approx(
        opening.inputs["canopy.nominal_diameter"].si)
    assert case.payload.mass == pytest.approx(opening.inputs["payload.mass"].si)
    assert case.deployment.velocity == pytest.approx(opening.inputs["deployment.velocity"].si)
    assert opening.measured_si("peak_force") is not None


def test_unknown_opening_names_the_valid_ones() -> None:
    with pytest.raises(ValueError, match="pepp-dgb-30ft-1967"):
        op.lookup("nonesuch")


def test_printed_values_convert_to_si() -> None:
    pepp = op.lookup("pepp-dgb-30ft-1967")
    assert pepp.measured_si("peak_force") == pytest.approx(3915 * LBF)
    assert pepp.measured_si("peak_force") == pytest.approx(17_400, rel=1e-3)  # printed in N
    assert pepp.inputs["payload.mass"].si == pytest.approx(90.7, rel=1e-3)  # printed in kg
    assert pepp.inputs["canopy.nominal_diameter"].si == pytest.approx(9.144)
    assert op.lookup("aspire-sr03-2018").measured_si("peak_force") == pytest.approx(67_400 * LBF)


# ------------------------------------------------------------------ the derivations


def test_pepp_derived_inputs_follow_from_the_printed_values() -> None:
    pepp = op.lookup("pepp-dgb-30ft-1967")
    q = pepp.conditions["dynamic_pressure"].si
    rho = RHO0 * density_ratio(pepp.inputs["deployment.altitude"].si)
    assert q == pytest.approx(11.4 * LBF / FT**2, rel=2e-3)  # the two printed q agree
    assert pepp.inputs["deployment.velocity"].si == pytest.approx(math.sqrt(2 * q / rho),
                                                                  rel=2e-4)
    assert pepp.inputs["canopy.drag_area"].si == pytest.approx(0.52 * 65.7, rel=1e-9)
    t_f = pepp.conditions["full_inflation_time"].si - pepp.conditions["line_stretch_time"].si
    assert pepp.measured_si("fill_time") == pytest.approx(t_f)
    n = t_f * pepp.inputs["deployment.velocity"].si / pepp.inputs["canopy.nominal_diameter"].si
    assert pepp.inputs["canopy.fill_constant"].value == pytest.approx(n, abs=0.005)


@pytest.mark.parametrize("key", ["aspire-sr01-2017", "aspire-sr02-2018", "aspire-sr03-2018"])
def test_aspire_altitude_and_speed_reproduce_the_printed_mach_and_q(key: str) -> None:
    from ambiance import Atmosphere

    opening = op.lookup(key)
    mach = opening.conditions["mach"].si
    q = opening.conditions["dynamic_pressure"].si
    p = 2 * q / (1.4 * mach**2)
    h = brentq(lambda z: float(Atmosphere(z).pressure[0]) - p, 20_000, 60_000)
    assert opening.inputs["deployment.altitude"].si == pytest.approx(h, abs=1.0)
    case = opening.case()
    a = float(Atmosphere(case.deployment.altitude).speed_of_sound[0])
    assert case.deployment.velocity == pytest.approx(mach * a, rel=2e-4)
    assert 0.5 * case.deployment.density * case.deployment.velocity**2 == pytest.approx(
        q, rel=5e-4)
    dgb = canopy_lookup("disk-gap-band")
    assert case.canopy.drag_area == pytest.approx(dgb.drag_area(21.5), rel=1e-4)


# ------------------------------------------------------------------ the ratios


def test_knacke_ratio_by_hand_on_the_pepp_dgb(table) -> None:
    pepp = op.lookup("pepp-dgb-30ft-1967")
    case = pepp.case()
    q = 0.5 * case.deployment.density * case.deployment.velocity**2
    c_x = canopy_lookup("disk-gap-band").opening_force_coefficient
    predicted = c_x * q * 0.52 * 65.7  # Knacke: F = C_x q (C_D S), infinite mass
    assert predicted == pytest.approx(24_247, rel=2e-4)
    row = table[(table["opening"] == pepp.key) & (table["method"] == "knacke")].iloc[0]
    assert row["status"] == "run"
    assert row["predicted_peak_force_N"] == pytest.approx(predicted, rel=1e-9)
    assert row["peak_force_ratio"] == pytest.approx(predicted / (3915 * LBF), rel=1e-9)
    assert row["peak_force_ratio"] == pytest.approx(1.392, abs=1e-3)
    # its fill time came from n derived from the measured fill time: no ratio
    assert row["fill_time_is_prediction"] is False and row["fill_time_ratio"] is None


def test_three_stage_fill_time_ratio_is_predicted_over_measured(table) -> None:
    row = table[(table["opening"] == "pepp-dgb-30ft-1967")
                & (table["method"] == "three_stage")].iloc[0]
    assert row["fill_time_is_prediction"] is True
    assert row["fill_time_ratio"] == pytest.approx(row["predicted_fill_time_s"] / 0.57)
    assert row["peak_force_ratio"] is None  # the three-stage method gives no force


def test_every_method_appears_for_every_opening_with_a_status(table) -> None:
    from parafill.methods import REGISTRY as METHODS

    assert len(table) == len(op.all_openings()) * len(METHODS)
    assert set(table["status"]) <= {"run", "skipped", "not applicable"}
    skipped = table[table["status"] == "skipped"]
    assert all(note for note in skipped["note"])  # a skipped method says why
    numeric = [c for c in op.COLUMNS if c.endswith(("_s", "_N", "_ratio"))]
    for col in numeric:  # missing numbers are None, never NaN
        assert all(v is None or math.isfinite(v) for v in table[col]), col


def test_summary_median_and_worst_on_a_known_table() -> None:
    import pandas as pd

    rows = [dict.fromkeys(op.COLUMNS) for _ in range(4)]
    for row, opening, ratio in zip(rows, "abcd", (0.9, 1.2, 0.4, 1.0), strict=True):
        row.update(opening=opening, method="m", status="run", peak_force_ratio=ratio)
    rows[3]["peak_force_ratio"] = None
    got = op.summary(pd.DataFrame(rows, columns=list(op.COLUMNS), dtype=object))
    assert got["m"]["peak_force"] == {"n": 3, "median_ratio": 0.9, "worst_ratio": 0.4,
                                      "worst_opening": "c"}
    assert got["m"]["fill_time"]["n"] == 0 and got["m"]["fill_time"]["median_ratio"] is None


def test_worst_is_farthest_from_one_on_a_log_scale() -> None:
    assert op._worst([0.6, 1.5]) == 0.6  # 1/0.6 = 1.67 > 1.5
    assert op._worst([0.8, 1.5]) == 1.5


# ------------------------------------------------------------------ the command


def test_cli_json_has_the_documented_keys(capsys, monkeypatch) -> None:
    code, out, err = run(["validate", "--json"], capsys, monkeypatch)
    assert code == 0, err
    data = json.loads(out)
    assert set(data) == {"rows", "summary", "openings", "sources"}
    assert set(data["rows"][0]) == set(op.COLUMNS)
    assert set(data["openings"]) == set(op.opening_keys())
    for entry in data["summary"].values():
        assert set(entry) == {"fill_time", "peak_force"}
        assert set(entry["peak_force"]) == {"n", "median_ratio", "worst_ratio",
                                            "worst_opening"}
    knacke = data["summary"]["knacke"]["peak_force"]
    verified = [o for o in op.all_openings() if not o.unverified]
    assert knacke["n"] == len(verified) == len(op.all_openings()) - 1  # SR01 left out
    sr03 = data["openings"]["aspire-sr03-2018"]
    assert sr03["assumed_inputs"] == [
        "canopy.drag_area", "canopy.effective_porosity", "canopy.suspension_line_length",
        "payload.mass"]
    assert sr03["measured"]["peak_force"] == {
        "value": "67.4 klbf", "si": pytest.approx(67_400 * LBF), "source": "aspire_sr02_sr03",
        "status": "measured", "note": "abstract: peak force 67.4 klbf"}
    assert set(sr03) >= {"key", "name", "test", "regime", "fill_time_given", "inputs",
                         "measured", "conditions"}


def test_cli_table_and_figure(tmp_path: Path, capsys, monkeypatch) -> None:
    out_dir = tmp_path / "figs" / "new"
    code, out, err = run(["validate", "--plot", str(out_dir)], capsys, monkeypatch)
    assert code == 0, err
    assert "pepp-dgb-30ft-1967" in out and "median" in out and "pepp_tmx1451" in out
    png = out_dir / op_figure_name()
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in out_dir.iterdir()) == [png.name]  # no temp file left
    assert str(png) in out


def op_figure_name() -> str:
    from parafill.cli.validate import FIGURE_NAME

    return FIGURE_NAME


@pytest.mark.parametrize("make_bad", [
    lambda tmp: tmp / "a_file.txt",  # a file, not a directory
    lambda tmp: tmp / "a_file.txt" / "below",  # cannot be created under a file
])
def test_bad_plot_dir_is_one_line_and_exit_2(make_bad, tmp_path: Path, capsys,
                                             monkeypatch) -> None:
    (tmp_path / "a_file.txt").write_text("not a directory", encoding="utf-8")
    bad = make_bad(tmp_path)
    code, out, err = run(["validate", "--plot", str(bad)], capsys, monkeypatch)
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("parafill: error: --plot")
    assert (tmp_path / "a_file.txt").read_text(encoding="utf-8") == "not a directory"


def test_a_failed_figure_write_leaves_no_file(tmp_path: Path, capsys, monkeypatch) -> None:
    class Broken:
        def savefig(self, path, **_kw) -> None:
            Path(path).write_bytes(b"\x89PNG half a file")
            raise OSError(28, "No space left on device")

    from parafill.plotting import validation as figures

    monkeypatch.setattr(figures, "plot_validation", lambda table: Broken())
    code, out, err = run(["validate", "--plot", str(tmp_path)], capsys, monkeypatch)
    assert code == 2 and out == ""
    assert err.startswith("parafill: error: --plot") and "No space left" in err
    assert list(tmp_path.iterdir()) == []  # neither the figure nor its temp file


def test_figure_gets_the_usual_file_mode(tmp_path: Path, capsys, monkeypatch) -> None:
    import os

    mask = os.umask(0o022)
    try:
        code, _, err = run(["validate", "--plot", str(tmp_path)], capsys, monkeypatch)
    finally:
        os.umask(mask)
    assert code == 0, err
    assert (tmp_path / op_figure_name()).stat().st_mode & 0o777 == 0o644


def test_docs_tables_are_the_current_output(table) -> None:
    doc = (Path(__file__).parents[1] / "docs" / "validation.md").read_text(encoding="utf-8")
    results, per_method = op.markdown(table).strip().split("\n\n")
    for marker, expected in (("validate-table", results), ("validate-summary", per_method)):
        begin, end = f"<!-- {marker}:begin -->\n", f"\n<!-- {marker}:end -->"
        shown = doc.split(begin, 1)[1].split(end, 1)[0]
        assert shown == expected, (
            f"docs/validation.md ({marker}) is out of date: regenerate it from "
            "parafill.openings.markdown(validate()) and review the prose")


# ------------------------------------------------------------------ Prometheus 2022 (subsonic)

G0 = 9.80665  # m/s^2, standard gravity


def _prometheus_log() -> Path:
    """$PARAFILL_SHARED_DATA/flight-logs/..., else shared/data beside the repository (looked
    for above it, so that a worktree one level deeper finds it too)."""
    rel = Path("flight-logs", "prometheus-2022",
               "2022-06-24-serial-6583-flight-0003-TeleMega.csv")
    if "PARAFILL_SHARED_DATA" in os.environ:
        return Path(os.environ["PARAFILL_SHARED_DATA"]) / rel
    repo = Path(__file__).resolve().parents[1]
    for parent in repo.parents:
        if (parent / "shared" / "data" / rel).is_file():
            return parent / "shared" / "data" / rel
    return repo.parent / "shared" / "data" / rel


def test_prometheus_derived_inputs_follow_from_the_printed_values() -> None:
    from ambiance import Atmosphere

    opening = op.lookup("prometheus-main-2022")
    assert opening.inputs["payload.mass"].si == pytest.approx(13.93 + 2.981)
    assert opening.inputs["canopy.drag_area"].si == pytest.approx(2.2 * math.pi * 0.9144**2,
                                                                  rel=1e-5)
    assert opening.inputs["canopy.nominal_diameter"].si == pytest.approx(72 * 0.0254)
    # one density, docs/reconstruct.md's: the log's pressure and board temperature at
    # 158.81 s, rho = p / (R T), not the (28.6 K colder) standard atmosphere's
    sigma = 81_861.0 / (287.05 * (32.1 + 273.15)) / RHO0
    assert opening.inputs["deployment.density_ratio"].si == pytest.approx(sigma, abs=1e-3)
    assert opening.case().deployment.sigma == pytest.approx(0.762)
    h = brentq(lambda z: float(Atmosphere(z).pressure[0]) - 81_861.0, 0, 5000)
    t_std = float(Atmosphere(h).temperature[0])
    assert 305.25 - t_std == pytest.approx(28.6, abs=0.1)
    # F = m (a + g): the logs' acceleration column has gravity removed
    m = opening.inputs["payload.mass"].si
    assert opening.measured_si("peak_force") == pytest.approx(m * (198.58 + G0), rel=1e-4)
    assert opening.measured_si("peak_force_second_log") == pytest.approx(m * (142.06 + G0),
                                                                         rel=1e-4)
    assert opening.fill_time_given is False and opening.measured_si("fill_time") is None
    # subsonic: the Mach number at deployment is far below any compressibility effect
    case = opening.case()
    a = math.sqrt(1.4 * 287.05 * 305.25)  # speed of sound at the log's temperature
    assert case.deployment.velocity / a < 0.1
    assert set(opening.assumed_inputs()) == {
        "canopy.type", "canopy.drag_area", "canopy.suspension_line_length",
        "canopy.effective_porosity"}
    # the impulse-averaged force: m (dv/dt + g) with dv the descent rates' difference
    dv = opening.inputs["deployment.velocity"].si - opening.conditions["main_descent_rate"].si
    assert opening.conditions["speed_change"].si == pytest.approx(dv, abs=0.05)
    dt = opening.conditions["pulse_duration"].si
    assert opening.measured_si("impulse_averaged_force") == pytest.approx(
        m * (17.82 / dt + G0), rel=1e-3)
    # the samples' impulse over the pulse exceeds the speed change: not a bound
    assert opening.conditions["sample_impulse"].si / opening.conditions["speed_change"].si \
        == pytest.approx(1.69, abs=0.01)
    # the descent check with the drogue's 0.47 m^2: the main's C_D S the log implies
    rho_main = 83_619.0 / (287.05 * (32.02 + 273.15))
    v = opening.conditions["main_descent_rate"].si
    total = 2 * m * G0 / (rho_main * v**2)
    drogue = 1.6 * math.pi * 0.3048**2
    assert drogue == pytest.approx(0.467, abs=1e-3)
    assert total == pytest.approx(7.67, abs=0.01) and total - drogue == pytest.approx(7.20,
                                                                                      abs=0.01)


@pytest.mark.skipif(not _prometheus_log().is_file(),
                    reason=f"shared flight log absent: {_prometheus_log()}")
def test_prometheus_values_re_derive_from_the_flight_log() -> None:
    import numpy as np
    import pandas as pd

    log = pd.read_csv(_prometheus_log(), skipinitialspace=True)
    log.columns = [c.strip().lstrip("#") for c in log.columns]
    log = log.drop_duplicates("time")
    t, height = log["time"].to_numpy(), log["height"].to_numpy()
    opening = op.lookup("prometheus-main-2022")
    drogue = (t >= 150.0) & (t <= 157.8)  # under the drogue, before main fire
    rate = -np.polyfit(t[drogue], height[drogue], 1)[0]
    assert opening.inputs["deployment.velocity"].si == pytest.approx(rate, abs=0.06)
    main = (t >= 165.0) & (t <= 200.0)  # steady descent under the main
    rate = -np.polyfit(t[main], height[main], 1)[0]
    assert opening.conditions["main_descent_rate"].si == pytest.approx(rate, abs=0.006)
    at = log[(log["time"] > 158.8) & (log["time"] < 158.82)]  # before the rise
    assert float(at["pressure"].iloc[0]) == 81_861.0
    assert float(at["temperature"].iloc[0]) == 32.1
    # the hypsometric check of the board temperature: the GPS altitude's rise from the pad
    gps = "altitude.1"  # the second "altitude" column is the GPS one
    pad_rows = log[log["time"] < -0.15]
    dz = float(at[gps].iloc[0]) - float(pad_rows[gps].mean())
    t_mean = G0 * dz / (287.05 * math.log(float(pad_rows["pressure"].mean()) / 81_861.0))
    assert dz == pytest.approx(474.0, abs=0.5) and t_mean == pytest.approx(304.1, abs=0.2)
    # the pulse: the rows repeating every value of the row before dropped (159.06 s)
    pulse = log[(log["time"] >= 158.80) & (log["time"] <= 159.22)]
    cols = ["acceleration", "pressure", "height", "speed"]
    pulse = pulse[~(pulse[cols].shift().eq(pulse[cols]).all(axis=1))]
    assert 159.06 not in pulse["time"].round(2).tolist()
    impulse = float(np.trapezoid(pulse["acceleration"], pulse["time"]))
    assert impulse == pytest.approx(opening.conditions["sample_impulse"].si, abs=0.05)
    opening_window = log[(log["time"] > 158.0) & (log["time"] < 160.0)]
    peak = opening_window.loc[opening_window["acceleration"].idxmax()]
    assert float(peak["time"]) == pytest.approx(opening.conditions["peak_sample_time"].si)
    m = opening.inputs["payload.mass"].si
    assert opening.measured_si("peak_force") == pytest.approx(
        m * (float(peak["acceleration"]) + G0), rel=1e-4)
    pad = log[log["time"] < -0.15]["acceleration"]  # on the pad, before ignition
    assert len(pad) >= 10 and abs(float(pad.mean())) < 1.0  # 0 at rest: gravity removed


def test_knacke_ratio_by_hand_on_prometheus(table) -> None:
    opening = op.lookup("prometheus-main-2022")
    case = opening.case()
    q = 0.5 * case.deployment.density * 24.5**2
    predicted = 1.7 * q * 2.2 * math.pi * 0.9144**2  # C_x (flat circular) q (C_D S)
    row = table[(table["opening"] == opening.key) & (table["method"] == "knacke")].iloc[0]
    assert row["predicted_peak_force_N"] == pytest.approx(predicted, rel=1e-4)
    measured = opening.measured_si("peak_force")
    assert row["peak_force_ratio"] == pytest.approx(predicted / measured, rel=1e-5)
    # no fill time was measured: no fill-time ratio, but the fill time is a prediction
    assert row["fill_time_ratio"] is None and row["fill_time_is_prediction"] is True


# ------------------------------------------------------------------ the seed model on them


@pytest.mark.parametrize("key", op.opening_keys())
def test_every_entry_has_the_effective_porosity_its_cloth_implies(key: str) -> None:
    """C = u / sqrt(2 dp / rho) (docs/porosity.md) with u the cloth's permeability at
    125 Pa: 100 cfm (MIL-C-7020 Type I, mid-range) for the nylon DGBs, 2.5 cfm
    (MIL-C-44378 Type I, mid-range) for the calendered ripstop rocketry canopy."""
    opening = op.lookup(key)
    c = opening.inputs["canopy.effective_porosity"]
    assert c.source == "porosity_relation" and c.status == "assumed" and "cfm" in c.note
    per_cfm = 0.00508 / math.sqrt(2 * 125.0 / RHO0)
    assert per_cfm == pytest.approx(3.556e-4, rel=1e-3)
    cfm = 2.5 if key.startswith("prometheus") else 100.0
    assert c.si == pytest.approx(cfm * per_cfm, rel=0.02)


def test_the_seed_model_runs_on_every_opening_and_says_where_its_basis_fails(table) -> None:
    seed = table[table["method"] == "mass_balance"]
    assert len(seed) == len(op.all_openings()) and set(seed["status"]) == {"run"}
    for rec in seed.to_dict(orient="records"):
        assert rec["predicted_fill_time_s"] > 0 and rec["predicted_peak_force_N"] > 0
        assert rec["peak_force_ratio"] is not None
        assert rec["note"].startswith("seed-model basis"), rec["note"]
    # measured fill times (PEPP, SR03): the seed model's is a prediction, with its ratio
    pepp = seed[seed["opening"] == "pepp-dgb-30ft-1967"].iloc[0]
    assert pepp["fill_time_is_prediction"] is True
    assert pepp["fill_time_ratio"] == pytest.approx(pepp["predicted_fill_time_s"] / 0.57)


def test_an_unverified_entry_is_shown_marked_and_left_out_of_the_statistics(table) -> None:
    sr01 = op.lookup("aspire-sr01-2017")
    assert "could not be reached" in sr01.unverified
    rows = table[table["opening"] == sr01.key]
    assert set(rows["verified"]) == {False}
    assert "aspire-sr01-2017 (unverified)" in op.markdown(table)
    for entry in op.summary(table).values():
        assert entry["peak_force"]["worst_opening"] != sr01.key
    assert op.summary(table)["knacke"]["peak_force"]["n"] == len(op.all_openings()) - 1


def test_cli_text_says_the_seed_basis_and_the_unverified_entry(capsys, monkeypatch) -> None:
    code, out, err = run(["validate"], capsys, monkeypatch)
    assert code == 0, err
    flat = " ".join(out.split())
    assert "aspire-sr01-2017: UNVERIFIED" in flat
    assert "prometheus-main-2022: seed-model basis (a circular canopy without a vent) holds" \
        " only in part" in flat
