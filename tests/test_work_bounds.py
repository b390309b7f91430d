"""Every method's work on one case is bounded over the whole valid input range: seeded
cases drawn log-uniformly between each input's limits (the limits :class:`parafill.Case`
accepts), every method, and the right-side evaluations of every integration counted
(scipy's solve_ivp is the one integrator of the one-case solvers). The bound is on the
work, never on wall time: the two-body run alone could take 1,000,000 evaluations
(minutes at about 50-100 us each) before it gave up; now each solver's budget ends it
with a SolverError saying what was tried."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

import parafill
from parafill.solve.two_body import TwoBodySettings

#: The most right-side evaluations predict may spend on one case, every method together
#: (the largest seen on these cases: about 1.5e5, the two-body budget plus the seed
#: model's trials and the drag-area growth run).
WORK_BOUND = 200_000

#: Seeded wide-range cases: with the two-body budget at 1,000,000, seeds 4, 7, 36 and 38
#: spent 20 s to more than 60 s in predict on the shared 2-core machine (all of it in the
#: two-body run); they now end at its budget, 100,000.
SEEDS = range(40)


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def wide_case(seed: int) -> dict[str, Any]:
    """A case anywhere in the valid range: every size log-uniform between its limits
    (parafill.inputs), the porosity uniform, altitude or density ratio half the time."""
    r = np.random.default_rng(seed)
    canopy = dict(nominal_diameter=_log_uniform(r, 0.01, 1000),
                  suspension_line_length=_log_uniform(r, 0.01, 5000),
                  drag_area=_log_uniform(r, 1e-4, 1e6),
                  effective_porosity=float(r.uniform(0.0, 0.499)),
                  fill_constant=_log_uniform(r, 1e-3, 1000))
    if r.random() < 0.5:
        deployment = dict(velocity=_log_uniform(r, 1e-3, 1000),
                          altitude=float(r.uniform(-5004, 81020)))
    else:
        deployment = dict(velocity=_log_uniform(r, 1e-3, 1000),
                          density_ratio=_log_uniform(r, 1e-6, 1.5))
    return dict(name=f"wide {seed}", canopy=canopy, payload=dict(mass=_log_uniform(
        r, 1e-3, 1e6)), deployment=deployment)


@pytest.fixture
def counted(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """Every solve_ivp call's right-side evaluations, summed in the list's one item."""
    import scipy.integrate

    import parafill.solve.descent as descent

    real = scipy.integrate.solve_ivp
    total = [0]

    def solve_ivp(fun: Any, *args: Any, **kwargs: Any) -> Any:
        def counting(t: Any, y: Any, *more: Any) -> Any:
            total[0] += 1
            return fun(t, y, *more)
        return real(counting, *args, **kwargs)

    monkeypatch.setattr(scipy.integrate, "solve_ivp", solve_ivp)
    monkeypatch.setattr(descent, "solve_ivp", solve_ivp)
    return total


def test_the_two_body_budget_is_below_the_work_bound() -> None:
    assert TwoBodySettings().max_rhs_evaluations < WORK_BOUND


@pytest.mark.slow  # 40 cases, every method: about a minute
@pytest.mark.parametrize("seed", SEEDS)
def test_every_method_on_a_wide_range_case_ends_within_the_work_bound(
        seed: int, counted: list[int]) -> None:
    case = parafill.Case(**wide_case(seed))
    pred = parafill.predict(case)  # a method that cannot finish is in failed, with why
    assert counted[0] <= WORK_BOUND, (counted[0], pred.failed)
    assert counted[0] > 0  # the count sees the integrations
    for name, why in pred.failed.items():
        assert str(why).strip(), name  # a typed error with its message
