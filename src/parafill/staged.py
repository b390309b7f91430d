"""Staged recovery: a drogue, then the main (docs/descent.md).

The case's ``[deployment]`` is the drogue's line stretch (or its release). The drogue
stage is the case with the drogue as its canopy, run through every method
(:func:`parafill.pipeline.predict`). The system then descends under the drogue, from
the governing drogue method's fill end (:mod:`parafill.height`,
:mod:`parafill.governing`), to ``drogue.main_altitude`` or ``drogue.main_time``. That
state is the main's line stretch, from which every method runs on the main canopy.
The height lost over the sequence runs from the drogue's start (release or line
stretch) to steady descent under the main, by the governing main method.

The code is in :mod:`parafill.pipeline` (:func:`~parafill.pipeline.run_sequence`),
since predict and the sequence call each other; this module gives it under its name.

Assumed: the main's fill models see the main alone (a drogue kept on adds its drag area
to the main's descent only), and the drogue's descent runs at its full drag area.
"""

from .pipeline import SequenceResult, Stage, run_sequence

__all__ = ["SequenceResult", "Stage", "run_sequence"]
