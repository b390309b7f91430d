"""The table of case keys, :mod:`parafill.fields`, under its edge's name: the file
readers and writers (``parafill.io``) and their callers import it from here."""

from ..fields import (
    CASE_ONLY_FIELDS,
    COLUMNS,
    FIELDS,
    LANDING_UNCERTAIN,
    PREFERRED_SHORT,
    TEXT_FIELDS,
    UNIT_FIELDS,
    FieldSpec,
    resolve,
)

__all__ = ["CASE_ONLY_FIELDS", "COLUMNS", "FIELDS", "LANDING_UNCERTAIN", "PREFERRED_SHORT",
           "TEXT_FIELDS", "UNIT_FIELDS", "FieldSpec", "resolve"]
