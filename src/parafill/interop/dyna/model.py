"""The FSI model of a case, as numbers: geometry, masses, air, mesh sizes, end time.

:func:`build_model` gathers everything the deck needs from a :class:`Case` (and the
options of ``parafill dyna``) and checks it; :mod:`.deck` turns it into keywords.
Nothing here imports the keyword library.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...errors import InputError
from ...inputs import Case, nearest
from .geometry import AleGrid, CanopyMesh, ale_grid, canopy_mesh, edge_lengths, triangle_areas
from .materials import DEFAULT_FABRIC, LINE_TYPE_III, Fabric, Line, fabric, leakage_curve

#: ALE elements across the nominal diameter, by ``--mesh``. The deck's element count
#: grows with the cube of this number (the air) and the canopy's with its square.
MESHES: dict[str, int] = {"coarse": 16, "medium": 32, "fine": 64}
#: Canopy element size as a fraction of the ALE element size (rule C2 below).
CANOPY_TO_ALE = 0.5
#: Coupling points per canopy segment edge (*CONSTRAINED_LAGRANGE_IN_SOLID NQUAD).
NQUAD = 3
#: Gore width at the skirt [m] of the cited 28 ft canopy: pi x 28 ft / 28 gores
#: (28 gores on 28 ft, NAVEDTRA 14014 ch. 11, navyaviation.tpub.com). A case gives no
#: gore count: parafill keeps this width (rounded to an even count, at least 8).
REFERENCE_GORE_WIDTH = math.pi * 28 * 0.3048 / 28
#: Projected over nominal diameter of the inflated flat circular canopy, used to size
#: the air domain when the case names no catalogue type (Knacke Table 5-1, midrange;
#: parafill's catalogue, flat-circular).
DEFAULT_PROJECTED_RATIO = 0.685
#: End time over the seed model's fill time, when --end-time is not given.
END_TIME_FACTOR = 1.5
#: Mouth diameter of the folded canopy, in ALE elements (rule C4).
MOUTH_ALE_ELEMENTS = 3.0
#: Half-width of the air box over D0; its upstream length and wake over D0.
BOX_HALF_WIDTH, BOX_UPSTREAM, BOX_WAKE = 0.75, 0.25, 0.5
GAMMA_AIR = 1.4  #: ratio of specific heats of air (ideal diatomic gas)


@dataclass(frozen=True)
class SizeRule:
    """One element-size rule: its name, the statement, the value and the limit."""

    name: str
    statement: str
    value: float
    limit: float

    @property
    def ok(self) -> bool:
        return self.value <= self.limit * (1 + 1e-9)


@dataclass(frozen=True)
class DynaModel:
    """Everything the deck holds, SI. Lengths [m], masses [kg], times [s], pressures [Pa]."""

    case_name: str
    mesh: str
    folded: bool
    gores: int
    nominal_diameter: float
    line_length: float
    vent_diameter: float
    canopy: CanopyMesh
    line_segments: int
    fabric: Fabric
    line: Line
    ale: AleGrid
    ale_size: float
    canopy_size: float
    air_density: float
    air_pressure: float
    velocity: float
    total_mass: float
    canopy_mass: float
    lines_mass: float
    payload_mass: float
    seed_fill_time: float
    end_time: float
    full_volume: float
    projected_diameter_full: float
    leakage_pressure: tuple[float, ...]
    leakage_speed: tuple[float, ...]
    effective_porosity: float
    assumptions: tuple[str, ...] = field(default=())

    @property
    def cloth_area(self) -> float:
        return float(triangle_areas(self.canopy.nodes, self.canopy.triangles).sum())

    @property
    def payload_spread(self) -> float:
        """Distance [m] of the payload's three mass nodes from the confluence."""
        return 0.05 * self.nominal_diameter

    def line_end_points(self) -> np.ndarray:
        """(gores, 3): each line's canopy end (a gore corner at the skirt)."""
        return self.canopy.nodes[self.canopy.corners]

    def size_rules(self) -> list[SizeRule]:
        """The coupling's element-size rules, evaluated on this model (docs/dyna.md)."""
        edges = edge_lengths(self.canopy.nodes, self.canopy.triangles)
        h_a = self.ale_size
        mouth = 2 * float(np.hypot(*self.line_end_points()[:, :2].T).mean())
        rules = [
            SizeRule("C1", "coupling points per ALE element edge >= 2: longest canopy edge / "
                     f"NQUAD ({NQUAD}) <= ALE size / 2", float(edges.max()) / NQUAD, h_a / 2),
            SizeRule("C2", "canopy elements no coarser than the air's: longest canopy edge "
                     "<= 1.5 x ALE size / 2", float(edges.max()), 1.5 * h_a * CANOPY_TO_ALE),
            SizeRule("C3", "the inflated canopy spans >= 10 ALE elements: ALE size <= "
                     "D_p / 10", h_a, self.projected_diameter_full / 10),
        ]
        if self.folded:
            rules.append(SizeRule("C4", "the folded mouth spans >= 3 ALE elements: 3 x ALE "
                                  "size <= mouth diameter", MOUTH_ALE_ELEMENTS * h_a, mouth))
        return rules


def default_gores(nominal_diameter: float) -> int:
    """An even gore count keeping the cited 28 ft canopy's gore width (at least 8)."""
    return max(8, 2 * round(math.pi * nominal_diameter / REFERENCE_GORE_WIDTH / 2))


def ambient_pressure(case: Case) -> float:
    """Air pressure [Pa] at deployment, US Standard Atmosphere 1976 (ambiance): at the
    case's altitude, or at the altitude whose density is the case's (sigma given)."""
    from ambiance import Atmosphere
    from scipy.optimize import brentq

    from ...atmosphere import ALTITUDE_MAX_M, ALTITUDE_MIN_M

    dep = case.deployment
    if dep.altitude is not None:
        height = float(dep.altitude)
    else:
        target = dep.density

        def gap(h: float) -> float:
            return float(Atmosphere([h]).density[0]) - target

        if gap(ALTITUDE_MIN_M) < 0 or gap(ALTITUDE_MAX_M) > 0:
            raise InputError("deployment.density_ratio", dep.density_ratio,
                             "must be a density of the US Standard Atmosphere 1976 (the deck "
                             "needs the pressure there)")
        height = brentq(gap, ALTITUDE_MIN_M, ALTITUDE_MAX_M, xtol=0.01)
    return float(Atmosphere([height]).pressure[0])


def build_model(case: Case, mesh: str = "coarse", folded: bool = True,
                end_time: float | None = None, gores: int | None = None,
                vent_diameter: float | None = None, fabric_key: str = DEFAULT_FABRIC) -> DynaModel:
    """The FSI model of ``case`` (filled from the catalogue at the input edge, as
    parafill.read_case does); InputError for what the deck cannot be built from."""
    from ...solve.mass_balance import solve_mass_balance

    if mesh not in MESHES:
        raise InputError("--mesh", mesh, "must be one of " + ", ".join(MESHES)
                         + nearest(mesh, MESHES))
    can = case.canopy
    d0 = float(can.nominal_diameter)
    line_length = can.require("suspension_line_length", "FSI deck")
    c = can.require("effective_porosity", "FSI deck's cloth leakage")
    n = default_gores(d0) if gores is None else int(gores)
    if not 8 <= n <= 200 or n % 2:
        raise InputError("--gores", gores, "must be an even number from 8 to 200")
    vent = vent_diameter
    if vent is None:
        lam = can.geometric_porosity
        vent = d0 * math.sqrt(lam / 100.0) if lam is not None else 0.0
    if not 0.0 <= vent < 0.5 * d0:
        raise InputError("--vent-diameter", vent, f"must be from 0 to half the nominal diameter "
                         f"({0.5 * d0:g} m)")
    fab = fabric(fabric_key)
    seed = solve_mass_balance(case)
    t_end = END_TIME_FACTOR * seed.fill_time_s if end_time is None else float(end_time)
    if not (math.isfinite(t_end) and seed.fill_time_s < t_end <= 100 * seed.fill_time_s):
        raise InputError("--end-time", end_time, "must be past the seed model's fill time "
                         f"{seed.fill_time_s:.4g} s (and at most 100 times it)")
    ratio = DEFAULT_PROJECTED_RATIO
    if can.type is not None:
        if can.type != "flat-circular":
            raise InputError("canopy.type", can.type, "the FSI deck models a flat circular "
                             "canopy only (type 'flat-circular', or no type)")
        filled = case.catalogue  # the type's values, filled at the input edge
        if filled is None or filled.canopy_type != can.type:
            raise InputError("canopy.type", can.type, "the case was not filled from the "
                             "catalogue: read it with parafill.read_case, or fill it with "
                             "parafill.catalogue.fill_case")
        ratio = filled.projected_diameter_ratio or ratio
    h_a = d0 / MESHES[mesh]
    h_c = CANOPY_TO_ALE * h_a
    mouth = MOUTH_ALE_ELEMENTS * h_a
    probe = canopy_mesh(d0, n, h_c, folded=folded, mouth_diameter=mouth, apex_z=0.0,
                        vent_diameter=vent)
    corner = probe.nodes[probe.corners[0]]
    corner_r = float(math.hypot(corner[0], corner[1]))
    if line_length <= corner_r:
        raise InputError("canopy.suspension_line_length", line_length,
                         f"must be longer than the skirt's radius {corner_r:.4g} m in the "
                         f"{'folded' if folded else 'flat'} shape (lines could not reach it)")
    apex_z = math.sqrt(line_length**2 - corner_r**2) - float(corner[2])
    canopy = canopy_mesh(d0, n, h_c, folded=folded, mouth_diameter=mouth, apex_z=apex_z,
                         vent_diameter=vent)
    z_top = max(apex_z, line_length + canopy.radius) + BOX_WAKE * d0
    ale = ale_grid(BOX_HALF_WIDTH * d0, -BOX_UPSTREAM * d0, z_top, h_a)
    rho = case.deployment.density
    area = float(triangle_areas(canopy.nodes, canopy.triangles).sum())
    canopy_mass = fab.areal_density * area
    lines_mass = n * line_length * LINE_TYPE_III.linear_density
    total = float(case.payload.mass)
    payload_mass = total - canopy_mass - lines_mass
    if payload_mass <= 0:
        raise InputError("payload.mass", total, f"must exceed the cloth and lines' mass "
                         f"{canopy_mass + lines_mass:.4g} kg (payload.mass is the whole system)")
    q = 0.5 * rho * case.deployment.velocity**2
    pressures, speeds = leakage_curve(c, rho, 4.0 * q)
    return DynaModel(
        case_name=case.name, mesh=mesh, folded=folded, gores=n, nominal_diameter=d0,
        line_length=line_length, vent_diameter=canopy.vent_level / canopy.levels * d0,
        canopy=canopy, line_segments=max(4, math.ceil(line_length / (2 * h_c))), fabric=fab,
        line=LINE_TYPE_III, ale=ale, ale_size=h_a, canopy_size=h_c, air_density=rho,
        air_pressure=ambient_pressure(case), velocity=float(case.deployment.velocity),
        total_mass=total, canopy_mass=canopy_mass, lines_mass=lines_mass,
        payload_mass=payload_mass, seed_fill_time=seed.fill_time_s, end_time=t_end,
        full_volume=seed.full_volume_m3, projected_diameter_full=ratio * d0,
        leakage_pressure=tuple(pressures), leakage_speed=tuple(speeds), effective_porosity=c,
        assumptions=tuple(_assumptions(case, gores, vent_diameter, can.geometric_porosity)))


def _assumptions(case: Case, gores: int | None, vent: float | None,
                 lam: float | None) -> list[str]:
    out = []
    if gores is None:
        out.append("gore count: the case gives none; parafill keeps the 28 ft canopy's gore "
                   "width (pi x 28 ft / 28 gores; give --gores to set it)")
    if vent is None and lam is None:
        out.append("no vent: the case gives no geometric porosity (give --vent-diameter)")
    if "suspension_line_length" in case.catalogue_supplied:
        out.append("suspension-line length from the catalogue's L_s/D0")
    return out
