"""Drag-area growth model (CPAS form) on a 2-D trajectory, with reefing.

Closed forms: with no gravity, no added mass and constant density the model must
reproduce Pflanz's reduction factor X1 (computed here from its formula, not taken
from parafill.models.pflanz); heavy payload -> C_k q C_D S; long runs end at
sqrt(2 m g/(rho C_D S)). Physical checks for the flight-path angle and reefing.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

from parafill.atmosphere import density
from parafill.catalogue import fill_case
from parafill.constants import G0, RHO0
from parafill.errors import InputError
from parafill.inputs import AddedMass, Canopy, Case, Deployment, ModelOptions, Payload, ReefingStage
from parafill.models.drag_area_growth import stage_drag_area
from parafill.pipeline import predict
from parafill.solve.trajectory import (
    TrajectoryProblem,
    TrajectorySettings,
    run_drag_area_growth,
    solve_trajectory,
)

NO_GRAVITY = TrajectorySettings(gravity=0.0)
D0, CDS, V_L, N_FILL, SIGMA = 8.5, 50.0, 80.0, 8.0, 0.8
RHO = SIGMA * RHO0


def make_case(mass: float = 100.0, j: float = 2.0, ck: float = 1.0, gamma: float = 90.0,
              added: AddedMass = "none", altitude: float | None = None,
              reefing: tuple[ReefingStage, ...] = (), n: float | None = N_FILL) -> Case:
    dep = (Deployment(velocity=V_L, altitude=altitude, flight_path_angle=gamma)
           if altitude is not None
           else Deployment(velocity=V_L, density_ratio=SIGMA, flight_path_angle=gamma))
    return Case(
        canopy=Canopy(nominal_diameter=D0, drag_area=CDS, fill_constant=n,
                      growth_exponent=j, overinflation=ck),
        payload=Payload(mass=mass), deployment=dep, model=ModelOptions(added_mass=added),
        reefing=reefing,
    )


def mass_for_ballistic_parameter(A: float) -> float:
    """m with A = 2 m / (C_D S rho v_L t_f), t_f = n D0 / v_L."""
    t_f = N_FILL * D0 / V_L
    return A * CDS * RHO * V_L * t_f / 2.0


def pflanz_x1(A: float, j: float) -> tuple[float, float]:
    """(X1, tau of the peak) from the closed form behind Knacke's Fig 5-51
    (NWC TP 6575, "Pflanz method")."""
    tau = (j * (j + 1.0) * A / (j + 2.0)) ** (1.0 / (j + 1.0))
    tau = min(tau, 1.0)
    return tau**j / (1.0 + tau ** (j + 1.0) / (A * (j + 1.0))) ** 2, tau


# ---------------------------------------------------------------- the drag-area curve


def test_stage_curve_shape() -> None:
    """Start value at 0, C_k times the stage value at t_f, linear ramp to it over t_k."""
    a0, a, tf, tk, ck = 5.0, 40.0, 0.5, 0.25, 1.2
    t = np.array([0.0, 0.25, 0.5, 0.625, 0.75, 2.0])
    got = stage_drag_area(t, a0, a, tf, 2.0, ck, tk)
    expect = [a0, a0 + (ck * a - a0) * 0.25, ck * a, ck * a - (ck - 1) * a * 0.5, a, a]
    np.testing.assert_allclose(got, expect, rtol=1e-14)


# ---------------------------------------------------------------- closed forms


@pytest.mark.parametrize("j", [1.0, 2.0, 6.0])
@pytest.mark.parametrize("A", [0.05, 0.3, 1.0, 3.0, 20.0])
def test_no_gravity_reproduces_pflanz_x1(j: float, A: float) -> None:
    """g = 0, C_k = 1, no added mass, constant rho: F_max/(q_L C_D S) = X1(A, j)."""
    res = solve_trajectory(make_case(mass_for_ballistic_parameter(A), j=j), NO_GRAVITY)
    x1, tau = pflanz_x1(A, j)
    t_f = N_FILL * D0 / V_L
    assert res.fill_time_s == pytest.approx(t_f, rel=1e-12)
    assert res.opening_shock_factor == pytest.approx(x1, rel=1e-6)
    assert res.peak_force_time_s == pytest.approx(tau * t_f, rel=1e-4)
    # the speed at full inflation, paper-free closed form: v/v_L = 1/(1 + 1/(A (j+1)))
    v_full = V_L / (1.0 + 1.0 / (A * (j + 1.0)))
    assert res.velocity_at_full_inflation_m_s == pytest.approx(v_full, rel=1e-8)


@pytest.mark.parametrize("ck", [1.1, 1.4])
def test_overinflation_no_gravity_is_pflanz_with_scaled_area(ck: float) -> None:
    """With C_k > 1 the curve rises to C_k C_D S at t_f, i.e. Pflanz's curve for the
    drag area C_k C_D S, whose ballistic parameter is A/C_k: F_max/(q C_D S) =
    C_k X1(A/C_k) (the force only falls after t_f: area and speed both drop)."""
    A, j = 0.8, 2.0
    res = solve_trajectory(make_case(mass_for_ballistic_parameter(A), j=j, ck=ck), NO_GRAVITY)
    assert res.opening_shock_factor == pytest.approx(ck * pflanz_x1(A / ck, j)[0], rel=1e-6)


@pytest.mark.parametrize("relax", [0.5, 1.0, 3.0])
def test_overinflation_relaxation_key_sets_the_ramp_down_time(relax: float) -> None:
    """canopy.overinflation_relaxation = t_k/t_f: halfway through the ramp, at
    t_f (1 + relax/2), the drag area is (C_k + 1)/2 C_D S; after t_f (1 + relax) it is
    C_D S. A heavy payload keeps the speed, so t_f = n D0 / v_L is known."""
    ck = 1.4
    base = make_case(mass=1e5, j=2.0, ck=ck)
    case = base.with_changes(**{"canopy.overinflation_relaxation": relax})
    res = solve_trajectory(case, NO_GRAVITY)
    t_f = res.stages[-1].fill_time_s
    mid = float(np.interp(t_f * (1 + relax / 2), res.time_s, res.drag_area_m2))
    assert mid == pytest.approx((ck + 1) / 2 * CDS, rel=1e-3)
    after = float(np.interp(t_f * (1 + relax) * 1.01, res.time_s, res.drag_area_m2))
    assert after == pytest.approx(CDS, rel=1e-9)
    assert ("overinflation_relaxation", "case") in res.sources
    assert not any("overinflation_relaxation" in w for w in res.warnings)


def test_missing_relaxation_with_overinflation_is_assumed_and_said() -> None:
    res = solve_trajectory(make_case(mass=1e5, j=2.0, ck=1.4), NO_GRAVITY)
    assert ("overinflation_relaxation", "assumed") in res.sources
    assert any("overinflation_relaxation" in w for w in res.warnings)


def test_negative_relaxation_is_an_input_error() -> None:
    with pytest.raises(InputError, match="overinflation_relaxation"):
        make_case(ck=1.4).with_changes(**{"canopy.overinflation_relaxation": -1.0})


def test_heavy_payload_peak_tends_to_ck_q_cds() -> None:
    """A -> infinity: the speed stays v_L, the peak is C_k q_L C_D S at t = t_f.
    (The problem object is used directly: a case caps the mass at 1e6 kg.)"""
    ck, j = 1.3, 2.0
    t_f = N_FILL * D0 / V_L
    base = TrajectoryProblem.from_case(make_case(j=j, ck=ck))
    assert base is not None
    factors = []
    for A in (10.0, 100.0, 1e6):
        problem = dataclasses.replace(base, mass=mass_for_ballistic_parameter(A))
        res = solve_trajectory(problem, NO_GRAVITY)
        factors.append(res.opening_shock_factor)
    assert factors[0] < factors[1] < factors[2] < ck
    assert factors[2] == pytest.approx(ck, rel=2e-6)
    assert res.peak_force_time_s == pytest.approx(t_f, rel=1e-6)


@settings(max_examples=15, deadline=None)
@given(j=hs.floats(0.5, 8.0), A=hs.floats(0.02, 50.0), ck=hs.floats(1.0, 2.0))
def test_no_gravity_peak_never_exceeds_ck_and_matches_closed_form(
        j: float, A: float, ck: float) -> None:
    res = solve_trajectory(make_case(mass_for_ballistic_parameter(A), j=j, ck=ck), NO_GRAVITY)
    assert res.opening_shock_factor <= ck * (1.0 + 1e-9)
    assert res.opening_shock_factor == pytest.approx(ck * pflanz_x1(A / ck, j)[0], rel=1e-6)


# ---------------------------------------------------------------- steady descent


@pytest.mark.parametrize("added", ["none", "linear", "full"])
def test_long_run_ends_at_steady_descent_rate(added: AddedMass) -> None:
    mass = 150.0
    res = solve_trajectory(make_case(mass, ck=1.2, added=added),
                           TrajectorySettings(steady_tolerance=1e-8))
    v_t = math.sqrt(2.0 * mass * G0 / (RHO * CDS))
    assert res.steady
    assert res.steady_descent_rate_m_s == pytest.approx(v_t, rel=1e-12)
    assert res.end_velocity_m_s == pytest.approx(v_t, rel=1e-7)
    assert res.altitude_m[0] == 0.0 and res.altitude_reference == "line stretch"
    assert res.end_altitude_m < -res.fill_distance_m  # fell at least the fill distance


def test_standard_atmosphere_descent() -> None:
    """With an altitude the density follows the US Std Atmosphere 1976 as the system
    falls; the reported rate uses the density at the end altitude."""
    mass, h0 = 150.0, 3000.0
    res = solve_trajectory(make_case(mass, altitude=h0))
    rho_end = density(res.end_altitude_m)
    assert res.altitude_reference == "geometric" and res.altitude_m[0] == h0
    assert res.steady_descent_rate_m_s == pytest.approx(
        math.sqrt(2.0 * mass * G0 / (rho_end * CDS)), rel=1e-7)  # spline vs ambiance
    assert res.end_velocity_m_s == pytest.approx(res.steady_descent_rate_m_s, rel=2e-3)
    # opening shock factor is referred to q at line stretch, rho(3000 m)
    q = 0.5 * density(h0) * V_L**2 * CDS
    assert res.opening_shock_factor == pytest.approx(res.peak_force_N / q, rel=1e-12)


# ---------------------------------------------------------------- flight-path angle


def test_horizontal_and_vertical_deployment() -> None:
    mass = 150.0
    down = solve_trajectory(make_case(mass, gamma=90.0))
    level = solve_trajectory(make_case(mass, gamma=0.0))
    # straight down stays straight down, with no horizontal travel
    np.testing.assert_allclose(down.flight_path_angle_deg, 90.0, atol=1e-12)
    assert np.max(np.abs(down.horizontal_distance_m)) < 1e-9
    # a level deployment turns monotonically toward the vertical, at g cos(gamma)/v
    gam = level.flight_path_angle_deg
    assert gam[0] == 0.0 and np.all(np.diff(gam) >= -1e-9)
    assert 89.9 < gam[-1] <= 90.0
    rate0 = math.radians(gam[1] - gam[0]) / (level.time_s[1] - level.time_s[0])
    assert rate0 == pytest.approx(G0 / V_L, rel=1e-3)
    assert level.horizontal_distance_m[-1] > 0.0
    # gravity adds speed along a vertical path only: a larger peak force, more drop
    assert level.peak_force_N < down.peak_force_N
    i_down = np.searchsorted(down.time_s, down.fill_time_s)
    i_level = np.searchsorted(level.time_s, level.fill_time_s)
    assert -level.altitude_m[i_level] < -down.altitude_m[i_down]
    # both end in the same steady descent
    assert level.end_velocity_m_s == pytest.approx(down.end_velocity_m_s, rel=2e-3)


# ---------------------------------------------------------------- reefing


def reefed_case(mass: float = 800.0) -> Case:
    return make_case(mass, ck=1.15, added="linear", reefing=(
        ReefingStage(ratio=0.08, fill_constant=4.0, disreef_time=3.0),
        ReefingStage(drag_area=0.3 * CDS, fill_constant=5.0, disreef_time=6.0),
    ))


def test_reefing_stages_reported_and_disreef_times_honoured() -> None:
    case = reefed_case()
    res = solve_trajectory(case)
    assert len(res.stages) == 3 and len(res.to_dict()["stages"]) == 3
    assert [s.start_time_s for s in res.stages] == [0.0, 3.0, 6.0]
    assert [s.disreef_time_s for s in res.stages] == [3.0, 6.0, None]
    areas = [0.08 * CDS, 0.3 * CDS, CDS]
    for st, area, n in zip(res.stages, areas, (4.0, 5.0, N_FILL), strict=True):
        assert st.drag_area_m2 == pytest.approx(area, rel=1e-12)
        diameter = D0 * math.sqrt(area / CDS)
        assert st.fill_time_s == pytest.approx(n * diameter / st.start_velocity_m_s, rel=1e-12)
        v_hist = np.interp(st.start_time_s, res.time_s, res.velocity_m_s)
        assert st.start_velocity_m_s == pytest.approx(v_hist, rel=1e-9)
        end = st.disreef_time_s if st.disreef_time_s is not None else res.end_time_s
        assert st.start_time_s <= st.peak_force_time_s <= end
        assert st.peak_force_N > 0.0
    # each reefed stage had settled at its drag area just before disreef
    for t_dis, area in ((3.0, areas[0]), (6.0, areas[1])):
        k = np.searchsorted(res.time_s, t_dis) - 1
        assert res.drag_area_m2[k] == pytest.approx(area, rel=1e-9)
    assert res.fill_time_s == pytest.approx(6.0 + res.stages[-1].fill_time_s, rel=1e-12)
    assert res.peak_force_N == max(s.peak_force_N for s in res.stages)
    # the point of reefing: a lower peak than the same canopy opened unreefed
    unreefed = solve_trajectory(case.with_changes(reefing=()))
    assert res.peak_force_N < 0.8 * unreefed.peak_force_N
    assert "stages" not in unreefed.to_dict()


def test_early_disreef_warns() -> None:
    case = make_case(800.0, reefing=(ReefingStage(ratio=0.1, fill_constant=4.0,
                                                   disreef_time=0.05),))
    res = solve_trajectory(case)
    assert any("before the stage has filled" in w for w in res.warnings)


def test_reefed_area_not_below_full_is_an_input_error() -> None:
    with pytest.raises(InputError, match=r"reefing\[0\].drag_area"):  # the Case refuses it
        solve_trajectory(make_case(reefing=(ReefingStage(drag_area=CDS * 1.5,
                                                         disreef_time=2.0),)))


def test_reefed_stage_without_fill_constant_uses_canopy_one_and_warns() -> None:
    case = make_case(800.0, reefing=(ReefingStage(ratio=0.2, disreef_time=3.0),))
    res = solve_trajectory(case)
    assert res.stages[0].fill_constant == N_FILL
    assert any("reefing[0] has no fill_constant" in w for w in res.warnings)


# ---------------------------------------------------------------- pipeline


def test_runner_skips_cases_without_fill_constant() -> None:
    """A seed-model case (no fill constant, no type) is left out, not an error."""
    from parafill.examples import example_case

    c9 = example_case("c9")
    assert run_drag_area_growth(c9) is None
    assert "drag_area_growth" not in predict(c9).to_dict()
    out = predict(c9.with_changes(**{"canopy.fill_constant": 8.0})).to_dict()
    keys = {"fill_time_s", "peak_force_N", "peak_force_time_s", "fill_distance_m",
            "opening_shock_factor", "steady_descent_rate_m_s",
            "velocity_at_full_inflation_m_s"}
    assert keys <= set(out["drag_area_growth"])


def test_catalogue_supplies_fill_constant_and_exponent() -> None:
    case = make_case(n=None, j=2.0).with_changes(**{"canopy.type": "flat-circular",
                                                    "canopy.growth_exponent": None})
    res = run_drag_area_growth(fill_case(case))  # the input edge fills, the solver reads
    assert res is not None
    src = dict(res.sources)
    assert src["fill_constant"] == "catalogue" and src["growth_exponent"] == "catalogue"
    assert src["overinflation"] == "case"
    assert res.stages[0].fill_constant > 0.0
    # without a drag area the catalogue's C_D0 pi D0^2/4 is used
    no_area = case.with_changes(**{"canopy.drag_area": None})
    from_cat = run_drag_area_growth(fill_case(no_area))
    assert from_cat is not None and dict(from_cat.sources)["drag_area"] == "catalogue"
    from parafill.catalogue import lookup

    assert from_cat.stages[-1].drag_area_m2 == pytest.approx(
        lookup("flat-circular").drag_coefficient * math.pi * D0**2 / 4.0, rel=1e-12)


# ---------------------------------------------------------------- limits of the run


def test_vertical_climb_stalls_with_a_solver_error() -> None:
    from parafill.errors import SolverError

    with pytest.raises(SolverError, match="stalled"):
        solve_trajectory(make_case(100.0, gamma=-90.0))


def test_bottom_of_the_atmosphere_ends_the_run_with_a_warning() -> None:
    """A fast-falling system deployed just above -5004 m (the atmosphere's floor)."""
    res = solve_trajectory(make_case(5000.0, altitude=-4900.0))
    assert not res.steady and res.end_altitude_m == pytest.approx(-5003.0, abs=1e-6)
    assert any("bottom of the US Standard Atmosphere" in w for w in res.warnings)


def test_slow_stage_start_warns_outside_knacke_speed_range() -> None:
    """Knacke states t_f = n D/v for about 45.7-152.4 m/s (NWC TP 6575 p. 5-44)."""
    res = solve_trajectory(make_case(100.0).with_changes(**{"deployment.velocity": 20.0}))
    assert any("outside 45.72-152.4 m/s" in w for w in res.warnings)
    assert not any("outside" in w for w in solve_trajectory(make_case(100.0)).warnings)


def test_tabulated_atmosphere_matches_ambiance() -> None:
    """The trajectory's ln rho table (a cubic spline per layer, 25 m knots) against
    parafill.atmosphere.density: at random altitudes and within 25 m of every layer
    base. 3e-7 allows for ambiance's own 2.6e-7 jump in density at 0 m."""
    from parafill.atmosphere import LAYER_BASES_M, log_density_spline

    spline = log_density_spline(82)
    rng = np.random.default_rng(1976)
    near = [b + d for b in (0.0, *LAYER_BASES_M) for d in (-20.0, -0.5, 0.5, 3.0, 20.0)]
    for h in [*rng.uniform(-5004.0, 81020.0, 150), *near]:
        assert math.exp(float(spline(h))) == pytest.approx(density(float(h)), rel=3e-7)


# ---------------------------------------------------------------- independent solver


def _reference_trajectory(mass: float, gamma0_deg: float, j: float, ck: float,
                          t_end: float) -> tuple[float, object]:
    """An independent solve of the same model in velocity form: v, gamma, x, h with
    scipy's Radau, no added mass, constant density, the drag area written out here
    (power law to C_k C_D S at t_f = n D0/v_L, linear back to C_D S over t_f).
    Returns (t_f, dense solution)."""
    from scipy.integrate import solve_ivp

    t_f = N_FILL * D0 / V_L

    def area(t: float) -> float:
        if t <= t_f:
            return ck * CDS * (t / t_f) ** j
        return CDS * (ck - (ck - 1.0) * min((t - t_f) / t_f, 1.0))

    def rhs(t: float, y: np.ndarray) -> list[float]:
        v, gam = y[0], y[1]
        drag = 0.5 * RHO * area(t) * v * v
        return [G0 * math.sin(gam) - drag / mass, G0 * math.cos(gam) / v,
                v * math.cos(gam), -v * math.sin(gam)]

    sol = solve_ivp(rhs, (0.0, t_end), [V_L, math.radians(gamma0_deg), 0.0, 0.0],
                    method="Radau", rtol=1e-11, atol=1e-12, dense_output=True,
                    max_step=t_f / 200)
    return t_f, sol


@pytest.mark.parametrize("gamma0", [0.0, 35.0, 90.0])
def test_coupled_model_matches_an_independent_velocity_form_solve(gamma0: float) -> None:
    """Gravity and a flight-path angle, overinflation, no added mass: parafill's
    momentum-form DOP853 solve against a velocity-form Radau solve written here."""
    mass, j, ck = 250.0, 2.0, 1.3
    res = solve_trajectory(make_case(mass, j=j, ck=ck, gamma=gamma0))
    t_end = min(res.end_time_s, 6.0)
    t_f, ref = _reference_trajectory(mass, gamma0, j, ck, t_end)
    assert res.stages[-1].fill_time_s == pytest.approx(t_f, rel=1e-12)
    t = res.time_s[(res.time_s > 0) & (res.time_s <= t_end)]
    v_ref, gam_ref, x_ref, h_ref = ref.sol(t)
    keep = np.isin(res.time_s, t)
    np.testing.assert_allclose(res.velocity_m_s[keep], v_ref, rtol=1e-7)
    np.testing.assert_allclose(np.radians(res.flight_path_angle_deg[keep]), gam_ref,
                               rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(res.horizontal_distance_m[keep], x_ref, rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(res.altitude_m[keep], h_ref, rtol=1e-7, atol=1e-7)
    # the peak force of the reference, on a fine grid around its maximum
    tt = np.sort(np.append(np.linspace(1e-6, t_end, 200_001), t_f))  # with the corner
    v = ref.sol(tt)[0]
    areas = np.where(tt <= t_f, ck * CDS * (tt / t_f) ** j,
                     CDS * (ck - (ck - 1.0) * np.minimum((tt - t_f) / t_f, 1.0)))
    force = 0.5 * RHO * areas * v * v
    assert res.peak_force_N == pytest.approx(float(force.max()), rel=1e-6)
    assert res.peak_force_time_s == pytest.approx(float(tt[force.argmax()]), abs=2 * t_end / 2e5)


def test_reefed_model_matches_an_independent_piecewise_solve() -> None:
    """One reefed stage (ratio 0.1, n = 4, disreef at 2 s) then the full canopy, straight
    down, no added mass, C_k = 1: a velocity-form Radau solve in two pieces written
    here, the second stage starting from the reefed drag area with t_f = n D0 / v(t_d)."""
    from scipy.integrate import solve_ivp

    mass, j, ratio, n1, t_d = 400.0, 2.0, 0.1, 4.0, 2.0
    case = make_case(mass, j=j, reefing=(ReefingStage(ratio=ratio, fill_constant=n1,
                                                      disreef_time=t_d),))
    res = solve_trajectory(case)
    a1 = ratio * CDS
    t_f1 = n1 * D0 * math.sqrt(ratio) / V_L

    def piece(area, t0: float, t1: float, v0: float):  # type: ignore[no-untyped-def]
        def rhs(t: float, y: np.ndarray) -> list[float]:
            return [G0 - 0.5 * RHO * area(t) * y[0] ** 2 / mass]
        return solve_ivp(rhs, (t0, t1), [v0], method="Radau", rtol=1e-11, atol=1e-12,
                         dense_output=True, max_step=(t1 - t0) / 400)

    s1 = piece(lambda t: a1 * min(t / t_f1, 1.0) ** j, 0.0, t_d, V_L)
    v_d = float(s1.y[0, -1])
    t_f2 = N_FILL * D0 / v_d
    s2 = piece(lambda t: a1 + (CDS - a1) * min((t - t_d) / t_f2, 1.0) ** j,
               t_d, t_d + 3 * t_f2, v_d)
    first, full = res.stages
    assert first.fill_time_s == pytest.approx(t_f1, rel=1e-12)
    assert full.start_velocity_m_s == pytest.approx(v_d, rel=1e-8)
    assert full.fill_time_s == pytest.approx(t_f2, rel=1e-8)
    for sol, lo, hi in ((s1, 0.0, t_d), (s2, t_d, t_d + 3 * t_f2)):
        t = res.time_s[(res.time_s > lo) & (res.time_s < hi)]
        np.testing.assert_allclose(np.interp(t, res.time_s, res.velocity_m_s),
                                   sol.sol(t)[0], rtol=1e-7)
    # the peak force of each stage, on a fine grid of the reference that holds the
    # end of the stage's fill (where the drag area has its corner)
    for sol, lo, hi, corner, area, st in (
            (s1, 0.0, t_d, t_f1, lambda t: a1 * np.minimum(t / t_f1, 1.0) ** j, first),
            (s2, t_d, t_d + 3 * t_f2, t_d + t_f2,
             lambda t: a1 + (CDS - a1) * np.minimum((t - t_d) / t_f2, 1.0) ** j, full)):
        tt = np.sort(np.append(np.linspace(lo, hi, 100_001), corner))
        force = 0.5 * RHO * area(tt) * sol.sol(tt)[0] ** 2
        assert st.peak_force_N == pytest.approx(float(force.max()), rel=1e-6)
