"""Figures of many-case runs: sweep lines and contours, Monte Carlo histograms, Sobol'
indices, deployment-height envelopes.

Axes carry human labels with units (:mod:`.labels`); every PNG is written complete or
not at all (:mod:`parafill.io.atomic`); matplotlib is imported inside the functions.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from ..design import RULE
from ..errors import InputError
from ..io.atomic import atomic_path
from ..many.sweep import PLOTTED_KEYS
from .labels import axis_label, method_label

if TYPE_CHECKING:
    from ..many.envelope import EnvelopeResult
    from ..many.montecarlo import MonteCarloResult
    from ..many.sensitivity import SensitivityResult
    from ..many.sweep import Vary

def figure_dir(out_dir: str | Path, field: str = "--plot") -> Path:
    """The figure directory, made if missing (InputError naming why it cannot be)."""
    from ..io.atomic import make_directory

    return make_directory(out_dir, field)


def save_figure(fig: Any, path: Path, field: str = "--plot") -> Path:
    """``fig`` as a PNG at ``path``, complete or not at all (parafill.io.atomic)."""
    with atomic_path(path, field=field) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
    return path


def plotted_columns(table: pd.DataFrame) -> list[tuple[str, str]]:
    """(method, key) of each ``<method>.<key>`` column worth plotting (some values)."""
    out = []
    for col in table.columns:
        method, _, key = str(col).partition(".")
        if key in PLOTTED_KEYS and pd.to_numeric(table[col], errors="coerce").notna().any():
            out.append((method, key))
    return out


def plot_sweep(table: pd.DataFrame, varies: Sequence[Vary], out_dir: str | Path) -> list[Path]:
    """PNG figures of a sweep: per result key a line plot (one varied input, one line per
    method) or per method and key a filled contour plot (two varied inputs)."""
    if len(varies) not in (1, 2):
        raise InputError("--plot", len(varies), "plots need one --vary (lines) or two "
                         "(contours)")
    out = figure_dir(out_dir)
    columns = plotted_columns(table)
    if len(varies) == 2 and min(len(v.values) for v in varies) == 1:
        varies = [v for v in varies if len(v.values) > 1] or list(varies[:1])  # a line
    if len(varies) == 1:
        return [_line_plot(table, varies[0], key, [m for m, k in columns if k == key], out)
                for key in PLOTTED_KEYS if any(k == key for _, k in columns)]
    return [_contour_plot(table, varies, method, key, out) for method, key in columns]


def _line_plot(table: pd.DataFrame, v: Vary, key: str, methods: list[str], out: Path) -> Path:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.2), layout="constrained")
    ax = fig.add_subplot()
    for method in methods:
        ax.plot(v.values, pd.to_numeric(table[f"{method}.{key}"]).to_numpy(), marker=".",
                label=method_label(method))
    ax.set_xlabel(axis_label(v.column))
    ax.set_ylabel(axis_label(key))
    ax.grid(True, alpha=0.3)
    ax.legend()
    return save_figure(fig, out / f"sweep_{key}.png")


def _contour_plot(table: pd.DataFrame, varies: Sequence[Vary], method: str, key: str,
                  out: Path) -> Path:
    from matplotlib.figure import Figure

    first, second = varies
    z = pd.to_numeric(table[f"{method}.{key}"]).to_numpy(dtype=float)
    z = np.ma.masked_invalid(z.reshape(len(first.values), len(second.values)))
    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    ax = fig.add_subplot()
    filled = ax.contourf(first.values, second.values, z.T, levels=15)
    ax.contour(first.values, second.values, z.T, levels=15, colors="k", linewidths=0.4)
    fig.colorbar(filled, ax=ax, label=axis_label(key))
    ax.set_xlabel(axis_label(first.column))
    ax.set_ylabel(axis_label(second.column))
    blank = " (blank: no result)" if z.mask.any() else ""
    ax.set_title(f"{method_label(method)}: {axis_label(key)}{blank}")
    return save_figure(fig, out / f"sweep_{method}_{key}.png")



def plot_histograms(result: MonteCarloResult, out_dir: str | Path, bins: int = 50) -> list[Path]:
    """One PNG histogram per method and key (fill_time_s, peak_force_N), with P5/P50/P95."""
    from matplotlib.figure import Figure

    out = figure_dir(out_dir)
    paths = []
    for method, keys in result.stats.items():
        for key, stats in keys.items():
            if "p50" not in stats:
                continue
            values = pd.to_numeric(result.table[f"{method}.{key}"], errors="coerce")
            fig = Figure(figsize=(6.4, 4.2), layout="constrained")
            ax = fig.add_subplot()
            ax.hist(values.dropna().to_numpy(), bins=bins, color="tab:blue", alpha=0.8)
            for p, style in (("p5", ":"), ("p50", "-"), ("p95", ":")):
                ax.axvline(stats[p], color="k", linestyle=style, label=f"{p.upper()} "
                           f"{stats[p]:.4g}")
            ax.set_xlabel(axis_label(key))
            ax.set_ylabel("samples")
            ax.set_title(f"{method_label(method)}: {axis_label(key)}\n({stats['n']} of "
                         f"{result.samples} samples, seed {result.seed})")
            ax.legend()
            paths.append(save_figure(fig, out / f"montecarlo_{method}_{key}.png"))
    return paths


def plot_sobol(result: SensitivityResult, out_dir: str | Path) -> list[Path]:
    """One PNG bar chart per analysed output: first-order (S1) and total (ST) Sobol'
    indices of each input side by side, with their 95 % bootstrap half-widths."""
    from matplotlib.figure import Figure

    out = figure_dir(out_dir)
    paths = []
    for output, by_input in result.indices.items():
        names = list(by_input)
        x = np.arange(len(names))
        fig = Figure(figsize=(6.4, 4.2), layout="constrained")
        ax = fig.add_subplot()
        for shift, key, colour in ((-0.2, "S1", "tab:blue"), (0.2, "ST", "tab:orange")):
            ax.bar(x + shift, [by_input[n][key] for n in names], width=0.4, color=colour,
                   yerr=[by_input[n][f"{key}_conf"] for n in names], capsize=3,
                   label="first order S1" if key == "S1" else "total ST")
        ax.set_xticks(x, [axis_label(n) for n in names], rotation=20, ha="right",
                      fontsize="small")
        ax.set_ylabel("Sobol' index [-]")
        ax.axhline(0.0, color="k", linewidth=0.6)
        method, _, key = output.partition(".")
        title = (f"{method_label(method)}: {axis_label(key)}" if key
                 else "Largest peak force over the methods [N]")
        ax.set_title(f"{title}\n({result.base_samples} base samples, {result.runs} cases, "
                     f"seed {result.seed})", fontsize="medium")
        ax.legend()
        paths.append(save_figure(fig, out / f"sobol_{output.replace('.', '_')}.png"))
    return paths


def plot_envelope(result: EnvelopeResult, out_dir: str | Path) -> Path:
    """envelope.png: minimum deployment height against speed, a line per flight-path
    angle (and mass, when both vary)."""
    out = figure_dir(out_dir)
    fig = envelope_figure(result)
    return save_figure(fig, out / "envelope.png")


def envelope_figure(result: EnvelopeResult) -> Any:
    """The envelope's figure (a matplotlib Figure): minimum deployment height against
    speed, a line per flight-path angle (and mass, when both vary); the envelope.png of
    ``parafill envelope --plot`` and the chart of ``parafill report --envelope``."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.4), layout="constrained")
    ax = fig.add_subplot()
    groups: dict[tuple[float, float], list[tuple[float, float]]] = {}
    for row in result.rows:
        height = row.get("minimum_deployment_height_m")
        if height is None:
            continue
        key = (row["flight_path_angle_deg"], row["mass_kg"])
        groups.setdefault(key, []).append((row["velocity_m_s"], height))
    masses = {m for _, m in groups}
    for (angle, mass), points in groups.items():
        points.sort()
        label = f"{angle:g} deg" + (f", {mass:g} kg" if len(masses) > 1 else "")
        ax.plot([p[0] for p in points], [p[1] for p in points], marker=".", label=label)
    where = "release" if result.starts_at == "release" else "line stretch"
    ax.set_xlabel(f"Velocity at {where} [m/s]")
    ax.set_ylabel("Minimum deployment height [m]")
    ax.set_title(f"From {where} to steady descent, margin {result.margin_m:g} m\n"
                 f"(method: {RULE})", fontsize="medium")
    ax.grid(True, alpha=0.3)
    if groups:
        ax.legend(title="flight-path angle")
    return fig

