"""Short codes for the warnings a row of a batch, sweep or Monte Carlo run can carry.

A batch row carries its warnings as codes (``knacke.low_speed_form``: the method, a
dot, the warning), and each code's meaning is said once: in the table's
``attrs["warning_legend"]``, in the command's summary and by ``parafill warnings
CODE``. ``predict`` and ``compare`` keep the full sentences, with the row's numbers
in them; ``--warning-text`` gives a batch the sentences too.

:data:`WARNINGS` is the one table: each warning's code, the pattern that recognises
its text (a regular expression searched in the message template, or in the text of
a ready-made message), and its meaning in one line. A warning no pattern recognises
gets the code :data:`OTHER`; ``tests/test_warning_codes.py`` checks that every
warning the methods give on a varied batch has a code of its own.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache


@dataclass(frozen=True)
class WarningCode:
    """code: the short name; pattern: a regular expression its text matches; meaning:
    one line, what it says."""

    code: str
    pattern: str
    meaning: str


#: A warning whose text no pattern recognises (its sentence: ``parafill predict``).
OTHER = "other"

WARNINGS: tuple[WarningCode, ...] = (
    WarningCode("reefed", r"^the case is reefed; the ",
                "the case is reefed; this method's result is for the unreefed canopy "
                "filling from line stretch, not the reefed opening"),
    WarningCode("n_eff_off", r"^the seed model's effective fill constant",
                "the seed model's fill time gives a fill constant n_eff = t_f v_L / D0 more "
                "than a factor 1.5 off the handbook's n for this canopy"),
    WarningCode("ringslot_fit", r"^the three-stage coefficients",
                "the three-stage coefficients are the seed paper's ringslot fit; for this "
                "canopy type the fill time is an extrapolation"),
    WarningCode("linear_form_below_150", r"^its fill time \(.*Knacke's linear form",
                "below 150 ft/s this fill time is Knacke's linear form n D0/v_L while the "
                "knacke row uses the low-speed form, hence the two fill times"),
    WarningCode("low_speed_form", r"Knacke's low-speed form for solid flat circular",
                "v_L below 150 ft/s: Knacke's low-speed form t_f = k D0/v^0.85 was used "
                "instead of n D0/v_L"),
    WarningCode("outside_linear_range", r"(is outside the .*range where Knacke states|"
                r"starts filling at .*where Knacke states)",
                "v_L outside 150-500 ft/s, where Knacke states t_f = n D0/v_L: the fill "
                "time is an extrapolation"),
    WarningCode("below_steady_descent", r"is below the steady descent rate v_t",
                "v_L is below the full canopy's steady descent rate: the load is about m g "
                "and a shock factor over q at line stretch is meaningless"),
    WarningCode("light_payload", r"^infinite mass assumed",
                "infinite mass assumed, but Pflanz's X1 shows the payload slows during the "
                "fill: force and fill distance are upper bounds"),
    WarningCode("gravity", r"^g t_f / v_L",
                "g t_f / v_L is large: gravity, which Pflanz's closed form leaves out, "
                "changes the speed over the fill"),
    WarningCode("j_outside_chart", r"^growth exponent j = .*outside",
                "the growth exponent j is outside the range Knacke charts X1 for (Fig "
                "5-51): the closed form is extrapolated"),
    WarningCode("j_assumed", r"^no growth exponent in the case",
                "no growth exponent in the case or the catalogue: linear drag-area growth "
                "assumed"),
    WarningCode("ck_assumed", r"^no overinflation factor in the case",
                "no overinflation factor in the case or the catalogue: C_k = 1 assumed (no "
                "overshoot of the drag area)"),
    WarningCode("relaxation_assumed", r"^no overinflation_relaxation in the case",
                "no overinflation_relaxation in the case: the drag area's relaxation from "
                "C_k is assumed"),
    WarningCode("ground_before_opening", r"^the trajectory reached the ground",
                "the ground came before the canopy had fully opened: deploy higher"),
    WarningCode("zero_gravity", r"^gravity is zero",
                "gravity is zero: there is no steady descent"),
    WarningCode("not_steady", r"^steady descent not reached",
                "steady descent not reached by the end of the run (the ground, the bottom "
                "of the atmosphere table or the time limit)"),
    WarningCode("force_rises_again", r"^the drag force rises again after the opening",
                "the drag force rises again after the opening, above the opening peak: size "
                "the parachute for that load too"),
    WarningCode("never_steady", r"^the descent rate never came within",
                "the descent rate never came near the steady descent rate: altitude_loss_m "
                "and time_to_steady_descent_s are not given"),
    WarningCode("off_vertical", r"^the seed model flies straight down",
                "the seed model flies straight down; the case's flight path angle is not "
                "used by it"),
    WarningCode("catalogue_assumed", r"are parafill's assumptions, not published values",
                "the canopy type's catalogue values used here are parafill's assumptions, "
                "not published values (parafill canopies --json names them)"),
    WarningCode("canopy_mass_estimated", r"^no canopy\.mass in the case",
                "no canopy.mass: estimated from the cloth area and the fabric's areal "
                "density; lines, tapes and bag are not in it"),
    WarningCode("riser_is_lines", r"^no riser\.length",
                "no riser.length: the suspension lines' length is the connection's length"),
    WarningCode("riser_stiffness_assumed", r"^no riser stiffness",
                "no riser stiffness: the connection is the suspension lines, as the fewest "
                "cords of the assumed line whose rated strengths carry the load"),
    WarningCode("damping_assumed", r"^no riser\.damping_ratio",
                "no riser.damping_ratio: 0 assumed (the undamped snatch, the larger first "
                "peak)"),
    WarningCode("no_snatch", r"^no snatch: deployment\.snatch_velocity = 0",
                "no snatch: snatch_velocity 0, the riser comes taut with no relative speed "
                "(snatch_force_N 0, no snatch time; the opening window starts at line "
                "stretch)"),
    WarningCode("compressible", r"is above Mach 0\.3",
                "v_L is above Mach 0.3: the seed model is incompressible"),
)

#: Code -> meaning.
MEANINGS: dict[str, str] = {w.code: w.meaning for w in WARNINGS}
MEANINGS[OTHER] = ("a warning without a code of its own: run the row's case through "
                   "parafill predict for its text")

_COMPILED = tuple((w.code, re.compile(w.pattern)) for w in WARNINGS)


@lru_cache(maxsize=4096)
def code_of(text: str) -> str:
    """The code of a warning's template or text (:data:`OTHER` when none matches)."""
    for code, pattern in _COMPILED:
        if pattern.search(text):
            return code
    return OTHER


def meaning(code: str) -> str | None:
    """What ``code`` ("knacke.low_speed_form" or "low_speed_form") means, or None."""
    return MEANINGS.get(code.rsplit(".", 1)[-1])
