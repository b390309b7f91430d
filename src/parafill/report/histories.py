"""The time histories of a prediction as one table: CSV or Parquet out.

Every method whose result carries histories (arrays from line stretch) gives its
time, velocity, force, drag area and volume, in SI, where it has them:

- ``mass_balance`` (seed paper Eqs 1-21): all five. Its drag area is the paper's
  linear law, (C_D S)(t) = (C_D S)max t/t_f (paper Eq 19), on the result's grid.
- ``drag_area_growth`` (CPAS form): time, velocity, force, drag area (the
  integrated drag area, reefed stages included); no volume (the model has none).
- ``pflanz`` (Knacke NWC TP 6575, Pflanz method, Fig 5-51): time, velocity
  (closed form, no gravity), force (with C_x) and the drag area of its growth law,
  (C_D S)max (t/t_f)^j; no volume.
- ``two_body`` (docs/two-body.md): time, the body's velocity, the riser force (not a
  drag force: the load between canopy and body), the canopy's drag area, the canopy's
  velocity and the body's sensed acceleration (what a flight computer on it logs,
  gravity excluded); no volume.

Layout. The methods have their own time grids, of different lengths and spans
(the mass-balance fill ends at t_f, the drag-area-growth run at steady descent),
so no common time column exists without interpolating, which would alter the
data. The **wide** layout (the default, and what ``parafill predict --histories``
writes) puts one column set per method side by side, ``<method>.time [s]``,
``<method>.velocity [m/s]`` ..., each method's rows from the top; a method with
fewer samples than the longest has empty cells (CSV) or nulls (Parquet) below
its last sample. Read one method back with its columns and ``dropna()``. The
**long** layout has one row per sample: ``method``, ``time [s]``, ``velocity
[m/s]``, ``force [N]``, ``drag area [m^2]``, ``volume [m^3]``, with empty cells
where a method lacks a quantity; it suits grouping and plotting libraries.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError, check_type
from ..io.atomic import atomic_path, check_output
from ..methods import REGISTRY
from ..quantities import HISTORY, Quantity

if TYPE_CHECKING:
    import pandas as pd

    from ..pipeline import Prediction

#: The quantities written for every result class that has them: (column name, result
#: attribute, SI unit). A result class writes further arrays, or these under other
#: names, by its fields' metadata (:func:`history_columns`).
QUANTITIES: tuple[tuple[str, str, str], ...] = (
    ("time", "time_s", "s"),
    ("velocity", "velocity_m_s", "m/s"),
    ("force", "force_N", "N"),
    ("drag area", "drag_area_m2", "m^2"),
    ("volume", "volume_m3", "m^3"),
    ("canopy velocity", "canopy_velocity_m_s", "m/s"),
    ("body acceleration", "body_acceleration_m_s2", "m/s^2"),
)

#: File suffixes :func:`write_histories` knows.
FORMATS: tuple[str, ...] = (".csv", ".parquet")

FloatArray = NDArray[np.float64]


def _derived_drag_area(key: str, result: Any, pred: Prediction) -> FloatArray | None:
    """The drag area history of a method that gives it by a law, not as an array (its
    record's :attr:`~parafill.methods.Method.drag_area_history`), or None."""
    law = REGISTRY[key].drag_area_history if key in REGISTRY else None
    return None if law is None else law(result, pred.case)


def history_columns(result_type: type) -> tuple[tuple[str, str, str], ...]:
    """(column name, attribute, SI unit) of the histories a result class may write:
    :data:`QUANTITIES`, each renamed where the class's field carries a
    :data:`~parafill.quantities.HISTORY` quantity, then the class's other fields that
    carry one, in field order."""
    named: dict[str, Quantity] = {}
    if dataclasses.is_dataclass(result_type):
        for f in dataclasses.fields(result_type):
            q = f.metadata.get(HISTORY)
            if q is not None:
                named[f.name] = q
    out = [(named[attr].label, attr, named[attr].unit) if attr in named else (name, attr, unit)
           for name, attr, unit in QUANTITIES]
    shared = {attr for _, attr, _ in QUANTITIES}
    out += [(q.label, attr, q.unit) for attr, q in named.items() if attr not in shared]
    return tuple(out)


def method_histories(pred: Prediction) -> dict[str, dict[str, FloatArray]]:
    """Method -> attribute (``time_s``, ``velocity_m_s`` ...) -> array, SI.

    Only methods whose result has a ``time_s`` array; only the quantities of its
    :func:`history_columns` the method has, in that order.
    """
    from ..pipeline import Prediction

    check_type(pred, Prediction, "pred", "a parafill.Prediction")
    out: dict[str, dict[str, FloatArray]] = {}
    for key, result in pred.results.items():
        time = getattr(result, "time_s", None)
        if not isinstance(time, np.ndarray) or time.ndim != 1 or time.size == 0:
            continue
        arrays: dict[str, FloatArray] = {}
        for _, attr, _ in history_columns(type(result)):
            value = getattr(result, attr, None)
            if value is None and attr == "drag_area_m2":
                value = _derived_drag_area(key, result, pred)
            if isinstance(value, np.ndarray) and value.shape == time.shape:
                arrays[attr] = np.asarray(value, dtype=float)
        out[key] = arrays
    return out


def _with_histories() -> str:
    """The registered methods whose result type has a ``time_s`` history, in words."""
    have = [m.name for m in REGISTRY.values()
            if "time_s" in {f.name for f in dataclasses.fields(m.result_type)}]
    return ", ".join(have[:-1]) + f" and {have[-1]}" if len(have) > 1 else "".join(have)


def _label(name: str, unit: str) -> str:
    return f"{name} [{unit}]"


def histories_table(pred: Prediction, layout: str = "wide") -> pd.DataFrame:
    """The histories as a DataFrame, ``layout`` "wide" or "long" (module docstring).

    Raises InputError when no method of ``pred`` has histories or the layout is unknown.
    """
    from ..pipeline import Prediction

    check_type(pred, Prediction, "pred", "a parafill.Prediction")
    import pandas as pd

    if layout not in ("wide", "long"):
        raise InputError("layout", layout, "must be 'wide' or 'long'")
    hist = method_histories(pred)
    if not hist:
        ran = ", ".join(pred.results) or "none"
        raise InputError("histories", None, "no method with histories ran on this case "
                         f"(ran: {ran}; {_with_histories()} have them)")
    named = {key: {attr: _label(name, unit)
                   for name, attr, unit in history_columns(type(pred.results[key]))}
             for key in hist}
    if layout == "long":
        every = list(dict.fromkeys(_label(name, unit) for name, _, unit in QUANTITIES))
        for key in hist:
            every += [c for c in named[key].values() if c not in every]
        parts = []
        for key, arrays in hist.items():
            size = arrays["time_s"].size
            cols: dict[str, Any] = {"method": [key] * size}
            have = {named[key][attr]: values for attr, values in arrays.items()}
            for column in every:
                cols[column] = have.get(column, np.full(size, np.nan))
            parts.append(pd.DataFrame(cols))
        return pd.concat(parts, ignore_index=True)
    columns: dict[str, pd.Series] = {}
    for key, arrays in hist.items():
        for attr, values in arrays.items():
            columns[f"{key}.{named[key][attr]}"] = pd.Series(values, dtype=float)
    return pd.DataFrame(columns)  # shorter series are padded with NaN


def write_histories(pred: Prediction, path: str | Path, layout: str = "wide",
                    inputs: Iterable[str | Path] = (), option: str = "--histories") -> Path:
    """Write :func:`histories_table` to ``path`` (.csv or .parquet), atomically.

    CSV: a header row of the column names (units in brackets), full float precision
    (shortest round-trip repr), empty cells for missing values. Parquet: float64
    columns, nulls for missing values (needs pyarrow: ``pip install parafill[parquet]``).
    ``inputs``: files that must not be overwritten (InputError naming ``option``).
    """
    from ..pipeline import Prediction

    check_type(pred, Prediction, "pred", "a Prediction (parafill.predict)")
    out = check_output(path, inputs, option)
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise InputError(option, str(out), "must end in .csv or .parquet")
    table = histories_table(pred, layout)
    if suffix == ".parquet":
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise InputError(option, str(out), "Parquet needs pyarrow (pip install "
                             "'parafill[parquet]'); or write .csv") from None
    with atomic_path(out, option) as tmp:
        if suffix == ".parquet":
            table.to_parquet(tmp, index=False)
        else:
            table.to_csv(tmp, index=False, na_rep="", lineterminator="\n")
    return out
