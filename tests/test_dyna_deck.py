"""The LS-DYNA deck of the C-9 case, checked without a solver: read back by PyDyna's
reader and counted by a reader of our own (tests/dyna_keyfile.py): cloth area, line
lengths, masses, the air box around the full canopy, the element-size rules of every
mesh option, and the growth of the deck with the mesh (docs/dyna.md)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("ansys.dyna.core")

from cli_run import run_cli  # noqa: E402
from dyna_keyfile import KeyFile, number  # noqa: E402

from parafill.catalogue import fill_case, lookup  # noqa: E402
from parafill.errors import InputError  # noqa: E402
from parafill.examples import example_case  # noqa: E402
from parafill.interop.dyna import build_model  # noqa: E402
from parafill.interop.dyna.deck import DECK_FILE, META_FILE, write_deck_dir  # noqa: E402
from parafill.interop.dyna.geometry import canopy_mesh, triangle_areas, valley_angle  # noqa: E402
from parafill.interop.dyna.model import MESHES, NQUAD  # noqa: E402
from parafill.solve.mass_balance import solve_mass_balance  # noqa: E402

C9 = Path(__file__).resolve().parents[1] / "src" / "parafill" / "examples" / "c9.toml"


@pytest.fixture(scope="module")
def case():  # type: ignore[no-untyped-def]
    return example_case("c9")


@pytest.fixture(scope="module")
def written(case, tmp_path_factory):  # type: ignore[no-untyped-def]
    """The coarse folded and flat decks of the C-9, and the medium folded one."""
    root = tmp_path_factory.mktemp("dyna")
    out = {}
    for name, mesh, folded in (("coarse", "coarse", True), ("flat", "coarse", False),
                               ("medium", "medium", True)):
        model = build_model(case, mesh=mesh, folded=folded)
        out[name] = (model, write_deck_dir(model, root / name))
    return out


@pytest.fixture(scope="module")
def keyfile(written):  # type: ignore[no-untyped-def]
    return {name: KeyFile(d / DECK_FILE) for name, (_, d) in written.items()}


def test_pydyna_reads_the_deck_back(written, case) -> None:  # type: ignore[no-untyped-def]
    from ansys.dyna.core import Deck

    model, d = written["coarse"]
    deck = Deck()
    deck.loads((d / DECK_FILE).read_text())
    kinds = {f"{k.keyword}_{k.subkeyword}" for k in deck.keywords}
    for needed in ("MAT_FABRIC", "CONSTRAINED_LAGRANGE_IN_SOLID", "ALE_MULTI-MATERIAL_GROUP",
                   "CONTROL_TERMINATION", "ELEMENT_SOLID", "ELEMENT_SHELL", "ELEMENT_BEAM",
                   "INITIAL_VELOCITY", "DATABASE_NODOUT", "DATABASE_CROSS_SECTION_SET"):
        assert needed in kinds, needed
    fab = next(iter(deck.get_kwds_by_type("MAT")))
    assert fab.subkeyword == "FABRIC"
    assert fab.ro == pytest.approx(model.fabric.density, rel=1e-6)
    assert fab.ea == pytest.approx(model.fabric.youngs_modulus, rel=1e-4)
    assert fab.prba == pytest.approx(0.3)
    clis = next(k for k in deck.keywords if k.subkeyword == "LAGRANGE_IN_SOLID")
    assert (clis.ctype, clis.nquad, clis.lcidpor, clis.ileak) == (4, NQUAD, 1, 2)
    end = next(k for k in deck.keywords if k.subkeyword == "TERMINATION").endtim
    assert end > solve_mass_balance(case).fill_time_s
    nodes = next(iter(deck.get_kwds_by_type("NODE"))).nodes
    assert len(nodes) == len(KeyFile(d / DECK_FILE).node_ids)


def test_the_cloth_area_is_the_nominal_area(keyfile, case) -> None:  # type: ignore[no-untyped-def]
    s0 = math.pi / 4 * case.canopy.nominal_diameter**2
    for name in ("coarse", "flat", "medium"):
        k = keyfile[name]
        tri = k.shells[:, 2:5]
        assert np.all(k.shells[:, 4] == k.shells[:, 5])  # triangles: n3 = n4
        a, b, c = (k.points(tri[:, j]) for j in range(3))
        area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()
        assert area == pytest.approx(s0, rel=0.01), name
        assert area == pytest.approx(s0, rel=1e-9), name  # exact: the layout's N-gon is S0


def test_every_line_has_the_case_length(keyfile, case) -> None:  # type: ignore[no-untyped-def]
    for name in ("coarse", "flat"):
        k = keyfile[name]
        seg = np.linalg.norm(k.points(k.beams[:, 2]) - k.points(k.beams[:, 3]), axis=1)
        ends = np.bincount(k.beams[:, 3], minlength=int(k.beams.max()) + 1)
        confluence = int(np.argmax(ends))  # the node every line ends at
        gores = int(ends[confluence])
        assert gores == 28  # the 28 ft canopy's 28 gores (NAVEDTRA 14014 ch. 11)
        per_line = seg.reshape(gores, -1).sum(axis=1)
        np.testing.assert_allclose(per_line, case.canopy.suspension_line_length, rtol=1e-6)
        np.testing.assert_allclose(k.points([confluence])[0], 0.0, atol=1e-12)


def test_the_masses_sum_to_the_case_mass(keyfile, case) -> None:  # type: ignore[no-untyped-def]
    k = keyfile["coarse"]
    ro_cloth = number(k.card("MAT_FABRIC")[1])
    thickness = number(k.card("SECTION_SHELL", 1)[0])
    tri = k.shells[:, 2:5]
    a, b, c = (k.points(tri[:, j]) for j in range(3))
    cloth = ro_cloth * thickness * 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()
    ro_line = number(k.card("MAT_CABLE_DISCRETE_BEAM")[1])
    volume = number(k.card("SECTION_BEAM", 1)[0])
    lines = ro_line * volume * len(k.beams)
    points = sum(m for _, m in k.masses)
    assert len(k.masses) == 3
    assert points + cloth + lines == pytest.approx(case.payload.mass, rel=1e-6)
    # MIL-C-7020 Type I: 1.1 oz/sq.yd = 37.3 g/m^2 on pi/4 (28 ft)^2 = 57.2 m^2 -> 2.13 kg
    assert cloth == pytest.approx(1.1 * 28.349523125 / 836.12736 * 57.205, rel=2e-3)


def test_the_air_box_encloses_the_full_canopy(keyfile, written, case) -> None:  # type: ignore[no-untyped-def]
    d0 = case.canopy.nominal_diameter
    reach = case.canopy.suspension_line_length + written["coarse"][0].canopy.radius
    dp = lookup("flat-circular").projected_diameter_ratio * d0  # Knacke Table 5-1
    for name in ("coarse", "flat", "medium"):
        k = keyfile[name]
        inner = k.solids[k.solid_pid == 3]  # air, inside the ambient layer
        box = k.points(inner.ravel())
        lo, hi = box.min(axis=0), box.max(axis=0)
        structure = k.points(np.unique(np.r_[k.shells[:, 2:6].ravel(), k.beams[:, 2:4].ravel()]))
        assert np.all(structure > lo) and np.all(structure < hi), name
        # the inflated canopy: diameter D_p anywhere from the confluence to the apex's reach
        assert min(-lo[0], hi[0], -lo[1], hi[1]) > dp / 2, name
        assert lo[2] < 0 < reach < hi[2], name


def test_ambient_layer_wraps_the_air(keyfile) -> None:  # type: ignore[no-untyped-def]
    k = keyfile["coarse"]
    parts = k.parts()
    assert set(parts) == {1, 2, 3, 4}
    assert number(k.card("SECTION_SOLID", 0, 1)[2]) == 4  # AET 4 on section 4
    outer = k.points(k.solids[k.solid_pid == 4].ravel())
    inner = k.points(k.solids[k.solid_pid == 3].ravel())
    assert np.all(outer.min(axis=0) < inner.min(axis=0))
    assert np.all(outer.max(axis=0) > inner.max(axis=0))


@pytest.mark.parametrize("mesh", list(MESHES))
def test_every_mesh_option_meets_the_size_rules(case, mesh) -> None:  # type: ignore[no-untyped-def]
    model = build_model(case, mesh=mesh)
    edges = model.canopy.nodes[model.canopy.triangles]
    longest = max(np.linalg.norm(edges[:, i] - edges[:, (i + 1) % 3], axis=1).max()
                  for i in range(3))
    h_a = case.canopy.nominal_diameter / MESHES[mesh]
    assert np.allclose(np.diff(model.ale.x), h_a, rtol=0.05)
    assert longest / NQUAD <= h_a / 2  # C1: two coupling points per ALE element edge
    assert longest <= 0.75 * h_a  # C2
    assert h_a <= lookup("flat-circular").projected_diameter_ratio \
        * case.canopy.nominal_diameter / 10  # C3
    assert all(r.ok for r in model.size_rules())


def test_written_decks_meet_the_size_rules(keyfile, written) -> None:  # type: ignore[no-untyped-def]
    for name in ("coarse", "medium"):
        k, model = keyfile[name], written[name][0]
        tri = k.shells[:, 2:5]
        longest = max(np.linalg.norm(k.points(tri[:, i]) - k.points(tri[:, (i + 1) % 3]),
                                     axis=1).max() for i in range(3))
        hexa = k.points(k.solids[:, :2])
        ale = float(np.linalg.norm(hexa[:, 1] - hexa[:, 0], axis=1).min())
        assert longest / NQUAD <= ale / 2, name
        meta = json.loads((written[name][1] / META_FILE).read_text())
        assert all(r["ok"] for r in meta["size_rules"]) and model.mesh == meta["mesh"]


def test_the_deck_grows_as_the_docs_say(keyfile, written, case) -> None:  # type: ignore[no-untyped-def]
    # docs/dyna.md: each step of --mesh halves the element sizes: about 8 x the air
    # elements, 4 x the cloth elements, and the file grows with the air
    coarse, medium = keyfile["coarse"], keyfile["medium"]
    assert len(medium.solids) / len(coarse.solids) == pytest.approx(8, rel=0.15)
    assert len(medium.shells) / len(coarse.shells) == pytest.approx(4, rel=0.25)
    size = {n: (written[n][1] / DECK_FILE).stat().st_size for n in ("coarse", "medium")}
    assert size["medium"] / size["coarse"] == pytest.approx(8, rel=0.25)
    fine = build_model(case, mesh="fine")
    assert fine.ale.elements / len(medium.solids) == pytest.approx(8, rel=0.15)


def test_the_leakage_curve_gives_the_case_porosity_at_the_dynamic_pressure(keyfile, case) -> None:  # type: ignore[no-untyped-def]
    k = keyfile["coarse"]
    lines = k.blocks["DEFINE_CURVE"][0][1:]
    dp = np.asarray([float(line[:20]) for line in lines])
    u = np.asarray([float(line[20:40]) for line in lines])
    rho, v = case.deployment.density, case.deployment.velocity
    q = 0.5 * rho * v**2
    # C is the through-flow over the inflow speed where dp is the inflow's dynamic pressure
    assert np.interp(q, dp, u) == pytest.approx(case.canopy.effective_porosity * v, rel=1e-9)
    np.testing.assert_allclose(u, case.canopy.effective_porosity * np.sqrt(2 * dp / rho))


def test_folded_and_flat_shapes(written, case) -> None:  # type: ignore[no-untyped-def]
    folded, flat = written["coarse"][0], written["flat"][0]
    assert folded.cloth_area == pytest.approx(flat.cloth_area, rel=1e-12)
    hem_flat = flat.canopy.nodes[flat.canopy.hem]
    assert np.ptp(hem_flat[:, 2]) < 1e-9  # the flat disc
    corners = folded.line_end_points()
    mouth = 2 * np.hypot(corners[:, 0], corners[:, 1]).mean()
    assert mouth == pytest.approx(3 * folded.ale_size, rel=1e-9)  # rule C4


def test_folding_keeps_every_wedge_shape() -> None:
    # valley angle: the two fold lines of a wedge keep its flat apex angle delta
    alpha, delta = math.radians(10.0), math.radians(3.0)
    beta = valley_angle(alpha, delta)
    u = np.array([math.sin(alpha), 0.0, -math.cos(alpha)])
    w = np.array([math.sin(beta) * math.cos(delta), math.sin(beta) * math.sin(delta),
                  -math.cos(beta)])
    assert math.acos(u @ w) == pytest.approx(delta, rel=1e-12)
    mesh = canopy_mesh(8.5344, 28, 0.2, folded=True, mouth_diameter=1.0, apex_z=0.0)
    flat = np.c_[mesh.flat_nodes, np.zeros(len(mesh.flat_nodes))]
    np.testing.assert_allclose(triangle_areas(mesh.nodes, mesh.triangles),
                               triangle_areas(flat, mesh.triangles), rtol=1e-9, atol=1e-12)


def test_bad_inputs_are_input_errors(case) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(InputError, match="--gores"):
        build_model(case, gores=7)
    with pytest.raises(InputError, match="--end-time"):
        build_model(case, end_time=0.1)
    with pytest.raises(InputError, match="effective_porosity"):
        build_model(case.with_changes(**{"canopy.effective_porosity": None}))
    with pytest.raises(InputError, match="suspension_line_length"):
        build_model(case.with_changes(**{"canopy.suspension_line_length": 1.0}), folded=False)
    with pytest.raises(InputError, match="payload.mass"):
        build_model(case.with_changes(**{"payload.mass": 3.0}))
    with pytest.raises(InputError, match="--fabric"):
        build_model(case, fabric_key="silk")
    with pytest.raises(InputError, match="flat circular canopy only"):
        build_model(case.with_changes(**{"canopy.type": "ringslot"}))


def test_cli_refuses_a_full_directory_and_writes_nothing_on_failure(
        tmp_path, capsys, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    full = tmp_path / "full"
    full.mkdir()
    (full / "keep.txt").write_text("x")
    code, _, err = run_cli(["dyna", str(C9), "-o", str(full)], capsys, monkeypatch)
    assert code == 2 and "does not exist yet" in err
    code, _, err = run_cli(["dyna", str(C9), "-o", str(tmp_path / "d"), "--mesh", "huge"],
                           capsys, monkeypatch)
    assert code == 2 and "--mesh" in err and not (tmp_path / "d").exists()

    import parafill.interop.dyna.readme as readme

    def broken(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise RuntimeError("disk full")

    monkeypatch.setattr(readme, "readme_text", broken)
    with pytest.raises(RuntimeError):
        write_deck_dir(build_model(example_case("c9")), tmp_path / "half")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["full"]


def test_cli_writes_a_deck_with_the_options_given(tmp_path, capsys, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "deck"
    code, stdout, err = run_cli(["dyna", str(C9), "-o", str(out), "--flat", "--gores", "24",
                                 "--vent-diameter", "18 in", "--end-time", "600 ms"],
                                capsys, monkeypatch)
    assert code == 0, err
    assert "not run here" in stdout
    assert sorted(p.name for p in out.iterdir()) == ["README.md", "model.k", "parafill-dyna.json"]
    meta = json.loads((out / META_FILE).read_text())
    assert (meta["gores"], meta["shape"], meta["end_time_s"]) == (24, "flat", pytest.approx(0.6))
    k = KeyFile(out / DECK_FILE)
    assert number(k.card("CONTROL_TERMINATION")[0]) == pytest.approx(0.6)
    # an 18 in vent, cut at the mesh level nearest to it: the cloth is S0 less the vent
    s0 = math.pi / 4 * 8.5344**2
    tri = k.shells[:, 2:5]
    a, b, c = (k.points(tri[:, j]) for j in range(3))
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()
    levels = math.ceil(written_radius(24) / (8.5344 / 32))
    vent_level = round(levels * 18 * 0.0254 / 8.5344)
    assert vent_level >= 1
    assert area == pytest.approx(s0 * (1 - (vent_level / levels) ** 2), rel=1e-9)


def written_radius(gores: int) -> float:
    from parafill.interop.dyna.geometry import gore_polygon_radius

    return gore_polygon_radius(8.5344, gores)


def test_a_typed_case_takes_its_line_length_from_the_catalogue(case) -> None:  # type: ignore[no-untyped-def]
    typed = case.with_changes(**{"canopy.type": "flat-circular",
                                 "canopy.suspension_line_length": None})
    model = build_model(fill_case(typed))  # filled at the input edge, as read_case does
    ratio = lookup("flat-circular").line_length_ratio  # L_s/D0 = 1.0 (docs/catalogue.md)
    assert model.line_length == pytest.approx(ratio * case.canopy.nominal_diameter)
    assert any("catalogue" in a for a in model.assumptions)
