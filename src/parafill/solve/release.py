"""The release phase's integration, from release to line stretch: it lives in
:mod:`parafill.release` (below the input types, which fly a case's release when they
check it) and is given here beside the other solvers."""

from ..release import ATOL, MAX_PHASE_S, METHOD, RTOL, ReleaseProblem, fly_to_line_stretch

__all__ = ["ATOL", "MAX_PHASE_S", "METHOD", "RTOL", "ReleaseProblem", "fly_to_line_stretch"]
