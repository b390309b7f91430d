"""The input edge's catalogue fill: :func:`fill_case` for a Case, :func:`fill_arrays` for
many rows (column-wise, one catalogue look-up per distinct type and material).

Both put every catalogue value a method may need into the case, so that nothing below
the input edge opens the catalogue: the canopy keys a case naming ``canopy.type`` left
out (drag_area = C_D0 pi/4 D0^2, suspension_line_length = L_s/D0 x D0, fill_constant,
opening_force_coefficient, growth_exponent; never effective_porosity, and never a value
the user gave), listed in ``catalogue_supplied``; and the values that are no case key
(:class:`parafill.filled.CatalogueValues`): Knacke's low-speed n and the projected-
diameter ratio of the type, the riser material ``riser.material`` names, the cord
assumed for suspension lines, where each filled key came from and the assumption note.
The data and their citations: ``canopies.toml``, ``risers.toml`` (docs/catalogue.md).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError, check_attributes, check_type
from ..filled import CatalogueValues, FilledKey, Material, assumption_note
from ..inputs import Case
from . import CanopyType, lookup, type_keys
from .risers import DEFAULT_LINE_MATERIAL, RiserMaterial, riser_material

if TYPE_CHECKING:
    from ..case_arrays import CaseArrays

__all__ = ["CATALOGUE_KEYS", "catalogue_values", "fill_arrays", "fill_case", "known_types",
           "material"]

#: Canopy keys the catalogue fills where a case leaves them out (never effective_porosity).
CATALOGUE_KEYS = ("drag_area", "suspension_line_length", "fill_constant",
                  "opening_force_coefficient", "growth_exponent")
#: The catalogue field each filled canopy key is taken from (its citation's key).
_FIELD = {"drag_area": "drag_coefficient", "suspension_line_length": "line_length_ratio"}


def material(entry: RiserMaterial) -> Material:
    """A riser-catalogue entry as the case carries it."""
    return Material(key=entry.key, name=entry.name, rated_load=entry.rated_load_N,
                    rated_load_lbf=entry.rated_load_lbf,
                    elongation_at_rated_load=entry.elongation_at_rated_load,
                    elongation_at_break=entry.elongation_at_break)


def _offer(entry: CanopyType, d0: Any) -> dict[str, Any]:
    """The value of each catalogue key for nominal diameter(s) d0 [m] (None: unpublished)."""
    return {"drag_area": entry.drag_area(d0),
            "suspension_line_length": entry.line_length_ratio * d0,
            "fill_constant": entry.fill_constant,
            "opening_force_coefficient": entry.opening_force_coefficient,
            "growth_exponent": entry.growth_exponent}


def _filled_key(entry: CanopyType, key: str) -> FilledKey:
    """How ``key`` was derived from ``entry`` and its citations (what the report shows)."""
    used = [entry.sources.get(_FIELD.get(key, key), "")]
    how = ""
    if key == "drag_area":
        used.insert(0, entry.sources.get("drag_coefficient_range", ""))
        how = f"C_D0 = {entry.drag_coefficient:g} \u00d7 \u03c0/4 D0\u00b2"
    elif key == "suspension_line_length":
        how = f"L_s/D0 = {entry.line_length_ratio:g} \u00d7 D0"
    return FilledKey(key=key, how=how, sources=tuple(c for c in used if c))


def _note(entry: CanopyType, keys: tuple[str, ...], values: dict[str, Any]) -> str | None:
    """The assumption note of a case whose assumed filled ``keys`` hold ``values``."""
    return assumption_note(entry.key, {k: values[k] for k in keys})


def _riser(key: str | None) -> tuple[Material | None, str | None]:
    """(the named material, or None; the reason it is unknown, or None)."""
    if key is None:
        return None, None
    try:
        return material(riser_material(key)), None
    except InputError as exc:
        return None, exc.valid


def catalogue_values(case: Case) -> CatalogueValues:
    """The :class:`~parafill.filled.CatalogueValues` of an already filled ``case``
    (its canopy keys as they stand, ``catalogue_supplied`` as it is)."""
    mat, why = _riser(case.riser.material)
    cord = material(riser_material(DEFAULT_LINE_MATERIAL))
    if case.canopy.type is None:
        return CatalogueValues(riser_material=mat, riser_material_error=why, line_cord=cord)
    entry = lookup(case.canopy.type)
    supplied = case.catalogue_supplied
    assumed = tuple(k for k in entry.assumed if k in supplied)
    values = {k: float(getattr(case.canopy, k)) for k in assumed}
    return CatalogueValues(
        canopy_type=entry.key, canopy_name=entry.name,
        low_speed_fill_constant=entry.low_speed_fill_constant,
        projected_diameter_ratio=entry.projected_diameter_ratio,
        filled=tuple(_filled_key(entry, k) for k in supplied), assumed=assumed,
        assumption_note=_note(entry, assumed, values), riser_material=mat,
        riser_material_error=why, line_cord=cord)


def fill_case(case: Case) -> Case:
    """``case`` with every catalogue value a method may need (module docstring).

    The canopy keys a typed case left out are filled (and listed in
    ``catalogue_supplied``), and ``catalogue`` holds the values that are no case key.
    Raises InputError naming the valid types for an unknown ``canopy.type`` (an
    unknown ``riser.material`` is said by the methods that need it). A case filled
    already is returned as it is.
    """
    check_type(case, Case, "case", "a parafill.Case")
    if case.canopy.type is not None:
        entry = lookup(case.canopy.type)
        missing = {k: v for k, v in _offer(entry, case.canopy.nominal_diameter).items()
                   if v is not None and getattr(case.canopy, k) is None}
        if missing:
            data = case.model_dump()
            supplied = list(case.catalogue_supplied)
            for key, value in missing.items():
                data["canopy"][key] = value
                if key not in supplied:
                    supplied.append(key)
            data["catalogue_supplied"] = tuple(supplied)
            case = Case(**data)
    values = catalogue_values(case)
    if case.catalogue == values:
        return case
    return case.model_copy(update={"catalogue": values})


def known_types(texts: NDArray[np.object_]) -> NDArray[np.bool_]:
    """Rows whose text names a catalogue canopy type."""
    import pandas as pd  # the batch's arrays only: a case file's start-up loads no pandas

    codes, names = pd.factorize(texts)  # one hash pass; None is code -1
    return np.append(np.isin(np.asarray(names, dtype=object), list(type_keys())),
                     False)[codes]


def _factorized(texts: NDArray[np.object_], rows: NDArray[np.bool_]
                ) -> list[tuple[str, NDArray[np.intp]]]:
    """(each distinct text on ``rows``, the indices of the rows holding it)."""
    import pandas as pd  # as known_types

    masked = np.array(texts, dtype=object)
    masked[~rows] = None
    codes, names = pd.factorize(masked)  # one hash pass; None is code -1
    order = np.argsort(codes, kind="stable")
    ends = np.searchsorted(codes[order], np.arange(len(names) + 1), side="left")
    return [(str(names[c]), order[ends[c]:ends[c + 1]]) for c in range(len(names))]


def fill_arrays(arrays: CaseArrays, rows: NDArray[np.bool_] | None = None) -> None:
    """:func:`fill_case` on the ``rows`` of ``arrays`` (default: the active ones), in
    place and column-wise: each canopy key of :data:`CATALOGUE_KEYS` a row naming a
    known type left out gets the entry's value (a constant the entry lacks stays not
    given) and is marked in ``catalogue_supplied``; ``arrays.filled`` gets the values
    that are no case key. Rows naming an unknown type are left as they are (the caller
    says so, through the row's Case)."""
    check_attributes(arrays, ("n", "active", "filled", "values"), "arrays",
                     "a parafill CaseArrays")
    n = arrays.n
    rows = arrays.active.copy() if rows is None else np.asarray(rows, dtype=bool)
    filled = arrays.filled
    filled.line_cord = material(riser_material(DEFAULT_LINE_MATERIAL))
    v = arrays.values
    d0 = v["canopy.nominal_diameter"]
    known_types = set(type_keys())
    for key, idx in _factorized(arrays.text["canopy.type"], rows):
        if key not in known_types:
            continue
        entry = lookup(key)
        for name, value in _offer(entry, d0[idx]).items():
            if value is None:
                continue
            column = v[f"canopy.{name}"]
            empty = np.isnan(column[idx])
            column[idx[empty]] = np.broadcast_to(value, idx.shape)[empty]
            mask = arrays.catalogue_supplied.setdefault(name, np.zeros(n, dtype=bool))
            mask[idx[empty]] = True
        if entry.low_speed_fill_constant is not None:
            filled.low_speed_fill_constant[idx] = entry.low_speed_fill_constant
        _assumed(arrays, entry, idx)
    for key, at in _factorized(arrays.text["riser.material"], rows):
        mat, why = _riser(key)
        if mat is None:
            filled.riser_material_error[at] = why
            continue
        filled.riser_rated_load[at] = mat.rated_load
        filled.riser_elongation_at_rated_load[at] = mat.elongation_at_rated_load
        filled.riser_elongation_at_break[at] = mat.elongation_at_break


def _assumed(arrays: CaseArrays, entry: CanopyType, idx: NDArray[np.intp]) -> None:
    """The assumed keys and assumption note of the rows ``idx`` of one type."""
    if not entry.assumed:
        return
    masks = [arrays.supplied(k)[idx] for k in entry.assumed]
    combos, inverse = np.unique(np.stack(masks, axis=1), axis=0, return_inverse=True)
    inverse = np.asarray(inverse).ravel()
    for c, combo in enumerate(combos.tolist()):
        keys = tuple(k for k, on in zip(entry.assumed, combo, strict=True) if on)
        if not keys:
            continue
        at = idx[inverse == c]
        arrays.filled.assumed[at] = ",".join(keys)
        values = {k: arrays.values[f"canopy.{k}"][at] for k in keys}
        for value, rows_of in _distinct_rows(values, keys):
            arrays.filled.assumption_note[at[rows_of]] = _note(entry, keys, value)


def _distinct_rows(values: dict[str, NDArray[np.float64]], keys: tuple[str, ...]
                   ) -> list[tuple[dict[str, float], NDArray[np.bool_]]]:
    """Each distinct combination of the ``keys``' values, with the rows holding it."""
    table = np.stack([values[k] for k in keys], axis=1)
    unique, inverse = np.unique(table, axis=0, return_inverse=True)
    inverse = np.asarray(inverse).ravel()
    return [(dict(zip(keys, map(float, u), strict=True)), inverse == i)
            for i, u in enumerate(unique.tolist())]
