"""One record per method: a stand-in method registered by its record alone (the registry
monkeypatched, nothing else touched) is found, with its title, reference, legend label
and its result fields' labels, in predict, compare, the report, the plots, the batch,
validate and calibrate; and every registered method's record and result fields are
complete.

The stand-in, ``ramp_fill``, is a closed form: Knacke's linear fill time t_f = n D0/v_L
(NWC TP 6575, printed p. 5-43) and, at infinite mass, a drag force q_L (C_D S)(t/t_f)^p
that ramps to q_L (C_D S) at t_f with p = RAMP (a test law, not a published one). Its
numbers are checked against that closed form, and its fit recovers the n of a
synthetic record made by it.
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from cli_run import run_cli  # tests/ is on sys.path under pytest

import parafill
from parafill import labels
from parafill import methods as registry
from parafill.quantities import (
    FILL_TIME,
    PEAK_FORCE,
    PEAK_FORCE_TIME,
    QUANTITY,
    Quantity,
    history,
    of,
)
from parafill.results import MethodResult, ReefStageResult

RAMP = 1.0
NAME = "ramp_fill"
TITLE = "Ramp fill: t_f = n D0/v_L, force q (C_D S)(t/t_f)^p (a stand-in method)"
SHORT = "Ramp fill (stand-in)"
LEGEND = "ramp fill (stand-in)"
REFERENCE = "Stand-in reference: Knacke, NWC TP 6575 (1991), printed p. 5-43, t_f = n D0/v_L."
EXPONENT = Quantity("stand-in ramp exponent p", "-", "Stand-in ramp exponent p [-]")
OPEN_FRACTION = Quantity("stand-in open fraction", "-")
TRUE_N = 7.0


@dataclass(frozen=True)
class RampFillResult(MethodResult):
    fill_time_s: float = field(metadata=of(FILL_TIME))
    peak_force_N: float = field(metadata=of(PEAK_FORCE))
    peak_force_time_s: float = field(metadata=of(PEAK_FORCE_TIME))
    ramp_exponent: float = field(metadata=of(EXPONENT))
    time_s: np.ndarray = field(repr=False)
    velocity_m_s: np.ndarray = field(repr=False)
    force_N: np.ndarray = field(repr=False)
    # (t/t_f)^p clipped to 1: a history only this method has, named by its metadata
    open_fraction: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0),
                                      metadata=history(OPEN_FRACTION))
    stages: tuple[ReefStageResult, ...] = ()


def _fill_time(case: parafill.Case, n: float) -> float:
    return n * case.canopy.nominal_diameter / case.deployment.velocity


def _full_force(case: parafill.Case) -> float:
    assert case.canopy.drag_area is not None
    return 0.5 * case.deployment.density * case.deployment.velocity**2 * case.canopy.drag_area


def ramp_force(full: float, t_f: float, t: np.ndarray) -> np.ndarray:
    """q (C_D S) (t/t_f)^p up to t_f, q (C_D S) after (0 before line stretch)."""
    return full * np.clip(np.asarray(t, dtype=float) / t_f, 0.0, 1.0) ** RAMP


def run(case: parafill.Case) -> RampFillResult:
    assert case.canopy.fill_constant is not None
    t_f = _fill_time(case, case.canopy.fill_constant)
    t = np.linspace(0.0, 2.0 * t_f, 201)
    full = _full_force(case)
    return RampFillResult(t_f, full, t_f, RAMP, t, np.full_like(t, case.deployment.velocity),
                          ramp_force(full, t_f, t), ramp_force(1.0, t_f, t))


def missing(case: parafill.Case) -> list[str]:
    return [f"canopy.{k}" for k in ("drag_area", "fill_constant")
            if getattr(case.canopy, k) is None]


def fit_ramp(op: Any, data: Any, events: Any, options: Any) -> Any:
    """n by calibrate's own least squares on the stand-in's force curve."""
    from parafill.calibrate import fit as cf

    case = op.case
    full = _full_force(case)
    scale = case.canopy.nominal_diameter / case.deployment.velocity
    model = cf._Shifted(lambda y, t: ramp_force(full, float(y[0]) * scale, t), data)
    n0 = min(max(events.fill_time_s / scale, 0.6), 45.0)  # the record's own fill time
    specs = cf.scan_start([cf.Spec("fill_constant", n0, 0.5, 50.0)], 0, model, data)
    x, err, rms, ok, warn = cf._fit(specs, model, data)
    params = {"fill_constant": cf._param(float(x[0]), float(err[0]), specs[0])}
    keys = {"canopy.fill_constant": params["fill_constant"].value}
    res = run(case.with_changes(**keys))
    ls = cf._line_stretch(data, x, err)
    t, f = cf._curve_on_window(model, [float(x[0])], ls.value, data)
    return cf.MethodFit(NAME, params, ls, rms, res.peak_force_N, res.fill_time_s, ok,
                        tuple(warn), t, f, keys)


def _record(held: tuple[str, ...] = ()) -> registry.Method:
    return registry.Method(
        NAME, TITLE, "docs/methods.md", "drag_area, fill_constant", missing, run, None,
        RampFillResult, short_title=SHORT, label=LEGEND, reference=REFERENCE,
        fill_time_from_n=lambda result: True,
        fit=registry.Fit(fit_ramp, rank=9, held=held))


@pytest.fixture()
def stand_in(monkeypatch: pytest.MonkeyPatch) -> registry.Method:
    record = _record()
    monkeypatch.setitem(registry.REGISTRY, NAME, record)
    return record


def _case(**changes: Any) -> parafill.Case:
    base = parafill.example_case("c9").with_changes(**{"canopy.fill_constant": TRUE_N})
    return base.with_changes(**changes) if changes else base


# ---------------------------------------------------------------- predict, compare, report


def test_predict_and_its_table_show_the_stand_in(stand_in, tmp_path: Path, capsys,
                                                 monkeypatch) -> None:
    case = _case()
    pred = parafill.predict(case)
    res = pred.results[NAME]
    assert res.fill_time_s == pytest.approx(TRUE_N * 8.5344 / 80.772, rel=1e-15)
    assert res.peak_force_N == pytest.approx(_full_force(case), rel=1e-15)
    path = tmp_path / "c9.toml"
    path.write_text(parafill.example_text("c9").replace(
        "effective_porosity = 0.046", "effective_porosity = 0.046\nfill_constant = 7.0"),
        encoding="utf-8")
    monkeypatch.setenv("COLUMNS", "200")
    code, out, err = run_cli(["predict", str(path), "--method", NAME], capsys, monkeypatch)
    assert code == 0, err
    assert TITLE.split(":")[0] in out and EXPONENT.label in out and "fill time t_f" in out
    assert "ramp_exponent" not in out  # under its label, not its JSON key
    code, out, err = run_cli(["compare", str(path)], capsys, monkeypatch)
    assert code == 0, err
    assert f"{NAME}: {TITLE}" in " ".join(out.split())


def test_the_report_prints_its_title_reference_and_field_labels(stand_in) -> None:
    from parafill.report import render_report

    html = render_report([("C-9 with a stand-in", parafill.predict(_case()))])
    assert SHORT in html and REFERENCE in html and EXPONENT.label in html
    assert "ramp_exponent" not in html.replace(f'data-key="{NAME}', "")


def test_histories_and_plots_use_its_record_and_fields(stand_in) -> None:
    from parafill.plotting import axis_label, method_label
    from parafill.plotting.methods import plot_methods
    from parafill.report import histories_table, overlay_figure

    pred = parafill.predict(_case(), [NAME, "knacke"])
    table = histories_table(pred)
    assert f"{NAME}.force [N]" in table.columns
    # its own history, named by its field's metadata, in both layouts
    fraction = table[f"{NAME}.{OPEN_FRACTION.label} [-]"].dropna().to_numpy()
    assert fraction[0] == 0.0 and fraction[-1] == 1.0
    assert f"knacke.{OPEN_FRACTION.label} [-]" not in table.columns
    long = histories_table(pred, "long")
    assert long.loc[long["method"] == NAME, f"{OPEN_FRACTION.label} [-]"].iloc[-1] == 1.0
    force = table[f"{NAME}.force [N]"].dropna().to_numpy()
    assert force[-1] == pytest.approx(_full_force(_case()), rel=1e-12)
    assert method_label(NAME) == LEGEND
    assert axis_label(f"{NAME}.ramp_exponent") == f"{EXPONENT.axis} ({LEGEND})"
    assert axis_label(f"{NAME}.fill_time_s") == f"Fill time t_f [s] ({LEGEND})"
    legend = [t.get_text() for t in plot_methods(pred).axes[0].get_legend().get_texts()]
    assert f"{NAME}: {TITLE}" in legend
    legend = [t.get_text() for t in
              overlay_figure(pred, "force_N").axes[0].get_legend().get_texts()]
    assert SHORT in legend


def test_compare_headings_are_the_result_fields_labels(stand_in, capsys,
                                                        monkeypatch) -> None:
    """compare's columns are headed by the compared fields' labels and units (from the
    metadata, here a relabelled fill time) and the stand-in has its row."""
    from parafill.cli import compare

    relabelled = Quantity("stand-in fill time", "s")
    monkeypatch.setattr(labels, "quantities", lambda: {**labels._gather(
        labels.result_types()), "fill_time_s": relabelled})
    assert compare.headings()[0] == ("fill_time_s", "stand-in fill time", "s")
    table, _ = compare.compare_table(parafill.predict(_case(), [NAME, "knacke"]))
    heads = [str(c.header).replace("\\[", "[") for c in table.columns]  # rich-escaped
    assert heads[1] == "stand-in fill time\n[s]"
    assert heads[3] == f"{PEAK_FORCE.label}\n[N]"
    assert table.columns[0]._cells[0] == NAME


def test_reconstruct_help_lists_it_from_the_registry(stand_in) -> None:
    """``reconstruct --help`` names the methods with a fit from the registry as it is
    when the command is registered: the stand-in among them, not among the defaults
    (its fit is by default, rank 9: listed last)."""
    import typer
    from typer.testing import CliRunner

    from parafill.cli import reconstruct

    app = typer.Typer(rich_markup_mode=None)
    reconstruct.register(app)
    out = CliRunner().invoke(app, ["reconstruct", "--help"], terminal_width=200).output
    line = " ".join(out.split())
    assert f"mass_balance, pflanz, two_body or {NAME} (repeat; default drag_area_growth, " \
           f"mass_balance, pflanz, {NAME})" in line, out
    assert reconstruct.method_help().count(NAME) == 2


def test_report_stage_table_is_headed_by_its_record_and_stage_fields(stand_in) -> None:
    from parafill.report.tables import stage_columns, stages_table

    stages = tuple(ReefStageResult(drag_area_m2=a, fill_constant=TRUE_N, diameter_m=3.0,
                                   start_time_s=t0, start_velocity_m_s=80.0,
                                   fill_time_s=0.3, peak_force_N=1e4, peak_force_time_s=t0,
                                   disreef_time_s=d)
                   for a, t0, d in ((5.0, 0.0, 2.0), (54.0, 2.0, None)))
    res = dataclasses.replace(run(_case()), stages=stages)
    html = stages_table(res)
    assert f"<caption>Stages ({SHORT})</caption>" in html
    cols = stage_columns(stages[0])
    assert [k for k, _ in cols] == ["drag_area_m2", "fill_constant", "start_time_s",
                                    "start_velocity_m_s", "fill_time_s", "peak_force_N",
                                    "peak_force_time_s", "disreef_time_s"]
    for key, heading in cols:
        assert f'<th scope="col">{heading}<br>' in html, key
    assert dict(cols)["peak_force_N"] == PEAK_FORCE.short


def test_the_validation_legend_is_its_record_label(stand_in) -> None:
    from parafill import openings as op
    from parafill.plotting.validation import plot_validation

    fig = plot_validation(op.validate(methods=[NAME, "knacke"]))
    # the peak-force panel (both fill times come from n: no fill-time marker)
    legend = [t.get_text() for t in fig.axes[1].get_legend().get_texts()]
    assert LEGEND in legend and "Knacke" in legend and NAME not in legend
    assert fig.axes[0].get_xlabel() == f"measured {FILL_TIME.label} [s]"


# ---------------------------------------------------------------- batch and validate


def test_the_batch_runs_it_row_by_row(stand_in) -> None:
    from parafill.many.batch import run_batch

    d0, v = np.array([8.5344, 10.0]), np.array([80.772, 50.0])
    table = run_batch({"nominal_diameter_m": d0, "drag_area_m2": [54.0, 70.0],
                       "fill_constant": [TRUE_N, 9.0], "mass_kg": [90.0, 90.0],
                       "velocity_m_s": v, "density_ratio": [0.533, 1.0]}, [NAME])
    assert table[f"{NAME}.fill_time_s"].tolist() == pytest.approx(
        (np.array([TRUE_N, 9.0]) * d0 / v).tolist(), rel=1e-15)
    assert table[f"{NAME}.ramp_exponent"].tolist() == [RAMP, RAMP]


def test_validate_does_not_credit_a_fill_time_from_n(stand_in) -> None:
    """On an opening whose n was derived from its measured fill time, the stand-in's
    fill time (from n, its record says) is 'given', not a prediction."""
    from parafill import openings as op

    table = op.validate(methods=[NAME])
    ran = table[table["status"] == "run"]
    assert len(ran) > 0
    given = {o.key for o in op.all_openings() if o.fill_time_given}
    for rec in ran.to_dict(orient="records"):
        assert rec["fill_time_is_prediction"] is (rec["opening"] not in given)
        if rec["opening"] in given:
            assert rec["fill_time_ratio"] is None
    assert any(o in given for o in ran["opening"]), "no opening with a given fill time ran"


# ---------------------------------------------------------------- calibrate


def _synthetic(tmp_path: Path, seed: int, n: float = TRUE_N) -> Any:
    from parafill.records import read_record
    from parafill.records.synthetic import synthetic_frame, write_padded_csv

    case = _case(**{"canopy.fill_constant": n})
    full, t_f = _full_force(case), _fill_time(case, n)
    frame = synthetic_frame(lambda t: ramp_force(full, t_f, t), line_stretch_s=5.0,
                            duration_s=8.0 * t_f, sample_rate_hz=400.0,
                            noise_N=0.01 * full, seed=seed, baseline_N=0.0, junk=False)
    path = tmp_path / f"ramp{seed}.csv"
    write_padded_csv(frame, path)
    return read_record(path), path


def test_reconstruct_fits_it_by_its_record(stand_in, tmp_path: Path) -> None:
    from parafill.calibrate import fit_methods, reconstruct
    from parafill.calibrate.methods import fitted_case
    from parafill.calibrate.plot import plot_reconstruction

    assert fit_methods()[-1] == NAME  # rank 9: after the built-in fits
    record, _ = _synthetic(tmp_path, 1)
    rec = reconstruct(record, _case(**{"canopy.fill_constant": None}), [NAME])
    n = rec.fits[NAME].parameters["fill_constant"]
    assert n.low <= TRUE_N <= n.high and n.high - n.low < 0.5
    case, notes = fitted_case(rec)
    assert case.canopy.fill_constant == pytest.approx(n.value)
    assert any(line.startswith(f"{NAME}: fill_constant = ") for line in notes)
    with warnings.catch_warnings():  # the long legend below a small figure
        warnings.simplefilter("ignore", UserWarning)
        fig = plot_reconstruction(rec)
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    import matplotlib.pyplot as plt

    plt.close(fig)  # pyplot's state as it was (tests/test_cli_core.py checks it)
    assert any(t.startswith(f"{LEGEND}: fill_constant") for t in legend)


def test_calibrate_shares_its_parameter_and_keeps_its_held_keys(monkeypatch,
                                                                tmp_path: Path) -> None:
    """Two tests at n = 6.8 and 7.2: the shared n lies between them, and leave-one-out
    predicts each with the other's n; a key the record holds is each test's own."""
    from parafill.calibrate.multi import TestEntry, calibrate_tests
    case_path = tmp_path / "case.toml"  # the C-9, n not given
    case_path.write_text(parafill.example_text("c9"), encoding="utf-8")
    tests = []
    for seed, n in ((5, 6.8), (6, 7.2)):
        _, path = _synthetic(tmp_path, seed, n)
        tests.append(TestEntry(f"t{seed}", path, case_path, group="ramp"))
    for held in ((), ("canopy.fill_constant",)):
        monkeypatch.setitem(registry.REGISTRY, NAME, _record(held))
        result = calibrate_tests(tests, [NAME])
        shared = result.shared["ramp"][NAME]["fill_constant"]
        assert 6.8 < shared.value < 7.2
        loo = result.leave_one_out["ramp"][NAME]
        for own, other in (("t5", "t6"), ("t6", "t5")):
            source = own if held else other  # held: the test's own n
            assert loo[own]["fill_time_s"] == pytest.approx(
                loo[source]["fitted_fill_time_s"], rel=1e-9), (held, own)


# ---------------------------------------------------------------- every record complete


def test_every_registered_method_has_its_presentation_and_rules() -> None:
    for m in registry.REGISTRY.values():
        assert m.short_title and m.label and m.reference, m.name
        assert m.display_title == m.short_title and m.legend == m.label
    assert registry.fits() == ("drag_area_growth", "mass_balance", "pflanz", "two_body")
    # two_body is fitted only by name (its fit runs the two-body solver hundreds of times)
    assert registry.fits(by_default=True) == ("drag_area_growth", "mass_balance", "pflanz")
    assert [m.name for m in registry.REGISTRY.values() if m.fit and m.fit.record_signal] \
        == ["two_body"]
    assert [m.name for m in registry.REGISTRY.values() if m.design_first] == ["two_body"]


def test_every_scalar_output_is_labelled_alike_in_every_result_class() -> None:
    """Each scalar field in a registered method's to_dict() carries a Quantity, and a key
    several result classes share has the same Quantity in each."""
    seen: dict[str, Quantity] = {}
    for cls in labels.result_types():
        for f in dataclasses.fields(cls):
            q = f.metadata.get(QUANTITY)
            if q is None:
                continue
            assert seen.setdefault(f.name, q) == q, (cls.__name__, f.name)
            assert q.unit in ("", "-") or q.unit[0].isalpha(), (f.name, q.unit)
    preds = [parafill.predict(parafill.example_case("c9"))]
    for pred in preds:
        for name, values in pred.to_dict().items():
            if name in ("case", "skipped", "warnings"):
                continue
            for key, value in values.items():
                if not isinstance(value, list | dict):
                    assert labels.quantity(key) is not None, (name, key)
