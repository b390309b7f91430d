"""Staged recovery: a drogue, then the main (docs/descent.md).

The case's ``[deployment]`` is the drogue's line stretch (or its release). The drogue
stage is the case with the drogue as its canopy, run through every method
(:func:`parafill.pipeline.predict`). The system then descends under the drogue, from
the governing drogue method's fill end (:mod:`parafill.height`,
:mod:`parafill.governing`), to ``drogue.main_altitude`` or ``drogue.main_time``. That
state is the main's line stretch, from which every method runs on the main canopy.
The height lost over the sequence runs from the drogue's start (release or line
stretch) to steady descent under the main, by the governing main method.

Assumed: the main's fill models see the main alone (a drogue kept on adds its drag area
to the main's descent only), and the drogue's descent runs at its full drag area.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

from . import governing
from .errors import InputError
from .inputs import Case


@dataclass(frozen=True)
class Stage:
    """One canopy of the sequence: name ("drogue" or "main"); line_stretch: time_s
    [s from the drogue's line stretch], altitude_m [m], velocity_m_s [m/s],
    flight_path_angle_deg [deg]; method: the governing method; peak_force_N [N] of it;
    prediction: every method's results on this stage."""

    name: str
    line_stretch: dict[str, float]
    method: str | None
    peak_force_N: float | None
    prediction: Any

    def to_dict(self) -> dict[str, Any]:
        out = self.prediction.to_dict()
        out.pop("case", None)
        return {"canopy": self.name, "line_stretch": dict(self.line_stretch),
                "governing_method": self.method, "peak_force_N": self.peak_force_N,
                "methods": out}


@dataclass(frozen=True)
class SequenceResult:
    """The drogue and main stages; height_lost_m [m] from the drogue's start to steady
    descent under the main (None when not reached), time_to_steady_descent_s [s from
    the drogue's line stretch]; main_case: the main stage's case."""

    stages: tuple[Stage, ...]
    height_lost_m: float | None
    time_to_steady_descent_s: float | None
    main_case: Case
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"stages": [s.to_dict() for s in self.stages],
                               "rule": governing.RULE}
        if self.height_lost_m is not None:
            out["height_lost_m"] = self.height_lost_m
        if self.time_to_steady_descent_s is not None:
            out["time_to_steady_descent_s"] = self.time_to_steady_descent_s
        if self.notes:
            out["notes"] = list(self.notes)
        return out


def _governing(pred: Any) -> tuple[str | None, float | None]:
    return governing.governing_method(pred)


def run_sequence(case: Case, methods: Any = None) -> SequenceResult:
    """The drogue-then-main sequence of ``case`` (which must have a ``[drogue]``)."""
    from .height import fill_end, line_stretch_problem
    from .pipeline import predict
    from .solve.descent import descend_to

    drogue = case.drogue
    if drogue is None:
        raise InputError("drogue", None, "the case has no [drogue] table")
    dep = case.deployment
    if drogue.main_altitude is not None and dep.altitude is None:
        raise InputError("drogue.main_altitude", drogue.main_altitude, "needs "
                         "deployment.altitude (give main_time with a density_ratio)")
    drogue_canopy = drogue.canopy()
    if drogue.drag_area is None:
        raise InputError("drogue.drag_area", None, "required key is missing (the descent "
                         "under the drogue needs it; or give drogue.drag_coefficient)")
    area = float(drogue.drag_area)
    drogue_case = case.model_copy(update={"canopy": drogue_canopy, "drogue": None})
    first = predict(drogue_case, methods)
    drogue_case = first.case  # filled from the catalogue (predict is the input edge)
    method, peak = _governing(first)
    if method is None:
        raise InputError("drogue", area, "no method gives the drogue's opening "
                         "load: " + "; ".join(f"{k}: {v}" for k, v in first.skipped.items()))
    start = fill_end(drogue_case, first.results[method])
    notes: list[str] = []
    if start is None or _past_trigger(start[0], drogue.main_altitude, drogue.main_time):
        # the fill-time laws do not end the drogue's fill before the main's trigger (a
        # drogue opened near zero speed, at apogee): it is taken as open at once at its
        # line stretch, as OpenRocket does, and the reader is told
        where = ("gives no end state" if start is None else
                 f"ends its fill at {start[0].h0:.4g} m, {start[0].t0:.4g} s, past the "
                 "main's trigger")
        notes.append(f"the governing drogue method ({method}) {where}: the descent under "
                     "the drogue starts at its line stretch with its full drag area (an "
                     "instant opening, OpenRocket's own assumption)")
        at_stretch = line_stretch_problem(drogue_case)
        assert at_stretch is not None  # the drogue's drag area was checked above
        problem = at_stretch
    else:
        problem = start[0]
    problem = replace(problem, drag_area=area + case.payload.drag_area)
    t, y = descend_to(problem, altitude=drogue.main_altitude, time=drogue.main_time)
    speed = math.sqrt(y[3] ** 2 + y[4] ** 2 + y[5] ** 2)
    angle = math.degrees(math.atan2(-y[5], math.hypot(y[3], y[4])))
    main_dep: dict[str, Any] = {"velocity": speed, "flight_path_angle": angle,
                                "ground_altitude": dep.ground_altitude}
    if dep.altitude is not None:
        main_dep["altitude"] = float(y[2])
    else:
        main_dep["density_ratio"] = dep.density_ratio
    data = case.model_dump(exclude={"drogue", "catalogue_supplied"})
    data["deployment"] = main_dep
    if drogue.keep_drogue:
        data["payload"] = {**data["payload"],
                           "drag_area": case.payload.drag_area + area}
    main_case = Case(**data)
    second = predict(main_case, methods)
    main_method, main_peak = _governing(second)
    out = second.to_dict()
    h_start = (dep.release_altitude if dep.release_altitude is not None
               else dep.altitude if dep.altitude is not None else 0.0)
    h_main = float(y[2])
    loss = t_steady = None
    if main_method and out[main_method].get("altitude_loss_m") is not None:
        loss = h_start - h_main + out[main_method]["altitude_loss_m"]
        t_steady = t + out[main_method]["time_to_steady_descent_s"]
    stages = (
        Stage("drogue", {"time_s": 0.0, "altitude_m": dep.altitude if dep.altitude is not None
                         else 0.0, "velocity_m_s": dep.velocity,
                         "flight_path_angle_deg": dep.flight_path_angle}, method, peak, first),
        Stage("main", {"time_s": t, "altitude_m": h_main, "velocity_m_s": speed,
                       "flight_path_angle_deg": angle}, main_method, main_peak, second),
    )
    return SequenceResult(stages, loss, t_steady, main_case, tuple(notes))


def _past_trigger(problem: Any, altitude: float | None, time: float | None) -> bool:
    """Whether a fill that ends at ``problem``'s start is already past the main's
    trigger (below its altitude, or after its time)."""
    return ((altitude is not None and problem.h0 <= altitude)
            or (time is not None and problem.t0 >= time))
