"""Shared figure plumbing: a new Agg figure, a title with the case name, an atomic save.

Figures are :class:`matplotlib.figure.Figure` objects drawn by the Agg canvas
(nothing touches pyplot's global state) with constrained layout, so titles and
labels are not clipped; long case names are wrapped.
"""

from __future__ import annotations

import textwrap
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..io.atomic import atomic_path, check_output, make_directory

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: Characters per line of a figure title before it is wrapped.
TITLE_WIDTH = 60
#: Resolution of written figures [dots per inch].
DPI = 120


def new_axes(ax: Axes | None = None, size: tuple[float, float] = (6.4, 4.6)
             ) -> tuple[Figure, Axes]:
    """The axes to draw on: ``ax`` (and its figure) or a new constrained-layout figure."""
    if ax is not None:
        return ax.figure, ax  # type: ignore[return-value]
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot()


def set_title(ax: Axes, title: str, case_name: str | None = None) -> None:
    """``title`` with the case name above it, each wrapped to :data:`TITLE_WIDTH`."""
    lines = textwrap.wrap(case_name, TITLE_WIDTH) if case_name else []
    lines += textwrap.wrap(title, TITLE_WIDTH)
    ax.set_title("\n".join(no_mathtext(line) for line in lines), fontsize="medium")


def no_mathtext(text: str) -> str:
    """Dollar signs shown as written (matplotlib would read $...$ as mathtext, and a
    name such as ``$\\frac{$`` would fail to draw): for any user text in a figure."""
    return text.replace("$", r"\$")


def check_targets(paths: Iterable[Path], inputs: Iterable[Any] = ()) -> list[Path]:
    """Each figure path checked before any work (InputError if one cannot be written)."""
    sources = list(inputs)
    return [check_output(p, sources, field="figure") for p in paths]


def save_figure(fig: Figure, path: Path) -> Path:
    """Write ``fig`` as PNG to ``path``, complete or not at all."""
    with atomic_path(path, field="figure") as tmp:
        fig.savefig(tmp, dpi=DPI, format="png")
    return path


def prepare_dir(out_dir: Path, field: str = "--out") -> Path:
    """``out_dir``, created if needed (:func:`parafill.io.atomic.make_directory`: a
    failed command removes it again); InputError if it cannot be."""
    return make_directory(out_dir, field)
