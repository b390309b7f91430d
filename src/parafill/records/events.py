"""Find the opening in a cleaned record: filter, line stretch, peak, end of fill.

Filtering: a 2nd-order Butterworth low-pass run forwards and backwards
(``scipy.signal.sosfiltfilt``: zero phase, so no event is shifted in time) on the
record resampled to its median step. The cut-off is chosen from the sample rate:
f_c = min(f_s / 5, 200 Hz). Below 50 Hz the record is not filtered at all (a
10 Hz log has a handful of samples in an opening; any smoothing would lower the
peak), and the cut-off is reported as None.

Events, in order:

- the opening is the largest force in the record (or in ``window``);
- the baseline and noise: the median force before it, and the noise from the
  median absolute first difference (robust to the opening itself);
- line stretch: given; or a snatch spike (a local maximum before the peak of at
  least a quarter of the opening force, after which the force falls to half of
  it again); or, without either, the force's rise extrapolated back to the
  baseline through its 10 % and 30 % crossings. A force that grows as t^j from
  line stretch leaves the noise only later, so this is an estimate; the fits
  estimate the time again with each model's parameters;
- the peak: the highest filtered sample, refined by a parabola through it and
  its neighbours; below 50 Hz the parabola through the top three raw samples
  bounds how much higher the true peak may lie between samples (reported);
- the end of the fill: the first time the measured drag area
  (C_D S)(t) = 2 F / (rho v^2) reaches 98 % of the case's full drag area (or of
  its own largest value in the opening, if that is less), with v from the
  momentum equation integrated from v_L at line stretch,
  d((m + m_a) v)/dt = m g sin(gamma) - F, F the force less its baseline before
  line stretch (a sensor's offset, or forces there before the canopy); without a
  full drag area in the case,
  the time of the peak force. The measured fill time runs from line stretch to it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..constants import G0
from ..errors import InputError, check_type
from ..models.added_mass import ADDED_MASS
from .read import FloatArray, Record

#: Below this sample rate [Hz] the record is not filtered.
UNFILTERED_BELOW_HZ: float = 50.0
#: Cut-off over sample rate, and its cap [Hz].
CUTOFF_FRACTION: float = 0.2
CUTOFF_MAX_HZ: float = 200.0
#: Fraction of the largest measured drag area that marks the end of the fill.
FILL_END_FRACTION: float = 0.98
#: The time [s] (rounded to samples, at least one) the drag area must hold its
#: fraction for the fill to end (a noisy record crosses it early otherwise).
FILL_END_HOLD_S: float = 0.03
#: Fewer samples than this between line stretch and the end of the fill: not resolved.
MIN_SAMPLES_IN_FILL: int = 5
#: An opening must rise this many noise levels above the baseline.
MIN_SIGNAL_TO_NOISE: float = 8.0


@dataclass(frozen=True)
class OpeningContext:
    """What the case says about the opening, SI: mass [kg], density [kg/m^3],
    line_stretch_velocity v_L [m/s], gravity_along_path g sin(gamma) [m/s^2],
    full_drag_area (C_D S)max [m^2] or None; nominal_diameter D0 [m] and
    added_mass (a models.added_mass form) for the air carried along."""

    mass: float
    density: float
    line_stretch_velocity: float
    gravity_along_path: float
    full_drag_area: float | None = None
    nominal_diameter: float = 0.0
    added_mass: str = "none"


@dataclass(frozen=True)
class TraceEvents:
    """The opening as the record shows it (SI). ``line_stretch_source``: "given",
    "snatch" or "rise" (extrapolated, an estimate); ``filter_cutoff_hz`` None when
    not filtered; ``peak_force_high_N`` the most the peak may be between samples;
    ``window_s`` the part of the record the fits use."""

    line_stretch_time_s: float
    line_stretch_source: str
    peak_force_N: float
    peak_force_time_s: float
    peak_force_high_N: float
    fill_end_time_s: float
    fill_time_s: float
    sample_rate_hz: float
    filter_cutoff_hz: float | None
    baseline_N: float
    noise_N: float
    window_s: tuple[float, float]
    warnings: tuple[str, ...]
    line_stretch_uncertainty_s: float = 0.0
    fill_time_uncertainty_s: float = 0.0
    fill_time_resolved: bool = True
    impulse_average_force_N: float | None = None
    impulse_window_s: tuple[float, float] | None = None
    speed_change_force_N: float | None = None
    format: str | None = None
    event: str | None = None
    mass_kg: float | None = None
    force_known: bool = True
    events: tuple[dict[str, object], ...] = ()
    sample_peak: tuple[float, float] | None = None
    saturated_samples: int | None = None
    saturated_in_opening: int | None = None

    @property
    def peak_acceleration_m_s2(self) -> float | None:
        """The opening's largest sample of specific force [m/s^2] where a flight log's
        event gives it (unfiltered), else the peak force over the mass; None without
        a mass."""
        if self.sample_peak is not None:
            return self.sample_peak[1]
        return None if self.mass_kg is None else self.peak_force_N / self.mass_kg

    @property
    def peak_acceleration_time_s(self) -> float | None:
        """When :attr:`peak_acceleration_m_s2` is reached [s]."""
        if self.sample_peak is not None:
            return self.sample_peak[0]
        return None if self.mass_kg is None else self.peak_force_time_s

    def to_dict(self) -> dict[str, object]:
        """The ``trace`` object of ``parafill reconstruct --json``. ``fill_time_s`` is
        null where the record does not resolve the fill (then the fits' values stand)."""
        acc = self.peak_acceleration_m_s2
        imp = self.impulse_average_force_N
        return {"line_stretch_time_s": self.line_stretch_time_s,
                "line_stretch_uncertainty_s": self.line_stretch_uncertainty_s,
                "line_stretch_source": self.line_stretch_source,
                "peak_force_N": self.peak_force_N if self.force_known else None,
                "peak_force_time_s": self.peak_force_time_s,
                "peak_acceleration_m_s2": acc,
                "peak_acceleration_g": None if acc is None else acc / G0,
                "peak_acceleration_time_s": self.peak_acceleration_time_s,
                "impulse_average_force_N": imp if self.force_known else None,
                "impulse_average_acceleration_m_s2": None if imp is None or
                self.mass_kg is None else imp / self.mass_kg,
                "impulse_window_s": None if self.impulse_window_s is None else
                list(self.impulse_window_s),
                "speed_change_force_N": self.speed_change_force_N if self.force_known
                else None,
                "fill_time_s": self.fill_time_s if self.fill_time_resolved else None,
                "fill_time_uncertainty_s": self.fill_time_uncertainty_s
                if self.fill_time_resolved else None,
                "fill_time_resolved": self.fill_time_resolved,
                "sample_rate_hz": self.sample_rate_hz,
                "filter_cutoff_hz": self.filter_cutoff_hz,
                "format": self.format, "event": self.event, "events": list(self.events),
                "saturated_samples": self.saturated_samples,
                "saturated_in_opening": self.saturated_in_opening,
                "warnings": list(self.warnings)}


def cutoff_for(sample_rate_hz: float) -> float | None:
    """The low-pass cut-off [Hz] for a sample rate (module doc), None: no filter."""
    check_type(sample_rate_hz, (int, float), "sample_rate_hz", "a number [Hz]")
    if sample_rate_hz < UNFILTERED_BELOW_HZ:
        return None
    return min(CUTOFF_FRACTION * sample_rate_hz, CUTOFF_MAX_HZ)


def filtered(record: Record) -> tuple[FloatArray, FloatArray, float | None]:
    """(uniform times [s], zero-phase low-passed force [N], cut-off [Hz] or None)."""
    check_type(record, Record, "record", "a parafill.records.Record")
    from scipy.signal import butter, sosfiltfilt

    t, f = record.time_s, record.force_N
    fs = record.sample_rate_near(float(t[int(np.argmax(f))]))
    grid = np.arange(t[0], t[-1] + 0.5 / fs, 1.0 / fs)
    grid = grid[grid <= t[-1]]
    uniform = np.interp(grid, t, f)
    fc = cutoff_for(fs)
    if fc is None or grid.size < 16:
        return grid, uniform, None
    sos = butter(2, fc, btype="low", fs=fs, output="sos")
    return grid, np.asarray(sosfiltfilt(sos, uniform), dtype=float), fc


def noise_level(force: FloatArray) -> float:
    """Noise [N]: 1.4826 MAD of the first differences / sqrt(2) (white noise)."""
    d = np.diff(force)
    return float(1.4826 * np.median(np.abs(d - np.median(d))) / math.sqrt(2.0))


def _crossing(t: FloatArray, f: FloatArray, level: float, i_peak: int) -> float:
    """Last time before index i_peak where f rises through ``level`` (interpolated)."""
    below = np.flatnonzero(f[: i_peak + 1] < level)
    if below.size == 0:
        return float(t[0])
    i = int(below[-1])
    if i >= i_peak:
        return float(t[i_peak])
    return float(t[i] + (level - f[i]) * (t[i + 1] - t[i]) / (f[i + 1] - f[i]))


#: The level triples whose spread of extrapolated line-stretch times is the
#: estimate's sensitivity (the middle one is the estimate).
RISE_LEVELS: tuple[tuple[float, float, float], ...] = ((0.05, 0.1, 0.2), (0.1, 0.2, 0.4),
                                                       (0.15, 0.3, 0.6))


def _rise_start(t: FloatArray, f: FloatArray, base: float, height: float, i_peak: int,
                levels_: tuple[float, float, float] = (0.1, 0.2, 0.4)) -> float:
    """Line stretch from the rise: the crossings t1 < t2 < t3 of 10, 20 and 40 % of the
    opening force fitted by a power law F - base = c (t - t0)^p (Pflanz's and CPAS's
    growth early in a fill), which gives p from (t2 - t1)/(t3 - t2) and then t0."""
    from scipy.optimize import brentq

    levels = np.array(levels_)
    t1, t2, t3 = (_crossing(t, f, base + lv * height, i_peak) for lv in levels)
    if not t1 < t2 < t3:
        return t1
    ratio = (t2 - t1) / (t3 - t2)

    def gap(q: float) -> float:  # q = 1/p
        a, b, c = levels**q
        return (b - a) / (c - b) - ratio

    try:
        q = brentq(gap, 0.05, 5.0)
    except ValueError:
        return t1 - (t2 - t1)  # no power law fits: a straight line through t1, t2
    a, b, _ = levels**q
    scale = (t2 - t1) / (b - a)
    return float(t1 - scale * a)


def _snatch(t: FloatArray, f: FloatArray, base: float, i_peak: int) -> float | None:
    """Time of a snatch spike before the peak (module doc), or None."""
    height = f[i_peak] - base
    for i in range(1, i_peak - 1):
        if f[i] - base < 0.25 * height or not (f[i] >= f[i - 1] and f[i] > f[i + 1]):
            continue
        dip = float(np.min(f[i:i_peak])) - base
        if dip < 0.5 * (f[i] - base):
            return float(t[i])
    return None


def _parabola(t: FloatArray, f: FloatArray, i: int) -> tuple[float, float]:
    """(time, value) of the vertex of the parabola through samples i-1, i, i+1."""
    if i <= 0 or i >= len(t) - 1:
        return float(t[i]), float(f[i])
    x, y = t[i - 1: i + 2], f[i - 1: i + 2]
    a, b, c = np.polyfit(x - x[1], y, 2)
    if a >= 0:
        return float(t[i]), float(f[i])
    dx = float(np.clip(-b / (2 * a), x[0] - x[1], x[2] - x[1]))
    return float(x[1] + dx), float(c + b * dx + a * dx * dx)


def measured_velocity(t: FloatArray, f: FloatArray, t_ls: float, ctx: OpeningContext
                      ) -> FloatArray:
    """v(t) [m/s] from line stretch by the momentum equation of the models,
    d((m + m_a) v)/dt = m g sin(gamma) - F (trapezoid), with m_a at the drag-area
    fraction the record shows, T = 2 F/(rho v^2 (C_D S)max) (fixed-point passes)."""
    from scipy.integrate import cumulative_trapezoid

    after = t >= t_ls
    tt = np.concatenate([[t_ls], t[after]])
    ff = np.concatenate([[np.interp(t_ls, t, f)], f[after]])
    p0 = ctx.mass * ctx.line_stretch_velocity
    p = p0 + cumulative_trapezoid(ctx.mass * ctx.gravity_along_path - ff, tt, initial=0.0)
    v = p / ctx.mass
    if ctx.full_drag_area is not None and ctx.added_mass != "none" and ctx.nominal_diameter:
        added: Any = ADDED_MASS[ctx.added_mass]  # typed for floats; numpy operators only
        for _ in range(8):
            frac = np.clip(2.0 * np.maximum(ff, 0.0) / (ctx.density * np.maximum(v, 1e-9) ** 2
                                                          * ctx.full_drag_area), 0.0, 1.0)
            frac = np.maximum.accumulate(frac)  # the canopy does not empty during the fill
            if ctx.added_mass == "full":  # branches on a scalar T
                m_a = np.array([added(ctx.density, ctx.nominal_diameter, float(x))[0]
                                for x in frac])
            else:
                m_a = np.asarray(added(ctx.density, ctx.nominal_diameter, frac)[0]) \
                    * np.ones_like(frac)
            v = p / (ctx.mass + m_a)
    out = np.full(t.size, ctx.line_stretch_velocity)
    out[after] = v[1:]
    return out


#: Half-width [s] of the part of a record kept around its largest force.
SEGMENT_HALF_WIDTH_S: float = 30.0


def _segment(record: Record, window_s: tuple[float, float] | None) -> Record:
    """The record inside ``window_s`` (or within SEGMENT_HALF_WIDTH_S of its largest
    force), so the sample rate and the filter are those of the opening, not of a
    faster or slower phase of the flight."""
    from dataclasses import replace

    t = record.time_s
    if window_s is not None:
        keep = (t >= window_s[0]) & (t <= window_s[1])
        if keep.sum() < 8:
            raise InputError("--window", f"{window_s[0]:g}:{window_s[1]:g}",
                             f"holds fewer than 8 samples of the record ({t[0]:g} to "
                             f"{t[-1]:g} s)")
    else:
        t_max = t[int(np.argmax(record.force_N))]
        keep = np.abs(t - t_max) <= SEGMENT_HALF_WIDTH_S
    if keep.all():
        return record
    cut: dict[str, Any] = {k: None if getattr(record, k) is None else getattr(record, k)[keep]
           for k in ("time_s", "force_N", "speed_m_s", "altitude_m", "pressure_Pa")}
    return replace(record, **cut)


def find_events(record: Record, ctx: OpeningContext, line_stretch_s: float | None = None,
                window_s: tuple[float, float] | None = None, unit: str = "N") -> TraceEvents:
    """The events of the opening in ``record`` (module doc); InputError when the
    record holds no opening. ``unit`` names the signal's unit in the messages ("m/s^2"
    for a record of specific force without a mass)."""
    check_type(record, Record, "record", "a parafill.records.Record")
    check_type(ctx, OpeningContext, "ctx", "an OpeningContext")
    record = _segment(record, window_s)
    t_all, f_all = record.time_s, record.force_N
    warnings = list(record.notes)
    grid, smooth, fc = filtered(record)
    fs = record.sample_rate_near(float(t_all[int(np.argmax(f_all))]))
    noise = noise_level(f_all)
    i_peak = int(np.argmax(smooth))
    before = smooth[: max(i_peak - max(int(0.1 * i_peak), 1), 1)]
    base = float(np.median(before)) if before.size else float(smooth[0])
    height = float(smooth[i_peak]) - base
    if height < MIN_SIGNAL_TO_NOISE * max(noise, 1e-300) or i_peak < 2:
        raise InputError("record", f"peak {smooth[i_peak]:.4g} {unit}", "holds no opening: no "
                         f"force rise of at least {MIN_SIGNAL_TO_NOISE:g} noise levels "
                         f"({noise:.3g} {unit}) above the baseline {base:.4g} {unit} "
                         "before it")
    if i_peak >= grid.size - 2:
        raise InputError("record", f"{grid[-1]:g} s", "ends at its highest force: the "
                         "opening is not complete in it")
    if line_stretch_s is not None:
        if not grid[0] <= line_stretch_s < grid[i_peak]:
            raise InputError("--line-stretch", line_stretch_s, f"must lie in the record "
                             f"before the peak ({grid[0]:g} to {grid[i_peak]:g} s)")
        t_ls, source = float(line_stretch_s), "given"
    else:
        snatch = _snatch(grid, smooth, base, i_peak)
        if snatch is not None:
            t_ls, source = snatch, "snatch"
        else:
            t_ls, source = max(_rise_start(grid, smooth, base, height, i_peak),
                               float(grid[0])), "rise"
            warnings.append("no snatch spike marks line stretch: it is estimated from the "
                            "force's rise (extrapolated to the baseline); each fit "
                            "estimates it again with its model")
    t_pk, f_pk = _parabola(grid, smooth, i_peak)
    high = f_pk
    if fc is None:
        raw_i = int(np.argmax(np.where((t_all >= grid[0]) & (t_all <= grid[-1]), f_all,
                                       -np.inf)))
        t_raw, high = _parabola(t_all, f_all, raw_i)
        t_pk, f_pk = float(t_all[raw_i]), float(f_all[raw_i])
        step = float(np.median(np.diff(t_all)))
        warnings.append(
            f"at {fs:.3g} Hz ({step:.3g} s between samples) the record is not filtered and "
            f"the peak can fall between samples: the highest sample is {f_pk:.4g} {unit} at "
            f"{t_pk:.4g} s; the parabola through it and its neighbours reaches "
            f"{high:.4g} {unit}; the peak time is known to +-{step / 2:.2g} s")
        high = max(high, f_pk)
    # below UNFILTERED_BELOW_HZ the fill is never a measurement: the end stays the raw
    # crossing (no baseline taken off), which is where the fits start from
    base_off = base if fs >= UNFILTERED_BELOW_HZ else 0.0
    t_end = _fill_end(grid, smooth, t_ls, t_pk, ctx, base=base_off)
    fill = t_end - t_ls
    step = 1.0 / fs
    u_ls = _line_stretch_uncertainty(grid, smooth, base, height, i_peak, t_ls, source, noise,
                                     step)
    spread = [_fill_end(grid, smooth, t_ls, t_pk, ctx, frac, base_off) for frac in (0.96, 0.99)]
    u_end = math.hypot(0.5 * step, 0.5 * abs(spread[1] - spread[0]))
    u_fill = math.hypot(_fill_sensitivity(grid, smooth, t_ls, t_pk, ctx, base_off, u_ls) * u_ls,
                        u_end)
    inside = int(np.count_nonzero((t_all >= t_ls) & (t_all <= max(t_end, t_pk))))
    resolved = inside >= MIN_SAMPLES_IN_FILL and fill > 2.0 * u_fill and fill >= 2.0 * step \
        and fs >= UNFILTERED_BELOW_HZ
    if fs < UNFILTERED_BELOW_HZ:
        warnings.append(
            f"at {fs:.3g} Hz the record's own fill time is not trusted: on synthetic "
            "records at 10 Hz (tests/test_records_recovery.py) it was off by up to 39 % "
            "and depends on a handful of samples; the fitted models' values stand instead")
    if not resolved:
        warnings.append(
            f"the opening is not resolved: {inside} samples lie between line stretch and "
            f"the end of the fill ({fill:.3g} s +- {u_fill:.2g} s at {fs:.3g} Hz); the "
            "record's fill time is not a measurement (it is left out: null in JSON), and "
            "the peak and any fitted growth law are uncertain by a sample step or more; "
            "the fitted models' fill times are given instead, marked as fitted")
    t_lo = max(float(grid[0]), t_ls - max(0.5 * fill, 3.0 / fs))
    t_hi = min(float(grid[-1]), t_end + max(2.0 * fill, 10.0 / fs))
    imp, imp_win, dv_force = _impulse_average(record, t_ls, t_pk, base, ctx)
    return TraceEvents(
        line_stretch_time_s=t_ls, line_stretch_source=source, peak_force_N=f_pk,
        peak_force_time_s=t_pk, peak_force_high_N=high, fill_end_time_s=t_end,
        fill_time_s=fill, sample_rate_hz=fs, filter_cutoff_hz=fc, baseline_N=base,
        noise_N=noise, window_s=(t_lo, t_hi), warnings=tuple(warnings),
        line_stretch_uncertainty_s=u_ls, fill_time_uncertainty_s=u_fill,
        fill_time_resolved=resolved, impulse_average_force_N=imp, impulse_window_s=imp_win,
        speed_change_force_N=dv_force)


def _fill_sensitivity(grid: FloatArray, smooth: FloatArray, t_ls: float, t_pk: float,
                      ctx: OpeningContext, base: float, u_ls: float) -> float:
    """|d(fill time)/d(line stretch)|: the end of the fill moves with line stretch too
    (the speed is integrated from it), so the fill time's share of the line-stretch
    uncertainty is this times u_ls (central difference over +-u_ls; 1 without a full
    drag area, where the end is the peak)."""
    if ctx.full_drag_area is None or u_ls <= 0.0:
        return 1.0
    lo, hi = t_ls - u_ls, min(t_ls + u_ls, t_pk - 1e-6)
    if not grid[0] <= lo < hi:
        return 1.0
    f_lo = _fill_end(grid, smooth, lo, t_pk, ctx, base=base) - lo
    f_hi = _fill_end(grid, smooth, hi, t_pk, ctx, base=base) - hi
    return max(abs(f_hi - f_lo) / (hi - lo), 1.0)


def _line_stretch_uncertainty(grid: FloatArray, smooth: FloatArray, base: float,
                              height: float, i_peak: int, t_ls: float, source: str,
                              noise: float, step: float) -> float:
    """Standard uncertainty [s] of line stretch: 0 when given; a sample step for a
    snatch spike; for the rise's extrapolation, the spread over RISE_LEVELS, the
    noise over the rise's slope at its 10 % crossing and half a step, in quadrature."""
    if source == "given":
        return 0.0
    if source == "snatch":
        return step
    starts = [_rise_start(grid, smooth, base, height, i_peak, lv) for lv in RISE_LEVELS]
    t10 = _crossing(grid, smooth, base + 0.1 * height, i_peak)
    k = int(np.clip(np.searchsorted(grid, t10), 1, grid.size - 2))
    slope = float((smooth[k + 1] - smooth[k - 1]) / (grid[k + 1] - grid[k - 1]))
    jitter = noise / slope if slope > 0 else step
    return float(math.sqrt(float(np.ptp(starts)) ** 2 + jitter ** 2 + (0.5 * step) ** 2))


def _impulse_average(record: Record, t_ls: float, t_pk: float, base: float,
                     ctx: OpeningContext) -> tuple[float | None, tuple[float, float] | None,
                                                   float | None]:
    """(mean force [N] over the pulse, the pulse [s], the mean force the speed change
    allows [N]). The pulse runs from line stretch to where the raw force falls back
    below half its height after the peak; its mean is (1/T) integral F dt
    (trapezoid on the samples). With a speed column, m (|v_0| - |v_1|)/T + m g sin(gamma)
    is the mean force the logged speed change across the pulse allows (momentum)."""
    t, f = record.time_s, record.force_N
    i_pk = int(np.argmin(np.abs(t - t_pk)))
    half = base + 0.5 * (f[i_pk] - base)
    after = np.flatnonzero(f[i_pk:] < half)
    if after.size == 0:
        return None, None, None
    t1 = float(t[i_pk + int(after[0])])
    sel = (t >= t_ls) & (t <= t1)
    if sel.sum() < 2 or t1 <= t_ls:
        return None, None, None
    tt = np.concatenate([[t_ls], t[sel], [t1]])
    ff = np.concatenate([[np.interp(t_ls, t, f)], f[sel], [np.interp(t1, t, f)]])
    span = t1 - t_ls
    mean = float(np.trapezoid(ff, tt) / span)
    dv_force = None
    if record.speed_m_s is not None and np.isfinite(record.speed_m_s).all():
        v0 = float(np.median(np.abs(record.speed_m_s[(t >= t_ls - 1.0) & (t <= t_ls)])
                             )) if ((t >= t_ls - 1.0) & (t <= t_ls)).any() else None
        v1 = float(np.median(np.abs(record.speed_m_s[(t >= t1) & (t <= t1 + 1.0)]))
                   ) if ((t >= t1) & (t <= t1 + 1.0)).any() else None
        if v0 is not None and v1 is not None:
            dv_force = ctx.mass * ((v0 - v1) / span + ctx.gravity_along_path)
    return mean, (t_ls, t1), dv_force


def _fill_end(grid: FloatArray, smooth: FloatArray, t_ls: float, t_pk: float,
              ctx: OpeningContext, fraction: float = FILL_END_FRACTION,
              base: float = 0.0) -> float:
    """End of the fill (module doc) [s]: the drag area reaches ``fraction`` of the
    full and stays there for FILL_END_HOLD_S, rounded to samples (noise alone does
    not end it). The
    canopy's force is the record's less its baseline before line stretch (a sensor's
    offset, or forces that were there before the canopy)."""
    if ctx.full_drag_area is None:
        return t_pk
    smooth = smooth - base
    span = (grid >= t_ls - 1.0 / max(len(grid), 1)) & (grid <= t_pk + 2.0 * (t_pk - t_ls))
    near = np.flatnonzero(span)
    if near.size < 2:
        return t_pk
    grid, smooth = grid[near], smooth[near]
    v = measured_velocity(grid, smooth, t_ls, ctx)
    idx = np.flatnonzero((grid >= t_ls) & (v > 0.2 * ctx.line_stretch_velocity))
    if idx.size < 2:
        return t_pk
    area = 2.0 * np.maximum(smooth[idx], 0.0) / (ctx.density * v[idx] ** 2)
    target = fraction * min(ctx.full_drag_area, float(area.max()))
    over = area >= target
    dt = float(np.median(np.diff(grid))) if grid.size > 1 else 1.0
    n_hold = max(1, int(round(FILL_END_HOLD_S / dt)))
    hold = np.convolve(over.astype(float), np.ones(n_hold), mode="full")[n_hold - 1:]
    held = np.flatnonzero((hold >= min(n_hold, int(over.sum()))) & over)
    k = int(held[0]) if held.size else int(np.flatnonzero(over)[0])
    if k == 0:
        return float(grid[idx[0]])
    a0, a1 = area[k - 1], area[k]
    t0, t1 = grid[idx[k - 1]], grid[idx[k]]
    return float(t0 + (target - a0) * (t1 - t0) / (a1 - a0))
