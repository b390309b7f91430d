"""What a result field is, for the people reading it: its label and SI unit.

Every scalar output of a result class (:mod:`parafill.results`) carries a
:class:`Quantity` in its dataclass field's metadata (key :data:`QUANTITY`); the CLI
tables, the HTML report and the plots read it there (:mod:`parafill.labels`), so a new
result class, or a new method's result, is labelled by its own fields. The quantities
several result classes share are defined once below.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

#: Field metadata key: the field's :class:`Quantity`.
QUANTITY = "quantity"
#: Field metadata key: False keeps a field out of ``to_dict()`` (how it was solved, not
#: a result).
IN_JSON = "json"
#: Field metadata key of an array field: the :class:`Quantity` it is written under as a
#: time history (``--histories``, :mod:`parafill.report.histories`), beside the
#: histories every result class shares there (time, velocity, force, ...).
HISTORY = "history"


@dataclass(frozen=True)
class Quantity:
    """label: what the tables print ("fill time t_f"); unit: its SI unit as the tables
    print it ("s", "m^2", "-" for a number without a unit, "" for text or a yes/no);
    axis: the plot axis label, with its symbol and unit ("Fill time t_f [s]"), or None
    for the label, capitalised, with its unit in brackets; short: the column heading of
    a narrow table (a reefed canopy's stages), or None for the label."""

    label: str
    unit: str
    axis: str | None = None
    short: str | None = None

    @property
    def axis_label(self) -> str:
        """The plot axis label (:attr:`axis`, else derived from the label and unit)."""
        if self.axis is not None:
            return self.axis
        unit = self.unit or "-"
        return f"{self.label[:1].upper()}{self.label[1:]} [{unit}]"

    @property
    def heading(self) -> str:
        """The narrow-table heading (:attr:`short`, else the label)."""
        return self.short if self.short is not None else self.label


def of(quantity: Quantity) -> dict[str, Any]:
    """The field metadata carrying ``quantity``:
    ``fill_time_s: float = field(metadata=of(FILL_TIME))``."""
    return {QUANTITY: quantity}


def history(quantity: Quantity) -> dict[str, Any]:
    """The field metadata of an array written as a time history under ``quantity``:
    ``open_fraction_t: np.ndarray = field(metadata=history(OPEN_FRACTION))``."""
    return {HISTORY: quantity}


def setting(default: Any, quantity: Quantity | None = None) -> Any:
    """A dataclass field with ``default`` that ``to_dict()`` leaves out (a solver setting
    or a description of how the result was obtained; a result class may still add it
    in ``_extra``, labelled by ``quantity``)."""
    meta: dict[str, Any] = {IN_JSON: False}
    if quantity is not None:
        meta[QUANTITY] = quantity
    return field(default=default, metadata=meta)


# ---------------------------------------------------------------- shared quantities

FILL_TIME = Quantity("fill time t_f", "s", "Fill time t_f [s]", "t_f")
FILL_DISTANCE = Quantity("fill distance", "m", "Fill distance [m]")
VELOCITY_AT_FULL_INFLATION = Quantity("velocity at full inflation", "m/s",
                                      "Velocity at full inflation [m/s]")
PEAK_FORCE = Quantity("peak opening force", "N", "Peak opening force F_max [N]", "peak F")
PEAK_FORCE_TIME = Quantity("time of peak force", "s", "Time of peak force [s]", "t peak")
OPENING_SHOCK_FACTOR = Quantity("opening shock factor", "-", "Opening shock factor X [-]")
FILL_CONSTANT = Quantity("fill constant n", "-", "Fill constant n [-]", "n")
GROWTH_EXPONENT = Quantity("drag-area growth exponent j", "-")
STEADY_DESCENT_RATE = Quantity("steady descent rate", "m/s", "Steady descent rate [m/s]")
ALTITUDE_LOSS = Quantity("altitude lost to steady descent", "m",
                         "Height lost to steady descent [m]")
TIME_TO_STEADY_DESCENT = Quantity("time to steady descent (within 5 %)", "s",
                                  "Time to steady descent [s]")
DRAG_AREA = Quantity("drag area", "m^2", short="C_D S")
HORIZONTAL_DISTANCE = Quantity("horizontal distance before line stretch", "m")
GROUND_ALTITUDE = Quantity("ground altitude", "m")
