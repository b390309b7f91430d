"""The ``two_body`` method on arrays of cases: :func:`two_body_arrays`, the registry's
array runner (the batch, sweeps and Monte Carlo runs).

It completes each row as :meth:`.setup.TwoBodyProblem.from_case` does (the
drag-area-growth set-up of :func:`parafill.solve.trajectory.arrays.prepare`; the canopy
mass, the riser and the damping with the same stated defaults and notes), runs
:func:`.many.two_body_many` (the compiled kernel, or the one-case solver row by row
without numba) and returns the keys of ``TwoBodyResult.to_dict()`` and the one-case
warnings (same text). Rows it does not run on arrays -- reefed, or
``two_body_inflation = "mass_balance"`` -- are marked in ``extras["run_one_by_one"]``
for the batch to run with the one-case solver.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...case_arrays import ONE_BY_ONE, ArrayOutput, CaseArrays, FloatArray
from ...errors import InputError
from ...models import two_body as tb
from ..trajectory.arrays import prepare
from ..trajectory.many import FORMS
from .many import two_body_many
from .one_case import NO_SNATCH
from .setup import MIN_LINES, NOT_FILLED, PLACEHOLDER_CORD, TwoBodySettings, line_cord_note

#: The result's scalar JSON keys (TwoBodyResult.to_dict without the histories).
JSON_KEYS: tuple[str, ...] = (
    "snatch_force_N", "snatch_time_s", "opening_force_N", "opening_time_s", "peak_force_N",
    "peak_force_time_s", "max_strain", "elongation_at_break", "passes_elongation_at_break",
    "fill_time_s", "riser_stiffness_N", "riser_length_m", "canopy_mass_kg", "damping_ratio")


def _text(inputs: CaseArrays, path: str) -> np.ndarray:
    found = inputs.text.get(path)
    return np.full(inputs.n, None, dtype=object) if found is None else np.asarray(found)


def two_body_arrays(inputs: CaseArrays,
                    settings: TwoBodySettings | None = None) -> ArrayOutput:
    """The two-body method on the active rows with a drag area and a fill constant
    (case or catalogue); see the module docstring."""
    st = settings or TwoBodySettings()
    inflation = _text(inputs, "model.two_body_inflation")
    seed = np.array([x == "mass_balance" for x in inflation.tolist()], dtype=bool)
    prep = prepare(replace(inputs, active=inputs.active & ~seed), st.trajectory, JSON_KEYS,
                   reefed_error=None)
    out = prep.out
    out.extras[ONE_BY_ONE] = inputs.active & (inputs.reefed | seed)
    if prep.rows.any():
        _run(inputs, prep.idx, prep.arrays, out, st)
    return out


def _riser(inputs: CaseArrays, idx: NDArray[np.intp], velocity: FloatArray,
           density: FloatArray, cds: FloatArray, d0: FloatArray) -> dict[str, Any]:
    """setup._riser per row of idx: length, ea, elongation (at break), rated (NaN: not
    known), the source of each (masks from_lines, from_d0, cords) with count and load
    of the assumed cords, and each row's error (None: none)."""
    v = inputs.values
    m = idx.size
    length = v["riser.length"][idx].copy()
    lines = v["canopy.suspension_line_length"][idx]
    no_length = np.isnan(length)
    from_lines = no_length & ~np.isnan(lines)
    from_d0 = no_length & np.isnan(lines)
    length[from_lines] = lines[from_lines]
    length[from_d0] = d0[from_d0]
    ea = v["riser.stiffness"][idx].copy()
    elong, rated = np.full(m, np.nan), np.full(m, np.nan)
    errors: list[str | None] = [None] * m
    material = _text(inputs, "riser.material")[idx]
    todo = np.isnan(ea)
    named = todo & np.array([x is not None for x in material.tolist()], dtype=bool)
    todo &= ~named
    filled = inputs.filled  # the named materials, filled at the input edge
    f_ea = filled.riser_stiffness[idx]
    known = named & ~np.isnan(f_ea)
    ea[known], elong[known], rated[known] = (f_ea[known],
                                             filled.riser_elongation_at_break[idx][known],
                                             filled.riser_rated_load[idx][known])
    why = filled.riser_material_error[idx]
    for k in np.flatnonzero(named & ~known).tolist():
        errors[k] = str(InputError("riser.material", material[k],
                                   why[k] or NOT_FILLED))
    r_load, r_elong = v["riser.rated_load"][idx], v["riser.elongation_at_rated_load"][idx]
    given = todo & ~np.isnan(r_load) & ~np.isnan(r_elong)
    ea[given] = r_load[given] / r_elong[given]
    rated[given] = r_load[given]
    cords = todo & ~given
    cord = filled.line_cord
    if cord is None:  # arrays not filled at the input edge: nothing to assume the lines by
        if cords.any():
            raise InputError("riser", None, NOT_FILLED)
        cord = PLACEHOLDER_CORD
    load = 0.5 * density * velocity**2 * cds
    count = np.maximum(MIN_LINES, np.ceil(load / cord.rated_load))
    ea[cords] = (count * cord.stiffness)[cords]
    elong[cords] = cord.elongation_at_break
    rated[cords] = (count * cord.rated_load)[cords]
    return {"length": length, "ea": ea, "elongation": elong, "rated": rated,
            "from_lines": from_lines, "from_d0": from_d0, "cords": cords, "count": count,
            "load": load, "errors": errors, "cord": cord}


def _run(inputs: CaseArrays, idx: NDArray[np.intp], arrays: dict[str, Any],
         out: ArrayOutput, st: TwoBodySettings) -> None:
    """Complete the two-body inputs of the rows idx (setup._problem: its checks in its
    order, then its notes), run them, fill out."""
    n = inputs.n
    v = inputs.values
    mass, d0 = arrays["mass"], arrays["nominal_diameter"]
    velocity = arrays["velocity"]
    density = inputs.density[idx]
    m_c = v["canopy.mass"][idx].copy()
    no_mass = np.isnan(m_c)
    m_c[no_mass] = tb.cloth_mass(1.0) * d0[no_mass] ** 2
    errors: list[str | None] = [None] * idx.size
    for k in np.flatnonzero(no_mass & ~(m_c < mass)).tolist():
        errors[k] = str(InputError("canopy.mass", None, (
            f"the cloth estimate {m_c[k]:.4g} kg is not less than payload.mass = "
            f"{mass[k]:g} kg (the whole system); give canopy.mass")))
    snatch = np.where(np.isnan(v["deployment.snatch_velocity"][idx]), 0.0,
                      v["deployment.snatch_velocity"][idx])
    for k in np.flatnonzero(snatch > velocity).tolist():
        if errors[k] is None:
            errors[k] = str(InputError("deployment.snatch_velocity", float(snatch[k]), (
                f"must be at most deployment.velocity = {velocity[k]:g} m/s (the canopy "
                "pack cannot fly backwards at line stretch)")))
    r = _riser(inputs, idx, velocity, density, arrays["drag_area"], d0)
    errors = [e if e is not None else re for e, re in zip(errors, r["errors"], strict=True)]
    zeta = v["riser.damping_ratio"][idx].copy()
    no_zeta = np.isnan(zeta)
    zeta[no_zeta] = 0.0
    good = np.array([e is None for e in errors], dtype=bool)

    def rows(local: NDArray[np.bool_]) -> NDArray[np.bool_]:
        full = np.zeros(n, dtype=bool)
        full[idx[local & good]] = True
        return full

    def spread(local: FloatArray) -> FloatArray:
        full = np.full(n, np.nan)
        full[idx] = local
        return full

    cord = r["cord"]
    out.warn(rows(no_mass), (
        "no canopy.mass in the case: {:.4g} kg estimated from the cloth area pi D0^2/4 at "
        f"{tb.CLOTH_AREAL_DENSITY_KG_M2 * 1000:.4g} g/m^2 (1.1 oz/yd^2, MIL-C-7020H type I); "
        "lines, tapes and bag are not in it"), spread(m_c))
    out.warn(rows(r["from_lines"]), "no riser.length: the suspension lines' length {:.4g} m "
             "is the connection's length", spread(r["length"]))
    out.warn(rows(r["from_d0"]), "no riser.length and no suspension_line_length: L = D0 = "
             "{:.4g} m assumed (L_s/D0 = 1, the design default of docs/catalogue.md)",
             spread(r["length"]))
    out.warn(rows(r["cords"]), line_cord_note(cord), spread(r["count"]), spread(r["load"]),
             spread(r["count"] * cord.stiffness))
    out.warn(rows(no_zeta), (
        "no riser.damping_ratio: 0 assumed (the undamped snatch model of AFFDL-TR-78-151 "
        "p. 337, the larger first peak)"))
    cols = {
        "canopy_mass": m_c, "body_mass": mass - m_c,
        "body_drag_area": np.where(np.isnan(v["payload.drag_area"][idx]), 0.0,
                                   v["payload.drag_area"][idx]),
        "nominal_diameter": d0, "drag_area": arrays["drag_area"],
        "fill_constant": arrays["fill_constant"], "growth_exponent": arrays["growth_exponent"],
        "overinflation": arrays["overinflation"],
        "relaxation": arrays["overinflation_relaxation"], "velocity": velocity,
        "flight_path_angle": arrays["flight_path_angle"], "density": density,
        "altitude": arrays["altitude"], "ground_altitude": arrays["ground_altitude"],
        "added_mass": np.array([float(FORMS.index(f)) for f in arrays["added_mass"].tolist()]),
        "riser_length": r["length"], "riser_stiffness": r["ea"], "damping_ratio": zeta,
        "snatch_velocity": snatch,
    }
    for k in np.flatnonzero(~good).tolist():
        out.errors[int(idx[k])].append(str(errors[k]))
    run = np.flatnonzero(good)
    got = two_body_many({key: np.asarray(a)[run] for key, a in cols.items()}, settings=st)
    rows_run = idx[run]
    ok = np.zeros(n, dtype=bool)
    for j, message in enumerate(got["error"]):
        if message is None:
            ok[rows_run[j]] = True
        else:
            out.errors[int(rows_run[j])].append(message)
    c = out.columns

    def put(key: str, values: FloatArray) -> None:
        col = np.full(n, np.nan)
        col[rows_run] = values
        c[key] = np.where(ok, col, np.nan)

    for key in ("snatch_force_N", "snatch_time_s", "opening_force_N", "opening_time_s",
                "peak_force_N", "peak_force_time_s", "max_strain", "fill_time_s"):
        put(key, got[key])
    elong = r["elongation"][run]
    put("elongation_at_break", elong)
    with np.errstate(invalid="ignore"):
        put("passes_elongation_at_break",
            np.where(np.isnan(elong), np.nan, (got["max_strain"] < elong).astype(float)))
    put("riser_stiffness_N", r["ea"][run])
    put("riser_length_m", r["length"][run])
    put("canopy_mass_kg", m_c[run])
    put("damping_ratio", zeta[run])
    out.ran = ok
    rated = np.full(n, np.nan)
    rated[rows_run] = r["rated"][run]
    end = np.full(n, np.nan)
    end[rows_run] = got["end_time_s"]
    ground = np.zeros(n, dtype=bool)
    ground[rows_run] = got["ground"]
    no_snatch = np.zeros(n, dtype=bool)
    no_snatch[rows_run] = snatch[run] == 0.0
    _run_warnings(out, ok, c, rated, end, ground & ok, no_snatch & ok)


def _run_warnings(out: ArrayOutput, ok: NDArray[np.bool_], c: dict[str, Any],
                  rated: FloatArray, end: FloatArray, ground: NDArray[np.bool_],
                  no_snatch: NDArray[np.bool_]) -> None:
    """one_case.build_result's warnings, from the scalar results."""
    out.warn(no_snatch, NO_SNATCH)
    out.warn(ok & np.isnan(c["opening_force_N"]), (
        "the riser's half-period pi sqrt(m_eff/k) outlasts the opening: the snatch and the "
        "opening are one hump (opening_force_N not given)"))
    with np.errstate(invalid="ignore"):
        breaks = ok & (c["passes_elongation_at_break"] == 0.0)
        over = ok & (c["peak_force_N"] > rated)
        before = ground & ~(c["fill_time_s"] <= end)
    out.warn(breaks, (
        "the riser's largest strain {:.3g} % exceeds its elongation at break {:.3g} %: it "
        "breaks (a linear spring past its break); use a stronger riser"),
        100 * c["max_strain"], 100 * c["elongation_at_break"])
    out.warn(over, "the peak riser force {:.4g} N exceeds the riser's rated load {:.4g} N",
             c["peak_force_N"], rated)
    out.warn(ground & ~before, "the body reached the ground at t = {:.4g} s", end)
    out.warn(before, "the body reached the ground at t = {:.4g} s, before full inflation",
             end)


__all__ = ["JSON_KEYS", "ONE_BY_ONE", "two_body_arrays"]
