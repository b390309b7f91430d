"""Knacke's fill-constant method and Pflanz's closed-form X1.

Sources: Knacke, Parachute Recovery Systems Design Manual, NWC TP 6575 (1991):
t_f = n D0/v (printed p. 5-43), Table 5-6 fill constants and the 150-500 ft/s range
(p. 5-44), the low-speed form t_f = 4.0 D0/v^0.85 in ft and ft/s for solid flat
circular canopies (p. 5-44), and the Pflanz method with its X1(A, j) chart (Fig 5-51,
p. 5-59). X1 is checked against an independent numerical solution of the same motion.
"""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

import parafill
import parafill.examples  # parafill.examples.example_text below: loaded here, not by chance
from parafill.io.case_file import case_from_dict
from parafill.models import knacke as kn
from parafill.models import pflanz as pf
from parafill.pipeline import predict
from parafill.solve.handbook import run_knacke, run_pflanz
from parafill.solve.mass_balance import solve_mass_balance

FT = 0.3048


def _case(**changes: object) -> parafill.Case:
    """The seed paper's C-9 with canopy.type and other top-level section changes."""
    data = tomllib.loads(parafill.examples.example_text("c9"))
    for path, value in changes.items():
        section, key = path.split("__")
        data.setdefault(section, {})[key] = value
    return case_from_dict(data)


# --- Knacke -----------------------------------------------------------------------------

def test_fill_constant_is_the_infinite_mass_fill_distance_in_diameters() -> None:
    case = _case(canopy__type="flat-circular")
    res = run_knacke(case)
    assert res is not None and res.fill_time_form == "linear"
    d0, v = case.canopy.nominal_diameter, case.deployment.velocity
    assert res.fill_time_s == pytest.approx(8.0 * d0 / v, rel=1e-12)
    assert res.fill_distance_m == pytest.approx(8.0 * d0, rel=1e-12)
    q = 0.5 * case.deployment.density * v**2
    assert res.peak_force_N == pytest.approx(1.7 * q * case.canopy.drag_area, rel=1e-12)
    assert res.opening_shock_factor == 1.7
    # 80.8 m/s is inside 45.7-152.4 m/s; the one warning is that A = 0.075 is far from
    # infinite mass (Pflanz's X1 = 0.10)
    assert len(res.warnings) == 1 and "infinite mass assumed" in res.warnings[0]


def test_no_infinite_mass_warning_for_a_heavy_payload() -> None:
    case = _case(canopy__type="flat-circular", payload__mass=1e5)
    res = run_knacke(case)  # A = 82.5
    # 1e5 kg under the C-9 descends at v_t = sqrt(2 m g/(rho C_D S)) = 235 m/s, above
    # v_L = 80.8 m/s: that is the one warning left
    assert case.canopy.drag_area is not None
    v_t = (2 * 1e5 * 9.80665 / (case.deployment.density * case.canopy.drag_area)) ** 0.5
    assert res is not None and len(res.warnings) == 1
    assert f"below the steady descent rate v_t = {v_t:.4g} m/s" in res.warnings[0]


@settings(max_examples=40, deadline=None)
@given(n=st.floats(1, 30), d0_ft=st.floats(1, 150), v_fts=st.floats(50, 1500))
def test_linear_form_is_unit_free(n: float, d0_ft: float, v_fts: float) -> None:
    # n is a pure number: the same t_f in ft and ft/s as in m and m/s.
    assert kn.fill_time_fill_constant(n, d0_ft * FT, v_fts * FT) == pytest.approx(
        n * d0_ft / v_fts, rel=1e-12)


def test_low_speed_form_in_si_equals_the_printed_ft_form() -> None:
    # Knacke p. 5-44: t_f = 4.0 D0/v^0.85 with D0 [ft], v [ft/s]; 28 ft at 100 ft/s.
    printed = 4.0 * 28.0 / 100.0**0.85
    assert kn.fill_time_low_speed_solid(4.0, 28 * FT, 100 * FT) == pytest.approx(printed, 1e-12)
    # A naive SI evaluation (metres and m/s in the printed formula) is wrong by 0.3048^-0.15.
    naive = 4.0 * (28 * FT) / (100 * FT) ** 0.85
    assert printed / naive == pytest.approx(FT**-0.15, rel=1e-12)


def test_low_speed_and_linear_forms_meet_near_150_ft_s() -> None:
    # With Knacke's constants (n = 8 linear, 4.0 low-speed, flat circular) the two forms
    # agree within 10 % at the 150 ft/s boundary (6.0 %); a constant of 2.5 would be 34 % off.
    d0 = 28 * FT
    linear = kn.fill_time_fill_constant(8.0, d0, 150 * FT)
    low = kn.fill_time_low_speed_solid(4.0, d0, 150 * FT)
    assert abs(low / linear - 1) < 0.10


@pytest.mark.parametrize(("v", "warns"), [(30.0, True), (45.0, True), (46.0, False),
                                          (152.0, False), (153.0, True)])
def test_linear_form_range_warning(v: float, warns: bool) -> None:
    assert (kn.linear_form_range_warning(v) is not None) is warns


def test_low_speed_form_is_used_below_the_range_for_the_catalogue_flat_circular() -> None:
    res = run_knacke(_case(canopy__type="flat-circular", deployment__velocity=30.0))
    assert res is not None and res.fill_time_form == "low-speed"
    assert res.fill_time_s == pytest.approx(
        4.0 * (8.5344 / FT) / (30.0 / FT) ** 0.85, rel=1e-12)
    assert any("low-speed" in w for w in res.warnings)


def test_a_user_fill_constant_below_the_range_keeps_the_linear_form_and_warns() -> None:
    res = run_knacke(_case(canopy__fill_constant=8.0, deployment__velocity=30.0))
    assert res is not None and res.fill_time_form == "linear"
    assert res.fill_time_s == pytest.approx(8.0 * 8.5344 / 30.0)
    assert any("outside" in w for w in res.warnings)
    assert res.peak_force_N is None  # no C_x without a type or a given value
    assert "peak_force_N" not in res.to_dict()  # no null in the JSON


def test_seed_case_files_run_without_the_handbook_methods() -> None:
    pred = predict(parafill.example_case("c9"))  # no type, no fill constant
    assert "knacke" not in pred.results and "pflanz" not in pred.results
    assert "knacke" not in pred.failed and "pflanz" not in pred.failed
    assert "knacke" in pred.not_applicable and "pflanz" in pred.not_applicable
    assert "mass_balance" in pred.results


# --- Pflanz closed form -------------------------------------------------------------------

def _x1_numerical(a: float, j: float) -> float:
    """X1 by integrating m dv/dt = -(rho/2) C_D S tau^j v^2 (v_L = 1, t_f = 1, no gravity)."""
    sol = solve_ivp(lambda t, v: [-(t**j) * v[0] ** 2 / a], (0.0, 1.0), [1.0],
                    dense_output=True, rtol=1e-11, atol=1e-13)
    def minus_force(t: float) -> float:
        return -(t**j) * float(sol.sol(t)[0]) ** 2
    grid = np.linspace(0.0, 1.0, 2001)
    k = int(np.argmin([minus_force(t) for t in grid]))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    best = minimize_scalar(minus_force, bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-12})
    return max(-best.fun, -minus_force(1.0))


@settings(max_examples=30, deadline=None)
@given(log_a=st.floats(-3, 3), j=st.floats(0.5, 3.0))
def test_x1_closed_form_equals_the_numerical_maximum(log_a: float, j: float) -> None:
    a = 10.0**log_a
    assert pf.reduction_factor_x1(a, j) == pytest.approx(_x1_numerical(a, j), rel=2e-6)


@settings(max_examples=40, deadline=None)
@given(log_a=st.floats(-3, 4), j=st.floats(0.5, 3.0), factor=st.floats(1.01, 10))
def test_x1_is_a_fraction_that_grows_with_a(log_a: float, j: float, factor: float) -> None:
    a = 10.0**log_a
    x1 = pf.reduction_factor_x1(a, j)
    assert 0.0 < x1 <= 1.0
    assert pf.reduction_factor_x1(a * factor, j) > x1


@pytest.mark.parametrize("a", [0.01, 0.1, 1.0, 1.49])
def test_x1_slotted_small_a_asymptote(a: float) -> None:
    # j = 1: tau* = sqrt(2A/3) < 1 for A < 1.5, and X1 = (3/4)^2 tau* = (9/16) sqrt(2A/3).
    assert pf.reduction_factor_x1(a, 1.0) == pytest.approx(9 / 16 * math.sqrt(2 * a / 3), 1e-12)


def test_x1_is_continuous_where_the_peak_reaches_full_inflation() -> None:
    j = 2.0
    a_star = (j + 2) / (j * (j + 1))  # tau* = 1 exactly
    assert pf.reduction_factor_x1(a_star * (1 - 1e-9), j) == pytest.approx(
        pf.reduction_factor_x1(a_star * (1 + 1e-9), j), rel=1e-7)


@pytest.mark.parametrize("j", [0.5, 1.0, 2.0])
def test_heavy_payload_limit_x1_to_one(j: float) -> None:
    # A -> infinity: X1 = 1/(1 + 1/(A (j+1)))^2 -> 1, so F -> C_x q (C_D S).
    for a, tol in ((1e3, 2.1e-3), (1e6, 2.1e-6), (1e12, 1e-11)):
        assert 1.0 - pf.reduction_factor_x1(a, j) <= tol
    q, cds, cx = 2000.0, 50.0, 1.7
    x1 = pf.reduction_factor_x1(1e12, j)
    assert pf.opening_force(cds, q, cx, x1) == pytest.approx(cx * q * cds, rel=1e-11)


def test_heavy_payload_runner_approaches_the_knacke_force() -> None:
    case = _case(canopy__type="flat-circular", payload__mass=1e6)  # A = 825
    res, knacke = run_pflanz(case), run_knacke(case)
    assert res is not None and knacke is not None and knacke.peak_force_N is not None
    assert res.ballistic_parameter > 800
    assert res.peak_force_N / knacke.peak_force_N == pytest.approx(
        1 / (1 + 1 / (3 * res.ballistic_parameter)) ** 2, rel=1e-12)
    assert res.peak_force_N / knacke.peak_force_N > 0.999
    assert res.peak_force_time_s == pytest.approx(res.fill_time_s)
    # the infinite-mass limit of Pflanz's peak time is Knacke's: the end of the fill
    assert knacke.to_dict()["peak_force_time_s"] == knacke.fill_time_s
    assert res.peak_force_time_s == pytest.approx(knacke.fill_time_s)


def test_pflanz_runner_on_the_c9() -> None:
    case = _case(canopy__type="flat-circular")
    res = run_pflanz(case)
    assert res is not None and res.fill_time_source == "knacke"
    c, d = case.canopy, case.deployment
    q = 0.5 * d.density * d.velocity**2
    a = 2 * case.payload.mass / (c.drag_area * d.density * d.velocity * res.fill_time_s)
    assert res.ballistic_parameter == pytest.approx(a, rel=1e-12)
    assert res.opening_shock_factor == pytest.approx(res.peak_force_N / (q * c.drag_area))
    assert res.peak_force_time_s == pytest.approx((6 * a / 4) ** (1 / 3) * res.fill_time_s)
    assert float(np.max(res.force_N)) == pytest.approx(res.peak_force_N, rel=1e-3)
    assert res.velocity_m_s[0] == d.velocity
    # the fill distance is the area under the closed-form v(t)
    assert res.fill_distance_m == pytest.approx(np.trapezoid(res.velocity_m_s, res.time_s),
                                                rel=1e-4)
    assert any("gravity" in w for w in res.warnings)  # g t_f / v_L = 0.10 here


def test_pflanz_with_the_seed_model_and_a_given_fill_time() -> None:
    seed = _case(canopy__type="flat-circular", model__pflanz_fill_time="mass_balance")
    res = run_pflanz(seed)
    assert res is not None and res.fill_time_source == "mass_balance"
    assert res.fill_time_s == pytest.approx(solve_mass_balance(seed).fill_time_s, rel=1e-12)
    given_t = run_pflanz(_case(canopy__type="flat-circular", model__pflanz_fill_time=0.5))
    assert given_t is not None and given_t.fill_time_source == "given"
    assert given_t.fill_time_s == 0.5


def test_pflanz_needs_its_inputs() -> None:
    assert run_pflanz(parafill.example_case("c9")) is None
    # conical: C_x and j in the catalogue, but no published fill constant for Knacke's t_f
    assert run_pflanz(_case(canopy__type="conical")) is None
    assert run_pflanz(_case(canopy__type="conical", model__pflanz_fill_time=0.6)) is not None
