"""Force histories of each method for trial parameters, fast enough to fit.

Each returns the opening force [N] on a grid of times after line stretch; the fit
shifts it by the trial line-stretch time and interpolates at the record's samples.
The physics is parafill's own, called through its functions:

- drag-area growth: :func:`parafill.models.drag_area_growth.stage_drag_area` with
  the fill-constant law t_f = n D0/v_L, and the point-mass equations of
  :func:`~parafill.models.drag_area_growth.trajectory_rates` (momentum form, the
  case's added mass and flight-path angle), integrated by scipy's DOP853 at rtol
  1e-8 piece by piece (the kinks of the drag-area curve are piece ends), at the
  density of line stretch (over an opening of a few seconds the standard
  atmosphere's change is a fraction of a per cent);
- the seed mass-balance model: :func:`parafill.solve.mass_balance.trial_history`,
  the one-case solver's own integration (paper Eqs 16 corrected, 19-21), run at
  rtol 1e-8 instead of 1e-11 (the fit's noise is far larger than either). Its force
  depends on the trial fill time t_f alone, since the drag area is linear in t/t_f
  (Eq 19) whatever C and k are; so t_f is fitted, and C or k follow from it by the
  volume condition, which is linear in both: V(t_f) = k A(t_f) - 2 C B(t_f) = V_max,
  A and B the volume integrals of Eq 21 with (k, C) = (1, 0) and (0, -1/2).
  After t_f the full drag area decelerates the system straight down (closed form);
- Pflanz: the closed form behind Knacke Fig 5-51 (:mod:`parafill.models.pflanz`),
  F = C_x q_L (C_D S) tau^j (v/v_L)^2 up to t_f, continued without gravity at the
  final drag area.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..inputs import Case
from ..models import drag_area_growth as dag
from ..models import pflanz as pf
from ..models.added_mass import ADDED_MASS
from ..solve.mass_balance import MassBalanceProblem, MassBalanceSettings, trial_history
from ..solve.trajectory import TrajectoryProblem

FloatArray = NDArray[np.float64]

#: solve_ivp relative tolerance of the drag-area growth forward model.
DAG_RTOL: float = 1e-6


@dataclass(frozen=True)
class Opening:
    """The case reduced to what the forward models need (SI)."""

    case: Case
    mass: float
    density: float
    velocity: float
    gamma_rad: float
    gravity: float
    nominal_diameter: float
    full_drag_area: float
    added_mass: str

    @classmethod
    def from_case(cls, case: Case, gravity: float) -> Opening:
        if case.reefing:
            raise InputError("reefing", len(case.reefing), "reconstruct fits unreefed "
                             "openings; remove the [[reefing]] stages (or fit the last "
                             "stage's record alone)")
        probe = case if case.canopy.fill_constant is not None else case.with_changes(
            **{"canopy.fill_constant": 8.0})
        pb = TrajectoryProblem.from_case(probe)
        if pb is None:
            raise InputError("canopy.drag_area", None, "required key is missing (fitting "
                             "a record needs the full drag area, or canopy.type)")
        return cls(case, pb.mass, pb.density, pb.velocity,
                   math.radians(pb.flight_path_angle_deg), gravity, pb.nominal_diameter,
                   pb.full_drag_area, pb.added_mass)

    @property
    def dynamic_pressure(self) -> float:
        return 0.5 * self.density * self.velocity**2


# ------------------------------------------------------------------ drag-area growth


def dag_force(op: Opening, n: float, j: float, ck: float, relax: float,
              t: FloatArray) -> FloatArray:
    """Drag [N] at times ``t`` >= 0 [s after line stretch] (module doc)."""
    from scipy.integrate import solve_ivp

    t_f = float(dag.stage_fill_time(n, op.nominal_diameter, op.velocity))
    t_k = relax * t_f if ck > 1.0 else 0.0
    added = ADDED_MASS[op.added_mass]

    peak = ck * op.full_drag_area
    cds_full, d0, rho, mass, g = op.full_drag_area, op.nominal_diameter, op.density, op.mass, \
        op.gravity

    def area(x: float) -> float:
        # models.drag_area_growth.stage_drag_area from zero area, for one scalar (that
        # function takes arrays; this is its formula, tests check that they agree)
        if x <= t_f:
            return peak * (max(x, 0.0) / t_f) ** j
        if t_k > 0.0 and x < t_f + t_k:
            return peak - (peak - cds_full) * (x - t_f) / t_k
        return cds_full

    def rhs(x: float, y: FloatArray) -> tuple[float, float]:
        cds = area(x)
        m_a = added(rho, d0, min(cds / cds_full, 1.0))[0]
        rates = dag.trajectory_rates(float(y[0]), float(y[1]), mass, m_a, rho, cds, g)
        return rates[0], rates[1]

    out = np.zeros(t.size)
    y = np.array([op.mass * op.velocity, op.gamma_rad])
    t_end = float(t.max()) if t.size else 0.0
    edges = sorted({0.0, *(x for x in (t_f, t_f + t_k) if x < t_end), t_end})
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        if b <= a:
            continue
        sol = solve_ivp(rhs, (a, b), y, method="DOP853", rtol=DAG_RTOL,
                        atol=[1e-10 * op.mass * op.velocity, 1e-10], dense_output=True)
        sel = (t >= a) & (t <= b)
        if sel.any():
            p, _ = sol.sol(t[sel])
            cds = np.asarray(dag.stage_drag_area(t[sel], 0.0, op.full_drag_area, t_f, j, ck,
                                                 t_k), dtype=float)
            m_a = _added_many(op, added, np.minimum(cds / op.full_drag_area, 1.0))
            v = p / (op.mass + m_a)
            out[sel] = dag.drag_force(op.density, cds, v)
        y = sol.y[:, -1]
    return out


def _added_many(op: Opening, added: Any, T: FloatArray) -> FloatArray:
    """m_a [kg] at drag-area fractions T: 'linear' and 'none' take arrays; 'full'
    branches on a scalar (models.added_mass), so it goes point by point."""
    if op.added_mass != "full":
        return np.asarray(added(op.density, op.nominal_diameter, T)[0], dtype=float) \
            * np.ones_like(T)
    return np.array([added(op.density, op.nominal_diameter, float(x))[0] for x in T])


# ------------------------------------------------------------------ seed model


def _problem(op: Opening, porosity: float, inflow: float) -> object:
    return replace(MassBalanceProblem.from_case(op.case), effective_porosity=porosity,
                   inflow_coefficient=inflow)


def _loose() -> object:
    return MassBalanceSettings(rtol=1e-8, atol_scale=1e-10)


def seed_force(op: Opening, fill_time: float, t: FloatArray) -> FloatArray:
    """The seed model's drag [N] at ``t`` [s after line stretch] for a trial t_f [s],
    continued after t_f at the full drag area, straight down (module doc)."""
    hist = trial_history(_problem(op, 0.0, 1.0), fill_time, points=201,  # type: ignore[arg-type]
                         settings=_loose())  # type: ignore[arg-type]
    out = np.interp(t, hist["time_s"], hist["force_N"])
    late = t > fill_time
    if late.any():
        v0 = float(hist["velocity_m_s"][-1])
        m_a = ADDED_MASS[op.added_mass](op.density, op.nominal_diameter, 1.0)[0]
        v = constant_area_speed(v0, t[late] - fill_time, op.mass, m_a, op.density,
                                op.full_drag_area, op.gravity)
        out[late] = dag.drag_force(op.density, op.full_drag_area, v)
    return out


def constant_area_speed(v0: float, dt: FloatArray, mass: float, added_mass: float,
                        rho: float, drag_area: float, gravity: float) -> FloatArray:
    """v [m/s] after dt [s] straight down at a constant drag area: (m + m_a) dv/dt =
    m g - (rho/2) C_D S v^2, whose solution relaxes to v_t = (2 m g/(rho C_D S))^(1/2)
    as a tanh (from below) or coth (from above)."""
    big_m = mass + added_mass
    k2 = 0.5 * rho * drag_area / big_m
    if gravity <= 0.0:
        return v0 / (1.0 + v0 * k2 * dt)
    vt = math.sqrt(mass * gravity / big_m / k2)
    if abs(v0 - vt) < 1e-12 * vt:
        return np.full_like(dt, vt)
    if v0 > vt:
        return vt / np.tanh(vt * k2 * dt + math.atanh(vt / v0))
    return vt * np.tanh(vt * k2 * dt + math.atanh(v0 / vt))


def seed_volume_terms(op: Opening, fill_time: float) -> tuple[float, float]:
    """(A, B) [m^3] at a trial t_f: V(t_f) = k A - 2 C B (module doc)."""
    a = trial_history(_problem(op, 0.0, 1.0), fill_time, points=3,  # type: ignore[arg-type]
                      settings=_loose())["volume_m3"][-1]  # type: ignore[arg-type]
    b = trial_history(_problem(op, -0.5, 0.0), fill_time, points=3,  # type: ignore[arg-type]
                      settings=_loose())["volume_m3"][-1]  # type: ignore[arg-type]
    return float(a), float(b)


# ------------------------------------------------------------------ Pflanz


def pflanz_force(op: Opening, cx: float, j: float, fill_time: float,
                 t: FloatArray) -> FloatArray:
    """Pflanz's drag [N] at ``t`` [s after line stretch] (module doc)."""
    a = float(pf.ballistic_parameter(op.mass, op.full_drag_area, op.density, op.velocity,
                                     fill_time))
    tau = np.clip(t / fill_time, 0.0, 1.0)
    force = cx * op.dynamic_pressure * op.full_drag_area * np.asarray(
        pf.force_ratio(tau, a, j), dtype=float)
    late = t > fill_time
    if late.any():
        v1 = op.velocity * float(pf.velocity_ratio(1.0, a, j))
        k2 = 0.5 * op.density * cx * op.full_drag_area / op.mass
        v = v1 / (1.0 + v1 * k2 * (t[late] - fill_time))
        force[late] = dag.drag_force(op.density, cx * op.full_drag_area, v)
    return force
