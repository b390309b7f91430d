"""The report's figures: each history quantity against time, the methods overlaid.

:func:`overlay_figure` gives a :class:`matplotlib.figure.Figure` (it displays inline
in Jupyter); :func:`overlay_svg` gives the same figure as an SVG fragment to put
inside HTML: no XML declaration, no DOCTYPE (whose DTD address a browser would not
fetch but a strict reader might), no namespace declarations (HTML places ``<svg>``
in the SVG namespace itself), ``href`` instead of ``xlink:href`` (SVG 2), text as
text (``svg.fonttype = none``: selectable, small, printed by the browser's fonts),
and every element id (and every reference to one) prefixed per figure, so that
several figures in one page never share an id. matplotlib is imported here, when a
figure is drawn, never at import.
"""

from __future__ import annotations

import io
import re
from typing import TYPE_CHECKING

from ..display.labels import method_title
from ..errors import InputError
from ..plotting.common import no_mathtext
from .histories import QUANTITIES, method_histories

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..pipeline import Prediction

#: Quantities drawn (result attribute, axis label), in page order.
PLOTTED: tuple[tuple[str, str], ...] = (
    ("velocity_m_s", "velocity v [m/s]"),
    ("force_N", "drag force F [N]"),
    ("drag_area_m2", "drag area C_D S [m^2]"),
    ("volume_m3", "canopy air volume V [m^3]"),
)

#: The time axis ends at this multiple of the longest fill time (or the longest history,
#: if shorter): the drag-area-growth run goes on to steady descent, which would squeeze
#: the openings into the left edge.
X_SPAN_FILL_TIMES = 2.0

#: One line style per method, so that the overlay reads in black and white too.
_STYLES = ("-", "--", "-.", ":")


def plotted_quantities(pred: Prediction) -> list[tuple[str, str]]:
    """The (attribute, label) pairs of :data:`PLOTTED` that some method of ``pred`` has."""
    hist = method_histories(pred)
    return [(attr, label) for attr, label in PLOTTED
            if any(attr in arrays for arrays in hist.values())]


def overlay_figure(pred: Prediction, quantity: str, *, figsize: tuple[float, float] = (6.4, 3.8)
                   ) -> Figure:
    """``quantity`` (a result attribute: velocity_m_s, force_N, drag_area_m2, volume_m3)
    against time from line stretch, one line per method that has it, fill times marked."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    labels = dict(PLOTTED)
    if quantity not in labels:
        raise InputError("quantity", quantity, f"must be one of {', '.join(labels)}")
    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    drawn = 0
    ends: list[float] = []
    fills: list[float] = []
    for i, (key, arrays) in enumerate(method_histories(pred).items()):
        if quantity not in arrays:
            continue
        color = f"C{i}"
        ax.plot(arrays["time_s"], arrays[quantity], color=color, ls=_STYLES[i % len(_STYLES)],
                lw=1.6, label=method_title(key))
        t_f = getattr(pred.results[key], "fill_time_s", None)
        if t_f is not None and t_f <= arrays["time_s"][-1] * (1 + 1e-12):
            ax.axvline(float(t_f), color=color, lw=0.8, ls=":", alpha=0.8)
            fills.append(float(t_f))
        ends.append(float(arrays["time_s"][-1]))
        drawn += 1
    ax.set_xlabel("time from line stretch t [s]")
    ax.set_ylabel(labels[quantity])

    ax.set_title(f"{no_mathtext(pred.case.name)}: {labels[quantity].split(' [')[0]}",
                 fontsize="medium")
    if ends:  # the openings, not the whole descent: to twice the longest fill time
        ax.set_xlim(0.0, min(max(ends), X_SPAN_FILL_TIMES * max(fills or ends)))
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.3)
    if drawn:
        ax.legend(fontsize="small", loc="best")
    return fig


_DROP = (
    re.compile(r"<\?xml[^>]*\?>\s*"),
    re.compile(r"<!DOCTYPE[^>]*>\s*", re.S),
    re.compile(r"<metadata>.*?</metadata>\s*", re.S),
    re.compile(r'\s+xmlns(:\w+)?="[^"]*"'),
)


def figure_svg(fig: Figure, salt: str) -> str:
    """``fig`` as an inline-HTML SVG fragment (module docstring); ``salt`` makes its ids
    unique in the page (use a different one per figure)."""
    import matplotlib

    buf = io.StringIO()
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": salt}):
        fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None,
                                                   "Format": None, "Type": None})
    text = buf.getvalue()
    for pattern in _DROP:
        text = pattern.sub("", text)
    text = text.replace("xlink:href=", "href=")
    # matplotlib names groups figure_1, axes_1 ... in every figure: prefix every id, and
    # every reference to one, with the salt so that the page has each id once
    text = re.sub(r'\bid="([^"]+)"', lambda m: f'id="{salt}-{m.group(1)}"', text)
    text = re.sub(r'href="#([^"]+)"', lambda m: f'href="#{salt}-{m.group(1)}"', text)
    text = re.sub(r"url\(#([^)]+)\)", lambda m: f"url(#{salt}-{m.group(1)})", text)
    return text.strip()


def overlay_svg(pred: Prediction, quantity: str, salt: str) -> str:
    """:func:`overlay_figure` as an inline SVG fragment (see :func:`figure_svg`)."""
    return figure_svg(overlay_figure(pred, quantity), salt)


__all__ = ["PLOTTED", "QUANTITIES", "figure_svg", "overlay_figure", "overlay_svg",
           "plotted_quantities"]
