"""Results as people read them: the names, units and references printed beside them
(:mod:`.labels`) and the HTML tables of a prediction and a Monte Carlo run
(:mod:`.tables`): Jupyter's displays of :class:`parafill.pipeline.Prediction` and
:class:`parafill.many.montecarlo.MonteCarloResult` (``_repr_html_``), and the
report's tables (:mod:`parafill.report`, which gives them under its name too).

Below the model chain, which shows its results with them, and above the method
registry and the result fields' labels, which they read.
"""

from .tables import montecarlo_html, prediction_html

__all__ = ["montecarlo_html", "prediction_html"]
