"""The two-body method: body and canopy on an elastic riser (docs/two-body.md).

Closed forms and limits:
- an undamped riser snatching two free masses peaks at F = dv sqrt(k m_eff), k = EA/L,
  m_eff = m_c m_b/(m_c + m_b) (Ewing, Bixby and Knacke, AFFDL-TR-78-151, 1978, p. 337,
  eqs 7-4 to 7-7), a quarter period pi/2 sqrt(m_eff/k) after line stretch;
- a stiff, damped riser with a light canopy flies the rigid system of drag_area_growth
  (the C-9): the same speeds, and a riser force equal to the body's m_b (g - dv/dt) on
  the rigid trajectory; without added mass that is drag_area_growth's drag force;
- no drag, no damping, no added mass: kinetic + potential + k x^2/2 is constant;
- a heavy payload (Knacke's B-47 drogue, NWC TP 6575 printed p. 5-51) on a real riser
  gives the rigid methods' opening load;
- invariants (hypothesis): the tension is never negative or NaN, and zero when slack.
"""

from __future__ import annotations

import json
import math
import tomllib
from importlib import resources

import numpy as np
import pytest
from cli_run import run_cli  # tests/ is on sys.path under pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_drag_area_growth_opening import B47_F, b47_case

import parafill
from parafill.catalogue import fill_case
from parafill.catalogue.risers import LBF_N, riser_material, riser_materials
from parafill.constants import G0
from parafill.errors import InputError, SolverError
from parafill.models import two_body as tb
from parafill.pipeline import predict
from parafill.solve.trajectory import solve_trajectory
from parafill.solve.trajectory.setup import Stage, TrajectoryProblem
from parafill.solve.two_body import TwoBodyProblem, solve_two_body


def c9(**changes: object) -> parafill.Case:
    """The seed paper's C-9 with Knacke's flat-circular n = 8 and j = 2."""
    base = {"canopy.fill_constant": 8.0, "canopy.growth_exponent": 2.0}
    return parafill.example_case("c9").with_changes(**{**base, **changes})


def snatch_case(k_ea: float, length: float, m_c: float, m_b: float, dv: float) -> parafill.Case:
    """Two masses on a riser, the canopy filling slowly (n = 100, j = 20: its drag area at
    the snatch peak is below 1e-40 of the full one), undamped, straight down at sea level."""
    return parafill.Case(
        canopy={"nominal_diameter": 2.0, "drag_area": 3.0, "fill_constant": 100.0,
                "growth_exponent": 20.0, "mass": m_c},
        payload={"mass": m_c + m_b},
        deployment={"velocity": 30.0, "density_ratio": 1.0, "snatch_velocity": dv},
        riser={"length": length, "stiffness": k_ea, "damping_ratio": 0.0})


# ---------------------------------------------------------------- closed forms


@pytest.mark.parametrize(("k_ea", "length", "m_c", "m_b", "dv"), [
    (30e3, 6.0, 1.0, 20.0, 10.0),     # a rocket main on a shock cord
    (300e3, 10.0, 5.0, 5.0, 4.0),     # equal masses, a stiffer cord
    (8.0e3, 2.0, 0.3, 3.0, 15.0),     # a soft hobby cord, a hard kick
])
def test_undamped_snatch_is_the_spring_mass_closed_form(k_ea: float, length: float, m_c: float,
                                                        m_b: float, dv: float) -> None:
    res = solve_two_body(snatch_case(k_ea, length, m_c, m_b, dv))
    k = k_ea / length
    want = dv * math.sqrt(k * m_c * m_b / (m_c + m_b))
    assert want == pytest.approx(tb.spring_mass_snatch_force(dv, k, m_c, m_b), rel=1e-15)
    assert res.snatch_force_N == pytest.approx(want, rel=0.03)
    quarter = 0.5 * tb.half_period(k, tb.reduced_mass(m_c, m_b))
    assert res.snatch_time_s == pytest.approx(quarter, rel=0.03)
    assert res.riser_stiffness_N == k_ea and res.damping_ratio == 0.0


def test_stiff_damped_riser_flies_the_rigid_c9_without_added_mass() -> None:
    """Light canopy (0.5 kg of 90.72), EA = 1e7 N on 8.5 m, critically damped, no snatch
    velocity, no added mass: the riser carries drag_area_growth's drag force."""
    case = c9(**{"canopy.mass": 0.5, "riser.stiffness": 1e7, "riser.damping_ratio": 1.0,
                 "model.added_mass": "none"})
    res, rigid = solve_two_body(case), solve_trajectory(case)
    assert res.opening_force_N == pytest.approx(rigid.peak_force_N, rel=0.03)
    assert res.peak_force_N == pytest.approx(rigid.peak_force_N, rel=0.03)
    assert res.opening_time_s == pytest.approx(rigid.peak_force_time_s, rel=0.03)
    assert res.fill_time_s == pytest.approx(rigid.fill_time_s, rel=1e-12)


@pytest.mark.parametrize("form", ["linear", "full"])
def test_stiff_damped_riser_flies_the_rigid_c9_with_added_mass(form: str) -> None:
    """With the apparent mass (paper Eq 20, or Eqs 17-18) the two methods fly the same
    trajectory; the riser then carries the body's m_b (g - dv/dt), which exceeds the
    rigid method's drag force by the entrained air's d(m_a v)/dt term (docs/two-body.md)."""
    case = c9(**{"canopy.mass": 0.5, "riser.stiffness": 1e7, "riser.damping_ratio": 1.0,
                 "model.added_mass": form})
    res, rigid = solve_two_body(case), solve_trajectory(case)
    t = np.linspace(0.0, rigid.fill_time_s, 41)
    np.testing.assert_allclose(np.interp(t, res.time_s, res.velocity_m_s),
                               np.interp(t, rigid.time_s, rigid.velocity_m_s), rtol=1e-3)
    a = np.gradient(rigid.velocity_m_s, rigid.time_s)
    window = rigid.time_s <= 1.5 * rigid.fill_time_s
    body_load = ((90.72 - 0.5) * (G0 - a))[window]
    assert res.peak_force_N == pytest.approx(body_load.max(), rel=0.03)
    assert res.peak_force_N > 1.05 * rigid.peak_force_N  # the entrainment term


def _no_drag_problem(snatch: float, angle: float) -> TwoBodyProblem:
    rigid = TrajectoryProblem(
        mass=12.0, nominal_diameter=2.0, full_drag_area=1.0,
        stages=(Stage(drag_area=0.0, fill_constant=50.0, diameter=2.0),),
        growth_exponent=1.0, overinflation=1.0, velocity=20.0,
        flight_path_angle_deg=angle, density=1.0, added_mass="none")
    return TwoBodyProblem(rigid=rigid, canopy_mass=2.0, body_mass=10.0, body_drag_area=0.0,
                          riser_length=5.0, riser_stiffness=4.0e4, damping_ratio=0.0,
                          snatch_velocity=snatch)


@pytest.mark.parametrize(("snatch", "angle"), [(8.0, 90.0), (5.0, 30.0), (12.0, -20.0)])
def test_energy_is_conserved_without_drag_and_damping(snatch: float, angle: float) -> None:
    """The riser goes taut and slack many times over the 5 s run; the energy stays."""
    problem = _no_drag_problem(snatch, angle)
    from parafill.solve.two_body.one_case import TwoBodyIntegrator, _integrate, histories
    from parafill.solve.two_body.setup import TwoBodySettings

    integ = TwoBodyIntegrator(problem, TwoBodySettings())
    run = _integrate(integ)
    hist = histories(integ, run)
    energy = np.array([tb.mechanical_energy(hist.y[:, i].tolist(), 2.0, 10.0, 4.0e4 / 5.0,
                                            5.0, G0) for i in range(hist.t.size)])
    kinetic0 = 0.5 * 2.0 * (20.0 - snatch) ** 2 + 0.5 * 10.0 * 20.0**2
    assert hist.t[-1] == pytest.approx(10.0, rel=1e-12)  # fill 50 x 2 / 20 s, then as long
    assert np.max(np.abs(energy - energy[0])) <= 1e-6 * kinetic0
    assert (hist.tension == 0.0).sum() > 10 and hist.tension.max() > 0.0  # slack and taut


def test_heavy_b47_payload_on_a_real_riser_gives_the_rigid_opening_load() -> None:
    """Knacke's B-47 drogue, 50 t level (tests/test_drag_area_growth_opening.py) on 10 m
    of four plies of 1 in tubular nylon (4 x 4,000 lbf at 21 %), 5 % damping: the
    opening load of drag_area_growth, of Knacke's C_x q C_D S and his printed 32.9 kN."""
    case = b47_case().with_changes(**{
        "riser.length": 10.0, "riser.rated_load": 4 * 4000.0 * LBF_N,
        "riser.elongation_at_rated_load": 0.21, "riser.damping_ratio": 0.05})
    res = solve_two_body(case)
    pred = predict(case, ["knacke", "drag_area_growth"])
    for rigid in (pred.results["knacke"].peak_force_N,
                  pred.results["drag_area_growth"].peak_force_N, B47_F):
        assert res.opening_force_N == pytest.approx(rigid, rel=0.03)
    assert any("estimated from the cloth area" in w for w in res.warnings)
    assert res.canopy_mass_kg == pytest.approx(17.76 * tb.CLOTH_AREAL_DENSITY_KG_M2, rel=1e-12)


# ---------------------------------------------------------------- invariants


@settings(max_examples=300, deadline=None)
@given(st.floats(-50.0, 50.0), st.floats(-50.0, 50.0), st.floats(-30.0, 30.0),
       st.floats(-30.0, 30.0), st.floats(0.1, 20.0), st.floats(0.0, 1e6),
       st.floats(0.0, 1e4), st.floats(-100.0, 100.0), st.floats(-100.0, 100.0))
def test_tension_is_never_negative_and_zero_when_slack(
        xc: float, hc: float, vcx: float, vch: float, length: float, k: float, c: float,
        vbx: float, vbh: float) -> None:
    y = [2.0 * vcx, 2.0 * vch, xc, hc, vbx, vbh, 0.0, 0.0]
    out = tb.two_body_rates(y, 2.0, 0.5, 10.0, 1.2, 1.2, 3.0, 0.1, k, c, length, G0)
    assert all(math.isfinite(v) for v in out)
    tension = out[8]
    assert tension >= 0.0
    if math.hypot(xc, hc) <= length:
        assert tension == 0.0


@settings(max_examples=8, deadline=None)
@given(st.floats(0.3, 3.0), st.floats(2.0, 60.0), st.floats(10.0, 80.0), st.floats(0.0, 0.9),
       st.floats(1e3, 1e6), st.floats(0.0, 0.5), st.floats(0.0, 90.0),
       st.sampled_from(["linear", "full", "none"]))
def test_runs_over_the_input_range_give_finite_non_negative_forces(
        d0: float, mass: float, v: float, kick: float, ea: float, zeta: float, angle: float,
        form: str) -> None:
    case = parafill.Case(
        canopy={"nominal_diameter": d0, "drag_coefficient": 0.8, "fill_constant": 8.0,
                "growth_exponent": 2.0, "overinflation": 1.2},
        payload={"mass": mass, "drag_area": 0.01},
        deployment={"velocity": v, "density_ratio": 0.9, "flight_path_angle": angle,
                    "snatch_velocity": kick * v},
        riser={"length": 3.0 * d0, "stiffness": ea, "damping_ratio": zeta},
        model={"added_mass": form})
    res = solve_two_body(case)
    for arr in (res.force_N, res.velocity_m_s, res.canopy_velocity_m_s,
                res.body_acceleration_m_s2):
        assert np.all(np.isfinite(arr))
    assert np.all(res.force_N >= 0.0)
    assert res.peak_force_N >= max(res.snatch_force_N, res.opening_force_N or 0.0) * (1 - 1e-12)
    # the refined peak is at least every sample, and the samples (4 per step) near it
    assert max(res.force_N) <= res.peak_force_N * (1 + 1e-12)
    assert res.peak_force_N == pytest.approx(max(res.force_N), rel=1e-2)


# ---------------------------------------------------------------- inputs and defaults


def test_without_a_riser_the_lines_are_the_connection_and_the_output_says_so() -> None:
    res = solve_two_body(c9())
    cord = riser_material("nylon-cord-type-iii")
    q_cds = 0.5 * c9().deployment.density * 80.772**2 * 54.4412
    count = math.ceil(q_cds / cord.rated_load_N)
    assert res.riser_stiffness_N == pytest.approx(count * cord.stiffness_N, rel=1e-12)
    assert res.riser_length_m == 8.5344
    text = " | ".join(res.warnings)
    assert f"assumed {count} cords" in text and "no riser.damping_ratio" in text
    assert dict(res.sources)["riser.stiffness"] == "assumed"


def test_a_catalogue_material_gives_its_stiffness_and_its_break_check() -> None:
    mat = riser_material("kevlar-cord-2000lb")
    assert mat.rated_load_N == pytest.approx(2000 * 4.4482216152605, rel=1e-15)
    soft = solve_two_body(fill_case(snatch_case(3e4, 6.0, 1.0, 20.0, 10.0).with_changes(
        **{"riser.stiffness": None, "riser.material": "kevlar-cord-2000lb"})))
    assert soft.riser_stiffness_N == pytest.approx(mat.rated_load_N / 0.0296, rel=1e-12)
    assert soft.passes_elongation_at_break is True
    assert soft.max_strain < 0.036
    given_ea = solve_two_body(snatch_case(3e4, 6.0, 1.0, 20.0, 10.0))
    assert given_ea.passes_elongation_at_break is None
    assert "passes_elongation_at_break" not in given_ea.to_dict()


def test_a_riser_strained_past_its_break_is_flagged() -> None:
    res = solve_two_body(fill_case(snatch_case(3e4, 6.0, 1.0, 20.0, 10.0).with_changes(
        **{"riser.stiffness": None, "riser.material": "kevlar-cord-500lb",
           "deployment.snatch_velocity": 25.0})))
    assert res.passes_elongation_at_break is False
    assert any("exceeds its elongation at break" in w for w in res.warnings)
    assert any("exceeds the riser's rated load" in w for w in res.warnings)


def test_mass_balance_inflation_uses_the_seed_models_fill_time() -> None:
    from parafill.solve.mass_balance import solve_mass_balance

    case = c9(**{"model.two_body_inflation": "mass_balance", "canopy.mass": 1.0})
    res = solve_two_body(case)
    seed = solve_mass_balance(case).fill_time_s
    assert res.fill_time_s == pytest.approx(seed, rel=1e-12)
    assert res.inflation == "mass_balance"
    full = res.drag_area_m2[res.time_s <= seed]
    np.testing.assert_allclose(full, 54.4412 * res.time_s[res.time_s <= seed] / seed,
                               rtol=1e-12)


@pytest.mark.parametrize(("changes", "field"), [
    ({"deployment.snatch_velocity": 90.0}, "deployment.snatch_velocity"),
    ({"riser.material": "tubular-nylon-2-inch"}, "riser.material"),
    ({"model.two_body_inflation": "mass_balance", "canopy.effective_porosity": None},
     "canopy.effective_porosity"),
    ({"payload.mass": 1.0}, "canopy.mass"),  # the cloth estimate, 2.1 kg, outweighs it
])
def test_bad_inputs_are_input_errors(changes: dict[str, object], field: str) -> None:
    with pytest.raises(InputError) as info:
        solve_two_body(c9(**changes))
    assert info.value.field == field


def test_a_riser_far_stiffer_than_the_opening_is_slow_is_a_solver_error() -> None:
    with pytest.raises(SolverError, match="half-periods"):
        solve_two_body(c9(**{"deployment.velocity": 1e-3}))


# ---------------------------------------------------------------- the catalogue


def test_every_riser_number_has_a_citation() -> None:
    raw = tomllib.loads(resources.files("parafill.catalogue").joinpath("risers.toml")
                        .read_text("utf-8"))
    for key, entry in raw["materials"].items():
        numeric = [f for f, v in entry.items() if isinstance(v, int | float)]
        assert set(numeric) == {"rated_load_lbf", "elongation_at_rated_load",
                                "elongation_at_break"}, key
        assert set(entry["cite"]) == set(numeric), key
        for source in entry["cite"].values():
            assert source in raw["sources"], (key, source)
    assert {m.key for m in riser_materials()} >= {
        "tubular-nylon-1-2-inch", "tubular-nylon-9-16-inch", "tubular-nylon-1-inch",
        "kevlar-cord-500lb", "kevlar-cord-2000lb"}
    # MIL-W-5625K's printed minimum breaking strengths
    assert [riser_material(f"tubular-nylon-{w}").rated_load_N / LBF_N
            for w in ("1-2-inch", "9-16-inch", "1-inch")] == pytest.approx([1000, 1500, 4000])


# ---------------------------------------------------------------- predict and the CLI


def test_predict_json_has_the_two_body_key(tmp_path, capsys, monkeypatch) -> None:
    text = parafill.example_text("c9").replace("[canopy]\n", "[canopy]\nfill_constant = 8.0\n"
                                               "mass = \"1 kg\"\n", 1)
    text += '\n[riser]\nlength = "6 m"\nmaterial = "tubular-nylon-1-inch"\n'
    path = tmp_path / "c9.toml"
    path.write_text(text, encoding="utf-8")
    code, out, err = run_cli(["predict", str(path), "--method", "two_body", "--json"],
                             capsys, monkeypatch)
    assert code == 0, err
    data = json.loads(out)["two_body"]
    for key in ("snatch_force_N", "opening_force_N", "opening_time_s",
                "peak_force_N", "max_strain", "passes_elongation_at_break", "fill_time_s"):
        assert key in data, key
    # no snatch_velocity in the example: no snatch, so no snatch time
    assert data["snatch_force_N"] == 0.0 and "snatch_time_s" not in data
    assert data["riser_length_m"] == 6.0 and data["canopy_mass_kg"] == 1.0
    hist = tmp_path / "h.csv"
    code, _, err = run_cli(["predict", str(path), "--method", "two_body", "--histories",
                            str(hist)], capsys, monkeypatch)
    assert code == 0, err
    header = hist.read_text().splitlines()[0].split(",")
    assert header == [f"two_body.{c}" for c in (
        "time [s]", "velocity [m/s]", "force [N]", "drag area [m^2]",
        "canopy velocity [m/s]", "body acceleration [m/s^2]")]
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("tubular-nylon-1-inch", "rope"), encoding="utf-8")
    code, _, err = run_cli(["predict", str(bad), "--method", "two_body"], capsys, monkeypatch)
    assert code == 2 and "riser.material = 'rope' is invalid" in err


def test_batch_runs_two_body_with_the_riser_columns() -> None:
    """The riser, canopy-mass and snatch columns reach each row; the row's numbers are
    the one-case solver's (the batch runs the compiled kernel: to 1e-6, the times of
    the maxima to 1e-5, tests/test_two_body_kernel.py)."""
    from parafill.many.batch import run_batch

    frame = {"nominal_diameter_m": [2.4], "drag_area_m2": [3.5], "fill_constant": [8.0],
             "mass_kg": [16.9], "velocity_m_s": [25.0], "density_ratio": [0.97],
             "canopy_mass_kg": [0.4], "riser_length_m": [6.0], "riser_stiffness_N": [3e4],
             "snatch_velocity_m_s": [5.0], "riser_damping_ratio": [0.05]}
    table = run_batch(frame, ["two_body"])
    assert table["error"].isna().all(), table["error"].tolist()
    one = solve_two_body(parafill.Case(
        canopy={"nominal_diameter": 2.4, "drag_area": 3.5, "fill_constant": 8.0, "mass": 0.4},
        payload={"mass": 16.9}, deployment={"velocity": 25.0, "density_ratio": 0.97,
                                            "snatch_velocity": 5.0},
        riser={"length": 6.0, "stiffness": 3e4, "damping_ratio": 0.05}))
    for key, want in one.to_dict().items():
        tol = 1e-5 if key.endswith("_time_s") and key != "fill_time_s" else 1e-6
        assert table[f"two_body.{key}"].iloc[0] == pytest.approx(want, rel=tol), key


def test_no_snatch_velocity_reports_no_snatch() -> None:
    """With the default snatch_velocity 0 the riser comes taut with no relative speed:
    no snatch hump (the largest tension in the first half-period is a remnant far below
    the opening's), so snatch_force_N is 0, its time None, the warning says why, and
    the opening window starts at line stretch; the batch (compiled kernel) agrees."""
    from parafill.solve.two_body.one_case import NO_SNATCH

    case = parafill.Case(
        canopy={"nominal_diameter": 2.4, "drag_area": 3.5, "fill_constant": 8.0,
                "growth_exponent": 2.0, "mass": 0.4},
        payload={"mass": 16.9},
        deployment={"velocity": 25.0, "altitude": 300.0},
        riser={"length": 6.0, "stiffness": 3.0e4, "damping_ratio": 0.05})
    res = solve_two_body(case)
    assert res.snatch_force_N == 0.0 and res.snatch_time_s is None
    assert NO_SNATCH in res.warnings
    pb = TwoBodyProblem.from_case(case)
    assert pb is not None
    half = tb.half_period(pb.spring_constant, pb.effective_mass)
    early = res.force_N[res.time_s <= half]
    # no hump: in the first half-period the tension only rises (the opening's start)
    assert early.max() < 0.02 * res.peak_force_N
    assert np.all(np.diff(early) >= -1e-9 * res.peak_force_N)
    assert res.opening_force_N is not None and res.opening_force_N > 0.0
    assert res.opening_time_s is not None and res.opening_time_s > half
    kicked = solve_two_body(case.with_changes(**{"deployment.snatch_velocity": 3.0}))
    assert kicked.snatch_force_N > 10.0 and NO_SNATCH not in kicked.warnings
    from parafill.solve.two_body.many import columns_from_problems, two_body_many

    got = two_body_many(columns_from_problems([pb]))
    assert got["snatch_force_N"][0] == 0.0 and math.isnan(got["snatch_time_s"][0])
    assert math.isclose(got["opening_force_N"][0], res.opening_force_N, rel_tol=1e-6)
