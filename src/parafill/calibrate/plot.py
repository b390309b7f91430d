"""The record and every fitted model against time (matplotlib, imported lazily)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..methods import label_of
from ..plotting.common import no_mathtext
from ..records.events import filtered
from .methods import Reconstruction


def plot_reconstruction(rec: Reconstruction, title: str | None = None, ax: Any = None) -> Any:
    """Figure: the record's samples, its filtered force, each fit's force, and the
    events (line stretch, peak, end of fill) over the fit window."""
    import matplotlib

    if ax is None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ev = rec.events
    lo, hi = ev.window_s
    for fit in rec.fits.values():  # a fit's own window (two_body's is wider)
        if fit.time_s.size:
            lo, hi = min(lo, float(fit.time_s[0])), max(hi, float(fit.time_s[-1]))
    pad = 0.15 * (hi - lo)
    t, f = rec.record.time_s, rec.record.force_N
    sel = (t >= lo - pad) & (t <= hi + pad)
    if ax is None:
        fig, ax = plt.subplots(figsize=(8.0, 5.4))
    else:
        fig = ax.figure
    ax.plot(t[sel], f[sel], "o", color="0.25", ms=4, zorder=5,
            label=f"record ({ev.sample_rate_hz:.3g} Hz)")
    if ev.filter_cutoff_hz is not None:
        grid, smooth, _ = filtered(rec.record)
        keep = (grid >= lo - pad) & (grid <= hi + pad)
        ax.plot(grid[keep], smooth[keep], "-", color="0.2", lw=1.0,
                label=f"filtered, {ev.filter_cutoff_hz:.3g} Hz zero-phase")
    for name, fit in rec.fits.items():
        params = ", ".join(f"{k} {p.value:.3g}" for k, p in fit.parameters.items())
        ax.plot(fit.time_s, fit.force_N, "-", lw=1.6,
                label=f"{label_of(name)}: {params} (rms {fit.rms_residual_N:.3g} N)")
    for x, what, style in ((ev.line_stretch_time_s, "line stretch", ":"),
                           (ev.peak_force_time_s, "peak", "--"),
                           (ev.fill_end_time_s, "end of fill", "-.")):
        ax.axvline(x, color="k", ls=style, lw=0.8)
        ax.annotate(what, (x, 0.97), xycoords=("data", "axes fraction"), rotation=90,
                    va="top", ha="right", fontsize=8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("force [N]")

    ax.set_title(no_mathtext(title or f"{rec.case.name}: record and fitted models"))
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=1)
    ax.grid(alpha=0.3)
    ax.set_xlim(lo - pad, hi + pad)
    ymax = max(float(np.max(f[sel])), *(float(np.max(x.force_N)) for x in rec.fits.values()))
    ax.set_ylim(min(float(np.min(f[sel])), 0.0), 1.25 * ymax)
    fig.tight_layout()
    return fig
