"""The landing spread of ``parafill montecarlo`` as text (:mod:`parafill.many.landing`)."""

from __future__ import annotations

from typing import Any

from rich.console import Console
from rich.markup import escape

from ..labels import quantity
from ..many.stats import PERCENTILES
from .output import fmt

#: Landing keys printed (headed by their result fields' short headings and units,
#: :mod:`parafill.labels`).
PRINTED: tuple[str, ...] = ("drift_m", "landing_x_m", "landing_y_m", "time_to_ground_s",
                            "landing_speed_m_s", "landing_kinetic_energy_J")


def heading(key: str) -> str:
    """The column heading of landing key ``key``: "drift [m]"."""
    q = quantity(key)
    return key if q is None else f"{q.heading} [{q.unit}]"


def print_landing(spread: dict[str, Any], console: Console) -> None:
    """The landing statistics as one rich table, then the spread's radii."""
    from rich.table import Table

    keys = [k for k in PRINTED if spread.get(k, {}).get("n")]
    if not keys:
        console.print(f"[yellow]landing: no sample landed ({spread.get('failed', 0)} "
                      "failed)[/yellow]")
        return
    table = Table(title=escape(f"landing ({spread['rule']})"), title_justify="left")
    table.add_column("statistic")
    for k in keys:
        table.add_column(escape(heading(k)), justify="right")
    for stat in ("n", "mean", "std", *(f"p{p}" for p in PERCENTILES)):
        table.add_row(stat.upper() if stat[0] == "p" else stat,
                      *(fmt(spread[k][stat]) if stat in spread[k] else "-" for k in keys))
    console.print(table)
    if "r50_m" in spread:
        cx, cy = spread["mean_point_m"]
        console.print(f"landing spread: mean point ({fmt(cx)}, {fmt(cy)}) m from line "
                      f"stretch; 50 % within {fmt(spread['r50_m'])} m of it, 95 % within "
                      f"{fmt(spread['r95_m'])} m", highlight=False)
    if spread.get("failed"):
        console.print(f"[yellow]{spread['failed']} samples did not land (no state to "
                      "descend from, or an error)[/yellow]")
