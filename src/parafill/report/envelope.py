"""The envelope's part of a report (``parafill report --envelope``): the minimum
deployment height chart (:func:`parafill.plotting.many.envelope_figure`) and its rows."""

from __future__ import annotations

from html import escape
from typing import Any

from ..design import RULE
from .figures import figure_svg


def _cell(value: Any, digits: int = 5) -> str:
    if value is None:
        return "-"
    return f"{value:.{digits}g}" if isinstance(value, float) else escape(str(value))


def envelope_html(result: Any, index: int = 0) -> str:
    """The chart and the table of an :class:`parafill.many.envelope.EnvelopeResult`."""
    from ..plotting.many import envelope_figure

    where = "release" if result.starts_at == "release" else "line stretch"
    svg = figure_svg(envelope_figure(result), salt=f"s{index}env")
    rows = "".join(
        "<tr>" + "".join(f'<td class="num">{_cell(row.get(k))}</td>' for k in (
            "velocity_m_s", "flight_path_angle_deg", "mass_kg",
            "minimum_deployment_height_m"))
        + f"<td>{_cell(row.get('method'))}</td><td>{_cell(row.get('error', ''))}</td></tr>"
        for row in result.rows)
    head = ("<tr><th>velocity [m/s]</th><th>flight-path angle [deg]</th><th>mass [kg]</th>"
            "<th>minimum deployment height [m]</th><th>method</th><th>note</th></tr>")
    return (f"<h3>Minimum deployment height</h3><p>From {escape(where)} to steady descent, "
            f"plus a margin of {result.margin_m:g} m, by the method of the design-load rule "
            f"({escape(RULE)}); parafill envelope, docs/descent.md.</p>"
            f'<figure class="envelope">{svg}<figcaption>Minimum deployment height against '
            f"the velocity at {escape(where)}, a line per flight-path angle.</figcaption>"
            f'</figure><table class="envelope"><thead>{head}</thead><tbody>{rows}</tbody>'
            "</table>")
