"""Figures of an FSI run beside parafill's methods (matplotlib imported lazily)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ...plotting.common import check_targets, new_axes, prepare_dir, save_figure, set_title
from ...plotting.methods import plot_methods
from .results import FsiResult

#: File names written by :func:`write_figures`.
FIGURES = ("dyna_force.png", "dyna_volume.png")


def write_figures(fsi: FsiResult, prediction: Any, out_dir: Path, case_name: str,
                  inputs: tuple[Any, ...] = ()) -> list[Path]:
    """``dyna_force.png``: the FSI riser force over every method's force history;
    ``dyna_volume.png``: the FSI canopy volume over the seed model's. Each complete or
    absent. ``prediction``: a :class:`parafill.pipeline.Prediction` or None."""

    out = prepare_dir(out_dir, field="--plot")
    targets = check_targets([out / name for name in FIGURES], inputs)
    fig, ax = new_axes()
    if prediction is not None and prediction.results:
        plot_methods(prediction, "force_N", ax=ax)
    ax.plot(fsi.force_time_s, fsi.force_N, color="k", lw=1.6, label=f"FSI ({fsi.force_source})")
    ax.plot([fsi.peak_force_time_s], [fsi.peak_force_N], "kv")
    if fsi.fill_time_s is not None:
        ax.axvline(fsi.fill_time_s, color="k", ls=":")
    _fit_limits(ax)
    ax.set_xlabel("time from line stretch t [s]")
    ax.set_ylabel("force F [N]")
    ax.legend(fontsize="small")
    set_title(ax, "riser force: LS-DYNA FSI and parafill's methods", case_name)
    paths = [save_figure(fig, targets[0])]
    fig, ax = new_axes()
    seed = None if prediction is None else prediction.results.get("mass_balance")
    if seed is not None:
        ax.plot(seed.time_s, seed.volume_m3, color="C0", label="seed model (mass balance)")
    ax.plot(fsi.time_s, fsi.volume_m3, color="k", lw=1.6, label="FSI (monitored canopy nodes)")
    ax.axhline(fsi.full_volume_m3, color="grey", ls="--", label="V_max")
    ax.set_xlabel("time from line stretch t [s]")
    ax.set_ylabel("canopy volume V [m^3]")
    ax.legend(fontsize="small")
    set_title(ax, "canopy volume: LS-DYNA FSI and the seed model", case_name)
    paths.append(save_figure(fig, targets[1]))
    return paths


def _fit_limits(ax: Any) -> None:
    """Axes from 0 to every drawn line's largest time and value (plot_methods zooms on
    the methods' opening; the FSI run may be longer and higher)."""
    import numpy as np

    xs = [np.nanmax(np.asarray(line.get_xdata(), float)) for line in ax.get_lines()]
    ys = [np.nanmax(np.asarray(line.get_ydata(), float)) for line in ax.get_lines()]
    ax.set_xlim(0.0, max(xs))
    ax.set_ylim(0.0, 1.05 * max(ys))
