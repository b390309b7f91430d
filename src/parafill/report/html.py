"""The design report: one self-contained HTML file from one or more predictions.

:func:`render_report` takes a list of sections, each a :class:`ReportSection` (or a
``(title, Prediction)`` pair): a case report from ``parafill report`` is one section,
an OpenRocket file with several deployments is one section per deployment. Each
section prints the inputs as written and in SI, what the catalogue supplied (with
its citations), every method's results side by side with validity flags and
warnings, the reefing stages, where each method's inputs came from, the figures
(velocity, force, drag area, volume against time, methods overlaid, inline SVG) and
the references. The page needs no network: no scripts, no fonts, no images by
address; its print style sheet gives A4 pages with each section on a new page and
no figure or table row split across pages. All user text is escaped.
"""

from __future__ import annotations

import datetime as _dt
import tomllib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from html import escape
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import InputError, check_path, check_type
from ..io.atomic import check_output, write_text_atomic
from ..io.units import check_system
from .figures import overlay_svg, plotted_quantities
from .labels import ATMOSPHERE_REFERENCE, method_title, pretty_unit
from .tables import details_table, methods_table, notes_list, number, stages_table

if TYPE_CHECKING:
    from ..pipeline import Prediction


@dataclass(frozen=True)
class ReportSection:
    """One case in a report.

    title: the section heading; prediction: what :func:`parafill.predict` returned
    (run it with ``strict=False`` to list the methods that failed and why);
    source_text: the case as the user wrote it (a case file's text), shown verbatim and
    used for the "as written" column; source_name: where it came from (a file name);
    context: extra (label, value) rows shown above the inputs, e.g. the flight state
    at an OpenRocket deployment event; notes: extra paragraphs (plain text).
    """

    title: str
    prediction: Prediction
    source_text: str | None = None
    source_name: str | None = None
    context: tuple[tuple[str, str], ...] = ()
    notes: tuple[str, ...] = ()
    #: A minimum deployment height envelope of the case (parafill.many.envelope),
    #: charted after the time histories.
    envelope: Any = None


SectionLike = ReportSection | tuple[str, Any]

#: Significant digits of the inputs' SI values: enough to show what was given exactly
#: (results are printed with 5).
INPUT_DIGITS = 10
#: Significant digits of the derived inputs (air density, density ratio).
DERIVED_DIGITS = 6
_DERIVED = ("air density used", "density ratio used")

_CSS = """
:root{--ink:#111;--rule:#b8b8b8;--soft:#f3f4f6;--warn:#8a5200;--ok:#1f6f3f}
*{box-sizing:border-box}
body{font:14px/1.45 -apple-system,"Segoe UI",Roboto,"DejaVu Sans",Arial,sans-serif;
 color:var(--ink);max-width:1120px;margin:0 auto;padding:24px}
h1{font-size:24px;margin:0 0 4px}h2{font-size:20px;margin:28px 0 8px;
 border-bottom:2px solid var(--ink);padding-bottom:2px}
h3{font-size:16px;margin:18px 0 6px}
p.meta{color:#444;margin:0 0 12px}
table{border-collapse:collapse;margin:6px 0 10px}
th,td{border:1px solid var(--rule);padding:3px 8px;text-align:left;vertical-align:top}
thead th,tr:first-child th{background:var(--soft)}
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
td.flag.warn{color:var(--warn);font-weight:600}td.flag.ok{color:var(--ok);font-weight:600}
caption{text-align:left;font-weight:600;padding:2px 0}
table.methods{width:100%}table.methods th[scope=row]{white-space:nowrap}
.tables{display:flex;flex-wrap:wrap;gap:4px 22px;align-items:flex-start}
ol.notes li,ul.not-run li{margin:2px 0}
ul.not-run{color:#444}
pre{background:var(--soft);border:1px solid var(--rule);padding:8px;font-size:12px;
 white-space:pre-wrap;word-break:break-word}
.figures{display:grid;grid-template-columns:1fr 1fr;gap:10px 16px}
figure{margin:0;break-inside:avoid;page-break-inside:avoid}
figure svg{width:100%;height:auto;display:block}
figcaption{font-size:12px;color:#444}
ol.refs li{margin:3px 0}
footer{margin-top:28px;border-top:1px solid var(--rule);padding-top:6px;color:#444;
 font-size:12px}
@page{size:A4;margin:14mm}
@media print{
 body{max-width:none;padding:0;font-size:11px}
 section.case+section.case{break-before:page;page-break-before:always}
 h2,h3,caption{break-after:avoid;page-break-after:avoid}
 tr,li{break-inside:avoid;page-break-inside:avoid}
 table{font-size:10.5px}
 nav{display:none}
 .figures{display:block}
 .figures figure{display:inline-block;width:49%;vertical-align:top;margin:0 0 8px}
}
"""


def _section(item: SectionLike) -> ReportSection:
    from ..pipeline import Prediction

    if isinstance(item, ReportSection):
        sec = item
    elif isinstance(item, tuple) and len(item) == 2:
        sec = ReportSection(title=str(item[0]), prediction=item[1])
    else:
        raise InputError("sections", item, "each must be a ReportSection or a "
                         "(title, Prediction) pair")
    check_type(sec.prediction, Prediction, "sections", "a Prediction (parafill.predict)")
    return sec


def _as_written(source_text: str | None) -> dict[str, Any]:
    """Dotted key -> value as written, from a TOML case text (empty when not TOML)."""
    if not source_text:
        return {}
    try:
        data = tomllib.loads(source_text)
    except tomllib.TOMLDecodeError:
        return {}
    out: dict[str, Any] = {}
    for section, table in data.items():
        if isinstance(table, dict):
            for key, value in table.items():
                out[f"{section}.{key}"] = value
        elif isinstance(table, list):
            for i, stage in enumerate(table):
                if isinstance(stage, dict):
                    for key, value in stage.items():
                        out[f"{section}[{i}].{key}"] = value
    return out


def _input_rows(pred: Prediction, written: dict[str, Any]) -> list[tuple[str, Any, Any, str, str]]:
    """(dotted key, as written, SI value, unit, origin) of every input the case holds."""
    from ..io.fields import FIELDS

    case = pred.case
    dump = case.model_dump(exclude_none=True)
    supplied = set(case.catalogue_supplied)
    rows = []
    for section in ("canopy", "payload", "deployment", "model", "three_stage"):
        for key, value in dump.get(section, {}).items():
            path = f"{section}.{key}"
            spec = FIELDS.get(path)
            origin = "catalogue" if section == "canopy" and key in supplied else (
                "case" if path in written or not written else "default")
            rows.append((path, written.get(path), value, spec.unit if spec else "", origin))
    for i, stage in enumerate(dump.get("reefing", ())):
        for key, value in stage.items():
            path = f"reefing[{i}].{key}"
            spec = FIELDS.get(f"reefing.{key}")
            rows.append((path, written.get(path), value, spec.unit if spec else "", "case"))
    dep = case.deployment
    rows.append(("air density used", None, dep.density, "kg/m^3",
                 "US Standard Atmosphere 1976" if dep.altitude is not None else "sigma x 1.225"))
    rows.append(("density ratio used", None, dep.sigma, "", "derived"))
    return rows


def _inputs_html(sec: ReportSection) -> str:
    """The inputs table; the "as written" column only when the case text is known."""
    written = _as_written(sec.source_text)
    head = ('<tr><th scope="col">input</th>'
            + ('<th scope="col">as written</th>' if written else "")
            + '<th scope="col">SI value</th><th scope="col">unit</th>'
            '<th scope="col">from</th></tr>')
    body = []
    for path, as_written, value, unit, origin in _input_rows(sec.prediction, written):
        shown = "\u2014" if as_written is None else escape(str(as_written))
        digits = DERIVED_DIGITS if path in _DERIVED else INPUT_DIGITS
        body.append(f"<tr><th scope=\"row\">{escape(path)}</th>"
                    + (f"<td>{shown}</td>" if written else "")
                    + f'<td class="num">{number(value, digits)}</td>'
                    f"<td>{escape(pretty_unit(unit))}</td>"
                    f"<td>{escape(origin)}</td></tr>")
    return f'<table class="inputs">{head}{"".join(body)}</table>'


def _catalogue_html(pred: Prediction) -> tuple[str, list[str]]:
    """The catalogue-supplied keys with their values and citations (as filled at the
    input edge, ``case.catalogue.filled``); the citations."""
    case = pred.case
    filled = case.catalogue
    if not case.catalogue_supplied or filled is None or filled.canopy_type is None:
        return "", []
    rows: list[str] = []
    cites: list[str] = []
    for item in filled.filled:
        value = getattr(case.canopy, item.key, None)
        used = list(item.sources)
        cite = "<br>".join(escape(c) for c in used)
        rows.append(f"<tr><th scope=\"row\">canopy.{escape(item.key)}</th>"
                    f'<td class="num">{number(value, INPUT_DIGITS)}</td>'
                    f"<td>{escape(item.how)}</td><td>{cite}</td></tr>")
        cites.extend(c for c in used if c not in cites)
    table = (f'<table class="catalogue"><caption>From the catalogue: '
             f"{escape(filled.canopy_name or '')} ({escape(filled.canopy_type)})</caption>"
             '<tr><th scope="col">key</th><th scope="col">SI value</th>'
             '<th scope="col">how</th><th scope="col">source</th></tr>'
             + "".join(rows) + "</table>")
    return table, cites


def _origins_html(pred: Prediction) -> str:
    """Each method's record of where its inputs came from (a result's ``sources``)."""
    parts = []
    for key, res in pred.results.items():
        sources = getattr(res, "sources", ())
        if not sources:
            continue
        items = []
        for item in sources:
            if isinstance(item, tuple | list) and len(item) == 2:
                items.append(f"<tr><td>{escape(str(item[0]))}</td>"
                             f"<td>{escape(str(item[1]))}</td></tr>")
            else:
                items.append(f'<tr><td colspan="2">{escape(str(item))}</td></tr>')
        parts.append(f'<table class="origins"><caption>{escape(method_title(key))}: '
                     "inputs and where they came from</caption>"
                     '<tr><th scope="col">input</th><th scope="col">from</th></tr>'
                     + "".join(items) + "</table>")
    return "".join(parts)


def _figures_html(pred: Prediction, index: int) -> str:
    figs = []
    for j, (attr, label) in enumerate(plotted_quantities(pred)):
        svg = overlay_svg(pred, attr, salt=f"s{index}f{j}")
        figs.append(f'<figure data-quantity="{attr}">{svg}<figcaption>'
                    f"{escape(label)} against time from line stretch, to twice the longest fill "
                    "time; dotted verticals: each method's fill time.</figcaption></figure>")
    if not figs:
        return "<p>No method with time histories ran on this case.</p>"
    return f'<div class="figures">{"".join(figs)}</div>'


def _references(pred: Prediction, catalogue_cites: list[str]) -> list[str]:
    from ..methods import REGISTRY

    refs = [f"{method_title(k)}: {REGISTRY[k].reference}" for k in pred.results
            if k in REGISTRY and REGISTRY[k].reference]
    if pred.case.deployment.altitude is not None:
        refs.append(f"Atmosphere: {ATMOSPHERE_REFERENCE}")
    refs += [f"Catalogue: {cite}" for cite in catalogue_cites]
    return refs


def _design_html(pred: Prediction) -> str:
    """The design load (parafill.design): its lines, the first in bold; empty when no
    method that ran gives a peak force."""
    from ..design import design_dict, design_lines

    data = design_dict(pred)
    if data is None:
        return ""
    first, *rest = design_lines(data)
    items = "".join(f"<li>{escape(line.strip())}</li>" for line in rest)
    return (f'<h3>Design load</h3><p class="design-load"><b>{escape(first)}</b></p>'
            + (f'<ul class="design-notes">{items}</ul>' if items else ""))


def section_html(sec: ReportSection, index: int = 0, units: str = "si") -> str:
    """One case's part of the report (an HTML ``<section>``); its results tables in
    ``units`` ('si', or 'us' for feet, pounds, ft/s and lbf)."""
    pred = sec.prediction
    anchor = f"case-{index + 1}"
    out = [f'<section class="case" id="{anchor}"><h2>{escape(sec.title)}</h2>']
    if pred.case.name and pred.case.name != sec.title:
        out.append(f'<p class="meta">case name: {escape(pred.case.name)}</p>')
    for note in sec.notes:
        out.append(f"<p>{escape(note)}</p>")
    if sec.context:
        rows = "".join(f'<tr><th scope="row">{escape(k)}</th><td>{escape(v)}</td></tr>'
                       for k, v in sec.context)
        out.append(f'<table class="context">{rows}</table>')
    out.append("<h3>Results by method</h3>")
    out.append(methods_table(pred, units=units))
    out.append(notes_list(pred))
    out.append(_design_html(pred))
    details = "".join(details_table(k, r, units) for k, r in pred.results.items())
    stages = "".join(stages_table(r, units) for r in pred.results.values())
    if details or stages:
        out.append(f'<div class="tables">{details}{stages}</div>')
    out.append("<h3>Time histories</h3>")
    out.append(_figures_html(pred, index))
    if sec.envelope is not None:
        from .envelope import envelope_html

        out.append(envelope_html(sec.envelope, index))
    out.append("<h3>Inputs</h3>")
    out.append(_inputs_html(sec))
    catalogue, cites = _catalogue_html(pred)
    origins = _origins_html(pred)
    if catalogue or origins:
        out.append(f'<div class="tables">{catalogue}{origins}</div>')
    refs = "".join(f"<li>{escape(r)}</li>" for r in _references(pred, cites))
    out.append(f'<h3>References</h3><ol class="refs">{refs}</ol>')
    if sec.source_text is not None:
        name = f" ({escape(sec.source_name)})" if sec.source_name else ""
        out.append(f"<h3>Case file as written{name}</h3><pre>{escape(sec.source_text)}</pre>")
    out.append("</section>")
    return "".join(out)


def render_report(sections: Iterable[SectionLike], title: str = "parafill report",
                  generated: _dt.datetime | None = None, units: str = "si") -> str:
    """The whole report as one HTML document (a str); ``generated``: the date printed
    (default: now, UTC); ``units``: 'si', or 'us' for the results tables in feet,
    pounds, ft/s and lbf (the inputs table keeps its SI column beside the value as
    written)."""
    check_system(units, "units")
    from .. import __version__

    if isinstance(sections, str | bytes) or not isinstance(sections, Iterable):
        raise InputError("sections", sections, "must be a list of ReportSection or "
                         "(title, Prediction) pairs")
    secs = [_section(s) for s in sections]
    if not secs:
        raise InputError("sections", [], "a report needs at least one prediction")
    when = (generated or _dt.datetime.now(_dt.UTC)).strftime("%Y-%m-%d %H:%M UTC")
    nav = ""
    if len(secs) > 1:
        links = "".join(f'<li><a href="#case-{i + 1}">{escape(s.title)}</a></li>'
                        for i, s in enumerate(secs))
        nav = f"<nav><ol>{links}</ol></nav>"
    body = "".join(section_html(s, i, units) for i, s in enumerate(secs))
    shown = ("results in US customary units (ft, lb, ft/s, lbf), inputs SI unless written "
             "otherwise" if units == "us" else "all values SI unless written otherwise")
    meta = (f"parafill {escape(__version__)} \u00b7 generated {escape(when)} \u00b7 "
            f"{shown}")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            '<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<title>{escape(title)}</title><style>{_CSS}</style></head><body>"
            f'<header><h1>{escape(title)}</h1><p class="meta">{meta}</p></header>{nav}'
            f"{body}<footer>{meta}. Fill time, fill distance and opening loads by "
            "parafill; check every input against your own data before relying on a "
            "result.</footer></body></html>\n")


def write_report(path: str | Path, sections: Sequence[SectionLike], title: str = "parafill "
                 "report", inputs: Iterable[str | Path] = (), option: str = "-o",
                 generated: _dt.datetime | None = None, units: str = "si") -> Path:
    """:func:`render_report` written to ``path`` atomically; never over one of ``inputs``
    (InputError naming ``option``)."""
    out = check_output(check_path(path, "path"), inputs, option)
    return write_text_atomic(out, render_report(sections, title, generated, units), option)
