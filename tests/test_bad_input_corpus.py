"""A corpus of bad inputs: case files, flags, tables and Python calls.

Each CLI entry runs the real entry point and must give exit code 2, exactly one line
on stderr ("parafill: error: ..."), no traceback, the offending field named, every
input file byte-for-byte unchanged and no new file in the working directory. Each
Python entry must raise parafill.errors.InputError naming the field.
"""

from __future__ import annotations

import datetime
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from parafill.cli import main
from parafill.errors import InputError
from parafill.examples import example_case, example_text

C9 = example_text("c9")


def _with(section: str, line: str, text: str = C9) -> str:
    """The C-9 case with ``line`` added at the top of ``[section]`` ('' = top level)."""
    if not section:
        return line + "\n" + text
    head = f"[{section}]"
    if head not in text:
        return text + f"\n{head}\n{line}\n"
    return text.replace(head, f"{head}\n{line}", 1)


def _without(key: str, text: str = C9) -> str:
    return "\n".join(ln for ln in text.splitlines() if not ln.startswith(f"{key} ="))


def _swap(key: str, value: str, text: str = C9) -> str:
    out = [f"{key} = {value}" if ln.startswith(f"{key} =") else ln for ln in text.splitlines()]
    return "\n".join(out) + "\n"


UNC = "[uncertainty]\n"
REEF = "[[reefing]]\n"

# (id, case file text or bytes, field named in the message)
CASE_FILES: list[tuple[str, str | bytes, str]] = [
    ("typo-key", _swap("nominal_diameter", "8.5").replace("nominal_diameter", "nominal_diamter"),
     "nominal_diamter"),
    ("typo-key-suggests", _with("payload", "mas = 3"), "did you mean mass"),
    ("typo-section", _with("", "[canopee]\nx = 1"), "canopee"),
    ("unknown-top-key", _with("", "nme = 'x'"), "nme"),
    ("missing-diameter", _without("nominal_diameter"), "canopy.nominal_diameter"),
    ("missing-mass", _without("mass"), "payload.mass"),
    ("missing-velocity", _without("velocity"), "deployment.velocity"),
    ("no-density", _without("density_ratio"), "deployment.density_ratio"),
    ("both-densities", _with("deployment", "altitude = 6096"), "deployment.altitude"),
    ("both-drag-inputs", _with("canopy", "drag_coefficient = 0.8"), "drag_coefficient"),
    ("mass-true", _swap("mass", "true"), "payload.mass"),
    ("mass-date", _swap("mass", "1979-05-27"), "payload.mass"),
    ("mass-datetime", _swap("mass", "1979-05-27T07:32:00Z"), "payload.mass"),
    ("mass-array", _swap("mass", "[1, 2]"), "payload.mass"),
    ("mass-table", _swap("mass", "{ a = 1 }"), "payload.mass"),
    ("mass-underscore", _swap("mass", '"90_72"'), "payload.mass"),
    ("mass-underscore-unit", _swap("mass", '"90_72 kg"'), "payload.mass"),
    ("mass-nan", _swap("mass", "nan"), "payload.mass"),
    ("mass-inf", _swap("mass", "inf"), "payload.mass"),
    ("mass-neg", _swap("mass", "-5"), "payload.mass"),
    ("mass-zero", _swap("mass", "0"), "payload.mass"),
    ("mass-huge", _swap("mass", "1e300"), "payload.mass"),
    ("mass-overflow-unit", _swap("mass", '"1e308 lb"'), "payload.mass"),
    ("mass-overflow-int", _swap("mass", "9" * 400), "payload.mass"),
    ("mass-wrong-unit", _swap("mass", '"3 m"'), "payload.mass"),
    ("mass-unknown-unit", _swap("mass", '"3 blorbs"'), "payload.mass"),
    ("mass-no-number", _swap("mass", '"kg"'), "payload.mass"),
    ("unit-power-tower", _swap("nominal_diameter", '"9**9**9 m"'), "canopy.nominal_diameter"),
    ("unit-power-caret", _swap("nominal_diameter", '"1 m^9^9"'), "canopy.nominal_diameter"),
    ("unit-power-big", _swap("nominal_diameter", '"1 m**99"'), "canopy.nominal_diameter"),
    ("unit-too-long", _swap("nominal_diameter", '"1 ' + "m*" * 60 + 'm"'),
     "canopy.nominal_diameter"),
    ("unit-expression", _swap("nominal_diameter", '"__import__(\'os\') m"'),
     "canopy.nominal_diameter"),
    ("velocity-year", _swap("velocity", '"a"'), "deployment.velocity"),
    ("velocity-no-unit", _swap("velocity", '"265"'), "deployment.velocity"),
    ("diameter-no-unit", _swap("nominal_diameter", '"8.5344"'), "canopy.nominal_diameter"),
    ("angle-no-unit", _with("deployment", 'flight_path_angle = "30"'),
     "deployment.flight_path_angle"),
    ("velocity-empty", _swap("velocity", '""'), "deployment.velocity"),
    ("velocity-too-fast", _swap("velocity", "5000"), "deployment.velocity"),
    ("velocity-zero", _swap("velocity", "0"), "deployment.velocity"),
    ("diameter-huge", _swap("nominal_diameter", "1e4"), "canopy.nominal_diameter"),
    ("diameter-denormal", _swap("nominal_diameter", "5e-324"), "canopy.nominal_diameter"),
    ("line-denormal", _swap("suspension_line_length", "5e-324"),
     "canopy.suspension_line_length"),
    ("drag-area-denormal", _swap("drag_area", "5e-324"), "canopy.drag_area"),
    ("mass-denormal", _swap("mass", "5e-324"), "payload.mass"),
    ("porosity-half", _swap("effective_porosity", "0.5"), "canopy.effective_porosity"),
    ("porosity-unit", _swap("effective_porosity", '"0.05 kg"'), "canopy.effective_porosity"),
    ("sigma-unit", _swap("density_ratio", '"0.5 kg"'), "deployment.density_ratio"),
    ("sigma-zero", _swap("density_ratio", "0"), "deployment.density_ratio"),
    ("altitude-space", _swap("density_ratio", "1").replace(
        "density_ratio = 1", "altitude = 1e6"), "deployment.altitude"),
    ("angle-range", _with("deployment", "flight_path_angle = 200"),
     "deployment.flight_path_angle"),
    ("added-mass-choice", _swap("added_mass", '"fulll"'), "model.added_mass"),
    ("search-choice", _swap("fill_time_search", '"steps"'), "model.fill_time_search"),
    ("pflanz-huge", _with("model", "pflanz_fill_time = 1e30"), "model.pflanz_fill_time"),
    ("pflanz-denormal", _with("model", "pflanz_fill_time = 5e-324"), "model.pflanz_fill_time"),
    ("pflanz-word", _with("model", 'pflanz_fill_time = "knake"'), "model.pflanz_fill_time"),
    ("pflanz-bool", _with("model", "pflanz_fill_time = true"), "model.pflanz_fill_time"),
    ("canopy-not-table", _swap("velocity", "1").replace("[canopy]", "canopy = 5\n[x]"),
     "canopy"),
    ("type-unknown", _with("canopy", 'type = "parafoil"'), "canopy.type"),
    ("type-control", _with("canopy", 'type = "flat\\u001bcircular"'), "canopy.type"),
    ("name-control", _swap("name", '"C-9\\u001b[31m red"'), "name"),
    ("name-bell", _swap("name", '"bell\\u0007"'), "name"),
    ("name-not-text", _swap("name", "5"), "name"),
    ("name-too-long", _swap("name", '"' + "x" * 500 + '"'), "name"),
    ("three-stage-range", _with("three_stage", "initial_area_fraction = 1.5"),
     "three_stage.initial_area_fraction"),
    ("reef-not-array", C9 + "\nreefing = 5\n", "reefing"),
    ("reef-both-sizes", C9 + f"\n{REEF}ratio = 0.1\ndrag_area = 5\ndisreef_time = 2\n",
     "reefing"),
    ("reef-no-size", C9 + f"\n{REEF}disreef_time = 2\n", "reefing"),
    ("reef-as-big-as-canopy", C9 + f"\n{REEF}drag_area = 54.4412\ndisreef_time = 2\n",
     "reefing[0].drag_area"),
    ("reef-bigger", C9 + f"\n{REEF}drag_area = 100\ndisreef_time = 2\n",
     "reefing[0].drag_area"),
    ("reef-ratio-one", C9 + f"\n{REEF}ratio = 1.0\ndisreef_time = 2\n", "reefing"),
    ("reef-order", C9 + f"\n{REEF}ratio = 0.1\ndisreef_time = 3\n"
     f"{REEF}ratio = 0.3\ndisreef_time = 2\n", "reefing.disreef_time"),
    ("reef-typo", C9 + f"\n{REEF}ratoi = 0.1\ndisreef_time = 2\n", "reefing[0].ratoi"),
    ("reef-too-many", C9 + "".join(f"\n{REEF}ratio = 0.1\ndisreef_time = {i + 1}\n"
                                   for i in range(11)), "reefing"),
    ("reef-time-unit", C9 + f'\n{REEF}ratio = 0.1\ndisreef_time = "2 m"\n',
     "reefing[0].disreef_time"),
    ("unc-not-table", C9 + "\nuncertainty = 5\n", "uncertainty"),
    ("unc-unknown-key", C9 + f"\n{UNC}mas = {{ distribution = 'normal', mean = 1, std = 1 }}\n",
     "uncertainty.mas"),
    ("unc-entry-not-table", C9 + f"\n{UNC}mass = 5\n", "uncertainty.mass"),
    ("unc-unknown-distribution", C9 + f"\n{UNC}mass = {{ distribution = 'gauss', mean = 1 }}\n",
     "uncertainty.mass.distribution"),
    ("unc-missing-param", C9 + f"\n{UNC}mass = {{ distribution = 'normal', mean = 90 }}\n",
     "uncertainty.mass.std"),
    ("unc-extra-param", C9 + f"\n{UNC}mass = {{ distribution = 'normal', mean = 90, std = 1, "
     "low = 0 }\n", "uncertainty.mass.low"),
    ("unc-negative-std", C9 + f"\n{UNC}mass = {{ distribution = 'normal', mean = 90, "
     "std = -1 }\n", "uncertainty.mass.std"),
    ("unc-low-above-high", C9 + f"\n{UNC}mass = {{ distribution = 'uniform', low = 95, "
     "high = 85 }\n", "uncertainty.mass.high"),
    ("unc-mode-outside", C9 + f"\n{UNC}mass = {{ distribution = 'triangular', low = 80, "
     "mode = 120, high = 100 }\n", "uncertainty.mass.mode"),
    ("unc-sigma-with-unit", C9 + f"\n{UNC}mass = {{ distribution = 'lognormal', "
     "median = 90, sigma = '0.05 kg' }\n", "uncertainty.mass.sigma"),
    ("unc-reefing-key", C9 + f"\n{UNC}disreef_time = {{ distribution = 'normal', mean = 1, "
     "std = 1 }\n", "uncertainty.disreef_time"),
    ("unc-text-param", C9 + f"\n{UNC}mass = {{ distribution = 'normal', mean = 'x', std = 1 }}\n",
     "uncertainty.mass.mean"),
    ("toml-syntax", C9 + "\nthis is not toml\n", "case file"),
    ("toml-duplicate-key", _with("payload", "mass = 3"), "case file"),
    ("toml-deep-arrays", "a = " + "[" * 3000 + "]" * 3000 + "\n", "case file"),
    ("binary", b"\x00\x01\x02PK\x03\x04" * 50, "case file"),
    ("latin-1", C9.replace("C-9 (seed paper example)", "C-9 caf\u00e9").encode("latin-1"),
     "case file"),
    ("utf-16", C9.encode("utf-16"), "case file"),
    ("empty", "", "canopy"),
]


@dataclass
class Run:
    code: int
    out: str
    err: str


def run_cli(args: list[str], monkeypatch: pytest.MonkeyPatch,
            capsys: pytest.CaptureFixture[str]) -> Run:
    monkeypatch.setattr(sys, "argv", ["parafill", *args])
    with pytest.raises(SystemExit) as info:
        main()
    out, err = capsys.readouterr()
    return Run(0 if info.value.code is None else int(info.value.code), out, err)


def _snapshot(folder: Path) -> dict[str, bytes | None]:
    """Every file's bytes and every directory (None) under ``folder``: a refused command
    changes no input and leaves no file, and no directory, empty or not."""
    return {str(p.relative_to(folder)): p.read_bytes() if p.is_file() else None
            for p in sorted(folder.rglob("*"))}


def assert_refused(run: Run, field: str) -> None:
    assert run.code == 2, (run.code, run.err, run.out)
    assert "Traceback" not in run.err + run.out
    lines = run.err.strip().splitlines()
    assert len(lines) == 1, run.err
    assert lines[0].startswith("parafill: error: "), lines[0]
    assert field in lines[0], (field, lines[0])
    assert "\x1b" not in run.err and "\x07" not in run.err  # nothing raw reaches a terminal


def check_cli(args: list[str], field: str, folder: Path, monkeypatch: pytest.MonkeyPatch,
              capsys: pytest.CaptureFixture[str]) -> Run:
    monkeypatch.chdir(folder)
    before = _snapshot(folder)
    run = run_cli(args, monkeypatch, capsys)
    assert_refused(run, field)
    assert _snapshot(folder) == before, "an input changed or an output appeared"
    return run


@pytest.mark.parametrize(("text", "field"), [(t, f) for _, t, f in CASE_FILES],
                         ids=[i for i, _, _ in CASE_FILES])
@pytest.mark.parametrize("command", ["predict", "compare"])
def test_bad_case_file(command: str, text: str | bytes, field: str, tmp_path: Path,
                       monkeypatch: pytest.MonkeyPatch,
                       capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "case.toml"
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    check_cli([command, "case.toml"], field, tmp_path, monkeypatch, capsys)


def test_a_directory_as_case_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "cases").mkdir()
    run = check_cli(["predict", "cases"], "case file", tmp_path, monkeypatch, capsys)
    assert "is a directory" in run.err and "does not exist" not in run.err


# ------------------------------------------------------------------------------- flags
FLAGS: list[tuple[str, list[str], str]] = [
    ("unknown-option", ["predict", "case.toml", "--bogus"], "--bogus"),
    ("unknown-command", ["predicts", "case.toml"], "predicts"),
    ("missing-argument", ["predict"], "case_file"),
    ("missing-file", ["predict", "nope.toml"], "case file"),
    ("units-choice", ["predict", "case.toml", "--units", "imperial"], "--units"),
    ("compare-units", ["compare", "case.toml", "--units", "x"], "--units"),
    ("example-unknown", ["example", "c10"], "example"),
    ("example-o-without-toml", ["example", "c9", "-o", "x.toml"], "-o"),
    ("example-o-directory", ["example", "c9", "--toml", "-o", "sub"], "-o"),
    ("example-o-device", ["example", "c9", "--toml", "-o", "/dev/full"], "-o"),
    ("example-o-no-parent", ["example", "c9", "--toml", "-o", "no/such/x.toml"], "-o"),
    ("trial-zero", ["plot", "case.toml", "--trial", "0"], "--trial"),
    ("trial-tiny", ["plot", "case.toml", "--trial", "1e-300"], "--trial"),
    ("trial-nan", ["plot", "case.toml", "--trial", "nan"], "--trial"),
    ("trial-word", ["plot", "case.toml", "--trial", "soon"], "--trial"),
    ("plot-out-is-file", ["plot", "case.toml", "-o", "case.toml"], "--out"),
    ("vary-year", ["sweep", "case.toml", "--vary", "velocity=a:b:3"], "velocity"),
    ("vary-unknown", ["sweep", "case.toml", "--vary", "nope=1:2:3"], "nope"),
    ("vary-no-equals", ["sweep", "case.toml", "--vary", "velocity"], "--vary"),
    ("vary-count-word", ["sweep", "case.toml", "--vary", "velocity=1:2:x"], "velocity"),
    ("vary-power", ["sweep", "case.toml", "--vary", "velocity=9**9**9:2:3"], "velocity"),
    ("vary-wrong-unit", ["sweep", "case.toml", "--vary", "velocity=1kg:2kg:3"], "velocity"),
    ("samples-one", ["montecarlo", "case.toml", "-n", "1"], "--samples"),
    ("samples-word", ["montecarlo", "case.toml", "-n", "many"], "--samples"),
    ("samples-1e10", ["montecarlo", "case.toml", "-n", "10000000000"], "at most 2,000,000"),
    ("samples-float", ["montecarlo", "case.toml", "-n", "1e10"], "--samples"),
    ("sweep-count-huge", ["sweep", "case.toml", "--vary", "velocity=40:50:10000000000"],
     "at most 1,000,000"),
    ("name-too-long-predict", ["predict", "x" * 300 + ".toml"], "255 bytes"),
    ("name-too-long-output", ["example", "c9", "--toml", "-o", "x" * 300 + ".toml"],
     "255 bytes"),
    ("name-too-long-report", ["report", "case.toml", "-o", "x" * 300 + ".html"], "255 bytes"),
    ("name-too-long-batch", ["batch", "x" * 300 + ".csv", "-o", "out.csv"], "255 bytes"),
    ("name-too-long-histories", ["predict", "case.toml", "--histories", "x" * 300 + ".csv"],
     "255 bytes"),
    ("name-too-long-plot", ["validate", "--plot", "x" * 300], "255 bytes"),
    ("name-too-long-reconstruct", ["reconstruct", "x" * 300 + ".csv", "--case", "case.toml"],
     "255 bytes"),
    ("name-too-long-montecarlo", ["montecarlo", "y" * 300 + ".toml"], "255 bytes"),
    ("seed-negative", ["montecarlo", "case.toml", "--seed", "-1"], "--seed"),
    ("montecarlo-no-table", ["montecarlo", "case.toml", "-n", "10", "--seed", "1"],
     "uncertainty"),
    ("method-unknown", ["batch", "cases.csv", "-o", "out.csv", "--method", "nope"], "nope"),
    ("workers-zero", ["batch", "cases.csv", "-o", "out.csv", "--workers", "0"], "--workers"),
    ("chunk-zero", ["batch", "cases.csv", "-o", "out.csv", "--chunk-size", "0"],
     "--chunk-size"),
    ("batch-no-output", ["batch", "cases.csv"], "--output"),
]


@pytest.mark.parametrize(("args", "field"), [(a, f) for _, a, f in FLAGS],
                         ids=[i for i, _, _ in FLAGS])
def test_bad_flag(args: list[str], field: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                  capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "case.toml").write_text(C9, encoding="utf-8")
    (tmp_path / "sub").mkdir()
    (tmp_path / "cases.csv").write_text(_CSV_GOOD, encoding="utf-8")
    check_cli(args, field, tmp_path, monkeypatch, capsys)


# ------------------------------------------------------------------------------- tables
_CSV_HEAD = ("nominal_diameter_m,suspension_line_length_m,drag_area_m2,effective_porosity,"
             "mass_kg,velocity_m_s,density_ratio")
_CSV_GOOD = f"{_CSV_HEAD}\n8.5344,8.5344,54.4412,0.046,90.72,80.772,0.533\n"

# (id, cases file name, its content (None: a directory), extra args, field, xfail reason)
TABLES: list[tuple[str, str, str | bytes | None, list[str], str, str | None]] = [
    ("unknown-column", "cases.csv", _CSV_GOOD.replace("mass_kg", "mass_kgs"), [], "mass_kgs",
     None),
    ("binary-csv", "cases.csv", b"\x00\x01\x02" * 100, [], "cases file", None),
    ("latin-1-csv", "cases.csv", (_CSV_HEAD + ",name\n8.5,8.5,54,0.05,90,80,0.5,caf\u00e9\n")
     .encode("latin-1"), [], "cases file", None),
    ("directory-as-cases", "cases.csv", None, [], "is a directory", None),
    ("wrong-suffix", "cases.txt", _CSV_GOOD, [], "cases file", None),
    ("output-is-input", "cases.csv", _CSV_GOOD, ["-o", "cases.csv"], "cases.csv", None),
    ("output-is-a-directory", "cases.csv", _CSV_GOOD, ["-o", "sub"], "sub", None),
    ("output-under-a-file", "cases.csv", _CSV_GOOD, ["-o", "cases.csv/out.csv"], "out.csv",
     None),
    ("output-suffix", "cases.csv", _CSV_GOOD, ["-o", "out.xlsx"], "-o", None),
    ("empty-file", "cases.csv", "", [], "cases file", None),
]


@pytest.mark.parametrize(("name", "content", "extra", "field", "reason"),
                         [pytest.param(n, c, e, f, r, marks=[pytest.mark.xfail(
                             strict=False, reason=r)] if r else [])
                          for _, n, c, e, f, r in TABLES],
                         ids=[t[0] for t in TABLES])
def test_bad_table(name: str, content: str | bytes | None, extra: list[str], field: str,
                   reason: str | None, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                   capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "sub").mkdir()
    path = tmp_path / name
    if content is None:
        path.mkdir()
    elif isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    args = ["batch", name, *(extra or ["-o", "out.csv"])]
    check_cli(args, field, tmp_path, monkeypatch, capsys)


# ------------------------------------------------------------------------------- Python
def _case() -> Any:
    return example_case("c9")


def _predict(*args: Any, **kwargs: Any) -> Any:
    from parafill.pipeline import predict

    return predict(*args, **kwargs)


def _read_case(arg: Any) -> Any:
    from parafill.io import read_case

    return read_case(arg)


def _from_dict(arg: Any) -> Any:
    from parafill.io import case_from_dict

    return case_from_dict(arg)


def _inputs(name: str, *args: Any, **kwargs: Any) -> Any:
    import parafill.inputs as inputs

    return getattr(inputs, name)(*args, **kwargs)


def _to_si(value: Any, path: str = "canopy.nominal_diameter") -> Any:
    from parafill.io.fields import FIELDS
    from parafill.io.units import to_si

    return to_si(FIELDS[path], value)


def _settings(**kwargs: Any) -> Any:
    from parafill.solve.mass_balance import MassBalanceSettings

    return MassBalanceSettings(**kwargs)


def _vary(*args: Any) -> Any:
    from parafill.many.sweep import vary

    return vary(*args)


def _public(module: str, name: str, *args: Any) -> Any:
    import importlib

    return getattr(importlib.import_module(module), name)(*args)


# (id, call, field named, xfail reason)
PYTHON: list[tuple[str, Callable[[], Any], str, str | None]] = [
    ("read_case-int", lambda: _read_case(5), "case file", None),
    ("read_case-none", lambda: _read_case(None), "case file", None),
    ("read_case-bytes", lambda: _read_case(b"case.toml"), "case file", None),
    ("case_from_dict-int", lambda: _from_dict(5), "case", None),
    ("case_from_dict-list", lambda: _from_dict([1]), "case", None),
    ("Case-positional", lambda: _inputs("Case", "x"), "Case", None),
    ("Case-empty", lambda: _inputs("Case"), "canopy", None),
    ("Canopy-positional", lambda: _inputs("Canopy", 8.5), "Canopy", None),
    ("with_changes-section", lambda: _case().with_changes(**{"nope.mass": 1}), "nope.mass",
     None),
    ("with_changes-key", lambda: _case().with_changes(**{"payload.mas": 1}), "payload.mas",
     None),
    ("with_changes-deep", lambda: _case().with_changes(**{"payload.mass.kg": 1}),
     "payload.mass.kg", None),
    ("Payload-bool", lambda: _inputs("Payload", mass=True), "payload.mass", None),
    ("Payload-text", lambda: _inputs("Payload", mass="90_72"), "payload.mass", None),
    ("Payload-date", lambda: _inputs("Payload", mass=datetime.date(2020, 1, 1)),
     "payload.mass", None),
    ("Payload-huge-int", lambda: _inputs("Payload", mass=10**400), "payload.mass", None),
    ("ModelOptions-1e30", lambda: _inputs("ModelOptions", pflanz_fill_time=1e30),
     "model.pflanz_fill_time", None),
    ("ModelOptions-5e-324", lambda: _inputs("ModelOptions", pflanz_fill_time=5e-324),
     "model.pflanz_fill_time", None),
    ("Canopy-both-drag", lambda: _inputs("Canopy", nominal_diameter=2.0, drag_area=1.0,
                                         drag_coefficient=0.8), "canopy.drag_coefficient",
     None),
    ("to_si-tower", lambda: _to_si("9**9**9 m"), "canopy.nominal_diameter", None),
    ("to_si-long", lambda: _to_si("1" * 10000 + " m"), "canopy.nominal_diameter", None),
    ("predict-none", lambda: _predict(None), "case", None),
    ("predict-unknown-method", lambda: _predict(_case(), methods=["nope"]), "nope", None),
    ("predict-method-string", lambda: _predict(_case(), methods="mass_balance"), "methods",
     None),
    ("predict-no-methods", lambda: _predict(_case(), methods=[]), "methods", None),
    ("settings-rtol-nan", lambda: _settings(rtol=math.nan), "MassBalanceSettings.rtol", None),
    ("settings-rtol-10", lambda: _settings(rtol=10.0), "MassBalanceSettings.rtol", None),
    ("settings-atol-nan", lambda: _settings(atol_scale=math.nan),
     "MassBalanceSettings.atol_scale", None),
    ("settings-rtol-text", lambda: _settings(rtol="1e-8"), "MassBalanceSettings.rtol", None),
    ("settings-method", lambda: _settings(method="Euler"), "MassBalanceSettings.method", None),
    ("settings-points", lambda: _settings(history_points=1),
     "MassBalanceSettings.history_points", None),
    ("vary-nan", lambda: _vary("velocity", math.nan, 10, 3), "--vary velocity start", None),
    ("vary-inf-stop", lambda: _vary("velocity", 1, math.inf, 3), "--vary velocity stop", None),
    ("vary-text", lambda: _vary("velocity", "10", 20, 3), "--vary velocity start", None),
    ("read_ork-int", lambda: _public("parafill.interop.openrocket", "read_ork", 5), "file",
     None),
    ("analyse_ork-none", lambda: _public("parafill.interop.openrocket", "analyse_ork", None),
     "file", None),
    ("build_case-none", lambda: _public("parafill.interop.openrocket", "build_case", None),
     "state", None),
    ("read_record-int", lambda: _public("parafill.records", "read_record", 5), "record", None),
    ("read_tests-int", lambda: _public("parafill.calibrate.multi", "read_tests", 5),
     "tests file", None),
    ("reconstruct-none", lambda: _public("parafill.calibrate", "reconstruct", None, None),
     "record", None),
    ("run_montecarlo-none", lambda: _public("parafill.many.montecarlo", "run_montecarlo", None,
                                            10), "case", None),
    ("render_report-none", lambda: _public("parafill.report", "render_report", [None]),
     "sections", None),
    ("render_report-int", lambda: _public("parafill.report", "render_report", 5), "sections",
     None),
    ("write_histories-none", lambda: _public("parafill.report", "write_histories", None,
                                             "h.csv"), "pred", None),
    ("check_unit-tower", lambda: _public("parafill.io.units", "check_unit", "9**9**9 N", "u"),
     "u", None),
]


@pytest.mark.parametrize(("call", "field"),
                         [pytest.param(c, f, marks=[pytest.mark.xfail(strict=False, reason=r)]
                                       if r else []) for _, c, f, r in PYTHON],
                         ids=[p[0] for p in PYTHON])
def test_bad_python_call(call: Callable[[], Any], field: str) -> None:
    with pytest.raises(InputError) as info:
        call()
    assert field in str(info.value)


def test_the_corpus_is_at_least_a_hundred_inputs() -> None:
    total = 2 * len(CASE_FILES) + 1 + len(FLAGS) + len(TABLES) + len(PYTHON)
    assert total >= 100, total
