"""HTML tables of results: shared by the report and the Jupyter displays.

Every text that comes from a user or a result (case names, warnings, keys) goes
through :func:`html.escape`; numbers are printed with 5 significant digits.
"""

from __future__ import annotations

import dataclasses
import math
from html import escape
from typing import TYPE_CHECKING, Any

from ..errors import check_attributes
from ..io.units import display
from ..labels import label_and_unit
from ..methods import REGISTRY
from ..quantities import QUANTITY
from .labels import COMPARED, method_title, pretty_unit, result_label, result_unit

if TYPE_CHECKING:
    from ..many.montecarlo import MonteCarloResult
    from ..pipeline import Prediction


def number(value: Any, digits: int = 5) -> str:
    """A number for a table cell: ``digits`` significant digits, whole numbers up to 1e10
    written out in full; text as escaped text."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return "\u2014"
        if 10.0**digits <= abs(value) < 1e10:  # 197117, not 1.9712e+05 (forces in N)
            return f"{value:.0f}"
        return f"{value:.{digits}g}"
    if value is None:
        return "\u2014"
    return escape(str(value))


def shown(value: Any, unit: str, units: str) -> tuple[Any, str]:
    """(value, unit) of an SI number for display in ``units`` ('si' or 'us'); anything
    that is not a float passes as it is."""
    if isinstance(value, float) and not isinstance(value, bool) and math.isfinite(value):
        return display(value, unit, units)
    return value, display(1.0, unit, units)[1]


def result_values(result: Any) -> dict[str, Any]:
    """A result's scalar outputs (``to_dict``), with the compared keys read from the
    object when ``to_dict`` leaves them out (e.g. velocity at full inflation)."""
    values = dict(result.to_dict())
    for key in COMPARED:
        if key not in values:
            attr = getattr(result, key, None)
            if isinstance(attr, int | float) and not isinstance(attr, bool):
                values[key] = attr
    return values


def warning_notes(pred: Prediction) -> list[tuple[str, str]]:
    """(method, message) of every warning, in table order (the notes' numbering)."""
    return [(key, str(msg)) for key, res in pred.results.items()
            for msg in getattr(res, "warnings", ())]


def methods_table(pred: Prediction, css_class: str = "methods", units: str = "si") -> str:
    """Every method run side by side: the compared quantities (in US units with
    ``units`` 'us'), then a validity row ("ok", or the numbers of its warnings, which
    :func:`notes_list` prints)."""
    keys = list(pred.results)
    head = "".join(f'<th scope="col" data-method="{escape(k)}">{escape(method_title(k))}</th>'
                   for k in keys)
    rows = [f'<tr><th scope="col">quantity</th><th scope="col">unit</th>{head}</tr>']
    values = {k: result_values(pred.results[k]) for k in keys}
    for k in keys:  # the height lost and the landing (parafill.height)
        if k in pred.descent:
            values[k].update({key: v for key, v in pred.descent[k].to_dict().items()
                              if key not in values[k]})
    for field in COMPARED:
        if not any(field in v for v in values.values()):
            continue
        label, unit = label_and_unit(field)
        cells = "".join(f'<td class="num">{number(shown(values[k].get(field), unit, units)[0])}'
                        "</td>" for k in keys)
        rows.append(f'<tr data-key="{field}"><th scope="row">{escape(label)}</th>'
                    f"<td>{escape(pretty_unit(shown(None, unit, units)[1]))}</td>{cells}</tr>")
    flags = []
    n = 0
    for k in keys:
        count = len(getattr(pred.results[k], "warnings", ()))
        if count:
            marks = ", ".join(f"[{i}]" for i in range(n + 1, n + count + 1))
            n += count
            word = "warning" if count == 1 else "warnings"
            flags.append(f'<td class="flag warn">{word} {marks}</td>')
        else:
            flags.append('<td class="flag ok">ok</td>')
    rows.append(f'<tr data-key="validity"><th scope="row">validity</th><td></td>'
                f'{"".join(flags)}</tr>')
    return f'<table class="{css_class}">' + "".join(rows) + "</table>"


def notes_list(pred: Prediction) -> str:
    """The numbered warnings, the methods not run (with why), as HTML lists."""
    parts = []
    notes = warning_notes(pred)
    if notes:
        items = "".join(f'<li value="{i}"><b>{escape(method_title(k))}</b>: {escape(m)}</li>'
                        for i, (k, m) in enumerate(notes, 1))
        parts.append(f'<ol class="notes">{items}</ol>')
    not_run = {k: ("not applicable: " + why if k in pred.not_applicable else why)
               for k, why in pred.skipped.items()}
    if not_run:
        items = "".join(f"<li><b>{escape(method_title(k))}</b> not run: "
                        f"{escape(' '.join(str(why).split()))}</li>"
                        for k, why in not_run.items())
        parts.append(f'<ul class="not-run">{items}</ul>')
    return "".join(parts)


def details_table(key: str, result: Any, units: str = "si") -> str:
    """The method's other scalar outputs (not among the compared quantities)."""
    compared = set(COMPARED)
    rows = []
    for field, value in result.to_dict().items():
        if field in compared or isinstance(value, list | dict):
            continue
        label = result_label(field)
        value, unit = shown(value, result_unit(field), units)
        rows.append(f"<tr><th scope=\"row\">{escape(label)}</th>"
                    f'<td class="num">{number(value)}</td><td>{escape(pretty_unit(unit))}</td>'
                    "</tr>")
    if not rows:
        return ""
    return (f'<table class="details"><caption>{escape(method_title(key))}</caption>'
            + "".join(rows) + "</table>")


def stage_columns(stage: Any) -> tuple[tuple[str, str], ...]:
    """(key, heading) of each labelled field of a stage result, in field order: the
    heading is the field's :attr:`~parafill.quantities.Quantity.heading`."""
    out = []
    for f in dataclasses.fields(stage):
        q = f.metadata.get(QUANTITY)
        if q is not None:
            out.append((f.name, q.heading))
    return tuple(out)


def method_of(result: Any) -> str | None:
    """The registered method whose result type ``result`` is, or None."""
    for m in REGISTRY.values():
        if type(result) is m.result_type:
            return m.name
    return None


def stages_table(result: Any, units: str = "si") -> str:
    """The stages of a reefed run, one row each (the last: full canopy); the columns are
    the stage result's labelled fields, the caption its method's title."""
    stages: tuple[Any, ...] = tuple(getattr(result, "stages", ()))
    if len(stages) < 2:
        return ""
    cols = stage_columns(stages[0])
    head = "".join(f'<th scope="col">{escape(h)}<br>'
                   f"[{escape(pretty_unit(shown(None, result_unit(k), units)[1]) or '-')}]</th>"
                   for k, h in cols)
    rows = [f'<tr><th scope="col">stage</th>{head}</tr>']
    for i, st in enumerate(stages, 1):
        data = st.to_dict()
        name = "full" if i == len(stages) else str(i)
        cells = "".join(f'<td class="num">{number(shown(data.get(k), result_unit(k), units)[0])}'
                        "</td>" for k, _ in cols)
        rows.append(f'<tr><th scope="row">{name}</th>{cells}</tr>')
    key = method_of(result)
    caption = "Stages" if key is None else f"Stages ({method_title(key)})"
    return (f'<table class="stages"><caption>{escape(caption)}</caption>'
            + "".join(rows) + "</table>")


#: Inline style of the notebook displays: scoped to their own class, no page-wide rules.
_NB_STYLE = ("<style>.parafill-nb table{border-collapse:collapse;margin:.3em 0}"
             ".parafill-nb th,.parafill-nb td{border:1px solid #ccc;padding:2px 6px;"
             "text-align:left}.parafill-nb td.num{text-align:right;"
             "font-variant-numeric:tabular-nums}.parafill-nb td.warn{color:#9a5b00}"
             ".parafill-nb td.ok{color:#1f6f3f}</style>")


def prediction_html(pred: Prediction) -> str:
    """A Prediction for Jupyter: its case name, the methods side by side, the notes."""
    check_attributes(pred, ("case", "results", "skipped"), "pred", "a parafill.Prediction")
    supplied = ""
    if pred.case.catalogue_supplied:
        supplied = (f"<p>From the catalogue ({escape(str(pred.case.canopy.type))}): "
                    f"{escape(', '.join(pred.case.catalogue_supplied))}</p>")
    return (f'{_NB_STYLE}<div class="parafill-nb"><b>{escape(pred.case.name)}</b>'
            f"{methods_table(pred)}{notes_list(pred)}{supplied}</div>")


def montecarlo_table(result: MonteCarloResult) -> str:
    """One row per method and quantity: n, mean, std, P1 ... P99 (SI)."""
    stat_keys = ("n", "mean", "std", "p1", "p5", "p50", "p95", "p99")
    head = "".join(f'<th scope="col">{k.upper() if k.startswith("p") else k}</th>'
                   for k in stat_keys)
    rows = [f'<tr><th scope="col">method</th><th scope="col">quantity</th>'
            f'<th scope="col">unit</th>{head}</tr>']
    for method, keys in result.stats.items():
        for key, stats in keys.items():
            cells = "".join(f'<td class="num">{number(stats.get(k))}</td>' for k in stat_keys)
            rows.append(f"<tr><td>{escape(method_title(method))}</td><td>{escape(key)}</td>"
                        f"<td>{escape(pretty_unit(result_unit(key)))}</td>{cells}</tr>")
    return '<table class="montecarlo">' + "".join(rows) + "</table>"


def montecarlo_html(result: MonteCarloResult) -> str:
    """A Monte Carlo result for Jupyter: the run, the failures, the statistics table."""
    check_attributes(result, ("uncertainty", "out_of_range", "stats", "samples"), "result",
               "a parafill.MonteCarloResult")
    inputs = ", ".join(f"{escape(path)} ({escape(str(entry.get('distribution')))})"
                       for path, entry in result.uncertainty.items())
    outside = ", ".join(f"{escape(p)}: {n}" for p, n in result.out_of_range.items() if n)
    lines = [f"<b>Monte Carlo</b>: {result.samples} samples, seed {result.seed}; "
             f"dispersed: {inputs or 'none'}",
             f"failed samples: {result.failed}" + (f" (outside range: {outside})"
                                                   if outside else "")]
    lines += [f"e.g. {escape(e)}" for e in result.error_examples]
    body = "<br>".join(lines)
    return (f'{_NB_STYLE}<div class="parafill-nb"><p>{body}</p>'
            f"{montecarlo_table(result)}</div>")
