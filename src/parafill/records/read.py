"""Read a measured opening record (CSV, TSV or Parquet) into SI arrays, and clean it.

A record has a time column and either a riser force or a payload acceleration,
optionally speed, altitude and pressure. Columns are found by name (``time``,
``force``, ``acceleration`` ...; case-insensitive, with or without a unit in the
header; else a header with such a word in it, "riser load") or named by the caller.
Units come from the header (``"force [lbf]"``, ``"t (ms)"``), else from the caller
(``force_unit="kN"``), else SI; they are parsed with pint
(:func:`parafill.io.units.registry`).

An accelerometer on the payload reads specific force (gravity not in it), so the
riser force is F = m a. A record that has had gravity removed (it reads 0 at rest,
as many flight computers export it) is given back its g with ``gravity_removed``;
``flip_sign`` turns a record whose axis points the other way.

What real logs hold and what is done with it, each counted in ``Record.notes``:
space padding (stripped), NaN or text cells in the signal (the row dropped), in the
optional columns (filled by interpolation), rows repeated with the same time stamp
(averaged), rows that repeat the row before exactly in the signal and every other
column read (a logger writing its last sample again, dropped), uneven steps (kept;
the fits use the sample times, the filter a uniform resampling). Time going
backwards, a constant or too-short signal, an unknown unit and a missing column are
:class:`InputError`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from ..constants import G0
from ..errors import InputError, check_path
from ..io import units
from ..io.units import check_unit

FloatArray = NDArray[np.float64]

#: Fewest samples a record must keep after cleaning.
MIN_SAMPLES: int = 8

#: Quantity -> (pint dimensionality, SI unit, header names tried in order).
QUANTITIES: dict[str, tuple[str, str, tuple[str, ...]]] = {
    "time": ("[time]", "s", ("time", "t", "time_s", "timestamp", "seconds")),
    "force": ("[force]", "N", ("force", "riser_force", "load", "tension", "f", "force_n")),
    "acceleration": ("[acceleration]", "m/s^2",
                     ("acceleration", "accel", "acc", "a", "acceleration_m_s2")),
    "speed": ("[velocity]", "m/s", ("speed", "velocity", "v", "speed_m_s")),
    "altitude": ("[length]", "m", ("altitude", "height", "alt", "h", "altitude_m")),
    "pressure": ("[pressure]", "Pa", ("pressure", "p", "pressure_pa")),
}

#: Unit spellings pint would read otherwise ("g" is a gram to pint).
_UNIT_ALIASES: dict[str, str] = {"g": "standard_gravity", "gee": "standard_gravity",
                                 "g0": "standard_gravity", "g_0": "standard_gravity",
                                 "G": "standard_gravity", "gs": "standard_gravity"}

_HEADER_UNIT = re.compile(r"^(?P<name>.*?)\s*[\[(](?P<unit>[^\])]*)[\])]\s*$")


@dataclass(frozen=True)
class RecordColumns:
    """Which columns to read and in what units (None: found by name / from the header / SI).

    flip_sign: the force or acceleration column is negated first (an axis pointing the
    other way); gravity_removed: the acceleration reads 0 at rest, so g is added back,
    F = m (a + g).
    """

    time: str | None = None
    force: str | None = None
    acceleration: str | None = None
    speed: str | None = None
    altitude: str | None = None
    pressure: str | None = None
    time_unit: str | None = None
    force_unit: str | None = None
    acceleration_unit: str | None = None
    speed_unit: str | None = None
    altitude_unit: str | None = None
    pressure_unit: str | None = None
    gravity_removed: bool = False
    flip_sign: bool = False


@dataclass(frozen=True)
class Record:
    """A cleaned record in SI: time_s [s] strictly increasing, force_N [N] (from the
    force or m times the specific force), optional speed_m_s [m/s] (magnitude),
    altitude_m [m], pressure_Pa [Pa]; ``signal`` is "force" or "acceleration";
    ``columns`` the column read for each quantity, with its unit; ``notes`` what
    the cleaning did (each a sentence)."""

    time_s: FloatArray
    force_N: FloatArray
    signal: str
    columns: dict[str, str]
    speed_m_s: FloatArray | None = None
    altitude_m: FloatArray | None = None
    pressure_Pa: FloatArray | None = None
    notes: tuple[str, ...] = field(default=())

    @property
    def sample_rate_hz(self) -> float:
        """1 / the median time step [Hz]."""
        return float(1.0 / np.median(np.diff(self.time_s)))

    def sample_rate_near(self, time_s: float, samples: int = 25) -> float:
        """1 / the median step of the ``samples`` steps on each side of ``time_s`` [Hz]."""
        i = int(np.searchsorted(self.time_s, time_s))
        part = self.time_s[max(i - samples, 0): i + samples + 1]
        return float(1.0 / np.median(np.diff(part))) if part.size > 2 else self.sample_rate_hz


def _split_header(header: str) -> tuple[str, str | None]:
    """("force", "lbf") from "force [lbf]" or "force (lbf)"; (name, None) without a unit."""
    text = str(header).strip()
    m = _HEADER_UNIT.match(text)
    if m and m.group("unit").strip():
        return m.group("name").strip(), m.group("unit").strip()
    return text, None


def _normal(name: str) -> str:
    return re.sub(r"[\s\-]+", "_", name.strip().lstrip("#").strip().lower())


def unit_factor(unit: str, quantity: str, where: str) -> float:
    """SI value of 1 ``unit`` for ``quantity`` (pint); InputError naming ``where``."""
    dimension, si, _ = QUANTITIES[quantity]
    text = _UNIT_ALIASES.get(unit.strip(), unit.strip()) if isinstance(unit, str) else unit
    text = check_unit(text, where)  # bounded before pint evaluates it
    ureg = units.registry()
    try:
        q = ureg.Quantity(1.0, text)
    except Exception:
        raise InputError(where, unit, f"is not a unit (a {quantity} unit such as "
                         f"{si} is expected)") from None
    try:
        return float(q.to(si.replace("^", "**")).magnitude)
    except Exception:
        raise InputError(where, unit, f"is not a {quantity} unit (SI: {si}; "
                         f"it is {q.dimensionality})") from None


def _load(path: Path) -> pd.DataFrame:
    if not path.is_file():
        raise InputError("record", str(path), "no such file")
    suffix = path.suffix.lower()
    try:
        if suffix in (".parquet", ".pq"):
            frame = pd.read_parquet(path)
        else:
            import io


            text = read_text(path)
            first = text.split("\n", 1)[0]
            sep = "\t" if suffix in (".tsv", ".tab") or ("\t" in first and "," not in first) \
                else ","
            frame = pd.read_csv(io.StringIO(text), sep=sep, skipinitialspace=True,
                                low_memory=False)
    except InputError:
        raise
    except UnicodeDecodeError:
        raise InputError("record", str(path), "is not a UTF-8 or UTF-16 text table (CSV "
                         "or TSV) or a Parquet file") from None
    except ImportError:
        raise InputError("record", str(path), "needs pyarrow to read Parquet "
                         "(pip install pyarrow)") from None
    except Exception as exc:  # pandas/pyarrow parser errors of many kinds
        first_line = " ".join(str(exc).split())[:160]
        raise InputError("record", str(path), f"cannot be read as a table ({first_line})"
                         ) from None
    if frame.shape[0] == 0 or frame.shape[1] == 0:
        raise InputError("record", str(path), "is empty (no rows or no columns)")
    return frame


def _pick(frame: pd.DataFrame, quantity: str, given: str | None,
          required: bool) -> tuple[str, str | None] | None:
    """(column, unit from its header) for ``quantity``; None if optional and absent."""
    headers = {str(c): _split_header(str(c)) for c in frame.columns}
    if given is not None:
        for col, (name, unit) in headers.items():
            if col.strip() == given.strip() or name == given.strip():
                return col, unit
        for col, (name, unit) in headers.items():
            if _normal(name) == _normal(given):
                return col, unit
        shown = ", ".join(str(c).strip() for c in list(frame.columns)[:12])
        more = " ..." if frame.shape[1] > 12 else ""
        raise InputError(f"--{quantity}", given, f"no such column (columns: {shown}{more})")
    by_name = {_normal(name): col for col, (name, _) in reversed(list(headers.items()))}
    for candidate in QUANTITIES[quantity][2]:
        if candidate in by_name:
            col = by_name[candidate]
            return col, headers[col][1]
    for candidate in (c for c in QUANTITIES[quantity][2] if len(c) >= 4):
        for name, col in by_name.items():  # "riser_load", "load_cell_force"
            if candidate in name.split("_"):
                return col, headers[col][1]
    if required:
        raise InputError(f"--{quantity}", None, f"no {quantity} column found by name (tried "
                         f"{', '.join(QUANTITIES[quantity][2])}); name it with --{quantity} COL")
    return None


def _numbers(frame: pd.DataFrame, col: str) -> FloatArray:
    series = frame[col]
    if series.dtype == object:
        series = series.astype(str).str.strip()
    return np.asarray(pd.to_numeric(series, errors="coerce"), dtype=float)


def read_record(path: str | Path, columns: RecordColumns | None = None,
                mass_kg: float | None = None) -> Record:
    """Read and clean a record (module doc). ``mass_kg`` [kg] is needed for an
    acceleration record (F = m a). Raises InputError on bad input."""
    cols = columns or RecordColumns()
    frame = _load(check_path(path, "record"))
    picked: dict[str, tuple[str, str | None]] = {}
    time = _pick(frame, "time", cols.time, True)
    assert time is not None
    picked["time"] = time
    if cols.force is not None and cols.acceleration is not None:
        raise InputError("--acceleration", cols.acceleration,
                         "give a force or an acceleration column, not both")
    if cols.acceleration is not None:
        signal, main = "acceleration", _pick(frame, "acceleration", cols.acceleration, True)
    elif cols.force is not None:
        signal, main = "force", _pick(frame, "force", cols.force, True)
    else:
        signal, main = "force", _pick(frame, "force", None, False)
        if main is None:
            signal, main = "acceleration", _pick(frame, "acceleration", None, False)
    if main is None:
        raise InputError("--force", None, "no force or acceleration column found by name "
                         "(tried force, load, tension, acceleration, accel ...); name one "
                         "with --force COL or --acceleration COL")
    picked[signal] = main
    for extra in ("speed", "altitude", "pressure"):
        got = _pick(frame, extra, getattr(cols, extra), False)
        if got is not None:
            picked[extra] = got
    data: dict[str, FloatArray] = {}
    labels: dict[str, str] = {}
    for quantity, (col, header_unit) in picked.items():
        flag = getattr(cols, f"{quantity}_unit")
        unit = flag or header_unit
        where = f"--{quantity}-unit" if flag else f"record column {str(col).strip()!r} unit"
        factor = 1.0 if unit is None else unit_factor(unit, quantity, where)
        data[quantity] = _numbers(frame, col) * factor
        labels[quantity] = (str(col).strip() if header_unit and not flag
                            else f"{str(col).strip()} [{unit or QUANTITIES[quantity][1]}]")
        if unit is None:
            labels[quantity] += " (no unit in the header: SI assumed)"
    hint = _g_hint(data.get("acceleration")) if "acceleration" in picked and \
        cols.acceleration_unit is None and picked["acceleration"][1] is None \
        else None
    if cols.flip_sign:
        data[signal] = -data[signal]
    if signal == "acceleration":
        if mass_kg is None:
            raise InputError("payload.mass", None, "an acceleration record needs the case's "
                             "mass to become a force (F = m a)")
        data[signal] = mass_kg * (data[signal] + (G0 if cols.gravity_removed else 0.0))
    rec = _clean(data, signal, labels)
    return rec if hint is None else replace(rec, notes=rec.notes + (hint,))


def _g_hint(accel: FloatArray | None) -> str | None:
    """A warning where an acceleration column with no unit reads about 1 over its first
    2 % (at least 3 samples), as an accelerometer at rest reads in g: it is read as
    m/s^2 (SI) all the same, for a log that starts in flight may read so too."""
    if accel is None or accel.size < 3:
        return None
    first = accel[: max(int(0.02 * accel.size), 3)]
    first = first[np.isfinite(first)]
    if first.size < 3:
        return None
    rest = float(np.median(first))
    if not 0.6 <= abs(rest) <= 1.6:
        return None
    return (f"the acceleration column names no unit and is read as m/s^2, but its first "
            f"samples read {rest:.3g}, as an accelerometer at rest reads in g: if it is in "
            "g, give --acceleration-unit g")


#: Range of a record's largest |signal| [N, or m/s^2 for an acceleration]: a micronewton
#: to a teranewton, far beyond any opening load either way, and well inside what the
#: fits' squared residuals hold in floating point (a force of 1e297 N overflowed them and one
#: of 1e-300 N left them NaN).
SIGNAL_PEAK_RANGE: tuple[float, float] = (1e-6, 1e12)


def _clean(data: dict[str, FloatArray], signal: str, labels: dict[str, str]) -> Record:
    notes: list[str] = []
    t, f = data["time"], data[signal]
    n0 = t.size
    keep = np.isfinite(t) & np.isfinite(f)
    if (~keep).any():
        notes.append(f"{int((~keep).sum())} of {n0} rows have no number in the time or "
                     f"{signal} column (NaN or text) and were dropped")
    extras = {k: v[keep] for k, v in data.items() if k not in ("time", signal)}
    t, f = t[keep], f[keep]
    if t.size < 2:
        raise InputError("record", int(t.size), f"has fewer than {MIN_SAMPLES} samples with a "
                         f"time and a {signal}")
    back = np.flatnonzero(np.diff(t) < 0)
    if back.size:
        i = int(back[0])
        raise InputError("record.time", float(t[i + 1]), f"time goes backwards (after "
                         f"{t[i]:.6g} s comes {t[i + 1]:.6g} s); sort the record or fix "
                         "the logger's clock")
    if np.ptp(f) == 0.0:
        raise InputError(f"record.{signal}", float(f[0]), f"is constant: the {signal} is the "
                         "same in every row, so there is no opening in it")
    peak = float(np.max(np.abs(f)))
    low, high = SIGNAL_PEAK_RANGE
    if not low <= peak <= high:  # the fits square residuals: 1e297 N overflowed them
        unit = "N" if signal == "force" else "m/s^2"
        raise InputError(f"record.{signal}", peak, f"its largest magnitude must lie in "
                         f"[{low:g}, {high:g}] {unit} (the fits' numbers)",
                         "the record's unit is likely not what was read: name it with "
                         "--force-unit (or in the column header, 'force [kN]')")
    extras = {k: _fill_nan(t, v, k, notes) for k, v in extras.items()}
    t, f, extras = _merge_repeated_times(t, f, extras, notes)
    t, f, extras = _drop_stale(t, f, extras, notes)
    if t.size < MIN_SAMPLES:
        raise InputError("record", int(t.size), f"is too short: {t.size} distinct samples, "
                         f"at least {MIN_SAMPLES} are needed")
    dt = np.diff(t)
    med = float(np.median(dt))
    if dt.max() > 1.5 * med or dt.min() < 0.5 * med:
        notes.append(f"uneven time steps: {dt.min():.3g} to {dt.max():.3g} s (median "
                     f"{med:.3g} s); the fits use the sample times as they are")
    speed = extras.get("speed")
    return Record(time_s=t, force_N=f, signal=signal, columns=labels,
                  speed_m_s=None if speed is None else np.abs(speed),
                  altitude_m=extras.get("altitude"), pressure_Pa=extras.get("pressure"),
                  notes=tuple(notes))


def _fill_nan(t: FloatArray, v: FloatArray, name: str, notes: list[str]) -> FloatArray:
    bad = ~np.isfinite(v)
    if not bad.any():
        return v
    if bad.all():
        notes.append(f"the {name} column has no numbers; it is not used")
        return np.full_like(v, np.nan)
    notes.append(f"{int(bad.sum())} {name} cells are NaN or text: interpolated")
    out = v.copy()
    out[bad] = np.interp(t[bad], t[~bad], v[~bad])
    return out


def _merge_repeated_times(t: FloatArray, f: FloatArray, extras: dict[str, FloatArray],
                          notes: list[str]) -> tuple[FloatArray, FloatArray,
                                                     dict[str, FloatArray]]:
    """Rows with the same time stamp become one, the mean of their values."""
    uniq, inverse, counts = np.unique(t, return_inverse=True, return_counts=True)
    if uniq.size == t.size:
        return t, f, extras
    notes.append(f"{t.size - uniq.size} rows repeat a time stamp: averaged with it")

    def mean(v: FloatArray) -> FloatArray:
        return np.bincount(inverse, weights=v) / counts

    return uniq, mean(f), {k: mean(v) if np.isfinite(v).all() else v[np.unique(
        inverse, return_index=True)[1]] for k, v in extras.items()}


def _drop_stale(t: FloatArray, f: FloatArray, extras: dict[str, FloatArray],
                notes: list[str]) -> tuple[FloatArray, FloatArray, dict[str, FloatArray]]:
    """Drop rows whose every value (the signal and at least one more column) equals
    the row before's: a logger repeating its last sample under a new time stamp, which
    carries no new measurement."""
    same = np.zeros(t.size, dtype=bool)
    others = [v for v in extras.values() if np.isfinite(v).all()]
    if not others:  # one signal alone: a constant stretch is a measurement, not a repeat
        return t, f, extras
    same[1:] = f[1:] == f[:-1]
    for v in others:
        same[1:] &= v[1:] == v[:-1]
    if not same.any():
        return t, f, extras
    notes.append(f"{int(same.sum())} rows repeat every value of the row before (a logger "
                 "writing its last sample again): dropped")
    keep = ~same
    return t[keep], f[keep], {k: v[keep] for k, v in extras.items()}


def as_array(values: Any) -> FloatArray:
    """``values`` as a float array (for callers building records in code)."""
    return np.asarray(values, dtype=float)


def read_text(path: Path) -> str:
    """The file's text: UTF-8 (a BOM dropped), or UTF-16 with a BOM or without one
    (told by the NUL bytes of ASCII text). InputError if it is neither."""
    path = check_path(path, "record")
    if not path.is_file():
        raise InputError("record", str(path), "no such file")
    raw = path.read_bytes()
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        encoding = "utf-16"
    elif raw.startswith(b"\xef\xbb\xbf"):
        encoding = "utf-8-sig"
    elif len(raw) >= 4 and raw[1:200:2].count(0) > 0.4 * len(raw[1:200:2]):
        encoding = "utf-16-le"
    elif len(raw) >= 4 and raw[0:200:2].count(0) > 0.4 * len(raw[0:200:2]):
        encoding = "utf-16-be"
    else:
        encoding = "utf-8"
    try:
        return raw.decode(encoding)
    except UnicodeDecodeError:
        raise InputError("record", str(path), f"is not {encoding.upper()} text") from None
