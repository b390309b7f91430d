"""Calibrate over several tests: shared parameters per canopy type, leave-one-out
errors, and an ``[uncertainty]`` table for ``parafill montecarlo``.

Each test is reconstructed on its own (:func:`parafill.calibrate.reconstruct`).
The shared value of a parameter over a group of tests is the inverse-variance
weighted mean of the per-test values, in the log space their intervals are computed
in (u = ln(value - floor), each variance that of its fit, :mod:`parafill.calibrate.fit`):
the linearised joint least-squares solution when the tests share the parameter and
keep their own line-stretch times. When the tests disagree by more than their
intervals allow (Birge ratio R = (chi^2/(N-1))^(1/2) > 1), the shared interval is
widened by R; it never reaches beyond the tests' own intervals together, nor below
the floor. With a single test the shared value and interval are its fit's.
Leave-one-out: the shared values of the other tests, put into the left-out test's
case and solved by parafill's solver, against that test's measured peak force (the
record's) and its fill time (its own fit's, so the definition of fill time is the
method's). For a fit whose model gives what the record holds
(:attr:`parafill.methods.Fit.record_signal`: two_body) the peak compared is that of
the record's signal (the riser tension, or payload.mass times the body's sensed
acceleration) on the record's baseline (a drogue's pull before line stretch, which
the model has not); two_body's shared riser
stiffness is written as ``riser.stiffness`` (a catalogue material or rated load in the
case is then cleared). A key two methods fit (drag-area growth's and two_body's n and
C_k) takes the first method's value in the calibrated case, in the order asked for.

The ``[uncertainty]`` table gives each shared parameter as a triangular
distribution that ``parafill montecarlo`` samples inside the key's valid range and
the fits' search bounds, so no sample it draws is out of range: its mode is the
centre, its 2.5 % and 97.5 % points the ends of the spread (:func:`triangular`), where
the spread is, with several tests, the per-test values' (geometric mean centre, ends
at exp(mean u -+ 1.96 std u), ddof 1), and with a single test its fit's 95 % interval.
Every warning of every reconstruction is kept in ``warnings`` (and a fit that did
not converge is named there), as ``"<test>: <method>: <warning>"``.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError, ParafillError, check_path
from ..inputs import Case
from ..io import read_case
from ..io.fields import FIELDS
from ..many.batch_input import field_bounds
from ..methods import get
from ..records import RecordColumns, read_record
from .fit import Z95, Parameter, default_fit_methods, finite, log_interval
from .methods import Reconstruction, reconstruct
from .two_body import CASE_KEYS, RISER_CLEARED

_COLUMN_KEYS = ("time", "force", "acceleration", "speed", "altitude", "pressure",
                "time_unit", "force_unit", "acceleration_unit", "speed_unit", "altitude_unit",
                "pressure_unit", "gravity_removed", "flip_sign")
_TEST_KEYS = {"name", "record", "case", "group", "line_stretch", "window", *_COLUMN_KEYS}


@dataclass(frozen=True)
class TestEntry:
    """One test of a TESTS.toml: its record and case files and how to read them."""

    name: str
    record: Path
    case: Path
    group: str | None = None
    columns: dict[str, Any] = field(default_factory=dict)
    line_stretch: float | None = None
    window: tuple[float, float] | None = None


@dataclass
class Calibration:
    """Per group: the tests' reconstructions, the shared parameters per method, the
    leave-one-out errors, and the calibrated case (with its [uncertainty] table)."""

    groups: dict[str, list[tuple[TestEntry, Reconstruction]]]
    shared: dict[str, dict[str, dict[str, Parameter]]]
    leave_one_out: dict[str, dict[str, dict[str, dict[str, float | None]]]]
    cases: dict[str, Case]
    #: Per group: every warning of its reconstructions (module doc).
    warnings: dict[str, list[str]] = field(default_factory=dict)

    def spread(self, group: str, method: str, key: str) -> dict[str, Any]:
        """The per-test values of one shared parameter and their spread (:func:`spread`:
        with several tests the centre and 95 % range of the values in log space, with
        one its fit's interval), as JSON: n, values, low, centre, high."""
        values = [r.fits[method].parameters[key] for _, r in self.groups[group]]
        low, centre, high = spread(values)
        return {"n": len(values), "values": [finite(v.value) for v in values],
                "low": finite(low), "centre": finite(centre), "high": finite(high)}

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for group, tests in self.groups.items():
            out[group] = {
                "tests": {t.name: r.to_dict() for t, r in tests},
                "shared": {m: {k: p.to_dict() for k, p in ps.items()}
                           for m, ps in self.shared[group].items()},
                "spread": {m: {k: self.spread(group, m, k) for k in ps}
                           for m, ps in self.shared[group].items()},
                "leave_one_out": {m: {t: {k: finite(v) if isinstance(v, float) else v
                                          for k, v in row.items()}
                                      for t, row in rows.items()}
                                  for m, rows in self.leave_one_out[group].items()},
                "uncertainty": {FIELDS[p].short: dict(d) for p, d in
                                self.cases[group].uncertainty.items()},
                "warnings": list(self.warnings.get(group, [])),
            }
        return {"groups": out}


def _is_number(value: Any) -> bool:
    """A finite real number (TOML int or float; not a boolean, text or date)."""
    return (isinstance(value, int | float) and not isinstance(value, bool)
            and math.isfinite(value))


def read_tests(path: str | Path) -> tuple[list[TestEntry], dict[str, Any]]:
    """The tests of a TESTS.toml and its top-level options (methods, seed_parameter)."""
    p = check_path(path, "tests file")
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError("tests file", str(p), f"cannot be read ({exc.strerror})") from None
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InputError("tests file", str(p), f"is not valid TOML ({exc})") from None
    options = {k: v for k, v in data.items() if k != "test"}
    for key in options:
        if key not in ("methods", "seed_parameter"):
            raise InputError(key, options[key], "unknown key; valid: methods, "
                             "seed_parameter, [[test]]")
    tests = data.get("test")
    if not isinstance(tests, list) or not tests:
        raise InputError("test", tests, "give one [[test]] table per test, each with "
                         "record = \"...\" and case = \"...\"")
    out = []
    for i, t in enumerate(tests):
        where = f"test[{i}]"
        unknown = [k for k in t if k not in _TEST_KEYS]
        if unknown:
            raise InputError(f"{where}.{unknown[0]}", t[unknown[0]],
                             f"unknown key; valid: {', '.join(sorted(_TEST_KEYS))}")
        for key in ("record", "case"):
            if not isinstance(t.get(key), str):
                raise InputError(f"{where}.{key}", t.get(key), "required: a file path")
        window = t.get("window")
        if window is not None and (not isinstance(window, list) or len(window) != 2
                                   or not all(_is_number(w) for w in window)):
            raise InputError(f"{where}.window", window, "must be [start, end] in seconds")
        line_stretch = t.get("line_stretch")
        if line_stretch is not None and not _is_number(line_stretch):
            raise InputError(f"{where}.line_stretch", line_stretch,
                             "must be a number: the line-stretch time [s] in the record's time")
        for key in ("name", "group", *_COLUMN_KEYS[:-2]):  # column names and units
            if key in t and not isinstance(t[key], str):
                raise InputError(f"{where}.{key}", t[key], "must be text")
        for key in ("gravity_removed", "flip_sign"):
            if key in t and not isinstance(t[key], bool):
                raise InputError(f"{where}.{key}", t[key], "must be true or false")
        out.append(TestEntry(
            name=str(t.get("name", Path(t["record"]).stem)),
            record=(p.parent / t["record"]), case=(p.parent / t["case"]),
            group=t.get("group"), columns={k: t[k] for k in _COLUMN_KEYS if k in t},
            line_stretch=None if line_stretch is None else float(line_stretch),
            window=None if window is None else (float(window[0]), float(window[1]))))
    names = [e.name for e in out]
    if len(set(names)) != len(names):
        raise InputError("test.name", names, "test names must differ")
    return out, options


def _combine(values: list[Parameter]) -> Parameter:
    """Inverse-variance mean in log space with the Birge-ratio widening (module doc)."""
    if len(values) == 1:
        return values[0]
    x = np.array([p.value for p in values])
    floor = values[0].floor
    sig = np.array([p.log_sigma for p in values])
    hull = (min(p.low for p in values), max(p.high for p in values))
    on = any(p.at_bound for p in values)
    search = (min(p.search[0] for p in values), max(p.search[1] for p in values))
    if floor is None or not np.all(np.isfinite(sig)) or np.any(sig <= 0) \
            or np.any(x <= floor):
        # no usable standard error: the geometric (or plain) mean, the tests' intervals
        mean = (float(floor + np.exp(np.mean(np.log(x - floor))))
                if floor is not None and np.all(x > floor) else float(np.mean(x)))
        return Parameter(mean, hull[0], hull[1], on, floor, math.inf, search)
    u = np.log(x - floor)
    w = 1.0 / sig**2
    mean_u = float(np.sum(w * u) / np.sum(w))
    err = float(np.sum(w) ** -0.5)
    birge = math.sqrt(float(np.sum(w * (u - mean_u) ** 2)) / (len(values) - 1))
    err *= max(1.0, birge)
    value = floor + math.exp(mean_u)
    lo, hi, _ = log_interval(value, floor, err)
    return Parameter(value, max(lo, hull[0]), min(hi, hull[1]), on, floor, err, search)


def spread(values: list[Parameter]) -> tuple[float, float, float]:
    """(low, centre, high) of a parameter over the tests (module doc)."""
    if len(values) == 1:
        return values[0].low, values[0].value, values[0].high
    x = np.array([p.value for p in values])
    floor = values[0].floor
    if floor is None or np.any(x <= floor):
        c, s = float(np.mean(x)), float(np.std(x, ddof=1))
        return c - Z95 * s, c, c + Z95 * s
    u = np.log(x - floor)
    centre = floor + math.exp(float(np.mean(u)))
    lo, hi, _ = log_interval(centre, floor, float(np.std(u, ddof=1)))
    return lo, centre, hi


#: Probability below the low end and above the high end of a spread.
TAIL: float = 0.025


def triangular(low: float, mode: float, high: float, support: tuple[float, float]
               ) -> dict[str, Any] | None:
    """The ``[uncertainty]`` entry of a triangular distribution with ``mode`` whose
    TAIL and 1 - TAIL points are ``low`` and ``high``, its ends held inside ``support``
    (None where low == high: nothing to disperse). With A = mode - a and B = b - mode
    the ends a, b solve (A - (mode - low))^2 = TAIL A (A + B) and (B - (high - mode))^2
    = TAIL B (A + B) (the triangular CDF at low and high); fixed-point iteration, a
    contraction (sqrt(2 TAIL) < 1)."""
    low, high = min(low, mode), max(high, mode)
    if not high > low:
        return None
    dl, dh = mode - low, high - mode
    a_, b_ = max(dl, 1e-3 * (dl + dh)), max(dh, 1e-3 * (dl + dh))  # 0 is a fixed point too
    for _ in range(500):
        a_new = dl + math.sqrt(TAIL * a_ * (a_ + b_))
        b_new = dh + math.sqrt(TAIL * b_ * (a_ + b_))
        done = abs(a_new - a_) + abs(b_new - b_) <= 1e-12 * (a_new + b_new)
        a_, b_ = a_new, b_new
        if done:
            break
    lo = max(mode - a_, support[0])
    hi = min(mode + b_, support[1])
    if not hi > lo:
        return None
    return {"distribution": "triangular", "low": lo, "mode": min(max(mode, lo), hi),
            "high": hi}


def _support(path: str, search: tuple[float, float]) -> tuple[float, float]:
    """The key's valid range (an open end moved inside it) within the search bounds."""
    bounds, _ = field_bounds(path)
    lo = max(bounds.get("ge", -math.inf), float(np.nextafter(bounds.get("gt", -math.inf),
                                                             math.inf)), search[0])
    hi = min(bounds.get("le", math.inf), float(np.nextafter(bounds.get("lt", math.inf),
                                                            -math.inf)), search[1])
    return lo, hi


def reconstruction_warnings(name: str, rec: Reconstruction) -> list[str]:
    """Every warning of one test's reconstruction, each named by its test (and method);
    a fit that did not converge first."""
    out = [f"{name}: {w}" for w in rec.events.warnings]
    for method, fit in rec.fits.items():
        if not fit.converged:
            out.append(f"{name}: {method}: NOT CONVERGED (its values and intervals are "
                       "not determined by the record)")
        out.extend(f"{name}: {method}: {w}" for w in fit.warnings)
    return out


def _path(key: str) -> str:
    """The case key of fitted parameter ``key`` (the two-body fit's riser stiffness and
    snatch velocity, :data:`.two_body.CASE_KEYS`; the seed model's inflow coefficient;
    else the canopy's)."""
    if key in CASE_KEYS:
        return CASE_KEYS[key]
    return f"model.{key}" if key == "inflow_coefficient" else f"canopy.{key}"


def _with_riser(changes: dict[str, Any]) -> dict[str, Any]:
    """``changes``, with the riser's other stiffness inputs cleared where it sets EA."""
    if "riser.stiffness" not in changes:
        return changes

    return {**changes, **RISER_CLEARED}


def _predict(case: Case, method: str, signal: str | None = None) -> tuple[float, float]:
    """(peak force [N], fill time [s]) of ``method`` on ``case`` by parafill's solver
    (the method's registry runner); with ``signal`` (a fit with
    :attr:`~parafill.methods.Fit.record_signal`) the peak of what the record holds:
    the riser tension for a force record, else payload.mass times the body's sensed
    acceleration (:mod:`.two_body`)."""
    r: Any = get(method).run(case)
    if r is None:
        raise InputError("method", method, "does not run on the calibrated case")
    peak = float(r.peak_force_N)
    if signal is not None and signal != "force":
        peak = case.payload.mass * float(np.max(r.body_acceleration_m_s2))
    return peak, math.nan if r.fill_time_s is None else float(r.fill_time_s)


def calibrate_tests(tests: list[TestEntry], methods: list[str] | None = None,
                    seed_parameter: str = "inflow_coefficient") -> Calibration:
    """Reconstruct every test, then combine per group (module doc)."""

    groups: dict[str, list[tuple[TestEntry, Reconstruction]]] = {}
    for entry in tests:
        case = read_case(entry.case)
        try:
            cols = RecordColumns(**entry.columns)
        except TypeError as exc:
            raise InputError(f"test {entry.name}", entry.columns, str(exc)) from None
        record = read_record(entry.record, cols, case.payload.mass)
        try:
            rec = reconstruct(record, case, methods, line_stretch_s=entry.line_stretch,
                              window_s=entry.window, seed_parameter=seed_parameter)
        except InputError as exc:
            raise InputError(f"test {entry.name}: {exc.field}", exc.value, exc.valid,
                             exc.fix) from None
        except ParafillError as exc:
            raise type(exc)(f"test {entry.name}: {exc}") from None
        group = entry.group or case.canopy.type or "all"
        groups.setdefault(group, []).append((entry, rec))
    shared: dict[str, dict[str, dict[str, Parameter]]] = {}
    loo: dict[str, dict[str, dict[str, dict[str, float | None]]]] = {}
    cases: dict[str, Case] = {}
    warnings: dict[str, list[str]] = {}
    for group, members in groups.items():
        warnings[group] = [w for e, r in members for w in reconstruction_warnings(e.name, r)]
        shared[group], loo[group] = {}, {}
        changes: dict[str, Any] = {}
        uncertainty: dict[str, dict[str, Any]] = {}
        for method in methods or default_fit_methods():  # a key two fit: the first's value
            fits = [r.fits[method] for _, r in members if method in r.fits]
            if len(fits) < len(members):
                continue
            keys = [k for k in fits[0].parameters if all(k in f.parameters for f in fits)]
            shared[group][method] = {k: _combine([f.parameters[k] for f in fits]) for k in keys}
            for k in keys:
                path = _path(k)
                if path in changes:
                    continue
                changes[path] = shared[group][method][k].value
                vals = [f.parameters[k] for f in fits]
                table = triangular(*spread(vals),
                                   _support(path, shared[group][method][k].search))
                if table is not None:
                    uncertainty[path] = table
            loo[group][method] = _leave_one_out(members, method, keys)
        first = members[0][1].case
        # Pflanz's C_x and j were fitted with each test's own t_f (its case's
        # model.pflanz_fill_time); the calibrated case keeps the first case's choice
        cases[group] = first.with_changes(**_with_riser(changes)).model_copy(
            update={"uncertainty": uncertainty, "name": f"{group} (calibrated)"})
    return Calibration(groups, shared, loo, cases, warnings)


def _leave_one_out(members: list[tuple[TestEntry, Reconstruction]], method: str,
                   keys: list[str]) -> dict[str, dict[str, float | None]]:
    out: dict[str, dict[str, float | None]] = {}
    if len(members) < 2:
        return out
    for i, (entry, rec) in enumerate(members):
        others = [r.fits[method] for j, (_, r) in enumerate(members) if j != i]
        changes = {_path(k): _combine([f.parameters[k] for f in others]).value
                   for k in keys}
        own = rec.fits[method]
        fit = get(method).fit
        for key in fit.held if fit is not None else ():  # kept from the test's own fit
            changes[key] = own.case_keys[key]
        on_record = fit is not None and fit.record_signal
        try:
            peak, fill = _predict(rec.case.with_changes(**_with_riser(changes)), method,
                                  rec.record.signal if on_record else None)
            if on_record:  # the record's peak stands on its baseline
                peak += rec.events.baseline_N
        except ParafillError as exc:
            out[entry.name] = {"error": str(exc)}  # type: ignore[dict-item]
            continue
        out[entry.name] = {
            "peak_force_N": peak, "measured_peak_force_N": rec.events.peak_force_N,
            "peak_force_error": peak / rec.events.peak_force_N - 1.0,
            "fill_time_s": fill, "fitted_fill_time_s": own.fill_time_s,
            "fill_time_error": (None if not own.fill_time_s
                                else fill / own.fill_time_s - 1.0)}
    return out
