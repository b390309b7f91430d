"""From an OpenRocket design to parafill's opening loads, one case per deployment.

OpenRocket opens every canopy at once: at a ``recoverydevicedeployment`` event the
parachute's full drag area C_D pi D^2/4 is switched on. parafill takes the state of
the flight at that event and runs every applicable opening method on it.

- :func:`read_ork` reads the file (:mod:`parafill.interop._ork_format`).
- :func:`deployment_states` gives, per simulation and parachute, the state at the
  event: time, altitude above the launch site, total velocity, mass, air density and
  the flight-path angle, each read from the data branch's columns by name and
  linearly interpolated to the event time. OpenRocket schedules the event at the
  trigger time plus the deploy delay (``BasicEventSimulationEngine.java`` lines
  392-393: ``event.getTime() + Math.max(0.001, deployConfig.getDeployDelay())``),
  so the event time already holds the delay and parafill does not add it again.
- :func:`build_case` makes a :class:`parafill.Case` of a state: drag area C_D pi D^2/4,
  nominal diameter D, suspension-line length, the mass, the density as a density
  ratio rho/1.225 (OpenRocket's own atmosphere, which may differ from the standard
  one), the flight-path angle, and a catalogue canopy type (default flat circular)
  for what OpenRocket does not know (fill constant, C_x, growth exponent).
- :func:`analyse_ork` does it all and runs :func:`parafill.pipeline.predict`; a
  dual-deploy design (two canopies opening one after the other on one branch) is
  also run as one drogue-then-main sequence (:mod:`._ork_sequence`).

**Which mass.** The ``Mass`` column of the branch that holds the event: the whole
stage that descends, parachutes, spent motor and every other part included, which is
what hangs under the canopy (parafill's ``payload.mass`` is "the whole suspended
system"). A drogue already open is part of that system and its drag is left out of
the main's fill. When several canopies open at the same time (within
:data:`SIMULTANEOUS_S`) on one branch, each gets the share of the mass in proportion to
its drag area, so that every canopy has the ballistic parameter of the cluster.
"""

from __future__ import annotations

import json
import math
import os
import re
import unicodedata
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..atmosphere import density
from ..catalogue import lookup
from ..constants import G0, RHO0
from ..errors import InputError, ParafillError, check_path, check_type
from ..inputs import MAX_NAME_LENGTH, Canopy, Case, Deployment, Payload
from ..io.atomic import make_directory, write_text_atomic
from ..io.case_file import case_to_toml
from ..pipeline import Prediction, predict
from ._ork_format import (
    DEFAULT_PARACHUTE_CD,
    DataBranch,
    DeployConfig,
    OrkDocument,
    OrkParachute,
    OrkSimulation,
    OrkStreamer,
    read_ork,
)
from ._ork_recovery import (
    AUTO_CANOPY_TYPE,
    ParachuteRecovery,
    canopy_type_for,
    case_keys,
    read_recovery,
)
from ._ork_sequence import run_sequences

__all__ = [
    "DEFAULT_PARACHUTE_CD", "DeploymentCase", "DeploymentState", "OpenRocketAnalysis",
    "OrkDocument", "OrkParachute", "analyse_ork", "build_case", "deployment_states",
    "read_ork", "slow_opening_caution", "write_case_files",
]

#: Most deployments (simulations x parachutes) one analysis runs every method on. The
#: examples shipped with OpenRocket have 2-12; each takes of the order of 0.1 s.
MAX_DEPLOYMENTS: int = 200

#: Canopies whose deployment events on one branch lie within this time [s] open together.
SIMULTANEOUS_S: float = 0.01

#: The catalogue canopy type used for what OpenRocket does not store.
DEFAULT_CANOPY_TYPE: str = "flat-circular"

#: What a missing state quantity is filled by (the CLI option).
FILLED_BY: dict[str, str] = {"velocity": "--velocity", "altitude": "--altitude",
                             "mass": "--mass"}


@dataclass(frozen=True)
class DeploymentState:
    """The flight at one parachute's deployment, as the OpenRocket file gives it.

    time_s [s] from launch; altitude_m [m] above the launch site (OpenRocket's
    ``Altitude``); velocity_m_s [m/s] OpenRocket's ``Total velocity`` (ground-relative);
    mass_kg [kg] the branch's ``Mass``; density_kg_m3 [kg/m^3] its ``Air density``;
    flight_path_angle_deg [deg below horizontal] from ``Vertical velocity``/``Total
    velocity``. None where the file does not give it (no flight data, or no event);
    note says why. mass_share [-] is this canopy's part of the mass when several open
    together (1 otherwise).
    """

    simulation: str
    parachute: OrkParachute
    deploy: DeployConfig
    launch_altitude_m: float = 0.0
    branch: str | None = None
    time_s: float | None = None
    altitude_m: float | None = None
    velocity_m_s: float | None = None
    mass_kg: float | None = None
    density_kg_m3: float | None = None
    flight_path_angle_deg: float | None = None
    mass_share: float = 1.0
    note: str = ""

    @property
    def missing(self) -> tuple[str, ...]:
        """The state quantities a case needs that the file does not give."""
        needed = {"velocity": self.velocity_m_s, "mass": self.mass_kg,
                  # the altitude only for the density, when the file has none
                  "altitude": self.altitude_m if self.density_kg_m3 is None else 0.0}
        return tuple(k for k, value in needed.items() if value is None)

    @property
    def instant_opening_load_N(self) -> float | None:
        """OpenRocket's instant opening, F = q C_D S with q = rho v^2/2 [N]."""
        if self.velocity_m_s is None or self.density_kg_m3 is None:
            return None
        q = 0.5 * self.density_kg_m3 * self.velocity_m_s**2
        return q * self.parachute.drag_area_m2


@dataclass
class DeploymentCase:
    """One deployment: its state, the parafill case (None when something is missing or
    wrong: see ``missing`` and ``error``) and the predictions of every method."""

    state: DeploymentState
    case: Case | None = None
    prediction: Prediction | None = None
    missing: tuple[str, ...] = ()
    error: str | None = None
    #: Warnings about the deployment itself (not about one method).
    cautions: tuple[str, ...] = ()
    #: State quantities the file lacks, taken from the caller (--velocity, ...).
    filled: tuple[str, ...] = ()
    #: Where the riser and canopy.mass came from, or what is left to a default
    #: (parafill.interop._ork_recovery.case_keys).
    recovery_notes: tuple[str, ...] = ()

    def altitude_lost_m(self) -> float | None:
        """Height lost over the fill by the drag-area growth trajectory [m]: the
        altitude at line stretch less that at its fill time (its own history)."""
        if self.prediction is None or "drag_area_growth" not in self.prediction.results:
            return None
        r = self.prediction.results["drag_area_growth"]
        h_end = float(np.interp(r.fill_time_s, r.time_s, r.altitude_m))
        return float(r.altitude_m[0] - h_end)

    def results_dict(self) -> dict[str, Any]:
        """Method key -> its JSON result as predict gives it (the descent's height lost
        included); drag_area_growth also gets altitude_lost_m."""
        if self.prediction is None:
            return {}
        full = self.prediction.to_dict()
        out = {k: full[k] for k in self.prediction.results}
        lost = self.altitude_lost_m()
        if lost is not None:
            out["drag_area_growth"]["altitude_lost_m"] = lost
        return out

    def to_dict(self) -> dict[str, Any]:
        s = self.state
        out: dict[str, Any] = {
            "simulation": s.simulation, "parachute": s.parachute.name,
            "time_s": s.time_s, "altitude_m": s.altitude_m, "velocity_m_s": s.velocity_m_s,
            "mass_kg": s.mass_kg, "density_kg_m3": s.density_kg_m3,
            "flight_path_angle_deg": s.flight_path_angle_deg,
            "instant_opening_load_N": s.instant_opening_load_N,
            "deploy_event": s.deploy.event, "deploy_altitude_m": s.deploy.altitude_m,
            "deploy_delay_s": s.deploy.delay_s,
            "results": self.results_dict(),
        }
        if s.mass_share != 1.0:
            out["mass_share"] = s.mass_share
        if self.missing:
            out["missing"] = [f"{k} ({FILLED_BY[k]})" for k in self.missing]
        if self.filled:
            out["filled"] = [f"{k} ({FILLED_BY[k]})" for k in self.filled]
        if s.note:
            out["note"] = s.note
        if self.recovery_notes:
            out["recovery"] = list(self.recovery_notes)
        if self.error:
            out["error"] = self.error
        warn: dict[str, list[str]] = {"deployment": list(self.cautions)} if self.cautions else {}
        if self.prediction is not None:
            if self.prediction.skipped:
                out["skipped"] = dict(self.prediction.skipped)
            warn.update(self.prediction.warnings())
        if warn:
            out["warnings"] = warn
        return out


@dataclass
class OpenRocketAnalysis:
    """Everything ``parafill openrocket`` shows: the document, one
    :class:`DeploymentCase` per deployment, and notes (streamers skipped, ...)."""

    document: OrkDocument
    deployments: list[DeploymentCase] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    #: Dual-deploy pairs run as one drogue-then-main sequence (._ork_sequence).
    sequences: list[Any] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """``{"file", "parachutes": [...], "deployments": [...]}`` (+ streamers, notes)."""
        out: dict[str, Any] = {
            "file": self.document.file,
            "parachutes": [parachute_dict(p) for p in self.document.parachutes],
            "deployments": [d.to_dict() for d in self.deployments],
        }
        if self.sequences:
            out["sequences"] = [s.to_dict() for s in self.sequences]
        if self.document.streamers:
            out["streamers"] = [streamer_dict(s) for s in self.document.streamers]
        if self.notes:
            out["notes"] = list(self.notes)
        return out


def parachute_dict(p: OrkParachute) -> dict[str, Any]:
    """A parachute as JSON: its name, id, diameter, C_D, lines and the component's
    default deploy event (what each simulation used is in its deployment's
    ``deploy_event``, ``deploy_altitude_m``, ``deploy_delay_s``)."""
    return {
        "name": p.name, "id": p.id, "diameter_m": p.diameter_m,
        "drag_coefficient": p.drag_coefficient, "drag_coefficient_auto": p.cd_auto,
        "line_count": p.line_count, "line_length_m": p.line_length_m,
        "deploy_event": p.deploy.event, "deploy_altitude_m": p.deploy.altitude_m,
        "deploy_delay_s": p.deploy.delay_s,
    }


def streamer_dict(s: OrkStreamer) -> dict[str, Any]:
    return {"name": s.name, "id": s.id, "strip_length_m": s.strip_length_m,
            "strip_width_m": s.strip_width_m}


# ------------------------------------------------------------------ states


def _angle(branch: DataBranch, t: float, speed: float | None) -> float | None:
    vz = branch.value_at("Vertical velocity", t)
    if vz is None or speed is None or speed <= 0.0:
        return None
    return math.degrees(math.asin(max(-1.0, min(1.0, -vz / speed))))


def _state_at(sim: OrkSimulation, branch: DataBranch, chute: OrkParachute, t: float
              ) -> DeploymentState:
    speed = branch.value_at("Total velocity", t)
    state = DeploymentState(
        simulation=sim.name, parachute=chute, deploy=chute.deploy_for(sim.config_id),
        launch_altitude_m=sim.launch_altitude_m, branch=branch.name, time_s=t,
        altitude_m=branch.value_at("Altitude", t), velocity_m_s=speed,
        mass_kg=branch.value_at("Mass", t), density_kg_m3=branch.value_at("Air density", t),
        flight_path_angle_deg=_angle(branch, t, speed),
    )
    if state.missing:
        note = (f"the data branch {branch.name!r} gives no {', '.join(state.missing)} at "
                f"{t:g} s (a column missing, NaN, or the time outside the recorded rows)")
        state = _replace(state, note=note)
    return state


def _with_shares(states: list[DeploymentState]) -> list[DeploymentState]:
    """Give canopies that open together on one branch their share of the mass."""
    out = []
    for s in states:
        group = [o for o in states if o.branch == s.branch and o.simulation == s.simulation
                 and o.time_s is not None and s.time_s is not None
                 and abs(o.time_s - s.time_s) <= SIMULTANEOUS_S]
        if len(group) > 1:
            total = sum(o.parachute.drag_area_m2 for o in group)
            share = s.parachute.drag_area_m2 / total if total > 0 else 1.0 / len(group)
            others = ", ".join(repr(o.parachute.name) for o in group if o is not s)
            note = (f"opens together with {others}: carries {share:.3g} of the mass "
                    "(its share of the drag area)")
            s = _replace(s, mass_share=share, note=note)
        out.append(s)
    return out


def _replace(s: DeploymentState, **changes: Any) -> DeploymentState:
    return replace(s, **changes)


def _simulation_states(doc: OrkDocument, sim: OrkSimulation) -> list[DeploymentState]:
    states: list[DeploymentState] = []
    seen: set[str] = set()
    for branch in sim.branches:
        for ev in branch.events:
            if ev.type != "recoverydevicedeployment":
                continue
            chute = doc.parachute(ev.source or "")
            if chute is None and ev.source is None and len(doc.parachutes) == 1:
                chute = doc.parachutes[0]
            if chute is None:
                continue  # a streamer, or an event naming no parachute
            seen.add(chute.id)
            states.append(_state_at(sim, branch, chute, ev.time_s))
    states = _with_shares(states)
    for chute in doc.parachutes:
        if chute.id in seen:
            continue
        deploy = chute.deploy_for(sim.config_id)
        if not sim.branches:
            why = "the simulation was saved without flight data"
        elif deploy.event == "never":
            why = "its deploy event is 'never' in this simulation's flight configuration"
        else:
            why = "the flight data has no deployment event for it"
        altitude = deploy.altitude_m if deploy.event == "altitude" else None
        states.append(DeploymentState(
            simulation=sim.name, parachute=chute, deploy=deploy,
            launch_altitude_m=sim.launch_altitude_m, altitude_m=altitude, note=why))
    return states


def deployment_states(doc: OrkDocument, simulation: str | None = None
                      ) -> list[DeploymentState]:
    """Every parachute deployment of every simulation (or of the one named).

    A parachute with no deployment event in a simulation still gets a state, with
    the quantities the file does not give left None and a note saying why.
    """
    check_type(doc, OrkDocument, "doc", "an OrkDocument (parafill.interop.openrocket.read_ork)")
    sims = doc.simulations
    if simulation is not None:
        sims = tuple(s for s in sims if s.name == simulation)
        if not sims:
            names = ", ".join(repr(s.name) for s in doc.simulations) or "none"
            raise InputError("--simulation", simulation,
                             f"no simulation of that name in the file; it has: {names}")
    if not sims:
        sims = (OrkSimulation(name="(no simulation)", config_id=None, launch_altitude_m=0.0),)
    deployments = sum(1 for sim in sims for b in sim.branches for e in b.events
                      if e.type == "recoverydevicedeployment") + len(sims) * len(doc.parachutes)
    if deployments > MAX_DEPLOYMENTS:
        raise InputError("file", doc.file, f"it holds about {deployments} parachute "
                         f"deployments, more than the {MAX_DEPLOYMENTS} parafill analyses "
                         "in one run", "choose one with --simulation")
    return [s for sim in sims for s in _simulation_states(doc, sim)]


# ------------------------------------------------------------------ cases


def build_case(state: DeploymentState, canopy_type: str | None = DEFAULT_CANOPY_TYPE,
               effective_porosity: float | None = None, velocity: float | None = None,
               altitude: float | None = None, mass: float | None = None,
               recovery: ParachuteRecovery | None = None) -> Case:
    """The parafill case of a deployment (SI).

    velocity [m/s], altitude [m above the launch site] and mass [kg] fill only what
    the state lacks; the density is the file's (as rho/1.225) or, without flight data,
    the US Standard Atmosphere 1976 at launch altitude + altitude. recovery: the
    design's shock cord and parachute mass (:mod:`._ork_recovery`), giving riser.length,
    riser.material and canopy.mass where it has them. Raises InputError naming what is
    still missing.
    """
    check_type(state, DeploymentState, "state", "a DeploymentState (deployment_states)")
    v = state.velocity_m_s if state.velocity_m_s is not None else velocity
    m = state.mass_kg if state.mass_kg is not None else mass
    h = state.altitude_m if state.altitude_m is not None else altitude
    lacking = [k for k, val in (("velocity", v), ("mass", m)) if val is None]
    if state.density_kg_m3 is None and h is None:
        lacking.insert(1, "altitude")
    if lacking:
        raise InputError("deployment", state.parachute.name,
                         "the file does not give its " + ", ".join(lacking),
                         "give " + ", ".join(FILLED_BY[k] for k in lacking))
    assert v is not None and m is not None
    chute = state.parachute
    deployment: dict[str, Any] = {"velocity": v}
    if state.density_kg_m3 is not None:
        deployment["density_ratio"] = state.density_kg_m3 / RHO0
    else:
        assert h is not None
        deployment["altitude"] = state.launch_altitude_m + h
    if state.flight_path_angle_deg is not None:
        deployment["flight_path_angle"] = state.flight_path_angle_deg
    canopy: dict[str, Any] = {"nominal_diameter": chute.diameter_m,
                              "drag_area": chute.drag_area_m2}
    if chute.line_length_m is not None:
        canopy["suspension_line_length"] = chute.line_length_m
    if canopy_type:
        canopy["type"] = canopy_type
    if effective_porosity is not None:
        canopy["effective_porosity"] = effective_porosity
    when = "" if state.time_s is None else f" at {state.time_s:.3f} s"
    case = Case(name=case_name(f"{state.simulation}: {chute.name}", when),
                canopy=Canopy(**canopy),
                payload=Payload(mass=m * state.mass_share),
                deployment=Deployment(**deployment))
    keys, _ = case_keys(recovery, m * state.mass_share)
    return case.with_changes(**keys) if keys else case


def case_name(text: str, tail: str = "") -> str:
    """A valid :class:`Case` name for a deployment, whatever the file calls its parts:
    control characters (which a case name refuses) become spaces, and the text is
    shortened so that with ``tail`` it is at most ``MAX_NAME_LENGTH`` characters."""
    clean = "".join(" " if unicodedata.category(c) in ("Cc", "Cf", "Cs") else c for c in text)
    clean = " ".join(clean.split()) or "deployment"
    room = MAX_NAME_LENGTH - len(tail)
    if len(clean) > room:
        clean = clean[:room - 3] + "..."
    return clean + tail


def _deployment_case(state: DeploymentState, options: dict[str, Any]) -> DeploymentCase:
    fill = {k: options.get(k) for k in FILLED_BY}
    missing = tuple(k for k in state.missing if fill.get(k) is None)
    if missing:
        return DeploymentCase(state, missing=missing)
    filled = state.missing
    try:
        state = _filled_state(state, fill)
        recovery = options.get("recovery", {}).get(state.parachute.id)
        canopy_type = options.get("canopy_type", DEFAULT_CANOPY_TYPE)
        named: tuple[str, ...] = ()
        if canopy_type == AUTO_CANOPY_TYPE:
            canopy_type, note = canopy_type_for(state.parachute.name, DEFAULT_CANOPY_TYPE)
            named = (note,)
        case = build_case(state, canopy_type, options.get("effective_porosity"), **fill,
                          recovery=recovery)
        dc = DeploymentCase(state, case, predict(case, strict=False), filled=filled,
                            recovery_notes=named + case_keys(recovery, case.payload.mass)[1])
    except ParafillError as exc:
        return DeploymentCase(state, error=" ".join(str(exc).split()))
    dc.cautions = _cautions(dc)
    return dc


def _filled_state(state: DeploymentState, fill: dict[str, float | None]) -> DeploymentState:
    """The state with what the file lacks taken from ``fill``; the density, when the
    file has none, from the US Standard Atmosphere 1976 at launch + deploy altitude."""
    changes: dict[str, float | None] = {}
    for key, attr in (("velocity", "velocity_m_s"), ("mass", "mass_kg"),
                      ("altitude", "altitude_m")):
        if getattr(state, attr) is None and fill.get(key) is not None:
            changes[attr] = fill[key]
    h = changes.get("altitude_m", state.altitude_m)
    if state.density_kg_m3 is None and h is not None:
        changes["density_kg_m3"] = density(state.launch_altitude_m + h)
    return _replace(state, **changes) if changes else state


def slow_opening_caution(case: Case) -> str | None:
    """A warning when the deployment speed v_L is below the canopy's steady descent
    rate v_e = sqrt(2 m g0/(rho C_D S)): the canopy then opens while the system falls
    and speeds up, which the fill-time laws t_f ~ D0/v_L do not describe."""
    check_type(case, Case, "case", "a parafill.Case")
    v_L = case.deployment.velocity
    if case.canopy.drag_area is None:
        return None
    v_e = math.sqrt(2.0 * case.payload.mass * G0
                    / (case.deployment.density * case.canopy.drag_area))
    if v_L >= v_e:
        return None
    return (f"the speed at deployment, {v_L:.3g} m/s, is below this canopy's steady descent "
            f"rate, {v_e:.3g} m/s: it opens while the system falls and speeds up, so the "
            "fill-time laws t_f ~ D0/v_L that the methods use give fill times, and so "
            "shock factors and altitude losses, that do not describe this opening")


def _cautions(dc: DeploymentCase) -> tuple[str, ...]:
    """Where the deployment is outside what the opening methods describe."""
    assert dc.case is not None
    out = []
    slow = slow_opening_caution(dc.case)
    if slow:
        out.append(slow)
    lost = dc.altitude_lost_m()
    h = dc.state.altitude_m
    if lost is not None and h is not None and lost > h:
        out.append(f"the drag-area growth trajectory loses {lost:.4g} m before the canopy "
                   f"is full, more than the {h:.4g} m above the launch site")
    return tuple(out)


def analyse_ork(path: str | Path, simulation: str | None = None, *,
                velocity: float | None = None, altitude: float | None = None,
                mass: float | None = None, canopy_type: str | None = AUTO_CANOPY_TYPE,
                effective_porosity: float | None = None) -> OpenRocketAnalysis:
    """Read an OpenRocket file and predict every deployment's opening.

    Returns an :class:`OpenRocketAnalysis` whose ``deployments`` hold, per deployment,
    the state, the :class:`Case` and the :class:`Prediction` (every applicable method,
    ``strict=False``). velocity [m/s], altitude [m above the launch site] and mass [kg]
    fill what the file does not give (they never replace flight data); canopy_type is
    the catalogue type for what OpenRocket does not store ("auto": the type each
    parachute's name names, elliptical or toroidal, else flat circular, with a note
    saying which); effective_porosity lets the seed mass-balance model run.
    """
    check_path(path, "file")
    if canopy_type is not None and canopy_type != AUTO_CANOPY_TYPE:
        lookup(canopy_type)  # an unknown type fails once, here
    doc = read_ork(path)
    options = {"velocity": velocity, "altitude": altitude, "mass": mass,
               "canopy_type": canopy_type, "effective_porosity": effective_porosity,
               "recovery": read_recovery(path)}
    analysis = OpenRocketAnalysis(doc)
    analysis.deployments = [_deployment_case(s, options)
                            for s in deployment_states(doc, simulation)]

    analysis.sequences = run_sequences(analysis.deployments)
    for s in doc.streamers:
        analysis.notes.append(f"streamer {s.name!r} skipped: parafill's methods are for "
                              "canopies that inflate, not streamers")
    if not doc.parachutes:
        analysis.notes.append("the file has no parachute")
    return analysis


# ------------------------------------------------------------------ case files


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")[:40] or "x"


def case_file_text(dc: DeploymentCase, source: str) -> str:
    """The deployment's case as a TOML case file (SI numbers), with where it came from."""
    assert dc.case is not None
    body = case_to_toml(dc.case).split("\n", 1)[1]  # the name line is written below
    s = dc.state
    head = [f"# From the OpenRocket file {case_name(source)}",
            f"# simulation {case_name(s.simulation)!r}, parachute {case_name(s.parachute.name)!r}"
            + ("" if s.time_s is None else f", deployment at {s.time_s:g} s"),
            "# mass = the branch's Mass at the event"
            + ("" if s.mass_share == 1.0 else f" x {s.mass_share:.6g} (its share)"),
            *(f"# {note}" for note in dc.recovery_notes),
            f"name = {json.dumps(dc.case.name, ensure_ascii=False)}"]
    return "\n".join(head) + "\n" + body


def check_case_dir(out_dir: str | Path) -> Path:
    """``out_dir`` as a Path if case files can be written there (it is a directory, or
    its nearest existing parent is a writable directory); InputError otherwise. Run
    before the work, so that an unusable ``-o`` costs nothing."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("-o", str(out), "must be a directory (case files go inside it)")
    base = out
    while not base.exists() and base != base.parent:
        base = base.parent
    if not base.is_dir():
        raise InputError("-o", str(out), "must be a directory path",
                         f"{base} is not a directory")
    if not os.access(base, os.W_OK | os.X_OK):
        raise InputError("-o", str(out), "must be a writable directory",
                         f"no permission to write in {base}")
    return out


def case_file_targets(analysis: OpenRocketAnalysis, out_dir: str | Path
                      ) -> list[tuple[Path, DeploymentCase]]:
    """(path, deployment) of each case file :func:`write_case_files` writes."""
    out = Path(out_dir)
    return [(out / f"{i:02d}-{_slug(dc.state.simulation)}-{_slug(dc.state.parachute.name)}"
             ".toml", dc) for i, dc in enumerate(analysis.deployments, 1) if dc.case is not None]


def write_case_files(analysis: OpenRocketAnalysis, out_dir: str | Path,
                     inputs: Iterable[str | Path] = (), force: bool = False) -> list[Path]:
    """One TOML case file per deployment that has a case, in ``out_dir``.

    Each file is written to a temporary file beside it and moved into place, so it is
    complete or absent. Before any is written: a target that is one of ``inputs`` (or
    the analysed file) is refused, and so is one that exists already (a case file a
    user may have edited) unless ``force``. Returns the paths written.
    """
    check_type(analysis, OpenRocketAnalysis, "analysis",
               "an OpenRocketAnalysis (parafill.interop.openrocket.analyse_ork)")
    out = check_case_dir(check_path(out_dir, "out_dir"))
    protected = {Path(p).resolve() for p in (*inputs, analysis.document.file)}
    targets = case_file_targets(analysis, out)
    for target, _ in targets:
        if target.resolve() in protected:
            raise InputError("-o", str(target), "would write over an input file")
    existing = [t for t, _ in targets if t.exists()]
    if existing and not force:
        raise InputError("-o", str(existing[0]), f"exists already ({len(existing)} of the "
                         f"{len(targets)} case files do): parafill does not write over them",
                         "give --force to replace them, or another -o directory")
    if targets:
        make_directory(out, "-o")
    source = Path(analysis.document.file).name
    for target, dc in targets:
        write_text_atomic(target, case_file_text(dc, source), field="-o")
    return [t for t, _ in targets]

