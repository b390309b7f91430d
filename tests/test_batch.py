"""parafill.many.batch and parafill.many.sweep: batch equals one-by-one, bad rows stay local,
vectorised validation equals inputs.Case, DataFrame and dict inputs, sweep grids."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from parafill.errors import InputError
from parafill.examples import example_case
from parafill.io.case_file import case_from_dict
from parafill.many.batch import ERROR_COLUMN, run_batch
from parafill.many.batch_input import out_of_range, parse_chunk
from parafill.many.sweep import case_to_row, parse_vary, run_sweep, sweep_frame, vary
from parafill.pipeline import predict

C9 = {  # the seed paper's C-9 example (examples/c9.toml), as a batch row
    "nominal_diameter_m": 8.5344, "suspension_line_length_m": 8.5344,
    "drag_area_m2": 54.4412, "effective_porosity": 0.046, "mass_kg": 90.72,
    "velocity_m_s": 80.772, "density_ratio": 0.533,
}
#: Relative agreement required of the batch mass-balance path (docs/performance.md).
RTOL_MASS_BALANCE = 1e-6


def row_case(row: pd.Series):
    """The Case the documented column convention means for one row (NaN = not given)."""
    from parafill.many.batch import as_frame

    return case_from_dict(parse_chunk(as_frame(row.to_frame().T.reset_index(drop=True)))
                          .row_dict(0))


def assert_same_as_predict(out: pd.Series, case, methods, rtol=RTOL_MASS_BALANCE):
    pred = predict(case, methods, strict=False)
    for method in methods:
        if method not in pred.results:
            assert all(pd.isna(out[c]) for c in out.index if c.startswith(f"{method}."))
            continue
        for key, want in pred.results[method].to_dict().items():
            if isinstance(want, float):
                # the kernels (mass balance, the compiled drag-area trajectory) agree with
                # the one-case solvers to their tolerance; the closed forms are the same
                # code on arrays. A flat maximum's time is placed to 1e-5.
                tol = (rtol if method == "mass_balance"
                       else (1e-5 if key == "max_force_after_opening_time_s" else 1e-6)
                       if method == "drag_area_growth" else 1e-14)
                assert out[f"{method}.{key}"] == pytest.approx(want, rel=tol), (method, key)


def test_batch_equals_one_by_one_on_random_cases(random_cases):
    cases = random_cases(30, seed=4)
    methods = ["mass_balance", "empirical", "three_stage"]
    out = run_batch(cases, methods, chunk_size=7)
    assert len(out) == 30 and list(out.index) == list(cases.index)
    assert out[ERROR_COLUMN].isna().all(), out[ERROR_COLUMN].dropna().tolist()
    for i in range(len(cases)):
        assert_same_as_predict(out.iloc[i], row_case(cases.iloc[i]), methods)


def test_c9_row_matches_the_case_file():
    out = run_batch(C9, ["mass_balance", "three_stage"]).iloc[0]
    case = example_case("c9").with_changes(**{"canopy.full_volume": None})
    assert_same_as_predict(out, case, ["mass_balance", "three_stage"])


def test_per_row_methods_and_catalogue_rows_match_predict():
    """Methods run through the registry (arrays or one case at a time); a canopy_type
    row gets its missing keys from the catalogue, recomputed from its own D0."""
    frame = pd.DataFrame([
        {**C9, "canopy_type": "flat-circular"},
        {**C9, "canopy_type": "flat-circular", "nominal_diameter_m": 12.0,
         "drag_area_m2": np.nan, "suspension_line_length_m": np.nan},
        C9,
    ])
    methods = ["knacke", "pflanz", "drag_area_growth", "mass_balance"]
    out = run_batch(frame, methods)
    assert out[ERROR_COLUMN].isna().all(), out[ERROR_COLUMN].tolist()
    for i in range(3):
        assert_same_as_predict(out.iloc[i], row_case(frame.iloc[i]), methods)
    assert out["knacke.fill_time_s"].iloc[:2].notna().all()
    assert pd.isna(out["knacke.fill_time_s"].iloc[2])  # no fill constant, no type


BAD_ROWS = [
    ({"mass_kg": -1.0}, "payload.mass"),
    ({"effective_porosity": 0.7}, "canopy.effective_porosity"),
    ({"added_mass": "heavy"}, "model.added_mass"),
    ({"mass_kg": np.nan}, "payload.mass"),
    ({"velocity_m_s": np.inf}, "deployment.velocity"),
    ({"altitude_m": 3000.0}, "deployment.altitude"),  # both density keys given
    ({"nominal_diameter_m": "28 furlongs"}, "canopy.nominal_diameter"),
    ({"drag_area_m2": np.nan}, "canopy.drag_area"),  # the mass-balance model needs it
]


def test_a_bad_row_does_not_spoil_the_others():
    good = pd.DataFrame([C9] * 3)
    clean = run_batch(good, ["mass_balance", "three_stage"])
    rows = [C9]
    for change, _ in BAD_ROWS:
        rows += [{**C9, **change}, C9]
    out = run_batch(pd.DataFrame(rows), ["mass_balance", "three_stage"])
    for j, (_, field) in enumerate(BAD_ROWS):
        message = out[ERROR_COLUMN].iloc[2 * j + 1]
        assert isinstance(message, str) and field in message, (field, message)
        assert pd.isna(out["mass_balance.fill_time_s"].iloc[2 * j + 1])
    good_rows = out.iloc[::2]
    assert good_rows[ERROR_COLUMN].isna().all()
    for col in clean.columns:
        if col.startswith(("mass_balance.", "three_stage.")):
            # the fast kernel iterates a batch together: its composition moves the last digits
            np.testing.assert_allclose(good_rows[col].to_numpy(float),
                                       np.full(len(good_rows), clean[col].iloc[0]),
                                       rtol=RTOL_MASS_BALANCE)


def test_only_the_method_that_needs_a_key_fails():
    out = run_batch({**C9, "drag_area_m2": np.nan, "geometric_porosity_percent": 20.0},
                    ["mass_balance", "empirical"]).iloc[0]
    assert out[ERROR_COLUMN].startswith("mass_balance: canopy.drag_area")
    assert out["empirical.fill_time_s"] == pytest.approx(0.65 * 20 * 8.5344 / 80.772)


def test_unit_strings_in_cells_are_converted():
    out = run_batch(pd.DataFrame([C9, {**C9, "nominal_diameter_m": "28 ft"}]), ["three_stage",
                                                                                 "mass_balance"])
    for col in ("mass_balance.fill_time_s", "three_stage.fill_time_s"):
        assert out[col].iloc[1] == pytest.approx(out[col].iloc[0], rel=1e-12)  # pint's 28 ft


def test_dataframe_and_dict_inputs_agree(random_cases):
    frame = random_cases(6, seed=11)
    as_dict = {c: frame[c].to_numpy() for c in frame.columns}
    a = run_batch(frame, ["mass_balance", "three_stage"])
    b = run_batch(as_dict, ["mass_balance", "three_stage"])
    pd.testing.assert_frame_equal(a, b)
    one = run_batch(C9, ["three_stage"])  # a dict of scalars is one case
    assert len(one) == 1


def test_unknown_column_and_method_are_input_errors():
    with pytest.raises(InputError, match="velocity_m_s"):
        run_batch({**C9, "velocity": 80.0})
    with pytest.raises(InputError, match="method"):
        run_batch(C9, ["no_such_method"])
    with pytest.raises(InputError, match="chunk_size"):
        run_batch(C9, ["three_stage"], chunk_size=0)


# Values near each bound of inputs.py, plus missing/NaN/inf and bad text.
_NEAR = st.sampled_from([-1.0, 0.0, 1e-9, 0.3, 0.5, 0.9, 1.0, 1.5, 1.6, 5.0, 90.0, 100.0,
                         1000.0, 1e6, 1e7, 81020.0, 9e4, -6000.0, np.nan, np.inf])


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(*[_NEAR] * 8, st.sampled_from(["linear", "full", "x", None]),
                          st.sampled_from(["root", "paper-steps", "steps"])),
                min_size=1, max_size=8))
def test_vectorised_validation_equals_case_validation(rows):
    cols = ["nominal_diameter_m", "effective_porosity", "mass_kg", "velocity_m_s",
            "density_ratio", "altitude_m", "overinflation", "initial_area_fraction",
            "added_mass", "fill_time_search"]
    frame = pd.DataFrame(rows, columns=cols)
    chunk = parse_chunk(frame)
    for i in range(len(frame)):
        try:
            case_from_dict(chunk.row_dict(i))
            valid = True
        except InputError:
            valid = False
        assert valid == (not chunk.errors[i]), (frame.iloc[i].to_dict(), chunk.errors[i])


def test_out_of_range_reads_the_bounds_of_inputs():
    c = np.array([-0.1, 0.0, 0.3, 0.5, np.nan])  # Canopy.effective_porosity: 0 <= C < 0.5
    np.testing.assert_array_equal(out_of_range("canopy.effective_porosity", c),
                                  [True, False, False, True, False])
    m = np.array([np.nan, 1.0])  # Payload.mass is required
    np.testing.assert_array_equal(out_of_range("payload.mass", m), [True, False])


def test_case_to_row_round_trip_and_reefing_refused():
    case = example_case("c9")
    row = case_to_row(case)
    assert row["nominal_diameter_m"] == case.canopy.nominal_diameter
    assert row["added_mass"] == "linear"
    data = case.model_dump(exclude_none=True, exclude={"reefing", "uncertainty",
                                                       "catalogue_supplied"})
    reefed = case_from_dict({**data,
                             "reefing": [{"ratio": 0.3, "disreef_time": 2.0}]})
    with pytest.raises(InputError, match="reefing"):
        case_to_row(reefed)


def test_sweep_grid_shape_and_order():
    case = example_case("c9")
    varies = [parse_vary("velocity=40:120:5"), parse_vary("mass=50:500:4")]
    frame = sweep_frame(case, varies)
    assert frame.shape[0] == 20
    assert list(frame.columns[:2]) == ["velocity_m_s", "mass_kg"]
    np.testing.assert_array_equal(frame["velocity_m_s"], np.repeat([40, 60, 80, 100, 120], 4))
    np.testing.assert_array_equal(frame["mass_kg"], np.tile([50, 200, 350, 500], 5))
    table = run_sweep(case, varies, ["three_stage"])
    want = [predict(case.with_changes(**{"deployment.velocity": v}), ["three_stage"])
            .results["three_stage"].fill_time_s for v in (40, 60, 80, 100, 120)]
    np.testing.assert_allclose(table["three_stage.fill_time_s"].to_numpy()[::4], want,
                               rtol=1e-14)


def test_sweep_altitude_replaces_density_ratio():
    frame = sweep_frame(example_case("c9"), [vary("altitude", 0.0, 6096.0, 3)])
    assert "density_ratio" not in frame.columns
    table = run_sweep(example_case("c9"), [vary("altitude", 0.0, 6096.0, 3)], ["three_stage"])
    assert table[ERROR_COLUMN].isna().all()


def test_parse_vary_units_and_errors():
    v = parse_vary("velocity=100ft/s:300ft/s:21")
    assert v.values[0] == pytest.approx(30.48) and v.values[-1] == pytest.approx(91.44)
    assert len(v.values) == 21 and v.column == "velocity_m_s"
    for bad, field in [("velocity=40:120", "--vary"), ("velocity=40:120:x", "--vary velocity"),
                       ("speed=1:2:3", "input name"), ("velocity=40kg:50:3", "--vary velocity"),
                       ("velocity=40:50:0", "--vary velocity")]:
        with pytest.raises(InputError, match=field):
            parse_vary(bad)


# ----------------------------------------------------------------------------- CLI
def write_cases_csv(path) -> None:
    rows = [C9, {**C9, "mass_kg": -5.0}, {**C9, "density_ratio": None, "altitude_m": 6096.0}]
    frame = pd.DataFrame(rows)
    text = frame.to_csv(index=False)
    row = {**C9, "mass_kg": "nan"}
    text += ",".join(str(row.get(k, "")) for k in frame.columns) + "\n"
    path.write_text(text)


def test_cli_batch_csv_and_parquet(tmp_path):
    from typer.testing import CliRunner

    from parafill.cli import app

    cases = tmp_path / "cases.csv"
    write_cases_csv(cases)
    runner = CliRunner()
    for name in ("out.csv", "out.parquet"):
        result = runner.invoke(app, ["batch", str(cases), "-o", str(tmp_path / name),
                                     "-m", "mass_balance", "-m", "three_stage"])
        assert result.exit_code == 0, result.output
    csv = pd.read_csv(tmp_path / "out.csv")  # pandas 3 reads floats back exactly
    parquet = pd.read_parquet(tmp_path / "out.parquet")
    assert len(csv) == 4
    np.testing.assert_array_equal(csv["mass_balance.fill_time_s"],
                                  parquet["mass_balance.fill_time_s"])
    errors = csv["error"].tolist()
    assert pd.isna(errors[0]) and pd.isna(errors[2])
    assert "payload.mass = -5.0" in errors[1]
    assert "payload.mass = 'nan'" in errors[3]  # a literal 'nan' cell is not 'not given'
    by_altitude = predict(case_from_dict({
        "canopy": {"nominal_diameter": 8.5344, "suspension_line_length": 8.5344,
                   "drag_area": 54.4412, "effective_porosity": 0.046},
        "payload": {"mass": 90.72}, "deployment": {"velocity": 80.772, "altitude": 6096.0}}),
        ["mass_balance"]).results["mass_balance"]
    assert csv["mass_balance.fill_time_s"][2] == pytest.approx(by_altitude.fill_time_s,
                                                               rel=RTOL_MASS_BALANCE)


def test_cli_batch_bad_output_and_missing_pyarrow(tmp_path, monkeypatch):
    import sys

    from typer.testing import CliRunner

    from parafill.cli import app

    cases = tmp_path / "cases.csv"
    write_cases_csv(cases)
    result = CliRunner().invoke(app, ["batch", str(cases), "-o", str(tmp_path / "out.txt")])
    assert isinstance(result.exception, InputError) and "-o" in str(result.exception)
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # as if pyarrow were not installed
    result = CliRunner().invoke(app, ["batch", str(cases), "-o", str(tmp_path / "o.parquet"),
                                      "-m", "three_stage"])
    assert isinstance(result.exception, InputError) and "pyarrow" in str(result.exception)
    result = CliRunner().invoke(app, ["batch", str(tmp_path / "none.csv"), "-o",
                                      str(tmp_path / "o.csv")])
    assert isinstance(result.exception, InputError) and "does not exist" in str(result.exception)


def test_cli_sweep_plots(tmp_path):
    from typer.testing import CliRunner

    from parafill.cli import app

    case = "src/parafill/examples/c9.toml"
    runner = CliRunner()
    one = runner.invoke(app, ["sweep", case, "--vary", "velocity=40:120:5", "-m", "three_stage",
                              "-m", "empirical", "--plot", str(tmp_path / "p1")])
    assert one.exit_code == 0, one.output
    assert "velocity_m_s" in one.stdout.splitlines()[0]
    assert (tmp_path / "p1" / "sweep_fill_time_s.png").stat().st_size > 0
    two = runner.invoke(app, ["sweep", case, "--vary", "velocity=40:120:5", "--vary",
                              "drag_area=40:60:4", "-m", "three_stage", "--plot",
                              str(tmp_path / "p2"), "-o", str(tmp_path / "t.csv")])
    assert two.exit_code == 0, two.output
    assert len(pd.read_csv(tmp_path / "t.csv")) == 20
    assert (tmp_path / "p2" / "sweep_three_stage_fill_time_s.png").stat().st_size > 0
    three = runner.invoke(app, ["sweep", case, "--vary", "velocity=40:120:2", "--vary",
                                "mass=50:60:2", "--vary", "drag_area=40:60:2", "--plot",
                                str(tmp_path / "p3")])
    assert isinstance(three.exception, InputError)


def test_progress_bar_only_after_a_second(monkeypatch, capsys):
    from parafill.many import distributed

    frame = pd.DataFrame([C9] * 6)
    run_batch(frame, ["three_stage"], chunk_size=2, progress=True)
    assert "cases" not in capsys.readouterr().err  # well under a second: no bar
    monkeypatch.setattr(distributed, "PROGRESS_AFTER_S", 0.0)
    run_batch(frame, ["three_stage"], chunk_size=2, progress=True)
    assert "cases" in capsys.readouterr().err


def test_cli_batch_streams_csv_like_an_in_memory_run(tmp_path, random_cases):
    """CSV -> CSV with array methods is read, run and written chunk by chunk; the file
    equals run_batch on the whole table with the same chunk size."""
    from typer.testing import CliRunner

    from parafill.cli import app

    cases = random_cases(23, seed=8)
    cases.loc[4, "mass_kg"] = -1.0
    cases.to_csv(tmp_path / "cases.csv", index=False)
    result = CliRunner().invoke(app, ["batch", str(tmp_path / "cases.csv"), "-o",
                                      str(tmp_path / "out.csv"), "--chunk-size", "5",
                                      "-m", "mass_balance", "-m", "empirical"])
    assert result.exit_code == 0, result.output
    streamed = pd.read_csv(tmp_path / "out.csv")
    whole = run_batch(pd.read_csv(tmp_path / "cases.csv"), ["mass_balance", "empirical"],
                      chunk_size=5)
    whole.to_csv(tmp_path / "whole.csv", index=False)
    pd.testing.assert_frame_equal(streamed, pd.read_csv(tmp_path / "whole.csv"))
    assert streamed["error"].notna().sum() == 1


def test_catalogue_rows_filled_on_arrays_equal_their_cases(random_cases):
    """The vectorised catalogue fill gives each typed row the values its Case gets from
    fill_from_catalogue, and unknown types or out-of-range fills keep the Case message."""
    from parafill.catalogue import fill_from_catalogue, type_keys
    from parafill.catalogue.fill import CATALOGUE_KEYS
    from parafill.many.batch_input import parse_chunk

    frame = random_cases(40, seed=9).drop(columns=["drag_area_m2", "suspension_line_length_m"])
    keys = list(type_keys())
    frame["canopy_type"] = [keys[i % len(keys)] for i in range(40)]
    frame.loc[3, "canopy_type"] = "no-such-canopy"
    frame.loc[4, "nominal_diameter_m"] = 999.0  # L_s = ratio x D0 may exceed its range
    chunk = parse_chunk(frame)
    for i in range(40):
        if i == 3:
            assert "unknown canopy type" in chunk.errors[i][0]
            continue
        try:
            case = fill_from_catalogue(case_from_dict(chunk.row_dict(i)))
        except InputError as exc:
            assert chunk.errors[i] and str(exc) == chunk.errors[i][0]
            continue
        assert not chunk.errors[i]
        for key in CATALOGUE_KEYS:
            want = getattr(case.canopy, key)
            got = chunk.values[f"canopy.{key}"][i]
            assert (np.isnan(got) and want is None) or got == pytest.approx(want, rel=1e-15)
        assert set(case.catalogue_supplied) <= set(CATALOGUE_KEYS)
