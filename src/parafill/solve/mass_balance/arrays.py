"""The seed model on arrays: the registry's array runner of ``mass_balance``.

:func:`mass_balance_arrays` takes :class:`parafill.case_arrays.CaseArrays` like every
other method's array runner. The complete ``root`` rows go to the batch kernel
(:func:`parafill.solve.mass_balance.batch.fill_time_many`, paper Eqs 1-21, one call per
added-mass form); the rows missing a key the model needs and the ``paper-steps`` rows
are solved one by one by the one-case solver (:func:`solve_mass_balance` on the row's
Case, :meth:`CaseArrays.case`), which names the missing key. A row the kernel finds
cannot fill, or on which its search fails, gets its own error (bounded: the kernel's
searches stop at max_fill_time_s and at the one-case solver's early exit for a canopy
that cannot fill).
"""

from __future__ import annotations

from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from ...case_arrays import ArrayOutput, CaseArrays, FloatArray, Notes
from ...constants import G0
from ...errors import ParafillError
from ...inputs import Deployment, ModelOptions
from ...models import geometry
from ...models.descent import BELOW_STEADY_DESCENT_TEMPLATE, below_steady_descent
from . import batch as kernel
from . import solve_mass_balance
from .one_case import case_warning_rules

#: The case keys the kernel needs on a row (the others are solved one by one).
NEEDED: tuple[str, ...] = ("canopy.suspension_line_length", "canopy.drag_area",
                           "canopy.effective_porosity")


def _on_arrays(fn: Any) -> Any:
    """A model function (typed for floats, written numpy-friendly) to call on arrays."""
    return cast(Any, fn)


def _default(values: FloatArray, default: Any) -> FloatArray:
    """``values`` with NaN (not given) replaced by ``default`` (the key's inputs.py
    default)."""
    return np.where(np.isnan(values), float(default), values)


def mass_balance_arrays(inputs: CaseArrays) -> ArrayOutput:
    """The seed model on the active rows of ``inputs`` (module doc): result columns under
    the kernel's RESULT_KEYS, each row's warnings, and per-row errors."""

    n = inputs.n
    hemisphere_volume = _on_arrays(geometry.hemisphere_volume)
    output = ArrayOutput({k: np.full(n, np.nan) for k in kernel.RESULT_KEYS},
                         np.zeros(n, dtype=bool))
    out = output.columns
    ok = inputs.active
    complete = ok & np.logical_and.reduce([inputs.given(p) for p in NEEDED])
    fast = complete & (inputs.text["model.fill_time_search"] == "root")
    v = inputs.values
    inflow_default = ModelOptions.model_fields["inflow_coefficient"].default
    for form in np.unique(inputs.text["model.added_mass"][fast].astype(str)):
        rows = np.flatnonzero(fast & (inputs.text["model.added_mass"] == form))
        d0 = v["canopy.nominal_diameter"][rows]
        full_volume = v["canopy.full_volume"][rows]
        full_volume = np.where(np.isnan(full_volume), hemisphere_volume(d0), full_volume)
        args = (d0, v["canopy.suspension_line_length"][rows], v["canopy.drag_area"][rows],
                v["canopy.effective_porosity"][rows], v["payload.mass"][rows],
                inputs.density[rows], v["deployment.velocity"][rows], full_volume)
        inflow = _default(v["model.inflow_coefficient"][rows], inflow_default)
        res = kernel.fill_time_many(*args, added_mass=str(form), gravity=G0,
                                    inflow_coefficient=inflow)
        status = np.asarray(res["status"])
        for key in kernel.RESULT_KEYS:
            out[key][rows] = np.where(status == 0, res[key], np.nan)
        output.ran[rows[status == 0]] = True
        _warnings(inputs, rows[status == 0], output.warnings)
        bad = np.flatnonzero(status != 0)
        if bad.size:
            messages = _failures(args, np.broadcast_to(inflow, d0.shape), str(form),
                                 status[bad], bad)
            for i, message in zip(rows[bad].tolist(), messages, strict=True):
                output.errors[i].append(message)
    _one_by_one(inputs, np.flatnonzero(ok & ~fast).tolist(), output)
    _fill_end(inputs, output)
    return output


def _fill_end(inputs: CaseArrays, output: ArrayOutput) -> None:
    """The end-of-fill state (descent_arrays.FILL_END_KEYS) in ``output.extras``: the
    seed model flies its fill straight along the line-stretch path (vertical at the
    default 90 deg), ending at its velocity at full inflation."""
    from ..fill_end import fill_end

    out = output.columns
    speed = out.get("velocity_at_full_inflation_m_s")
    ran = output.ran
    output.extras.update(fill_end(
        inputs, np.where(ran, out["fill_time_s"], np.nan),
        np.where(ran, out["fill_distance_m"], np.nan),
        None if speed is None else np.asarray(speed, dtype=float)))


def _one_by_one(inputs: CaseArrays, rows: list[int], output: ArrayOutput) -> None:
    """The one-case solver on each row's Case: its to_dict() in the columns, its
    warnings, or its error."""
    out = output.columns
    warned: list[int] = []
    messages: list[tuple[str, ...]] = []
    for i in rows:
        try:
            result = solve_mass_balance(inputs.case(i))
        except ParafillError as exc:
            output.errors[i].append(str(exc))
            continue
        output.ran[i] = True
        for key, value in result.to_dict().items():
            if key not in out:
                out[key] = np.full(inputs.n, np.nan, dtype=object if isinstance(value, str)
                                   else float)
            out[key][i] = value
        if result.warnings:
            warned.append(i)
            messages.append(tuple(result.warnings))
    output.warnings.add_texts(warned, messages)


def _failures(args: tuple[FloatArray, ...], inflow: FloatArray, form: str,
              status: NDArray[Any], bad: NDArray[np.intp]) -> list[str]:
    """One message per failed row: the kernel's, and for a row that cannot fill the
    reasons the one-case solver gives (outflow above inflow at line stretch; negative
    net inflow at terminal velocity, so longer fills hold less air)."""

    d0, ls, cds, c, m, rho, vl, vmax = (a[bad] for a in args)
    inflow_k = inflow[bad]
    # the kernel solves (k, C) as (1, C/k) with target V_max/k (fill_time_many)
    pr = kernel.Params(d0=d0, ls=ls, cds=cds, c=c / inflow_k, m=m, rho=rho, vl=vl,
                       vmax=vmax / inflow_k, form=kernel.FORM_CODES[form], gravity=G0)
    slope = kernel.terminal_volume_rate(pr) * inflow_k
    g0 = _on_arrays(geometry.net_inflow_factor)(d0, ls, c, 0.0, inflow_k)
    out = []
    for k, code in enumerate(status.tolist()):
        message = kernel.status_message(code)
        if code == kernel.STATUS_NO_FILL:
            if g0[k] < 0.0:
                message += (f"; the outflow through the cloth (2C = {2 * c[k]:g}) exceeds the "
                            f"inflow through the mouth early in the fill")
            if slope[k] <= 0.0:
                message += (f"; at terminal velocity the net inflow is negative "
                            f"({slope[k]:.3g} m^3 per second of fill time), so longer fills "
                            f"hold less air")
            message += "; lower the effective porosity or lengthen the suspension lines"
        out.append(message)
    return out


def _warnings(inputs: CaseArrays, rows: NDArray[np.intp], notes: Notes) -> None:
    """The seed solver's warnings on ``rows``: v_L below the steady descent rate, then
    its case warnings (one_case.case_warning_rules), both on arrays."""

    n = inputs.n
    v = inputs.values
    solved = np.zeros(n, dtype=bool)
    solved[rows] = True
    density = np.full(n, np.nan)
    density[rows] = inputs.density[rows]
    velocity = v["deployment.velocity"]
    slow, vt = below_steady_descent(velocity, v["payload.mass"], G0, density,
                                    v["canopy.drag_area"])
    notes.warn(solved & slow, BELOW_STEADY_DESCENT_TEMPLATE, velocity, vt)
    angle = _default(v["deployment.flight_path_angle"],
                     Deployment.model_fields["flight_path_angle"].default)
    for on, template, value in case_warning_rules(velocity, angle):
        notes.warn(solved & on, template, value)
