"""Figures of the seed model (presentation only; no physics here).

- :func:`plot_velocity`: system velocity vs time during the fill (paper Fig 1);
- :func:`plot_volume_trials`: canopy air volume vs time for several trial fill
  times, with V_max marked (paper Fig 2);
- :func:`plot_force`: the model's drag force vs time;
- :func:`write_core_figures`: the three as PNG files (``parafill plot``).

matplotlib is imported inside the functions (it costs ~0.3 s at start-up), and
figures are built as :class:`matplotlib.figure.Figure` objects drawn by the Agg
canvas, so nothing touches pyplot's global state or the user's backend.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import InputError, check_type
from ..inputs import Case
from ..results import MassBalanceResult
from ..solve.mass_balance import (
    MassBalanceProblem,
    MassBalanceSettings,
    solve_mass_balance,
    trial_history,
)
from .common import check_targets, new_axes, prepare_dir, save_figure, set_title

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: Offsets of the default trial fill times below the paper-steps fill time, in
#: search steps: the C-9 gives 0.38, 0.35 and 0.32 s as in paper Fig 2.
DEFAULT_TRIAL_STEPS: tuple[int, ...] = (0, 3, 6)

#: Fallback trial fractions of the fill time when a default trial would be <= 0 s.
FALLBACK_TRIAL_FRACTIONS: tuple[float, ...] = (0.84, 0.92, 1.0)


def _axes(ax: Axes | None) -> tuple[Figure, Axes]:
    return new_axes(ax)


#: Bounds of a trial fill time [s] and the most trials in one figure.
TRIAL_RANGE_S: tuple[float, float] = (1e-3, 1e3)
MAX_TRIALS = 10


def plot_velocity(result: MassBalanceResult, ax: Axes | None = None,
                  case_name: str | None = None) -> Figure:
    """System velocity v [m/s] vs time t [s] from line stretch to full inflation
    (paper Fig 1). The area under the curve is the fill distance."""
    check_type(result, MassBalanceResult, "result", "a MassBalanceResult")
    fig, ax = _axes(ax)
    ax.plot(result.time_s, result.velocity_m_s, color="C0",
            label=f"v(t); fill distance {result.fill_distance_m:.4g} m")
    ax.fill_between(result.time_s, result.velocity_m_s, alpha=0.12, color="C0")
    ax.axvline(result.fill_time_s, color="0.5", ls=":",
               label=f"full inflation, t_f = {result.fill_time_s:.4g} s")
    ax.set_xlabel("time from line stretch t [s]")
    ax.set_ylabel("system velocity v [m/s]")
    set_title(ax, "Velocity during inflation (seed paper Fig 1)", case_name)
    ax.set_xlim(0.0, 1.03 * result.time_s[-1])
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right")
    return fig


def plot_volume_trials(case: Case, trials_s: Sequence[float], ax: Axes | None = None
                       ) -> Figure:
    """Canopy air volume V [m^3] vs time t [s] for each trial fill time in
    ``trials_s`` (paper Fig 2, Eq 21), with V_max as a horizontal line.

    The trial whose end volume meets V_max first is the fill time.
    """
    check_type(case, Case, "case", "a parafill.Case")

    problem = MassBalanceProblem.from_case(case)
    fig, ax = _axes(ax)
    for i, t_f in enumerate(sorted(trials_s)):
        hist = trial_history(problem, t_f)
        v_end = float(hist["volume_m3"][-1])
        ax.plot(hist["time_s"], hist["volume_m3"], color=f"C{i}",
                label=f"trial t_f = {t_f:.4g} s: V = {v_end:.4g} m$^3$")
        ax.plot([hist["time_s"][-1]], [v_end], "o", color=f"C{i}", ms=4)
    ax.axhline(problem.full_volume, color="k", ls="--", lw=1,
               label=f"V_max = {problem.full_volume:.4g} m$^3$")
    ax.set_xlabel("time from line stretch t [s]")
    ax.set_ylabel("canopy air volume V [m$^3$]")
    set_title(ax, "Canopy volume for trial fill times (seed paper Fig 2)", case.name)
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right")
    return fig


def plot_force(result: MassBalanceResult, ax: Axes | None = None,
               case_name: str | None = None) -> Figure:
    """The model's drag force F = (rho/2)(C_D S)max T v^2 [N] vs time t [s]
    (paper Eq 19 times v^2), with the peak marked. No overinflation is modelled."""
    check_type(result, MassBalanceResult, "result", "a MassBalanceResult")
    fig, ax = _axes(ax)
    ax.plot(result.time_s, result.force_N, color="C3", label="drag force F(t)")
    ax.plot([result.peak_force_time_s], [result.peak_force_N], "o", color="C3",
            label=f"peak {result.peak_force_N:,.0f} N at t = {result.peak_force_time_s:.3g} s")
    ax.set_xlabel("time from line stretch t [s]")
    ax.set_ylabel("opening force F [N]")
    set_title(ax, "Opening force during inflation (seed model, no overinflation)", case_name)
    ax.set_xlim(0.0, 1.03 * result.time_s[-1])
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right")
    return fig


def default_trials(case: Case, result: MassBalanceResult) -> list[float]:
    """Trial fill times for :func:`plot_volume_trials` [s]: the paper-steps fill
    time t_p and t_p - 3 and t_p - 6 search steps (0.38, 0.35, 0.32 s for the C-9,
    as in paper Fig 2); t_f * (0.84, 0.92, 1.0) if any of those would be <= 0."""
    check_type(case, Case, "case", "a parafill.Case")
    check_type(result, MassBalanceResult, "result", "a MassBalanceResult")

    step = MassBalanceSettings().paper_step_s
    t_p = _paper_step_fill_time(case, result, step)
    trials = [t_p - k * step for k in DEFAULT_TRIAL_STEPS]
    if min(trials) <= 0.0:
        trials = [result.fill_time_s * f for f in FALLBACK_TRIAL_FRACTIONS]
    return sorted(trials)


def _paper_step_fill_time(case: Case, result: MassBalanceResult, step: float) -> float:
    """The paper-steps fill time [s], from the root when it is known.

    V(T = 1) rises with the trial t_f, so the first step reaching V_max is the
    step just at or above the root; the two neighbouring steps are checked and
    the stepping search is run in full only if they disagree.
    """
    if result.fill_time_search == "paper-steps":
        return result.fill_time_s

    problem = MassBalanceProblem.from_case(case)

    def volume_at(t: float) -> float:
        return float(trial_history(problem, t, points=2)["volume_m3"][-1])

    k = max(1, math.ceil(result.fill_time_s / step - 1e-9))
    if volume_at(k * step) >= problem.full_volume and (
        k == 1 or volume_at((k - 1) * step) < problem.full_volume
    ):
        return k * step
    return solve_mass_balance(case, search="paper-steps").fill_time_s


def check_trials(trials: Sequence[float] | None) -> None:
    """Trial fill times for the volume figure: at most :data:`MAX_TRIALS`, each finite
    and within :data:`TRIAL_RANGE_S`; InputError names ``--trial``."""
    if trials is not None and not isinstance(trials, list | tuple):
        raise InputError("--trial", trials, "must be a list of trial fill times [s] or None")
    if not trials:
        return
    if len(trials) > MAX_TRIALS:
        raise InputError("--trial", f"{len(trials)} values", f"at most {MAX_TRIALS} trial "
                         "fill times fit one figure")
    lo, hi = TRIAL_RANGE_S
    for t in trials:
        if not (math.isfinite(t) and lo <= t <= hi):
            raise InputError("--trial", t, f"a trial fill time must lie from {lo:g} s to "
                             f"{hi:g} s")


#: The files :func:`write_core_figures` writes.
CORE_FIGURES: tuple[str, ...] = ("velocity.png", "volume.png", "force.png")


def write_core_figures(case: Case, out_dir: Path, trials: list[float] | None,
                       inputs: Sequence[Any] = ()) -> list[Path]:
    """Solve ``case`` and write velocity.png, volume.png and force.png to
    ``out_dir`` (created if needed); returns the three paths.

    ``trials``: trial fill times [s] for the volume figure (default:
    :func:`default_trials`), checked by :func:`check_trials`. ``inputs``: files the
    figures must not overwrite. Each figure is complete or not written.
    """
    check_type(case, Case, "case", "a parafill.Case")

    check_trials(trials)
    out = prepare_dir(out_dir)
    paths = check_targets([out / name for name in CORE_FIGURES], inputs)
    result = solve_mass_balance(case)
    chosen = list(trials) if trials else default_trials(case, result)
    figures: list[Any] = [
        plot_velocity(result, case_name=case.name),
        plot_volume_trials(case, chosen),
        plot_force(result, case_name=case.name),
    ]
    return [save_figure(fig, path) for fig, path in zip(figures, paths, strict=True)]
