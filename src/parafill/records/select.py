"""A log as the fits read it: its reader, its events, the opening picked.

:func:`prepare` reads a file with its named reader (:mod:`.formats`) or the
column-name reader (:mod:`.read`), finds every shock and opening in it
(:mod:`.openings`), and picks the opening ``event`` names; the reconstruction then
reads the window of that opening only. A generic record (a drop test: one opening,
no flight) keeps the old rule, the largest force in the record or in ``--window``,
unless an event is asked for.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..constants import G0
from ..errors import InputError
from .events import MIN_SIGNAL_TO_NOISE, TraceEvents, noise_level
from .formats import FlightLog, read_log
from .openings import (
    SPIKE_NEIGHBOUR_FRACTION,
    SPIKE_TEST_MIN_RATE_HZ,
    FlightEvents,
    Opening,
    find_flight_events,
)
from .read import Record, RecordColumns, read_record


@dataclass(frozen=True)
class Prepared:
    """``record`` (force F = m a; with no mass, 1 kg: the specific force in m/s^2),
    the window to read, the format's name, the opening picked (None: the largest
    force), every event found, and the log's units."""

    record: Record
    window_s: tuple[float, float] | None
    format: str
    opening: Opening | None
    events: FlightEvents | None
    mass_kg: float | None
    units: dict[str, str]
    log: FlightLog | None = None

    def saturation(self) -> dict[str, int | None]:
        """Samples at the accelerometer's clip level in the whole log and in the window
        the reconstruction reads (None: a generic record, which is not checked)."""
        log = self.log
        if log is None:
            return {"saturated_samples": None, "saturated_in_opening": None}
        window = self.window_s or (float(log.time_s[0]), float(log.time_s[-1]))
        return {"saturated_samples": int(log.saturated),
                "saturated_in_opening": log.clipped_between(*window)}

    @staticmethod
    def clip_warning(ev: TraceEvents) -> tuple[str, ...]:
        """The warning for an opening with clipped samples (none without)."""
        if not ev.saturated_in_opening:
            return ()
        return (f"{ev.saturated_in_opening} samples of the opening's window sit at the "
                "accelerometer's clip level: the peak is higher than logged (the largest "
                "sample is a lower bound of it)",)

    def events_list(self) -> list[dict[str, object]]:
        """The ``events`` list of the JSON trace: each opening, then each shock that
        is not part of one."""
        if self.events is None:
            return []
        parts = {id(s) for o in self.events.openings for s in o.shocks}
        out: list[dict[str, object]] = [o.to_dict() for o in self.events.openings]
        out += [s.to_dict() for s in self.events.shocks if id(s) not in parts]
        return out


def prepare(path: Path, fmt: str | None, columns: RecordColumns, mass_kg: float | None,
            event: str | None, window_s: tuple[float, float] | None,
            log: FlightLog | None = None) -> Prepared:
    """Read ``path`` (or take its ``log``, already read) and pick the opening (module
    doc)."""
    log = log if log is not None else read_log(path, fmt)
    m = 1.0 if mass_kg is None else mass_kg
    if log is None:
        record = read_record(path, columns, m)
        flight = None
        if event is not None:
            accel = record.force_N / m if record.signal == "acceleration" else None
            if accel is None and mass_kg is not None:
                accel = record.force_N / mass_kg + G0
            if accel is None:
                raise InputError("--event", event, "a force record without a case has no "
                                 "acceleration to find events in; give --case")
            flight = find_flight_events(record.time_s, accel, None, record.speed_m_s,
                                        record.altitude_m, ())
        units = dict(record.columns)
        fmt_name = "generic"
        if event is None:
            record = drop_spikes(record)
    else:
        if columns.flip_sign:
            log = _flipped(log)
        record = log.to_record(mass_kg)
        unused = [k for k, v in vars(columns).items() if v not in (None, False)
                  and k != "flip_sign"]
        if unused:
            record = replace(record, notes=record.notes + (
                f"the {log.format} reader knows its columns and units: "
                f"{', '.join('--' + k.replace('_', '-') for k in unused)} not used "
                "(--format generic reads by column names)",))
        flight = find_flight_events(log.time_s, log.accel_m_s2 if log.accel_m_s2 is not None
                                    else np.zeros_like(log.time_s), log.accel_axes,
                                    log.speed_m_s, log.altitude_m, log.states)
        units = dict(log.units)
        fmt_name = log.format
        event = event or "main"
    if flight is None or event is None:
        return Prepared(record, window_s, fmt_name, None, flight, mass_kg, units, log)
    opening = _pick(flight, event, record)
    window = window_s or opening.window_s
    snatch = next(s for s in opening.shocks if s.kind == "snatch")
    t = record.time_s
    pre = (t >= snatch.start_s - 1.5) & (t <= snatch.start_s - 0.3)
    base = float(np.median(record.force_N[pre])) if pre.sum() >= 3 else 0.0
    if np.interp(snatch.peak_time_s, t, record.force_N) < base:
        record = replace(record, force_N=-record.force_N, notes=record.notes + (
            f"the {opening.name} opening pulls the logger's axis the other way (the body "
            "hangs inverted): the signal is negated",))
    return Prepared(record, window, fmt_name, opening, flight, mass_kg, units, log)


def drop_spikes(record: Record) -> Record:
    """The record with its one-sample spikes replaced by the mean of their neighbours,
    each said in ``notes``: where sampled at SPIKE_TEST_MIN_RATE_HZ or more, a sample more than
    MIN_SIGNAL_TO_NOISE noise levels from the median of the seven samples around it,
    whose two neighbours both lie within SPIKE_NEIGHBOUR_FRACTION of its deviation of
    that median, is a glitch of the logger, never an opening (the rule of
    :mod:`.openings`); without this the largest-force rule of a generic record would
    take it as the peak."""

    t, f = record.time_s, record.force_N
    if f.size < 8 or record.sample_rate_hz < SPIKE_TEST_MIN_RATE_HZ:
        return record
    pad = np.pad(f, 3, mode="edge")
    med = np.median(np.lib.stride_tricks.sliding_window_view(pad, 7), axis=1)
    dev = f - med
    noise = max(noise_level(f), 1e-12 * float(np.max(np.abs(f))))
    big = np.abs(dev) > MIN_SIGNAL_TO_NOISE * noise
    big[[0, -1]] = False
    lone = np.zeros_like(big)
    lone[1:-1] = big[1:-1] & (np.abs(dev[:-2]) < SPIKE_NEIGHBOUR_FRACTION * np.abs(dev[1:-1])) \
        & (np.abs(dev[2:]) < SPIKE_NEIGHBOUR_FRACTION * np.abs(dev[1:-1]))
    hits = np.flatnonzero(lone)
    local_rate = 2.0 / (t[np.minimum(hits + 1, t.size - 1)] - t[np.maximum(hits - 1, 0)])
    hits = hits[local_rate >= SPIKE_TEST_MIN_RATE_HZ]  # a coarse stretch: maybe real
    if hits.size == 0:
        return record
    out = f.copy()
    out[hits] = 0.5 * (f[hits - 1] + f[hits + 1])
    shown = ", ".join(f"{f[i]:.4g} at {t[i]:.6g} s" for i in hits[:3])
    more = f" and {hits.size - 3} more" if hits.size > 3 else ""
    note = (f"{hits.size} one-sample spike{'s' if hits.size > 1 else ''} ({shown}{more}; "
            "its neighbours below a quarter of it) replaced by the mean of its neighbours: a "
            "glitch or a transient one sample long, never an opening")
    return replace(record, force_N=out, notes=record.notes + (note,))


def _pick(flight: FlightEvents, event: str, record: Record) -> Opening:
    if event == "main" and flight.openings and not any(o.name == "main"
                                                       for o in flight.openings):
        last = flight.openings[-1]
        return replace(last, name=f"{last.name} (no main in the log: the last opening)")
    return flight.pick(event)


def _flipped(log: FlightLog) -> FlightLog:
    if log.accel_m_s2 is None:
        return log
    axes = None if log.accel_axes is None else -log.accel_axes
    accel = -log.accel_m_s2 if log.accel_kind == "axial" else log.accel_m_s2
    return replace(log, accel_m_s2=accel, accel_axes=axes)
