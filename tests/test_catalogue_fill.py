"""The catalogue is read once, at the input edge (parafill.catalogue.fill): the solvers
import no catalogue; a filled case gives each solver the numbers of the same case with
the catalogue's values written out by hand; the fill changes nothing the user gave,
marks what it filled and is the same on arrays (column-wise) as on one case."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import grimp
import numpy as np
import pandas as pd
import pytest

import parafill
from parafill.case_arrays import CaseArrays
from parafill.catalogue import fill_case, lookup, type_keys
from parafill.catalogue.fill import CATALOGUE_KEYS, fill_arrays
from parafill.catalogue.risers import DEFAULT_LINE_MATERIAL, riser_material, riser_materials
from parafill.errors import InputError
from parafill.filled import FilledArrays
from parafill.io import case_from_dict, case_to_toml
from parafill.many.batch_input import parse_chunk
from parafill.methods import REGISTRY
from parafill.models import knacke as kn
from parafill.pipeline import predict
from parafill.solve.two_body import solve_two_body

ROOT = Path(__file__).resolve().parents[1]


def typed(kind: str, **extra: object) -> parafill.Case:
    """A typed case that leaves every catalogue key out (porosity given: not a catalogue
    value), unfilled (built in Python)."""
    data: dict[str, object] = {
        "canopy": {"type": kind, "nominal_diameter": 3.0, "effective_porosity": 0.05},
        "payload": {"mass": 40.0}, "deployment": {"velocity": 60.0, "density_ratio": 0.9}}
    for path, value in extra.items():
        section, key = path.split(".")
        data.setdefault(section, {})[key] = value  # type: ignore[index]
    return parafill.Case(**data)  # type: ignore[arg-type]


# ---------------------------------------------------------------- the contract


def test_the_solvers_import_no_catalogue_lazy_imports_included() -> None:
    """The import graph (function-level imports counted, as lint-imports does): no chain
    from parafill.solve to parafill.catalogue, and the solvers contract in pyproject.toml
    ignores no catalogue import."""
    graph = grimp.build_graph("parafill", include_external_packages=False,
                              exclude_type_checking_imports=True)
    assert "parafill.solve.two_body.setup" in graph.modules
    chain = graph.find_shortest_chains(importer="parafill.solve", imported="parafill.catalogue",
                                       as_packages=True)
    assert not chain, chain
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    contract = next(c for c in config["tool"]["importlinter"]["contracts"]
                    if c["source_modules"] == ["parafill.solve"])
    assert "parafill.catalogue" in contract["forbidden_modules"]
    assert not [i for i in contract.get("ignored_imports", []) if "catalogue" in i]


# ---------------------------------------------------------------- one case


@pytest.mark.parametrize("kind", type_keys())
def test_the_fill_changes_nothing_given_and_marks_what_it_filled(kind: str) -> None:
    entry = lookup(kind)
    given = typed(kind, **{"canopy.growth_exponent": 3.5})
    case = fill_case(given)
    assert case.canopy.growth_exponent == 3.5 and "growth_exponent" not in \
        case.catalogue_supplied
    assert case.canopy.effective_porosity == 0.05
    assert case.canopy.drag_area == entry.drag_coefficient * math.pi / 4 * 3.0**2
    assert case.canopy.suspension_line_length == entry.line_length_ratio * 3.0
    want = [k for k in CATALOGUE_KEYS if k != "growth_exponent"
            and getattr(entry, k, 0.0) is not None]
    assert list(case.catalogue_supplied) == want
    filled = case.catalogue
    assert filled is not None and filled.canopy_type == kind
    assert [f.key for f in filled.filled] == want
    assert all(f.sources for f in filled.filled)  # each filled key with its citation
    assert filled.low_speed_fill_constant == entry.low_speed_fill_constant
    assert filled.projected_diameter_ratio == entry.projected_diameter_ratio
    assert filled.assumed == tuple(k for k in entry.assumed if k in want)
    assert (filled.assumption_note is None) == (not filled.assumed)
    assert fill_case(case) is case  # filled once; a second fill changes nothing
    assert given.catalogue is None  # the user's case itself is not touched


def test_the_record_is_no_input_and_survives_with_changes() -> None:
    case = fill_case(typed("ringslot", **{"riser.material": "tubular-nylon-1-inch"}))
    assert "catalogue" not in case.model_dump()
    assert case_from_dict(tomllib.loads(case_to_toml(case))) == case  # read_case fills
    for same in ({"payload.mass": 50.0}, {"riser.material": "tubular-nylon-1-inch",
                                          "canopy.type": "ringslot"}):
        assert case.with_changes(**same).catalogue == case.catalogue
    assert case.with_changes(**{"canopy.type": "conical"}).catalogue is None
    other = case.with_changes(**{"riser.material": "kevlar-cord-500lb"})
    assert other.catalogue is not None and other.catalogue.riser_material is None
    assert other.catalogue.low_speed_fill_constant == case.catalogue.low_speed_fill_constant
    with pytest.raises(InputError, match="fill_case") as info:
        solve_two_body(other)
    assert info.value.field == "riser.material"
    assert solve_two_body(fill_case(other)).riser_stiffness_N == pytest.approx(
        riser_material("kevlar-cord-500lb").stiffness_N, rel=1e-15)


def test_an_unknown_riser_material_is_the_two_body_methods_error_only() -> None:
    case = fill_case(typed("flat-circular", **{"riser.material": "tubular-nylon-9-inch"}))
    assert case.catalogue is not None and case.catalogue.riser_material is None
    pred = predict(case)
    assert "two_body" in pred.failed and "riser.material" in pred.failed["two_body"]
    assert "did you mean" in pred.failed["two_body"]
    assert "knacke" in pred.results


def test_a_solver_refuses_a_case_the_edge_did_not_fill() -> None:
    """The cord assumed for the suspension lines is the catalogue's: an unfilled case
    without a riser stiffness is an InputError saying how to fill it; predict fills."""
    bare = parafill.Case(canopy={"nominal_diameter": 3.0, "drag_area": 5.0,
                                 "fill_constant": 8.0},
                         payload={"mass": 40.0},
                         deployment={"velocity": 60.0, "density_ratio": 0.9})
    with pytest.raises(InputError, match="fill_case"):
        solve_two_body(bare)
    assert predict(bare, ["two_body"]).results["two_body"].peak_force_N > 0


# ------------------------------------------------- a filled case gives the same numbers


def _written_out(case: parafill.Case) -> parafill.Case:
    """The filled case's catalogue values given by hand (no type, nothing supplied)."""
    data = case.model_dump()
    data["canopy"]["type"] = None
    data["catalogue_supplied"] = ()
    return fill_case(parafill.Case(**data))


@pytest.mark.parametrize("method", ["mass_balance", "knacke", "pflanz", "empirical",
                                    "three_stage", "drag_area_growth", "two_body"])
def test_a_filled_case_gives_each_solver_the_written_out_numbers(method: str) -> None:
    """Every number of a method's result on a typed, filled case equals the same case
    with the catalogue's values written out (only the sources and notes say where
    they came from)."""
    case = fill_case(typed("flat-circular", **{"canopy.mass": 1.0,
                                               "canopy.geometric_porosity": 5.0}))
    mine, theirs = REGISTRY[method].run(case), REGISTRY[method].run(_written_out(case))
    assert mine is not None and theirs is not None
    a, b = mine.to_dict(), theirs.to_dict()
    numbers = [k for k, v in a.items() if isinstance(v, float)]
    assert numbers
    for key in numbers:
        assert a[key] == b[key], key


def test_knackes_low_speed_form_takes_the_filled_constant() -> None:
    """Below 150 ft/s a typed case's catalogue n switches Knacke to the low-speed form
    t_f = n D0/v^0.85 (ft, ft/s) with the type's published constant (NWC TP 6575
    p. 5-44), read from the filled case."""
    case = fill_case(typed("flat-circular", **{"deployment.velocity": 30.0}))
    n_low = lookup("flat-circular").low_speed_fill_constant
    assert n_low is not None and case.catalogue is not None
    assert case.catalogue.low_speed_fill_constant == n_low
    res = REGISTRY["knacke"].run(case)
    assert res.fill_time_s == pytest.approx(
        float(kn.fill_time_low_speed_solid(n_low, 3.0, 30.0)), rel=1e-15)
    given = fill_case(case.with_changes(**{"canopy.fill_constant": 8.0}))
    assert REGISTRY["knacke"].run(given).fill_time_s == pytest.approx(8.0 * 3.0 / 30.0)


@pytest.mark.parametrize("material", [m.key for m in riser_materials()])
def test_a_named_riser_material_gives_two_body_its_rated_stiffness(material: str) -> None:
    """EA = rated load / elongation at rated load of the named material equals the same
    riser given by its rated load and elongation."""
    mat = riser_material(material)
    base = {"canopy.mass": 1.0, "riser.length": 5.0}
    named = fill_case(typed("flat-circular", **base, **{"riser.material": material}))
    given = fill_case(typed("flat-circular", **base, **{
        "riser.rated_load": mat.rated_load_N,
        "riser.elongation_at_rated_load": mat.elongation_at_rated_load}))
    a, b = solve_two_body(named), solve_two_body(given)
    assert a.riser_stiffness_N == b.riser_stiffness_N == mat.stiffness_N
    assert a.peak_force_N == b.peak_force_N
    assert a.elongation_at_break == mat.elongation_at_break


def test_the_assumed_cord_is_the_catalogues() -> None:
    cord = riser_material(DEFAULT_LINE_MATERIAL)
    case = fill_case(typed("flat-circular", **{"canopy.mass": 1.0}))
    res = solve_two_body(case)
    q_cds = 0.5 * case.deployment.density * 60.0**2 * case.canopy.drag_area
    count = max(4, math.ceil(q_cds / cord.rated_load_N))
    assert res.riser_stiffness_N == pytest.approx(count * cord.stiffness_N, rel=1e-15)
    assert any(f"{cord.name} (550 lbf at 30 %)" in w for w in res.warnings)


# ---------------------------------------------------------------- many cases


def _frame() -> pd.DataFrame:
    kinds = [*type_keys(), None, "no-such-canopy"]
    materials = [None, "kevlar-cord-500lb", "tubular-nylon-9-inch", "tubular-nylon-1-inch"]
    n = 3 * len(kinds)
    return pd.DataFrame({
        "canopy_type": [kinds[i % len(kinds)] for i in range(n)],
        "riser_material": [materials[i % len(materials)] for i in range(n)],
        "nominal_diameter_m": np.linspace(1.0, 9.0, n),
        "drag_area_m2": [2.0 if i % 5 == 0 else np.nan for i in range(n)],
        "effective_porosity": 0.05, "mass_kg": 80.0,
        "velocity_m_s": [30.0 if i % 2 else 70.0 for i in range(n)], "density_ratio": 0.8})


def test_the_column_wise_fill_equals_each_rows_case_fill() -> None:
    """parse_chunk fills the rows column-wise (fill_arrays); each valid row's arrays,
    catalogue_supplied and filled values equal its own Case's (fill_case), and a row
    naming an unknown type keeps its Case's message."""
    frame = _frame()
    arrays = parse_chunk(frame)
    names = ("low_speed_fill_constant", "riser_rated_load", "riser_elongation_at_rated_load",
             "riser_elongation_at_break", "riser_material_error", "assumed",
             "assumption_note")
    checked = 0
    for i in range(len(frame)):
        if frame["canopy_type"][i] == "no-such-canopy":
            assert "unknown canopy type" in arrays.errors[i][0]
            continue
        assert arrays.active[i], arrays.errors[i]
        case = arrays.case(i)
        one = CaseArrays.from_case(case)
        for path in one.values:
            if path.startswith("canopy."):
                np.testing.assert_array_equal(arrays.values[path][i:i + 1], one.values[path],
                                              err_msg=f"{i} {path}")
        for key in set(arrays.catalogue_supplied) | set(one.catalogue_supplied):
            assert arrays.supplied(key)[i] == one.supplied(key)[0], (i, key)
        for name in names:
            got, want = getattr(arrays.filled, name)[i], getattr(one.filled, name)[0]
            assert got == want or (got != got and want != want), (i, name, got, want)
        assert arrays.filled.line_cord == one.filled.line_cord
        checked += 1
    assert checked >= 20


def test_fill_arrays_on_arrays_made_from_a_case_equals_the_case_fill() -> None:
    case = typed("ringslot", **{"riser.material": "kevlar-cord-500lb"})
    arrays = CaseArrays.from_case(case)  # unfilled: nothing supplied yet
    assert arrays.filled.line_cord is None and not arrays.catalogue_supplied
    fill_arrays(arrays)
    filled = CaseArrays.from_case(fill_case(case))
    for path, values in filled.values.items():
        np.testing.assert_array_equal(arrays.values[path], values, err_msg=path)
    assert arrays.catalogue_supplied.keys() == filled.catalogue_supplied.keys()
    assert FilledArrays.of(fill_case(case).catalogue).riser_stiffness == pytest.approx(
        arrays.filled.riser_stiffness)
    assert arrays.filled.assumption_note.tolist() == filled.filled.assumption_note.tolist()
