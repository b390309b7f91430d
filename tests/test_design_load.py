"""The design load (parafill.design, docs/design-load.md): the rule picks a stand-in
method registered by record, two_body first where it runs; the C-9 under a catalogue
flat-circular canopy; the batch's columns agree with predict's; the spread is
parafill validate's ratios; the seed model's peak is never the design method."""

from __future__ import annotations

import dataclasses
import json
import statistics
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from cli_run import run_cli  # tests/ is on sys.path under pytest

import parafill
from parafill import design, openings
from parafill import methods as registry
from parafill.io.case_file import case_from_dict
from parafill.many.batch import run_batch
from parafill.pipeline import predict
from parafill.results import MethodResult

C9_TEXT = parafill.example_text("c9")
#: The methods other than two_body (which the rule takes first wherever it runs).
HANDBOOK = ["mass_balance", "three_stage", "knacke", "pflanz", "drag_area_growth"]


def c9_flat_circular(**changes: object) -> parafill.Case:
    """The seed paper's C-9 (a flat circular canopy) with the catalogue's flat-circular
    constants, so that knacke, pflanz and drag_area_growth run on it."""
    data = tomllib.loads(C9_TEXT)
    data["canopy"]["type"] = "flat-circular"
    case = case_from_dict(data)
    return case.with_changes(**changes) if changes else case


@dataclass(frozen=True)
class StandInResult(MethodResult):
    peak_force_N: float


def stand_in(name: str, factor: float) -> registry.Method:
    """A method whose peak is ``factor`` q_L (C_D S)max."""
    def run(case: parafill.Case) -> StandInResult:
        assert case.canopy.drag_area is not None
        q = 0.5 * case.deployment.density * case.deployment.velocity**2
        return StandInResult(factor * q * case.canopy.drag_area)

    return registry.Method(name, f"{factor:g} q C_D S (a test method)", "docs/methods.md",
                           "drag_area", lambda case: [], run, None, StandInResult)


def q_cds(case: parafill.Case) -> float:
    assert case.canopy.drag_area is not None
    return 0.5 * case.deployment.density * case.deployment.velocity**2 * case.canopy.drag_area


def test_the_rule_picks_a_stand_in_with_the_largest_peak(monkeypatch) -> None:
    record = stand_in("triple_load", 3.0)
    monkeypatch.setitem(registry.REGISTRY, record.name, record)
    case = c9_flat_circular(**{"design.safety_factor": 1.5})
    load = design.design_load(predict(case, [*HANDBOOK, "triple_load"]), uncertainty=False)
    assert load.method == "triple_load"
    assert load.peak_force_N == pytest.approx(3.0 * q_cds(case), rel=1e-12)
    assert load.design_load_N == pytest.approx(1.5 * 3.0 * q_cds(case), rel=1e-12)
    assert load.safety_factor_source == "case"
    assert set(load.candidates) == {"triple_load", "pflanz", "drag_area_growth"}


def test_two_body_is_taken_first_where_it_runs(monkeypatch) -> None:
    """A (stand-in) two_body below the handbook peaks is still the design method: its
    record says design_first."""
    big = stand_in("triple_load", 3.0)
    two_body = dataclasses.replace(stand_in("two_body", 0.01), design_first=True)
    for record in (big, two_body):
        monkeypatch.setitem(registry.REGISTRY, record.name, record)
    case = c9_flat_circular()
    pred = predict(case)
    load = design.design_load(pred, uncertainty=False)
    assert load.method == "two_body"
    assert load.peak_force_N == pytest.approx(0.01 * q_cds(case), rel=1e-12)
    assert load.safety_factor == design.DEFAULT_SAFETY_FACTOR
    # when two_body cannot run, the largest of the others, and the output says why
    monkeypatch.setitem(registry.REGISTRY, "two_body", registry.Method(
        "two_body", "stand-in", "docs/methods.md", "riser.length",
        lambda case: ["riser.length"], two_body.run, None, StandInResult, design_first=True))
    load = design.design_load(predict(case), uncertainty=False)
    assert load.method == "triple_load"
    assert any("two_body did not run (needs riser.length)" in n for n in load.notes)


def test_c9_design_load_is_pflanz_times_the_default_factor() -> None:
    """On the C-9 the payload slows during the fill (Pflanz's X1 ~ 0.1 < 0.9), so
    Knacke's infinite-mass force (C_x q C_D S, 10 times Pflanz's) is passed over; of
    pflanz and drag_area_growth the larger is Pflanz's; the seed model's peak never
    counts."""
    pred = predict(c9_flat_circular(), HANDBOOK)
    peaks = {k: pred.results[k].peak_force_N for k in ("knacke", "pflanz", "drag_area_growth")}
    assert pred.results["pflanz"].reduction_factor_x1 < 0.9
    assert peaks["knacke"] > peaks["pflanz"] > peaks["drag_area_growth"]
    load = design.design_load(pred)
    assert load.method == "pflanz"
    assert load.design_load_N == pytest.approx(2.0 * peaks["pflanz"], rel=1e-15)
    assert "mass_balance" not in load.candidates and "knacke" not in load.candidates
    assert any("knacke's infinite-mass force is an upper bound" in n for n in load.notes)
    # the spread is validate's ratios of pflanz over the verified openings
    table = openings.validate(methods=("pflanz",))
    table = table[table["verified"] != False]  # noqa: E712 - an unverified entry is out
    ratios = [float(r) for r in table["peak_force_ratio"] if openings.present(r)]
    assert load.uncertainty is not None
    assert sorted(load.uncertainty["ratios"].values()) == pytest.approx(sorted(ratios))
    assert load.uncertainty["median_ratio"] == pytest.approx(statistics.median(ratios))
    assert load.uncertainty["n"] == len(ratios) >= 1


def test_the_seed_model_alone_gives_no_design_load() -> None:
    """The C-9 example as published runs only the seed model (and the fill-time laws):
    its peak force is no opening load, so there is no design load, and it says so."""
    load = design.design_load(predict(parafill.example_case("c9"), HANDBOOK))
    assert load.method is None and load.design_load_N is None
    assert any("not design loads: mass_balance" in n for n in load.notes)


def test_under_prediction_is_stated_when_validate_shows_it() -> None:
    """pflanz and drag_area_growth, the methods the seed model's caveat sends users to,
    both under-predict the published openings (median ratio below 1), and the caveat
    and the design load say so."""
    for method in ("pflanz", "drag_area_growth"):
        spread = openings.peak_force_spread(method)
        assert spread["n"] >= 1 and spread["median_ratio"] < 1.0
        note = design.under_prediction_note(method, spread, 100.0, 150.0)
        assert note is not None and f"{method} under-predicts" in note
        implied = 100.0 / spread["worst_ratio"]
        assert f"{implied:.4g} N" in note
    assert "under-predict" in registry.REGISTRY["mass_balance"].caveat
    assert design.under_prediction_note("x", {"n": 3, "median_ratio": 1.2,
                                              "worst_ratio": 1.5}) is None


def test_batch_columns_follow_the_same_rule(monkeypatch) -> None:
    record = stand_in("triple_load", 3.0)
    monkeypatch.setitem(registry.REGISTRY, record.name, record)
    cases = [c9_flat_circular(), c9_flat_circular(**{"payload.mass": 50000.0,
                                                     "design.safety_factor": 1.25})]
    frame = {"nominal_diameter_m": [8.5344] * 2, "canopy_type": ["flat-circular"] * 2,
             "drag_area_m2": [54.4412] * 2, "mass_kg": [90.72, 50000.0],
             "velocity_m_s": [80.772] * 2, "density_ratio": [0.533] * 2,
             "safety_factor": [np.nan, 1.25]}
    for methods in (("knacke", "pflanz", "drag_area_growth"),
                    ("knacke", "pflanz", "drag_area_growth", "triple_load")):
        table = run_batch(frame, list(methods))
        for i, case in enumerate(cases):
            want = design.design_load(predict(case, list(methods)), uncertainty=False)
            assert table["design_load.method"].iloc[i] == want.method
            assert table["design_load.peak_force_N"].iloc[i] == pytest.approx(
                want.peak_force_N, rel=1e-9)
            assert table["design_load.design_load_N"].iloc[i] == pytest.approx(
                want.design_load_N, rel=1e-9)
    # the heavy row: X1 close to 1, Knacke's force is a candidate and the largest
    assert table["design_load.method"].iloc[1] == "triple_load"
    knacke_only = run_batch(frame, ["knacke", "pflanz"])
    assert knacke_only["pflanz.reduction_factor_x1"].iloc[1] > 0.9
    assert knacke_only["design_load.method"].tolist() == ["pflanz", "knacke"]


def test_predict_and_compare_print_the_design_load(tmp_path: Path, capsys,
                                                   monkeypatch) -> None:
    path = tmp_path / "c9.toml"
    path.write_text(C9_TEXT.replace("[canopy]", '[canopy]\ntype = "flat-circular"'),
                    encoding="utf-8")
    want = design.design_load(predict(c9_flat_circular()))  # every registered method
    assert want.method is not None
    code, out, _ = run_cli(["predict", str(path), "--json"], capsys, monkeypatch)
    data = json.loads(out)["design_load"]
    assert code == 0
    assert {"method", "peak_force_N", "safety_factor", "design_load_N", "rule"} <= set(data)
    assert data["method"] == want.method and data["rule"] == design.RULE
    assert data["peak_force_N"] == pytest.approx(want.peak_force_N, rel=1e-12)
    assert data["design_load_N"] == pytest.approx(2.0 * data["peak_force_N"], rel=1e-15)
    assert data["uncertainty"]["n"] >= 1
    code, out, _ = run_cli(["predict", str(path)], capsys, monkeypatch)
    assert code == 0 and "Design load" in out
    code, out, _ = run_cli(["compare", str(path)], capsys, monkeypatch)
    words = " ".join(out.split())  # rich wraps the lines
    assert code == 0 and f"design load: {2.0 * data['peak_force_N']:.5g} N" in words
    assert f"the peak of {want.method}" in words
    code, out, _ = run_cli(["compare", str(path), "--json"], capsys, monkeypatch)
    assert json.loads(out)["design_load"]["method"] == want.method


def test_the_report_has_the_design_load() -> None:
    from parafill.report import render_report

    pred = predict(c9_flat_circular(), HANDBOOK, strict=False)
    html = render_report([("C-9", pred)])
    load = design.design_load(pred)
    assert "<h3>Design load</h3>" in html
    assert f"design load: {load.design_load_N:.5g} N" in html
    assert "pflanz under-predicts" in html


@pytest.mark.slow  # every method, two_body included, on six deployments
@pytest.mark.requires_shared_data("openrocket/Dual parachute deployment.ork")
def test_openrocket_gives_one_design_load_line_per_deployment(cli, shared_data) -> None:
    path = shared_data / "openrocket" / "Dual parachute deployment.ork"
    run = cli("openrocket", path, "--json")
    assert run.code == 0, run.err
    deployments = [d for d in json.loads(run.out)["deployments"] if d.get("results")]
    assert deployments and all("design_load" in d for d in deployments)
    for d in deployments:
        load = d["design_load"]
        assert load["method"] in d["results"]
        assert load["peak_force_N"] == d["results"][load["method"]]["peak_force_N"]
    run = cli("openrocket", path)
    code, out = run.code, run.out
    words = " ".join(out.split())
    assert code == 0 and words.count(": design load ") == len(deployments)


@pytest.mark.skipif("two_body" not in registry.REGISTRY or registry.REGISTRY[
    "two_body"].title.endswith("(a test method)"), reason="the two_body method is not "
    "registered in this build")
def test_the_registered_two_body_is_the_design_method_where_it_runs() -> None:
    pred = predict(c9_flat_circular())
    assert "two_body" in pred.results, pred.skipped.get("two_body")
    load = design.design_load(pred, uncertainty=False)
    assert load.method == "two_body"
    assert load.peak_force_N == pytest.approx(pred.results["two_body"].peak_force_N,
                                              rel=1e-15)
