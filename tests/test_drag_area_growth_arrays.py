"""The drag-area growth method on arrays (the compiled trajectory kernel behind the
batch) gives the numbers and the warnings of the one-case runner, row by row."""

from __future__ import annotations

import numpy as np
import pytest

import parafill
from parafill import methods as registry
from parafill.case_arrays import CaseArrays
from parafill.catalogue import fill_case
from parafill.many.batch import run_batch
from parafill.pipeline import predict
from parafill.solve.trajectory.arrays import drag_area_growth_arrays

TYPES = [None, "flat-circular", "ringslot", "conical-ribbon", "hemispherical"]


def _frame(n: int, seed: int) -> dict[str, list[object]]:
    """Valid unreefed cases: catalogue types or given constants, standard atmosphere or
    constant density, a ground or none, climbing to vertical, each added-mass form."""
    rng = np.random.default_rng(seed)
    out: dict[str, list[object]] = {k: [] for k in (
        "canopy_type", "nominal_diameter_m", "drag_area_m2", "fill_constant", "growth_exponent",
        "overinflation", "overinflation_relaxation", "mass_kg", "velocity_m_s", "altitude_m",
        "density_ratio", "ground_altitude_m", "flight_path_angle_deg", "added_mass")}
    for _ in range(n):
        kind = TYPES[int(rng.integers(len(TYPES)))]
        d0 = float(10 ** rng.uniform(0.0, 1.5))
        out["canopy_type"].append(kind)
        out["nominal_diameter_m"].append(d0)
        out["drag_area_m2"].append(np.nan if kind and rng.random() < 0.5
                                   else d0**2 * rng.uniform(0.3, 0.8))
        out["fill_constant"].append(np.nan if kind and rng.random() < 0.5
                                    else rng.uniform(2.0, 14.0))
        out["growth_exponent"].append(np.nan if rng.random() < 0.4 else rng.uniform(0.5, 3.0))
        ck = np.nan if rng.random() < 0.5 else rng.uniform(1.0, 1.8)
        out["overinflation"].append(ck)
        out["overinflation_relaxation"].append(np.nan if rng.random() < 0.5
                                               else rng.uniform(0.3, 3.0))
        out["mass_kg"].append(float(10 ** rng.uniform(0.0, 4.0)))
        out["velocity_m_s"].append(float(10 ** rng.uniform(1.0, 2.4)))
        standard = rng.random() < 0.7
        alt = rng.uniform(200.0, 12000.0)
        out["altitude_m"].append(alt if standard else np.nan)
        out["density_ratio"].append(np.nan if standard else rng.uniform(0.3, 1.2))
        out["ground_altitude_m"].append(alt - rng.uniform(1.0, 3000.0)
                                        if standard and rng.random() < 0.5 else np.nan)
        out["flight_path_angle_deg"].append(rng.uniform(-20.0, 90.0))
        out["added_mass"].append(["linear", "full", "none"][int(rng.integers(3))])
    return out


def _case(frame: dict[str, list[object]], i: int) -> parafill.Case:
    def given(key: str) -> object:
        value = frame[key][i]
        return None if isinstance(value, float) and np.isnan(value) else value

    canopy = {"type": given("canopy_type"), "nominal_diameter": given("nominal_diameter_m"),
              "drag_area": given("drag_area_m2"), "fill_constant": given("fill_constant"),
              "growth_exponent": given("growth_exponent"),
              "overinflation": given("overinflation"),
              "overinflation_relaxation": given("overinflation_relaxation")}
    deployment = {"velocity": given("velocity_m_s"), "altitude": given("altitude_m"),
                  "density_ratio": given("density_ratio"),
                  "ground_altitude": given("ground_altitude_m"),
                  "flight_path_angle": given("flight_path_angle_deg")}
    return fill_case(parafill.Case(  # filled at the input edge, as the batch's rows
        canopy={k: v for k, v in canopy.items() if v is not None},
        payload={"mass": frame["mass_kg"][i]},
        deployment={k: v for k, v in deployment.items() if v is not None},
        model={"added_mass": frame["added_mass"][i]}))


def test_the_registry_runs_the_compiled_kernel_in_the_batch() -> None:
    assert registry.REGISTRY["drag_area_growth"].run_array is drag_area_growth_arrays


def test_batch_rows_equal_predict_for_drag_area_growth_on_random_cases() -> None:
    frame = _frame(50, seed=1)
    table = run_batch(frame, ["drag_area_growth"], warning_text=True)
    columns = [c for c in table.columns if c.startswith("drag_area_growth.")]
    compared = 0
    for i in range(50):
        pred = predict(_case(frame, i), ["drag_area_growth"])
        error = table["error"].iloc[i]
        if "drag_area_growth" in pred.failed:
            assert isinstance(error, str) and "drag_area_growth:" in error, i
            continue
        assert not isinstance(error, str), (i, error)
        if "drag_area_growth" in pred.not_applicable:  # a type with no fill constant
            assert table.loc[i, columns].isna().all(), i
            continue
        result = pred.results["drag_area_growth"]
        want = result.to_dict()
        assert set(want) <= {c.removeprefix("drag_area_growth.") for c in columns}
        for column in columns:
            key = column.removeprefix("drag_area_growth.")
            got = table[column].iloc[i]
            if key not in want:
                assert np.isnan(got), (i, key, got)
            else:
                # the time of the force maximum after the opening is that of a flat
                # maximum (dF/dt = 0 with a small curvature): the kernel and the one-case
                # solver place it within 1e-5 of each other, the force itself to 1e-6
                rel = 1e-5 if key == "max_force_after_opening_time_s" else 1e-6
                assert got == pytest.approx(float(want[key]), rel=rel, abs=1e-9), (i, key)
        row_warnings = table["warnings"].iloc[i] or ""
        for message in result.warnings:
            if "low-speed form" not in message:  # a registry flag: predict only
                assert f"drag_area_growth: {message}" in row_warnings, (i, message)
        compared += 1
    assert compared >= 40


def test_the_kernel_finds_the_higher_of_two_close_opening_maxima() -> None:
    """Two close force maxima in one opening: the kernel refines every local maximum of
    its step-end forces, as the one-case solver does (before: only the piece's largest
    sample, and here the lower maximum, 0.1 % low)."""
    case = _case(_frame(50, seed=1), 1)  # flat circular, j = 2.95, C_k = 1.58, 228 m/s
    want = registry.run_drag_area_growth(case)
    assert want is not None
    got = drag_area_growth_arrays(CaseArrays.from_case(case)).row(0)
    assert got["peak_force_N"] == pytest.approx(want.peak_force_N, rel=1e-6)


def test_the_one_row_arrays_of_a_case_give_its_result() -> None:
    """On the typed C-9: the same keys, the same numbers, the same warnings."""
    case = parafill.example_case("c9")
    case = fill_case(parafill.Case(canopy={**case.canopy.model_dump(exclude_none=True),
                                           "type": "flat-circular"},
                                   payload=case.payload, deployment=case.deployment))
    result = registry.run_drag_area_growth(case)
    assert result is not None
    out = drag_area_growth_arrays(CaseArrays.from_case(case))
    row = {k: v for k, v in out.row(0).items() if v is not None}
    assert set(row) == set(result.to_dict())
    for key, want in result.to_dict().items():
        assert row[key] == pytest.approx(want, rel=1e-6), key
    assert out.warnings.row(0) == list(result.warnings)
