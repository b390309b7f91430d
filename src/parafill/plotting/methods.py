"""Every method that ran, on one figure: force and velocity histories from line stretch.

Used by ``parafill compare --plot`` and ``parafill plot``. The axes are zoomed on the
opening (to :data:`ZOOM_MARGIN` times the latest fill end or peak), each method's fill
end is marked (dotted line, open circle) and, on the force figure, its peak (triangle).
matplotlib is imported lazily; figures are written complete or not at all
(:mod:`parafill.io.atomic`), and carry the case name in their title.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..methods import REGISTRY
from .common import check_targets, new_axes, prepare_dir, save_figure, set_title

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..pipeline import Prediction

#: The histories a result needs to be drawn.
HISTORY_FIELDS: tuple[str, str, str] = ("time_s", "force_N", "velocity_m_s")

#: (result history, axis label, file stem) of the two overlays.
OVERLAYS: tuple[tuple[str, str, str], ...] = (
    ("force_N", "force F [N]", "compare_force"),
    ("velocity_m_s", "velocity v [m/s]", "compare_velocity"),
)

#: The zoom runs to this multiple of the latest fill end (or peak) among the methods.
ZOOM_MARGIN = 1.25


def with_histories(results: Mapping[str, Any]) -> dict[str, Any]:
    """The results that carry time, force and velocity histories."""
    return {key: res for key, res in results.items()
            if all(getattr(res, name, None) is not None for name in HISTORY_FIELDS)}


def _finite(value: Any) -> float | None:
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def zoom_end(results: Mapping[str, Any]) -> float | None:
    """The right edge of the zoom [s]: :data:`ZOOM_MARGIN` times the latest fill end or
    peak-force time, not beyond the longest history; None without any."""
    ends = [t for res in results.values()
            for t in (_finite(getattr(res, "fill_time_s", None)),
                      _finite(getattr(res, "peak_force_time_s", None))) if t]
    if not ends:
        return None
    longest = max(float(res.time_s[-1]) for res in results.values())
    return min(ZOOM_MARGIN * max(ends), longest)


def plot_methods(pred: Prediction, quantity: str = "force_N", ax: Any = None) -> Figure:
    """One line per method with histories: ``quantity`` ("force_N" or "velocity_m_s")
    against time from line stretch, zoomed on the opening, fill ends and peaks marked;
    the figure (the caller's when ``ax`` is given)."""
    import numpy as np

    label = dict((q, lab) for q, lab, _ in OVERLAYS)[quantity]
    fig, ax = new_axes(ax)
    results = with_histories(pred.results)
    for i, (key, res) in enumerate(results.items()):
        color = f"C{i}"
        title = REGISTRY[key].title if key in REGISTRY else key
        t, y = np.asarray(res.time_s, float), np.asarray(getattr(res, quantity), float)
        ax.plot(t, y, color=color, label=f"{key}: {title}")
        t_fill = _finite(getattr(res, "fill_time_s", None))
        if t_fill is not None and t.size:
            ax.axvline(t_fill, color=color, ls=":", lw=1)
            ax.plot([t_fill], [float(np.interp(t_fill, t, y))], "o", color=color, ms=5,
                    mfc="white")
        if quantity == "force_N":
            peak, t_peak = (_finite(getattr(res, name, None))
                            for name in ("peak_force_N", "peak_force_time_s"))
            if peak is not None and t_peak is not None:
                ax.plot([t_peak], [peak], "v", color=color, ms=7)
    end = zoom_end(results)
    if end is not None:
        ax.set_xlim(0.0, end)
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel("time from line stretch t [s]")
    ax.set_ylabel(label)
    what = label.split(" [")[0]
    marks = "dotted: fill end; triangle: peak" if quantity == "force_N" else "dotted: fill end"
    set_title(ax, f"{what[:1].upper()}{what[1:]} by method ({marks})", pred.case.name)
    ax.grid(True, alpha=0.3)
    if results:
        ax.legend(fontsize="small")
    return fig


def write_overlays(pred: Prediction, out_dir: Path, inputs: Sequence[Any] = ()) -> list[Path]:
    """compare_force.png and compare_velocity.png in ``out_dir`` (created if needed),
    each complete or absent; ``inputs``: files they must not overwrite."""
    out = prepare_dir(out_dir, field="--plot")
    paths = check_targets([out / f"{stem}.png" for _, _, stem in OVERLAYS], inputs)
    return [save_figure(plot_methods(pred, quantity), path)
            for (quantity, _, _), path in zip(OVERLAYS, paths, strict=True)]
