"""parafill.many.sensitivity: Sobol' indices checked on functions whose indices are known
exactly, then on parafill's own outputs where a closed form fixes them, and the CLI."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from cli_run import run_cli

from parafill.errors import InputError
from parafill.io import read_case
from parafill.many.sensitivity import (
    DESIGN_HEIGHT,
    LARGEST_PEAK,
    check_base,
    run_sensitivity,
    sobol_of_function,
)

PI = math.pi


def ishigami(x: np.ndarray, a: float = 7.0, b: float = 0.1) -> np.ndarray:
    """Ishigami and Homma (1990): sin x1 + a sin^2 x2 + b x3^4 sin x1, x_i ~ U(-pi, pi)."""
    return np.sin(x[:, 0]) + a * np.sin(x[:, 1]) ** 2 + b * x[:, 2] ** 4 * np.sin(x[:, 0])


def ishigami_exact(a: float = 7.0, b: float = 0.1) -> dict[str, tuple[float, float]]:
    """The exact (S1, ST) of each input (Sobol' and Levitan 1999; Saltelli et al. 2008,
    'Global Sensitivity Analysis: The Primer', Wiley): the partial variances
    V1 = (1 + b pi^4/5)^2 / 2, V2 = a^2/8, V3 = 0, V13 = 8 b^2 pi^8 / 225, and
    V = V1 + V2 + V13; ST1 = (V1 + V13)/V, ST2 = V2/V, ST3 = V13/V."""
    v1 = 0.5 * (1 + b * PI**4 / 5) ** 2
    v2 = a**2 / 8
    v13 = 8 * b**2 * PI**8 / 225
    v = v1 + v2 + v13
    return {"x1": (v1 / v, (v1 + v13) / v), "x2": (v2 / v, v2 / v), "x3": (0.0, v13 / v)}


def test_ishigami_indices_match_the_exact_ones():
    """N = 8192 (40960 evaluations): the estimates' bootstrap half-widths are 0.01-0.03,
    so 0.03 is within about two of them; the exact values are S1 = 0.3139, 0.4424, 0
    and ST = 0.5576, 0.4424, 0.2437 (the Primer's table)."""
    exact = ishigami_exact()
    assert exact["x1"][0] == pytest.approx(0.3139, abs=1e-4)
    assert exact["x3"][1] == pytest.approx(0.2437, abs=1e-4)
    uniform = ("uniform", {"low": -PI, "high": PI})
    got = sobol_of_function(ishigami, {"x1": uniform, "x2": uniform, "x3": uniform},
                            8192, seed=1)
    for name, (s1, st) in exact.items():
        assert got[name]["S1"] == pytest.approx(s1, abs=0.03), name
        assert got[name]["ST"] == pytest.approx(st, abs=0.03), name
        assert got[name]["ST_conf"] < 0.05
    # x3 acts only with x1: no first-order share, a quarter of the variance in total
    assert got["x3"]["ST"] - got["x3"]["S1"] > 0.2


def test_additive_function_shares_out_the_variances_of_each_distribution():
    """Y = 2 X1 + X2 + 3 X3 (additive, so S1 = ST = a_i^2 V_i / sum): the normal,
    lognormal and triangular inverse CDFs must give the closed-form variances
    V(normal) = std^2, V(lognormal) = m^2 e^{s^2} (e^{s^2} - 1),
    V(triangular) = (a^2 + b^2 + c^2 - ab - ac - bc) / 18."""
    m, s = 2.0, 0.3
    lo, mode, hi = 0.0, 1.0, 4.0
    variances = {"n": 2.0**2 * 0.5**2,
                 "l": m**2 * math.exp(s**2) * (math.exp(s**2) - 1),
                 "t": 3.0**2 * (lo**2 + mode**2 + hi**2 - lo * mode - lo * hi - mode * hi) / 18}
    total = sum(variances.values())
    got = sobol_of_function(
        lambda x: 2 * x[:, 0] + x[:, 1] + 3 * x[:, 2],
        {"n": ("normal", {"mean": 1.0, "std": 0.5}),
         "l": ("lognormal", {"median": m, "sigma": s}),
         "t": ("triangular", {"low": lo, "mode": mode, "high": hi})}, 4096, seed=7)
    for name, var in variances.items():
        assert got[name]["S1"] == pytest.approx(var / total, abs=0.03), name
        assert got[name]["ST"] == pytest.approx(var / total, abs=0.03), name


@pytest.mark.parametrize("base", [0, 1, 3, 100, 1000, True, 2.0, 2**21])
def test_base_samples_must_be_a_power_of_two(base):
    with pytest.raises(InputError, match="power of 2"):
        check_base(base)


CASE = """name = "C-9 sensitivity"
[canopy]
nominal_diameter = 8.5344
suspension_line_length = 8.5344
drag_area = 54.4412
effective_porosity = 0.046
full_volume = 42.0222
fill_constant = 8.0
opening_force_coefficient = 1.8
[payload]
mass = 90.72
[deployment]
velocity = 80.772
altitude = 6096
[uncertainty]
velocity = { distribution = "uniform", low = 70.0, high = 90.0 }
mass = { distribution = "normal", mean = 90.72, std = 5.0 }
"""


@pytest.fixture
def case_file(tmp_path: Path) -> Path:
    path = tmp_path / "case.toml"
    path.write_text(CASE, encoding="utf-8")
    return path


def test_outputs_that_ignore_an_input_give_it_no_share(case_file):
    """Knacke's t_f = n D0 / v_L and F = C_x q_L (C_D S) do not depend on the mass, so
    every A_B^(mass) case repeats its A case exactly: ST(mass) = 0 to rounding and the
    velocity takes all the variance; the seed model's t_f depends on both."""
    result = run_sensitivity(read_case(case_file), 64, seed=3,
                             methods=["mass_balance", "knacke", "drag_area_growth"])
    assert result.runs == 64 * 4 and result.failed == 0
    knacke = result.indices["knacke.fill_time_s"]
    assert abs(knacke["payload.mass"]["ST"]) < 1e-12
    assert knacke["deployment.velocity"]["ST"] == pytest.approx(1.0, abs=0.3)
    seed_model = result.indices["mass_balance.fill_time_s"]
    assert seed_model["payload.mass"]["ST"] > 0.05
    assert "drag_area_growth.altitude_loss_m" in result.indices
    assert set(result.peak_force_methods) == {"mass_balance", "knacke", "drag_area_growth"}
    # the largest peak here is Knacke's (C_x = 1.8 on the full drag area), mass-free
    assert abs(result.indices[LARGEST_PEAK]["payload.mass"]["ST"]) < 1e-12
    again = run_sensitivity(read_case(case_file), 64, seed=3,
                            methods=["mass_balance", "knacke", "drag_area_growth"])
    assert again.to_dict() == result.to_dict()


def test_an_output_with_failed_cases_is_not_analysed(case_file):
    """A porosity dispersion reaching below 0 puts some cases out of range (every
    method fails on them): the outputs are named in not_analysed, with no indices from
    an incomplete design."""
    text = CASE + ('effective_porosity = { distribution = "normal", mean = 0.046, '
                   'std = 0.03 }\n')
    case_file.write_text(text, encoding="utf-8")
    result = run_sensitivity(read_case(case_file), 32, seed=1, methods=["mass_balance",
                                                                        "knacke"])
    assert result.out_of_range["canopy.effective_porosity"] > 0
    assert "mass_balance.fill_time_s" in result.not_analysed
    assert "Sobol' estimators need every case" in result.not_analysed["mass_balance.fill_time_s"]
    assert "knacke.fill_time_s" in result.not_analysed and not result.indices


def test_cli_sensitivity_json_table_and_plot(case_file, tmp_path, capsys, monkeypatch):
    code, out, err = run_cli(["montecarlo", str(case_file), "--sensitivity", "-n", "32",
                              "--seed", "5", "--json", "-m", "knacke", "-m", "mass_balance",
                              "--plot", str(tmp_path / "fig")], capsys, monkeypatch)
    assert code == 0, err
    data = json.loads(out)
    assert data["base_samples"] == 32 and data["runs"] == 128
    assert data["inputs"] == ["deployment.velocity", "payload.mass"]
    idx = data["sobol"]["knacke.fill_time_s"]["deployment.velocity"]
    assert set(idx) == {"S1", "S1_conf", "ST", "ST_conf"}
    assert sorted(data["design_load_methods"]) == ["knacke", "mass_balance"]
    pngs = sorted(p.name for p in (tmp_path / "fig").iterdir())
    assert "sobol_design_load_N.png" in pngs and "sobol_knacke_fill_time_s.png" in pngs
    code, out, err = run_cli(["montecarlo", str(case_file), "--sensitivity", "-n", "32",
                              "--seed", "5", "-m", "knacke"], capsys, monkeypatch)
    assert code == 0 and "knacke.fill_time_s" in out and "ST" in out


def test_cli_refuses_a_base_that_is_not_a_power_of_two(case_file, capsys, monkeypatch):
    code, out, err = run_cli(["montecarlo", str(case_file), "--sensitivity", "-n", "100"],
                             capsys, monkeypatch)
    assert code == 2 and "power of 2" in err and len(err.strip().splitlines()) == 1


def test_cli_with_no_analysable_output_exits_2(case_file, capsys, monkeypatch):
    case_file.write_text(CASE + ('effective_porosity = { distribution = "normal", '
                                 'mean = 0.046, std = 0.03 }\n'), encoding="utf-8")
    code, out, err = run_cli(["montecarlo", str(case_file), "--sensitivity", "-n", "16",
                              "--seed", "1", "-m", "knacke"], capsys, monkeypatch)
    assert code == 2 and "no output could be analysed" in err


def test_every_method_height_lost_reaches_the_indices(tmp_path):
    """With a ground, every method that gives a height has ``altitude_loss_m`` indices
    (the straight-path methods by the array descent, drag-area growth by its own
    trajectory), and the design-load height is, case by case, the height of the method
    the rule picked. The height lost by Knacke is n D0 plus the fall from v_L to the
    5 % band, which depends on the mass: ST(mass) > 0."""
    path = tmp_path / "ground.toml"
    path.write_text(CASE.replace("altitude = 6096", "altitude = 6096\nground_altitude = 4000"),
                    encoding="utf-8")
    methods = ["mass_balance", "knacke", "pflanz", "drag_area_growth"]
    case = read_case(path)
    case = case.model_copy(update={"canopy": case.canopy.model_copy(
        update={"growth_exponent": 2.0})})
    result = run_sensitivity(case, 16, seed=2, methods=methods)
    for m in methods:
        assert f"{m}.altitude_loss_m" in result.indices, (m, result.not_analysed)
    assert DESIGN_HEIGHT in result.indices
    table = result.table
    for i in range(len(table)):
        chosen = table["design_load.method"].iloc[i]
        assert table["design_load.altitude_loss_m"].iloc[i] == \
            table[f"{chosen}.altitude_loss_m"].iloc[i]
    assert result.indices["knacke.altitude_loss_m"]["payload.mass"]["ST"] > 0.05
    assert "drag_area_growth.time_to_ground_s" not in table.columns  # no landing pass
    assert (table["knacke.altitude_loss_m"] > 8.0 * 8.5344).all()
