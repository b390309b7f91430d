"""The LS-DYNA keyword deck of a :class:`~.model.DynaModel`, written with PyDyna's
keyword classes (``ansys-dyna-core``, the ``parafill[dyna]`` extra; no solver needed).

:func:`make_deck` returns the ``Deck`` and the numbering the results reader needs;
:func:`write_deck_dir` writes ``DIR`` (``model.k``, ``parafill-dyna.json``,
``README.md``) complete or not at all. Each keyword and why: docs/dyna.md.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import InputError
from ...io.atomic import atomic_directory
from . import readme
from .model import GAMMA_AIR, NQUAD, DynaModel

#: Name of the deck and of the description the results reader reads, in DIR.
DECK_FILE, META_FILE, README_FILE = "model.k", "parafill-dyna.json", "README.md"
#: Part ids.
CANOPY, LINES, AIR, AMBIENT = 1, 2, 3, 4
#: Set ids: part sets, node sets, beam set.
PSET_CANOPY, PSET_AIR = 1, 2
NSET_MONITOR, NSET_CONFLUENCE, NSET_STRUCTURE, NSET_PAYLOAD = 1, 2, 3, 4
BSET_RISER = 1
#: Curve id of the cloth's leakage; cross-section id of the riser force.
CURVE_LEAKAGE, SECTION_RISER = 1, 1
#: Output intervals: d3plot states and ASCII history points over the end time.
D3PLOT_STATES, HISTORY_POINTS = 100, 400
#: Time-step scale factor (parafill's choice: below LS-DYNA's default 0.9 for coupled ALE).
TSSFAC = 0.67


def _kwd() -> Any:
    try:
        from ansys.dyna.core import keywords
    except ImportError:  # pragma: no cover - the extra is installed in CI
        raise InputError("parafill dyna", "ansys-dyna-core", "needs the optional package "
                         "ansys-dyna-core", "pip install 'parafill[dyna]'") from None
    return keywords


@dataclass(frozen=True)
class Numbering:
    """LS-DYNA ids the results reader needs: the monitor grid (meridian x level node
    ids), the confluence node, the payload's mass nodes."""

    monitor_grid: list[list[int]]
    confluence: int
    payload_nodes: list[int]
    canopy_nodes: int
    line_nodes: int
    ale_nodes: int
    shells: int
    beams: int
    solids: int


def monitor_grid(model: DynaModel) -> list[list[int]]:
    """0-based canopy node indices: gore corners and gore centres (meridians) at about 16
    levels from the apex (or vent edge) to the skirt, for volume and projected diameter."""
    c = model.canopy
    first = c.vent_level
    step = max(1, math.ceil((c.levels - first) / 16))
    levels = sorted(set(range(first, c.levels + 1, step)) | {c.levels})
    rays = range(0, len(c.ray_nodes), c.pleats)
    return [[c.ray_nodes[k][i] for i in levels] for k in rays]


def make_deck(model: DynaModel) -> tuple[Any, Numbering]:
    """The deck of ``model`` and its numbering."""
    import pandas as pd
    from ansys.dyna.core import Deck

    kw = _kwd()
    deck = Deck()
    deck.title = f"parafill FSI inflation: {model.case_name} ({model.mesh}, " \
                 f"{'folded' if model.folded else 'flat'})"
    c = model.canopy
    n_canopy = len(c.nodes)
    # lines: from each gore corner to the confluence (the origin), interior nodes
    ends = model.line_end_points()
    seg = model.line_segments
    frac = np.arange(1, seg) / seg
    line_xyz = (ends[:, None, :] * (1 - frac)[None, :, None]).reshape(-1, 3)
    first_line = n_canopy + 1
    confluence = first_line + len(line_xyz)
    a = model.payload_spread
    payload_xyz = np.asarray([[a, 0, 0], [-a / 2, a * math.sqrt(3) / 2, 0],
                              [-a / 2, -a * math.sqrt(3) / 2, 0]])
    payload = [confluence + 1 + i for i in range(3)]
    first_ale = payload[-1] + 1
    ale_xyz = model.ale.node_xyz()
    xyz = np.vstack([c.nodes, line_xyz, np.zeros((1, 3)), payload_xyz, ale_xyz])
    nodes = kw.Node()
    nodes.nodes = pd.DataFrame({"nid": np.arange(1, len(xyz) + 1), "x": xyz[:, 0],
                                "y": xyz[:, 1], "z": xyz[:, 2]})

    shells = kw.ElementShell()
    t = c.triangles + 1
    n_sh = len(t)
    shells.elements = pd.DataFrame({"eid": np.arange(1, n_sh + 1), "pid": CANOPY,
                                    "n1": t[:, 0], "n2": t[:, 1], "n3": t[:, 2], "n4": t[:, 2]})
    # beams: per line, corner -> interior nodes -> confluence
    starts, stops, riser = [], [], []
    for line in range(model.gores):
        chain = [int(c.corners[line]) + 1,
                 *range(first_line + line * (seg - 1), first_line + (line + 1) * (seg - 1)),
                 confluence]
        starts += chain[:-1]
        stops += chain[1:]
        riser.append(n_sh + len(starts))
    beams = kw.ElementBeam()
    n_bm = len(starts)
    beams.elements = pd.DataFrame({"eid": np.arange(n_sh + 1, n_sh + n_bm + 1), "pid": LINES,
                                   "n1": starts, "n2": stops})
    hexes = model.ale.hexes() + first_ale
    ambient = model.ale.boundary_layer()
    solids = kw.ElementSolid()
    first_solid = n_sh + n_bm + 1
    solids.elements = pd.DataFrame({"eid": np.arange(first_solid, first_solid + len(hexes)),
                                    "pid": np.where(ambient, AMBIENT, AIR),
                                    **{f"n{j + 1}": hexes[:, j] for j in range(8)}})

    deck.extend([*_control(kw, model), *_parts(kw, model), *_materials(kw, model),
                 nodes, shells, beams, solids])
    for i, nid in enumerate(payload):
        deck.append(kw.ElementMass(eid=i + 1, nid=nid, mass=model.payload_mass / 3))
    grid0 = monitor_grid(model)
    grid = [[i + 1 for i in row] for row in grid0]
    monitored = sorted({n for row in grid for n in row} | {confluence, *payload})
    structure = list(range(1, first_ale))
    deck.extend([
        _node_set(kw, NSET_MONITOR, monitored), _node_set(kw, NSET_CONFLUENCE, [confluence]),
        _node_set(kw, NSET_STRUCTURE, structure),
        _node_set(kw, NSET_PAYLOAD, [confluence, *payload]),
        kw.SetPartList(sid=PSET_CANOPY, parts=[CANOPY]),
        kw.SetPartList(sid=PSET_AIR, parts=[AIR, AMBIENT]),
    ])
    riser_set = kw.SetBeam(sid=BSET_RISER)
    riser_set.element = riser
    rigid = kw.ConstrainedNodalRigidBody()
    rigid.constrained_nodal_rigid_bodies = pd.DataFrame({"pid": [10], "nsid": [NSET_PAYLOAD]})
    deck.extend([riser_set, rigid, *_air_and_coupling(kw, model, payload), *_output(kw, model)])
    numbering = Numbering(monitor_grid=grid, confluence=confluence, payload_nodes=payload,
                          canopy_nodes=n_canopy, line_nodes=len(line_xyz), ale_nodes=len(ale_xyz),
                          shells=n_sh, beams=n_bm, solids=len(hexes))
    return deck, numbering


def _node_set(kw: Any, sid: int, ids: list[int]) -> Any:
    s = kw.SetNodeList(sid=sid)
    s.nodes = list(ids)
    return s


def _control(kw: Any, m: DynaModel) -> list[Any]:
    return [kw.ControlTermination(endtim=m.end_time),
            kw.ControlTimestep(tssfac=TSSFAC),
            kw.ControlAle(dct=-1, nadv=1, meth=2, pref=m.air_pressure)]


def _parts(kw: Any, m: DynaModel) -> list[Any]:
    import pandas as pd

    t = m.fabric.thickness
    part = kw.Part()
    part.parts = pd.DataFrame({
        "heading": ["canopy cloth", "suspension lines", "air", "air, ambient boundary layer"],
        "pid": [CANOPY, LINES, AIR, AMBIENT], "secid": [1, 2, 3, 4], "mid": [1, 2, 3, 3],
        "eosid": [0, 0, 1, 1]})
    seg_len = m.line_length / m.line_segments
    return [part,
            kw.SectionShell(secid=1, elform=9, nip=1, t1=t, t2=t, t3=t, t4=t),
            kw.SectionBeam(secid=2, elform=6, vol=m.line.area * seg_len, iner=0.0,
                           ca=m.line.area),
            kw.SectionSolid(secid=3, elform=11),
            kw.SectionSolid(secid=4, elform=11, aet=4)]


def _materials(kw: Any, m: DynaModel) -> list[Any]:
    f, line = m.fabric, m.line
    return [
        kw.MatFabric(mid=1, ro=f.density, ea=f.youngs_modulus, eb=f.youngs_modulus,
                     prba=f.poisson_ratio, prab=f.poisson_ratio, cse=1.0, damp=0.05, aopt=0.0),
        kw.MatCableDiscreteBeam(mid=2, ro=line.fibre_density,
                                e=line.axial_stiffness / line.area),
        kw.MatNull(mid=3, ro=m.air_density, pc=0.0),
        kw.EosLinearPolynomial(eosid=1, c4=GAMMA_AIR - 1, c5=GAMMA_AIR - 1,
                               e0=m.air_pressure / (GAMMA_AIR - 1), v0=1.0),
    ]


def _air_and_coupling(kw: Any, m: DynaModel, payload: list[int]) -> list[Any]:
    import pandas as pd

    group = kw.AleReferenceSystemGroup(sid=PSET_AIR, stype=0, prtype=5, prid=1)
    # PyDyna 0.12.1 repeats card 1 of this keyword as its cards 2 and 3; LS-DYNA would
    # read them as the PRTYPE 4/7/8 parameters, so only card 1 is written.
    group._cards = group._cards[:1]
    curve = kw.DefineCurve(lcid=CURVE_LEAKAGE, title="cloth leakage: pressure difference "
                           "[Pa] -> through-flow speed [m/s]")
    curve.curves = pd.DataFrame({"a1": m.leakage_pressure, "o1": m.leakage_speed})
    return [
        kw.AleMulti_MaterialGroup(sid=PSET_AIR, idtype=0),
        group,
        kw.AleReferenceSystemNode(id=1, nid1=payload[0], nid2=payload[1], nid3=payload[2]),
        kw.InitialVelocity(nsid=NSET_STRUCTURE, vz=-m.velocity),
        curve,
        kw.ConstrainedLagrangeInSolid(coupid=1, lstrsid=PSET_CANOPY, alesid=PSET_AIR,
                                      lstrstyp=0, alestyp=0, nquad=NQUAD, ctype=4, direc=1,
                                      mcoup=0, start=0.0, end=1e10, pfac=0.1, ileak=2,
                                      pleak=0.1, lcidpor=CURVE_LEAKAGE),
    ]


def _output(kw: Any, m: DynaModel) -> list[Any]:
    dt = m.end_time / HISTORY_POINTS
    return [
        kw.DatabaseBinaryD3Plot(dt=m.end_time / D3PLOT_STATES),
        kw.DatabaseNodout(dt=dt, binary=3),
        kw.DatabaseSecforc(dt=dt, binary=3),
        kw.DatabaseGlstat(dt=dt, binary=3),
        kw.DatabaseHistoryNodeSet(id1=NSET_MONITOR),
        kw.DatabaseCrossSectionSet(csid=SECTION_RISER, nsid=NSET_CONFLUENCE, bsid=BSET_RISER),
    ]


def describe(model: DynaModel, numbering: Numbering) -> dict[str, Any]:
    """The JSON description ``parafill dyna-results`` reads back (SI)."""
    return {
        "format": "parafill-dyna 1", "case": model.case_name, "mesh": model.mesh,
        "shape": "folded" if model.folded else "flat", "gores": model.gores,
        "nominal_diameter_m": model.nominal_diameter,
        "suspension_line_length_m": model.line_length, "velocity_m_s": model.velocity,
        "air_density_kg_m3": model.air_density, "air_pressure_Pa": model.air_pressure,
        "total_mass_kg": model.total_mass, "payload_mass_kg": model.payload_mass,
        "canopy_mass_kg": model.canopy_mass, "lines_mass_kg": model.lines_mass,
        "cloth_area_m2": model.cloth_area, "full_volume_m3": model.full_volume,
        "seed_fill_time_s": model.seed_fill_time, "end_time_s": model.end_time,
        "ale_element_m": model.ale_size, "canopy_element_m": model.canopy_size,
        "monitor_grid": numbering.monitor_grid, "confluence_node": numbering.confluence,
        "payload_nodes": numbering.payload_nodes, "riser_section": SECTION_RISER,
        "counts": {"canopy_nodes": numbering.canopy_nodes, "line_nodes": numbering.line_nodes,
                   "ale_nodes": numbering.ale_nodes, "shells": numbering.shells,
                   "beams": numbering.beams, "solids": numbering.solids},
        "size_rules": [{"rule": r.name, "statement": r.statement, "value": r.value,
                        "limit": r.limit, "ok": r.ok} for r in model.size_rules()],
        "assumptions": list(model.assumptions),
    }


def write_deck_dir(model: DynaModel, out_dir: str | Path) -> Path:
    """Write ``DIR/model.k``, ``DIR/parafill-dyna.json`` and ``DIR/README.md``; the
    directory is complete or absent (parafill.io.atomic)."""

    bad = [r for r in model.size_rules() if not r.ok]
    if bad:
        raise InputError("--mesh", model.mesh, "gives elements outside the coupling's size "
                         "rules: " + "; ".join(f"{r.name} ({r.statement}: {r.value:.4g} > "
                                               f"{r.limit:.4g})" for r in bad))
    deck, numbering = make_deck(model)
    with atomic_directory(out_dir, field="-o") as tmp:
        deck.export_file(str(tmp / DECK_FILE))
        (tmp / META_FILE).write_text(json.dumps(describe(model, numbering), indent=1) + "\n",
                                     encoding="utf-8")
        (tmp / README_FILE).write_text(readme.readme_text(model, numbering), encoding="utf-8")
    return Path(out_dir)
