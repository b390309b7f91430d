"""Where a standard-atmosphere trajectory stops, and the ln rho table it flies through.

- The steady-descent stop is the FIRST time the steady gap max(|v - v_q|/v_t,
  |cos gamma|) - tol reaches zero. In thin air the gap can dip below zero for a
  couple of seconds as v crosses v_q and rise again (the linearised v_q is only an
  approximation of where the speed settles); a dip inside one integrator step was
  missed by solve_ivp's event (sign changes between step ends only).
- The density table (atmosphere.log_density_spline) is a C2 cubic spline between the
  density kinks, and jumps only exactly at them (by ambiance's own jump there).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from parafill.atmosphere import LAYER_BASES_M, density_array, log_density_spline
from parafill.constants import G0
from parafill.inputs import Canopy, Case, Deployment, ModelOptions, Payload
from parafill.solve.trajectory import TrajectorySettings, solve_trajectory
from parafill.solve.trajectory.one_case import DENSITY_KINKS_M

TOL = TrajectorySettings().steady_tolerance

# A 1.5 t payload under a 9 m^2 canopy, straight down from 12.6 km at 110 m/s: the gap
# is below zero from about 5.01 s to 7.31 s, then positive again until about 55 s.
MASS, CDS, V_L, ALT, N_FILL = 1500.0, 9.0, 110.0, 12600.0, 8.0
D0 = math.sqrt(CDS / 0.8 * 4.0 / math.pi)
DIP = (5.0, 7.31)


def dip_case() -> Case:
    return Case(canopy=Canopy(nominal_diameter=D0, drag_area=CDS, fill_constant=N_FILL,
                              growth_exponent=1.0, overinflation=1.0),
                payload=Payload(mass=MASS),
                deployment=Deployment(velocity=V_L, altitude=ALT, flight_path_angle=90.0),
                model=ModelOptions(added_mass="linear"))


def steady_gap(v: np.ndarray, gamma: np.ndarray, h: np.ndarray) -> np.ndarray:
    """The documented stop rule, from a history: v_t = sqrt(2 m g/(rho C_D S)),
    v_q = v_t - (v_t/(2 g)) (v_t/2) (d ln rho/dh) v sin(gamma), the gap 1 where
    |v_q - v_t| > 5 % of v_t (the linearisation not trusted)."""
    table = log_density_spline(82)
    rho, slope = np.exp(table(h)), table.derivative()(h)
    vt = np.sqrt(2.0 * MASS * G0 / (rho * CDS))
    vq = vt - vt / (2.0 * G0) * (0.5 * vt * slope * v * np.sin(gamma))
    gap = np.maximum(np.abs(v - vq) / vt, np.abs(np.cos(gamma))) - TOL
    return np.where(np.abs(vq - vt) > 0.05 * vt, 1.0, gap)


def test_the_run_stops_where_the_steady_gap_first_reaches_zero() -> None:
    res = solve_trajectory(dip_case())
    assert res.steady
    assert DIP[0] < res.end_time_s < DIP[1]  # the dip, not the 55 s stop after it
    assert res.opening_end_time_s is not None
    descent = res.time_s >= res.opening_end_time_s
    gap = steady_gap(res.velocity_m_s[descent], np.radians(res.flight_path_angle_deg[descent]),
                     res.altitude_m[descent])
    assert abs(gap[-1]) < 1e-9  # the end is a zero of the gap ...
    assert np.all(gap[:-1] > 0.0)  # ... and no sample before it is at steady descent
    assert gap.size > 150


def test_a_dip_straddled_by_the_steps_still_stops_the_run() -> None:
    """The same case with steps allowed to grow long (rtol 1e-6): solve_ivp's own event
    sees few step ends in the 2.3 s dip; the stop must not move."""
    tight = solve_trajectory(dip_case())
    loose = solve_trajectory(dip_case(), TrajectorySettings(rtol=1e-6, atol_scale=1e-8))
    assert loose.steady
    assert DIP[0] < loose.end_time_s < DIP[1]
    assert loose.end_time_s == pytest.approx(tight.end_time_s, rel=1e-3)


def test_the_kernel_stops_in_the_same_dip() -> None:
    """The compiled kernel samples each descent step for the steady gap as the one-case
    solver does (kernel_steps._first_steady): testing step ends only, it stopped at 55 s,
    after a dip that one of its steps straddled."""
    pytest.importorskip("numba")
    from parafill.solve.trajectory.many import drag_area_growth_many

    arrays = {"mass": [MASS], "nominal_diameter": [D0], "drag_area": [CDS],
              "fill_constant": [N_FILL], "velocity": [V_L], "altitude": [ALT],
              "flight_path_angle": [90.0], "added_mass": ["linear"]}
    fast = drag_area_growth_many({k: np.asarray(v) for k, v in arrays.items()},
                                 backend="numba")
    assert float(fast["end_time_s"][0]) == pytest.approx(
        solve_trajectory(dip_case()).end_time_s, rel=1e-6)


# ---------------------------------------------------------------- the ln rho table


def _one_sided(table: object, i: int, nu: int) -> tuple[float, float]:
    """(left limit, right limit) of the nu-th derivative at interior breakpoint i."""
    x, c = table.x, table.c  # type: ignore[attr-defined]
    dx = x[i] - x[i - 1]
    left = sum(c[m, i - 1] * math.perm(3 - m, nu) * dx ** (3 - m - nu)
               for m in range(4 - nu))
    return float(left), math.factorial(nu) * float(c[3 - nu, i])


def test_the_density_table_is_a_c2_spline_between_the_kinks() -> None:
    table = log_density_spline(82)
    kinks = set(DENSITY_KINKS_M)
    interior = [i for i in range(1, len(table.x) - 1) if float(table.x[i]) not in kinks]
    assert len(interior) > 3000  # every 25 m from -5 km to 81 km
    for i in interior:
        # ln rho is within -11..0.6, its slope within 1.7e-4 1/m, its curvature within
        # 4e-9 1/m^2: each continuous to 1e-13, 1e-17 and 1e-18 (about 1e-13 of the
        # slope's size, 3e-10 of the curvature's: round-off in the spline's solve)
        for nu, tol in ((0, 1e-13), (1, 1e-17), (2, 1e-18)):
            left, right = _one_sided(table, i, nu)
            assert abs(left - right) <= tol, (float(table.x[i]), nu, left, right)


def test_the_density_table_jumps_only_at_a_kink_by_ambiance_own_jump() -> None:
    """The breakpoints between layers are the layer bases (and 0 m) themselves, where
    the integrators end a piece; ln rho jumps there by what ambiance's does."""
    table = log_density_spline(82)
    xs = [float(x) for x in table.x]
    assert DENSITY_KINKS_M == (0.0, *LAYER_BASES_M)
    for kink in DENSITY_KINKS_M:
        assert kink in xs
        left, right = _one_sided(table, xs.index(kink), 0)
        below, above = np.log(density_array(np.array([kink - 1e-9, kink + 1e-9])))
        assert abs((right - left) - (above - below)) < 1e-10, kink
        # the kink itself: d ln rho/dh changes (dT/dh jumps) except at 0 m
        d_left, d_right = _one_sided(table, xs.index(kink), 1)
        if kink:
            assert abs(d_right - d_left) > 1e-6
    # away from the kinks the table follows ambiance to 3e-7
    h = np.array([k + d for k in DENSITY_KINKS_M for d in (-1e-4, 1e-4, -0.01, 0.01)])
    np.testing.assert_allclose(np.exp(table(h)), density_array(h), rtol=3e-7)


# ---------------------------------------------------------------- against the kernel


def test_the_kernel_and_the_one_case_solver_end_the_same_runs() -> None:
    """Standard-atmosphere cases of the kernel test's random draw: every key, the end of
    the run (end_time_s, end_velocity_m_s, end_altitude_m) too, to 1e-6 relative."""
    pytest.importorskip("numba")
    from test_trajectory_kernel import assert_same, random_cases

    from parafill.solve.trajectory.many import RESULT_KEYS, drag_area_growth_many

    cases = random_cases(7001, 150)
    keep = ~np.isnan(cases["altitude"])
    cases = {k: v[keep] for k, v in cases.items()}
    assert keep.sum() > 60
    fast = drag_area_growth_many(cases, backend="numba")
    slow = drag_area_growth_many(cases, backend="per-case")
    assert_same(fast, slow, rtol=1e-6, keys=RESULT_KEYS)
