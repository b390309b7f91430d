"""Names, units and references the report prints: :mod:`parafill.display.labels`, under
the report's name (the model chain's displays read them below the report)."""

from ..display.labels import (
    ATMOSPHERE_REFERENCE,
    COMPARED,
    method_title,
    pretty_unit,
    result_label,
    result_unit,
    unit_of_key,
)

__all__ = ["ATMOSPHERE_REFERENCE", "COMPARED", "method_title", "pretty_unit", "result_label",
           "result_unit", "unit_of_key"]
