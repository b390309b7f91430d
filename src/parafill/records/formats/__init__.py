"""Named readers for flight-computer logs, found by their header.

Each module reads one maker's export into a :class:`FlightLog` (SI, with the
units it found and how it found them): ``altos`` (Altus Metrum TeleMega,
TeleMetrum, EasyMega, EasyMini), ``cats`` (CATS Vega), ``blueraven``
(Featherweight Blue Raven HR + LR), ``ravenfip`` (Featherweight Raven, FIP export),
``baro`` (PerfectFlite StratoLogger/Pnut, Missile Works RRC3, Eggtimer: altitude
only) and ``generic`` (any CSV with columns found by name, :mod:`..read`).
:func:`read_log` sniffs the header (UTF-8, or UTF-16 with or without a BOM) and
picks the reader; ``fmt`` forces one. Where each layout comes from is said in its
module and in docs/reconstruct.md ("Flight-computer logs").
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...errors import InputError, check_path
from ..read import FloatArray, Record, _clean, read_text

#: A state or pyro event the flight computer logged: (time [s], kind), kind one of
#: "launch", "burnout", "apogee", "drogue", "main", "landed" or the logger's own name.
LoggedEvent = tuple[float, str]


@dataclass(frozen=True)
class FlightLog:
    """One flight's log in SI.

    ``accel_m_s2`` is the specific force [m/s^2] with gravity in it (about +9.81 at
    rest), along the axis the logger gives or, for a 3-axis IMU, the magnitude;
    ``accel_axes`` (n, k) the axes themselves where there are several (for the
    signed impulse); None in a baro-only log. ``speed_m_s`` (signed, up positive),
    ``altitude_m`` and ``pressure_Pa`` share ``time_s`` (NaN where not logged).
    ``states`` the computer's own events; ``units`` quantity -> the unit read and
    how it was found; ``saturated`` samples at the accelerometer's clip level, and
    ``clipped`` which (on ``time_s``; None: none found)."""

    format: str
    time_s: FloatArray
    accel_m_s2: FloatArray | None
    accel_kind: str = "axial"
    accel_axes: FloatArray | None = None
    speed_m_s: FloatArray | None = None
    altitude_m: FloatArray | None = None
    pressure_Pa: FloatArray | None = None
    states: tuple[LoggedEvent, ...] = ()
    units: dict[str, str] = field(default_factory=dict)
    saturated: int = 0
    notes: tuple[str, ...] = ()
    clipped: np.ndarray | None = None

    def clipped_between(self, lo: float, hi: float) -> int:
        """Samples at the clip level in [lo, hi] [s]."""
        if self.clipped is None:
            return 0
        sel = (self.time_s >= lo) & (self.time_s <= hi)
        return int(np.count_nonzero(self.clipped[sel]))

    def event_time(self, kind: str) -> float | None:
        """Time [s] of the first logged event of ``kind``, or None."""
        return next((t for t, k in self.states if k == kind), None)

    def to_record(self, mass_kg: float | None) -> Record:
        """The log as a :class:`Record` for the fits: force F = m a (the specific
        force times ``mass_kg``); without a mass, 1 kg, so the "force" is the specific
        force in m/s^2 (only accelerations are reported then)."""
        if self.accel_m_s2 is None:
            raise InputError("record", self.format, "is a baro-only log: it has no "
                             "accelerometer, so no opening force or fill time can be "
                             "read from it (it gives the speed at deployment and the "
                             "descent rates)")
        m = 1.0 if mass_kg is None else mass_kg
        data: dict[str, FloatArray] = {"time": self.time_s, "acceleration": m * self.accel_m_s2}
        labels = {"time": "time [s]",
                  "acceleration": f"acceleration ({self.accel_kind}) "
                                  f"[{self.units.get('acceleration', 'm/s^2')}]"}
        for key, arr in (("speed", self.speed_m_s), ("altitude", self.altitude_m),
                         ("pressure", self.pressure_Pa)):
            if arr is not None and np.isfinite(arr).any():
                data[key] = arr
                labels[key] = f"{key} [{self.units.get(key, '')}]"
        rec = _clean(data, "acceleration", labels)
        from dataclasses import replace

        return replace(rec, notes=self.notes + rec.notes)


@dataclass(frozen=True)
class Reader:
    """A named reader: ``sniff(first_lines, path)`` says whether the file is its
    format; ``read(path, text)`` reads it."""

    name: str
    description: str
    sniff: Callable[[list[str], Path], bool]
    read: Callable[[Path, str], FlightLog]


#: The column-name reader of :mod:`..read` (a force or acceleration record).
GENERIC = "generic"


def readers() -> dict[str, Reader]:
    """Every named reader, in the order they are tried."""
    from . import altos, baro, blueraven, cats, ravenfip

    return {r.name: r for r in (altos.READER, cats.READER, blueraven.READER, ravenfip.READER,
                                baro.READER)}


def format_names() -> list[str]:
    """The names ``--format`` takes."""
    return [*readers(), GENERIC]


def sniff(path: Path, text: str | None = None) -> Reader | None:
    """The reader whose header matches ``path``; None: no named format (the
    column-name reader then)."""
    path = check_path(path, "record")
    first = (read_text(path) if text is None else text).splitlines()[:40]
    return next((r for r in readers().values() if r.sniff(first, path)), None)


def read_log(path: str | Path, fmt: str | None = None) -> FlightLog | None:
    """Read a flight log with the reader ``fmt`` names, or the one its header
    matches; None when it is no named format (or ``fmt`` is "generic")."""
    p = check_path(path, "record")
    if fmt == GENERIC:
        return None
    found = readers()
    text = read_text(p)
    if fmt is not None:
        if fmt not in found:
            raise InputError("--format", fmt, f"must be one of {', '.join(format_names())}")
        reader: Reader | None = found[fmt]
        assert reader is not None
        if not reader.sniff(text.splitlines()[:40], p):
            raise InputError("--format", fmt, f"{p.name} does not have the {fmt} header "
                             f"({reader.description})")
    else:
        reader = sniff(p, text)
        if reader is None:
            return None
    return reader.read(p, text)


__all__ = ["GENERIC", "FlightLog", "LoggedEvent", "Reader", "format_names", "read_log",
           "read_text", "readers", "sniff"]
