"""The validation figure: predicted against measured, log-log (presentation only).

:func:`plot_validation` takes the table of
:func:`parafill.openings.validate` and draws, for fill time and peak force,
one marker per method (its record's legend label), the 1:1 line and the bands within
a factor 1.25 and 2 of it; the axes labelled by the result fields' labels and units.
matplotlib is imported inside the function and drawn by the Agg canvas.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..labels import label_and_unit
from ..methods import label_of
from ..openings import present

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

__all__ = ["BAND_FACTORS", "plot_validation"]

#: The factor bands drawn around the 1:1 line of :func:`plot_validation`.
BAND_FACTORS = (1.25, 2.0)


def plot_validation(table: pd.DataFrame) -> Figure:
    """Predicted against measured, log-log: fill time and peak force, one marker per
    method, the 1:1 line and the bands within a factor 1.25 and 2 of it. Returns a
    matplotlib Figure (matplotlib imported here, lazily); rows with no ratio are not
    drawn."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure(figsize=(10.0, 4.6), layout="constrained")
    FigureCanvasAgg(fig)
    markers = "osD^vP*X"
    methods = list(dict.fromkeys(table["method"]))
    panels = (("fill_time", "fill_time_s", "predicted_fill_time_s", "measured_fill_time_s"),
              ("peak_force", "peak_force_N", "predicted_peak_force_N",
               "measured_peak_force_N"))
    for i, (quantity, key, pred_col, meas_col) in enumerate(panels):
        name, unit = label_and_unit(key)  # the result field's label and unit
        label = f"{name} [{unit}]"
        ax = fig.add_subplot(1, 2, i + 1)
        values: list[float] = []
        named: set[str] = set()  # each opening labelled once per panel
        for k, method in enumerate(methods):
            sub = table[(table["method"] == method) & table[f"{quantity}_ratio"].map(present)]
            if sub.empty:
                continue
            x = [float(v) for v in sub[meas_col]]
            y = [float(v) for v in sub[pred_col]]
            values += x + y
            ax.plot(x, y, linestyle="none", marker=markers[k % len(markers)],
                    label=label_of(method))  # the method record's legend label
            for xi, yi, name in zip(x, y, sub["opening"], strict=True):
                if name not in named:
                    named.add(name)
                    ax.annotate(name, (xi, yi), fontsize=6, xytext=(4, -8),
                                textcoords="offset points")
        lo, hi = (min(values) / 3.0, max(values) * 3.0) if values else (0.1, 10.0)
        line = [lo, hi]
        ax.plot(line, line, color="black", linewidth=1, label="1:1")
        for factor, alpha in zip(BAND_FACTORS, (0.18, 0.08), strict=True):
            ax.fill_between(line, [v / factor for v in line], [v * factor for v in line],
                            color="grey", alpha=alpha, linewidth=0,
                            label=f"within a factor {factor:g}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
        ax.set_xlabel(f"measured {label}")
        ax.set_ylabel(f"predicted {label}")
        ax.set_title(f"{label.split(' [')[0]}: predicted against measured")
        ax.legend(fontsize="x-small", loc="upper left")
    return fig
