"""What the catalogue filled in a case: :class:`CatalogueValues` (one case) and
:class:`FilledArrays` (many cases, column-wise).

The catalogue (:mod:`parafill.catalogue`) is read once, at the input edge: the case-file
reader, :func:`parafill.pipeline.predict` and the batch's row parser call
:func:`parafill.catalogue.fill.fill_case` (or ``fill_arrays``), which put every catalogue
value a method may need into the case: the canopy keys the case left out (on
:class:`parafill.inputs.Canopy`, listed in ``Case.catalogue_supplied``) and, here, the
values that are no case key -- Knacke's low-speed fill constant of the type, its
projected-diameter ratio, the riser material a case names (rated load, elongation), the
cord assumed for suspension lines without a given riser stiffness, where each filled key
came from and the note naming the filled values that are parafill's assumptions. The
solvers, the batch, the report and the LS-DYNA writer read these; none of them opens the
catalogue. Nothing the user gave is changed by the fill.

This module sits below :mod:`parafill.inputs` (which holds a :class:`CatalogueValues` in
``Case.catalogue``) and imports nothing of parafill's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict

__all__ = ["CatalogueValues", "FilledArrays", "FilledKey", "Material"]

_CONFIG = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class Material(BaseModel):
    """A riser material (or cord) of the riser-material catalogue, SI: key, name,
    rated_load [N] (the rated, minimum breaking, strength), rated_load_lbf [lbf] as
    printed, elongation_at_rated_load [-], elongation_at_break [-]."""

    model_config = _CONFIG

    key: str
    name: str
    rated_load: float
    rated_load_lbf: float
    elongation_at_rated_load: float
    elongation_at_break: float

    @property
    def stiffness(self) -> float:
        """EA [N] = rated load / elongation at rated load (a secant stiffness)."""
        return self.rated_load / self.elongation_at_rated_load


class FilledKey(BaseModel):
    """One canopy key the catalogue filled: key ("drag_area"), how it was derived
    ("C_D0 = 0.8 x pi/4 D0^2", "" for a value taken as printed) and the citations."""

    model_config = _CONFIG

    key: str
    how: str = ""
    sources: tuple[str, ...] = ()


class CatalogueValues(BaseModel):
    """Every catalogue value a method may need for one case (``Case.catalogue``).

    canopy_type, canopy_name: the type's key and display name (None: no type);
    low_speed_fill_constant: Knacke's dimensional low-speed n of the type (t_f = n
    D0/v^0.85, D0 in ft, v in ft/s; None where unpublished); projected_diameter_ratio
    [-] D_p/D0 of the type (None: unpublished); filled: each canopy key filled, with how
    and its citations; assumed: the filled keys whose values are parafill's assumptions;
    assumption_note: the sentence every result using one of those carries (None: none);
    riser_material: the material ``riser.material`` names (None: none named, or unknown);
    riser_material_error: why the named material could not be filled (the valid keys),
    None when it was; line_cord: the cord assumed for the suspension lines when a case
    gives no riser stiffness.
    """

    model_config = _CONFIG

    canopy_type: str | None = None
    canopy_name: str | None = None
    low_speed_fill_constant: float | None = None
    projected_diameter_ratio: float | None = None
    filled: tuple[FilledKey, ...] = ()
    assumed: tuple[str, ...] = ()
    assumption_note: str | None = None
    riser_material: Material | None = None
    riser_material_error: str | None = None
    line_cord: Material

    def keeping(self, supplied: tuple[str, ...], values: dict[str, float]) -> CatalogueValues:
        """These values for a case whose catalogue_supplied became ``supplied`` (a key
        the caller gave since is no longer the catalogue's); ``values``: the canopy's."""
        assumed = tuple(k for k in self.assumed if k in supplied)
        if assumed == self.assumed and all(f.key in supplied for f in self.filled):
            return self
        note = None if self.canopy_type is None else assumption_note(
            self.canopy_type, {k: values[k] for k in assumed})
        return self.model_copy(update={
            "filled": tuple(f for f in self.filled if f.key in supplied),
            "assumed": assumed, "assumption_note": note})


def assumption_note(canopy_type: str, values: dict[str, float]) -> str | None:
    """The note every result that uses a filled value that is parafill's assumption
    carries: ``values`` the assumed keys filled (None when there is none)."""
    if not values:
        return None
    shown = ", ".join(f"{k} = {v:g}" for k, v in values.items())
    are = "is parafill's assumption, not a published value" if len(values) == 1 else \
        "are parafill's assumptions, not published values"
    return (f"canopy.type {canopy_type!r}: {shown} {are} "
            "(none is published for this canopy; parafill canopies "
            "--json and docs/catalogue.md say what was taken instead): give them in the "
            "case to replace them")


FloatArray = NDArray[np.float64]
ObjectArray = NDArray[np.object_]


@dataclass
class FilledArrays:
    """:class:`CatalogueValues` for n rows, column-wise (NaN / None: not filled).

    low_speed_fill_constant; riser_rated_load [N], riser_elongation_at_rated_load,
    riser_elongation_at_break of the named riser material; riser_material_error (text);
    assumed: each row's assumed filled keys, comma-joined (None: none);
    assumption_note (text); line_cord: the cord assumed for suspension lines (one for
    every row; None when the arrays were not filled).
    """

    low_speed_fill_constant: FloatArray
    riser_rated_load: FloatArray
    riser_elongation_at_rated_load: FloatArray
    riser_elongation_at_break: FloatArray
    riser_material_error: ObjectArray
    assumed: ObjectArray
    assumption_note: ObjectArray
    line_cord: Material | None = None

    @classmethod
    def empty(cls, n: int) -> FilledArrays:
        """n rows with nothing filled."""
        def nan() -> FloatArray:
            return np.full(n, np.nan)

        def none() -> ObjectArray:
            return np.full(n, None, dtype=object)

        return cls(nan(), nan(), nan(), nan(), none(), none(), none())

    @classmethod
    def of(cls, values: CatalogueValues | None) -> FilledArrays:
        """The one-row arrays of a case's values (None: nothing filled)."""
        out = cls.empty(1)
        if values is None:
            return out
        if values.low_speed_fill_constant is not None:
            out.low_speed_fill_constant[0] = values.low_speed_fill_constant
        mat = values.riser_material
        if mat is not None:
            out.riser_rated_load[0] = mat.rated_load
            out.riser_elongation_at_rated_load[0] = mat.elongation_at_rated_load
            out.riser_elongation_at_break[0] = mat.elongation_at_break
        out.riser_material_error[0] = values.riser_material_error
        out.assumed[0] = ",".join(values.assumed) or None
        out.assumption_note[0] = values.assumption_note
        out.line_cord = values.line_cord
        return out

    @property
    def riser_stiffness(self) -> FloatArray:
        """EA [N] of the named material per row (NaN: none filled)."""
        return self.riser_rated_load / self.riser_elongation_at_rated_load
