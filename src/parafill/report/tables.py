"""HTML tables of results, shared by the report and the Jupyter displays:
:mod:`parafill.display.tables`, under the report's name (the model chain's displays
read them below the report)."""

from ..display.tables import (
    details_table,
    method_of,
    methods_table,
    montecarlo_html,
    montecarlo_table,
    notes_list,
    number,
    prediction_html,
    result_values,
    shown,
    stage_columns,
    stages_table,
    warning_notes,
)

__all__ = ["details_table", "method_of", "methods_table", "montecarlo_html",
           "montecarlo_table", "notes_list", "number", "prediction_html", "result_values",
           "shown", "stage_columns", "stages_table", "warning_notes"]
