"""A case reduced to the two-body method's inputs: :class:`TwoBodyProblem`.

The canopy's inflation (drag area, fill constant, growth exponent, overinflation,
reefing stages, the atmosphere and the ground) is the drag-area-growth method's own
set-up, :class:`parafill.solve.trajectory.setup.TrajectoryProblem`, so that the two
methods agree in the rigid limit. Beside it, with each value's source recorded and
every assumption said in the notes:

- canopy mass: ``canopy.mass``, else the cloth estimate of
  :func:`parafill.models.two_body.cloth_mass` (MIL-C-7020H 1.1 oz/yd^2 cloth);
- the riser: ``[riser]`` (length; stiffness EA, or a catalogue material, or a rated
  load with its elongation; damping ratio). Without a length, the suspension lines'
  length (case or catalogue), else D0. Without a stiffness, the suspension lines:
  Z cords of MIL-C-5040H type III nylon (550 lbf at 30 %) in parallel, Z the fewest
  (at least 4) whose rated strengths add up to the steady drag at line stretch,
  q (C_D S) -- parafill's assumption, said in the notes. A given riser is the whole
  connection: to add the lines' stretch, give the series stiffness (docs/two-body.md);
- damping ratio: ``riser.damping_ratio``, else 0 (the handbook's undamped snatch
  model, AFFDL-TR-78-151 p. 337; the larger first peak);
- ``[model] two_body_inflation = "mass_balance"``: the seed model's fill time t_f and
  its projected-diameter history D_p = (2 D0/pi) (t/t_f)^(1/2) (paper Eq 6), so the
  drag area (C_D S)max (D_p/D_pmax)^2 = (C_D S)max t/t_f (paper Eq 19).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...constants import G0
from ...errors import InputError
from ...filled import CatalogueValues, Material
from ...inputs import Case
from ...models import two_body as tb
from ..trajectory.setup import TrajectoryProblem, TrajectorySettings

#: Fewest suspension lines assumed.
MIN_LINES: int = 4
#: Why a case or arrays not filled at the input edge cannot give the riser.
NOT_FILLED: str = ("the riser material or the cord assumed for the suspension lines comes "
                   "from the catalogue, and this case was not filled from it: read it with "
                   "parafill.read_case, run it through parafill.predict, or fill it with "
                   "parafill.catalogue.fill_case")
#: A cord of no strength, standing in where arrays that were not filled assume no cords.
PLACEHOLDER_CORD = Material(key="", name="", rated_load=1.0, rated_load_lbf=1.0,
                            elongation_at_rated_load=1.0, elongation_at_break=1.0)


@dataclass(frozen=True)
class TwoBodySettings:
    """Integrator settings: rtol, the one-case solver's error per step relative to each
    state's characteristic size (:meth:`TwoBodyProblem.error_scales`; solve_ivp's own
    relative tolerance is set to its floor), kernel_rtol the same for the compiled
    kernel (batch, sweeps, Monte Carlo), atol_scale an absolute floor added to both
    (times the same sizes), method (solve_ivp), gravity [m/s^2]; settle_fill_times:
    the run goes on this many of the last stage's fill times after the opening has
    ended; history_subdivisions: samples inside each integrator step in the histories;
    max_rhs_evaluations: the budget of one run (SolverError beyond it);
    max_half_periods: the most riser half-periods pi sqrt(m_eff/k) a run may span (a
    SolverError before integrating: the explicit integrator resolves every
    oscillation); trajectory: the drag-area-growth settings the set-up shares
    (ramp-down fraction, stage diameters, fill-time bound)."""

    rtol: float = 1e-10
    kernel_rtol: float = 1e-9
    atol_scale: float = 1e-13
    method: str = "DOP853"
    gravity: float = G0
    settle_fill_times: float = 1.0
    history_subdivisions: int = 4
    max_rhs_evaluations: int = 100_000
    max_half_periods: float = 2.0e4
    trajectory: TrajectorySettings = TrajectorySettings()


@dataclass(frozen=True)
class TwoBodyProblem:
    """The case in SI floats: rigid (the drag-area-growth set-up: stages, j, C_k, the
    deployment); canopy_mass, body_mass [kg]; body_drag_area [m^2]; riser_length [m];
    riser_stiffness [N] EA; damping_ratio [-]; snatch_velocity [m/s]; inflation
    ("drag_area_growth" or "mass_balance"); seed_fill_time [s] (mass_balance only);
    elongation_at_break [-] and rated_load [N] of the riser (None: not known);
    sources; notes (set-up warnings)."""

    rigid: TrajectoryProblem
    canopy_mass: float
    body_mass: float
    body_drag_area: float
    riser_length: float
    riser_stiffness: float
    damping_ratio: float
    snatch_velocity: float
    inflation: str = "drag_area_growth"
    seed_fill_time: float | None = None
    elongation_at_break: float | None = None
    rated_load: float | None = None
    sources: tuple[tuple[str, str], ...] = ()
    notes: tuple[str, ...] = ()

    @property
    def spring_constant(self) -> float:
        """k = EA / L [N/m]."""
        return tb.riser_spring_constant(self.riser_stiffness, self.riser_length)

    @property
    def effective_mass(self) -> float:
        """m_eff = m_c m_b / (m_c + m_b) [kg] (no apparent mass: none at line stretch)."""
        return tb.reduced_mass(self.canopy_mass, self.body_mass)

    def error_scales(self) -> tuple[float, ...]:
        """The characteristic size of each component of the integrated state (p_c [kg
        m/s], r_c - r_b [m], v_b [m/s], r_b [m]): the tolerance on each is rtol times it.
        The canopy's momentum m_c v_L (at line stretch, before it carries air: the
        smallest; an error in it is an error in the canopy's speed); the body's speed
        v_L; its position the riser's length (at least 1 m); the riser's vector, whose
        length minus L is the extension: the extension under the smaller load scale,
        the snatch dv sqrt(k m_eff) (taken at no less than 5 % of the drag) or the
        steady drag at line stretch q (C_D S):
        x_ref = min(q (C_D S), max(dv sqrt(k m_eff), 0.05 q (C_D S))) / k."""
        r = self.rigid
        v0 = r.velocity
        drag = 0.5 * r.density * v0 * v0 * r.full_drag_area
        k = self.spring_constant
        snatch = self.snatch_velocity * math.sqrt(k * self.effective_mass)
        x_ref = min(drag, max(snatch, 0.05 * drag)) / k
        p = self.canopy_mass * v0
        length = max(self.riser_length, 1.0)
        return (p, p, x_ref, x_ref, v0, v0, length, length)

    @property
    def damping(self) -> float:
        """c = 2 zeta sqrt(k m_eff) [N s/m]."""
        return tb.damping_coefficient(self.damping_ratio, self.spring_constant,
                                      self.effective_mass)

    @classmethod
    def from_case(cls, case: Case, settings: TwoBodySettings | None = None
                  ) -> TwoBodyProblem | None:
        """The problem, or None when the case has no drag area or fill constant."""
        return _problem(case, settings or TwoBodySettings())


def _problem(case: Case, st: TwoBodySettings) -> TwoBodyProblem | None:
    rigid = TrajectoryProblem.from_case(case, st.trajectory)
    if rigid is None:
        return None
    sources = list(rigid.sources)
    notes = list(rigid.notes)
    d0 = case.canopy.nominal_diameter
    if case.canopy.mass is not None:
        m_c = float(case.canopy.mass)
        sources.append(("canopy.mass", "case"))
    else:
        m_c = tb.cloth_mass(d0)
        sources.append(("canopy.mass", "assumed"))
        notes.append(f"no canopy.mass in the case: {m_c:.4g} kg estimated from the cloth "
                     f"area pi D0^2/4 at {tb.CLOTH_AREAL_DENSITY_KG_M2 * 1000:.4g} g/m^2 "
                     "(1.1 oz/yd^2, MIL-C-7020H type I); lines, tapes and bag are not in it")
        if not m_c < case.payload.mass:
            raise InputError("canopy.mass", None, f"the cloth estimate {m_c:.4g} kg is not "
                             f"less than payload.mass = {case.payload.mass:g} kg (the whole "
                             "system); give canopy.mass")
    dep = case.deployment
    if dep.snatch_velocity > dep.velocity:
        raise InputError("deployment.snatch_velocity", dep.snatch_velocity,
                         f"must be at most deployment.velocity = {dep.velocity:g} m/s (the "
                         "canopy pack cannot fly backwards at line stretch)")
    length, ea, elong, rated = _riser(case, rigid, sources, notes)
    zeta = case.riser.damping_ratio
    if zeta is None:
        zeta = 0.0
        sources.append(("riser.damping_ratio", "assumed"))
        notes.append("no riser.damping_ratio: 0 assumed (the undamped snatch model of "
                     "AFFDL-TR-78-151 p. 337, the larger first peak)")
    seed_t_f = None
    inflation = case.model.two_body_inflation
    if inflation == "mass_balance":
        seed_t_f = _seed_fill_time(case)
        sources.append(("fill_time", "mass_balance"))
    return TwoBodyProblem(
        rigid=rigid, canopy_mass=m_c, body_mass=case.payload.mass - m_c,
        body_drag_area=case.payload.drag_area, riser_length=length, riser_stiffness=ea,
        damping_ratio=float(zeta), snatch_velocity=dep.snatch_velocity,
        inflation=inflation, seed_fill_time=seed_t_f, elongation_at_break=elong,
        rated_load=rated, sources=tuple(sources), notes=tuple(notes))


def _riser(case: Case, rigid: TrajectoryProblem, sources: list[tuple[str, str]],
           notes: list[str]) -> tuple[float, float, float | None, float | None]:
    """(length [m], EA [N], elongation at break or None, rated load [N] or None)."""
    r = case.riser
    if r.length is not None:
        length = float(r.length)
        sources.append(("riser.length", "case"))
    elif case.canopy.suspension_line_length is not None:
        length = float(case.canopy.suspension_line_length)
        where = ("catalogue" if "suspension_line_length" in case.catalogue_supplied
                 else "case")
        sources.append(("riser.length", f"canopy.suspension_line_length ({where})"))
        notes.append(f"no riser.length: the suspension lines' length {length:.4g} m is the "
                     "connection's length")
    else:
        length = case.canopy.nominal_diameter
        sources.append(("riser.length", "assumed"))
        notes.append(f"no riser.length and no suspension_line_length: L = D0 = {length:.4g} m "
                     "assumed (L_s/D0 = 1, the design default of docs/catalogue.md)")
    if r.stiffness is not None:
        sources.append(("riser.stiffness", "case"))
        return length, float(r.stiffness), None, None
    if r.material is not None:
        filled = case.catalogue
        if filled is None or (filled.riser_material is None
                              and filled.riser_material_error is None):
            raise InputError("riser.material", r.material, NOT_FILLED)
        mat = filled.riser_material
        if mat is None:
            raise InputError("riser.material", r.material, filled.riser_material_error
                             or NOT_FILLED)
        sources.append(("riser.stiffness", f"catalogue ({mat.key})"))
        return length, mat.stiffness, mat.elongation_at_break, mat.rated_load
    if r.rated_load is not None and r.elongation_at_rated_load is not None:
        sources.append(("riser.stiffness", "riser.rated_load / elongation_at_rated_load"))
        return (length, float(r.rated_load) / float(r.elongation_at_rated_load), None,
                float(r.rated_load))
    cord = _filled(case).line_cord
    q = 0.5 * rigid.density * rigid.velocity**2
    count = max(MIN_LINES, math.ceil(q * rigid.full_drag_area / cord.rated_load))
    sources.append(("riser.stiffness", "assumed"))
    notes.append(line_cord_note(cord).format(count, q * rigid.full_drag_area,
                                             count * cord.stiffness))
    return (length, count * cord.stiffness, cord.elongation_at_break,
            count * cord.rated_load)


def line_cord_note(cord: Material) -> str:
    """The template of the assumed-lines note, of (cords, q (C_D S) [N], EA [N])."""
    return ("no riser stiffness: the connection is the suspension lines, assumed {:g} cords "
            f"of {cord.name} ({cord.rated_load_lbf:g} lbf at "
            f"{100 * cord.elongation_at_rated_load:g} %) in parallel, the fewest whose rated "
            "strengths carry q (C_D S) = {:.4g} N (parafill's assumption): EA = {:.4g} N; "
            "give [riser] for a real one")


def _filled(case: Case) -> CatalogueValues:
    """The catalogue's values filled in ``case`` at the input edge; InputError for a
    case that was not filled (read it with parafill.read_case, or run parafill.predict,
    or fill it with parafill.catalogue.fill_case)."""
    if case.catalogue is None:
        raise InputError("riser", None, NOT_FILLED)
    return case.catalogue


def _seed_fill_time(case: Case) -> float:
    """The seed model's fill time for the case (InputError naming what it lacks)."""
    if case.reefing:
        raise InputError("model.two_body_inflation", "mass_balance",
                         "the seed model has no reefing stages: use 'drag_area_growth' "
                         "for a reefed case")
    from ..mass_balance import solve_mass_balance

    for key in ("suspension_line_length", "effective_porosity"):
        case.canopy.require(key, "seed model (model.two_body_inflation = 'mass_balance')")
    return float(solve_mass_balance(case).fill_time_s)
