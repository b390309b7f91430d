"""The canopy catalogue: published canopy data by type, each number with its citation.

The data live in ``canopies.toml`` (a data file, not code). :func:`lookup` gives one
:class:`CanopyType`; :func:`all_types` gives them all; :func:`fill_case`
(:mod:`parafill.catalogue.fill`, the input edge) fills the canopy keys a case left out
when it names ``[canopy] type``, and every other catalogue value a method may need.

Conventions (see ``docs/catalogue.md``): drag coefficients are on the nominal area
S0 = pi D0^2/4; ``opening_force_coefficient`` is C_x at infinite mass;
``fill_constant`` is n of t_f = n D0 / v_L (None where unpublished);
``growth_exponent`` is j of C_D S ~ (t/t_f)^j (Pflanz).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from typing import Any

from ..errors import InputError, check_type
from ..inputs import Case

__all__ = ["CanopyType", "all_types", "assumed_supplied", "assumption_note", "fill_arrays",
           "fill_case", "fill_from_catalogue", "lookup", "sources", "type_keys"]

#: Numeric catalogue fields, in display order.
NUMERIC_FIELDS = (
    "drag_coefficient_range",
    "drag_coefficient",
    "opening_force_coefficient_range",
    "opening_force_coefficient",
    "fill_constant",
    "low_speed_fill_constant",
    "growth_exponent",
    "line_length_ratio",
    "projected_diameter_ratio_range",
    "projected_diameter_ratio",
)


@dataclass(frozen=True)
class CanopyType:
    """One catalogue entry. Dimensionless throughout.

    key: catalogue key ("flat-circular"); name: display name; canopy_class: "solid"
    or "slotted"; drag_coefficient_range: (lo, hi) of C_D0 on S0 as printed;
    drag_coefficient: typical C_D0 used; opening_force_coefficient: C_x (infinite
    mass); fill_constant: n or None; growth_exponent: j; line_length_ratio: typical
    L_s/D0; projected_diameter_ratio: D_p/D0; sources: field -> citation text;
    alternatives: field -> (value, citation) where another source disagrees;
    low_speed_fill_constant: Knacke's dimensional n of t_f = n D0/v^0.85 (D0 in ft,
    v in ft/s), or None. opening_force_coefficient and projected_diameter_ratio are
    None where nothing is published (the vendor-rated rocketry canopies).
    reference_area: what C_D0 is referred to ("nominal": S0 = pi D0^2/4 of the cloth
    area; "named diameter": pi D^2/4 of the diameter the vendor names the canopy by).
    assumed: the fields whose values are parafill's assumptions, not published (their
    sources say what was taken instead); every result that uses one says so
    (:func:`assumption_note`).
    """

    key: str
    name: str
    canopy_class: str
    drag_coefficient_range: tuple[float, float]
    drag_coefficient: float
    opening_force_coefficient: float | None
    fill_constant: float | None
    growth_exponent: float
    line_length_ratio: float
    projected_diameter_ratio: float | None
    sources: dict[str, str] = field(default_factory=dict)
    opening_force_coefficient_range: tuple[float, float] | None = None
    projected_diameter_ratio_range: tuple[float, float] | None = None
    alternatives: dict[str, tuple[Any, str]] = field(default_factory=dict)
    #: Knacke's dimensional low-speed constant (t_f = n D0/v^0.85, ft and ft/s), or None.
    low_speed_fill_constant: float | None = None
    reference_area: str = "nominal"
    assumed: tuple[str, ...] = ()

    def drag_area(self, nominal_diameter: float) -> float:
        """(C_D S) [m^2] = C_D0 * pi/4 * D0^2 for a nominal diameter D0 [m]."""
        return self.drag_coefficient * math.pi / 4.0 * nominal_diameter**2

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: every field, ranges as lists, with its citations."""
        out: dict[str, Any] = {"key": self.key, "name": self.name, "class": self.canopy_class,
                               "reference_area": self.reference_area}
        for name in NUMERIC_FIELDS:
            value = getattr(self, name)
            out[name] = list(value) if isinstance(value, tuple) else value
        out["sources"] = dict(self.sources)
        if self.alternatives:
            out["alternatives"] = {k: {"value": v, "source": s}
                                   for k, (v, s) in self.alternatives.items()}
        if self.assumed:  # field -> why its value is an assumption (its source text)
            out["assumed"] = {f: self.sources.get(f, "") for f in self.assumed}
        return out


def _pair(value: Any) -> tuple[float, float] | None:
    if value is None:
        return None
    lo, hi = value
    return (float(lo), float(hi))


@cache
def _raw() -> dict[str, Any]:
    text = resources.files(__package__).joinpath("canopies.toml").read_text(encoding="utf-8")
    return tomllib.loads(text)


def sources() -> dict[str, str]:
    """Citation key -> full citation text."""
    return dict(_raw()["sources"])


def _entry(key: str, data: dict[str, Any]) -> CanopyType:
    refs = sources()
    cite = {f: refs[c] for f, c in data.get("cite", {}).items()}
    alts = {f: (a["value"], refs.get(a["source"], a["source"]))
            for f, a in data.get("alternatives", {}).items()}
    fill = data.get("fill_constant")
    low = data.get("low_speed_fill_constant")
    cx = data.get("opening_force_coefficient")
    dp = data.get("projected_diameter_ratio")
    return CanopyType(
        key=key,
        name=str(data["name"]),
        canopy_class=str(data["class"]),
        drag_coefficient_range=_pair(data["drag_coefficient_range"]) or (0.0, 0.0),
        drag_coefficient=float(data["drag_coefficient"]),
        opening_force_coefficient=None if cx is None else float(cx),
        fill_constant=None if fill is None else float(fill),
        growth_exponent=float(data["growth_exponent"]),
        line_length_ratio=float(data["line_length_ratio"]),
        projected_diameter_ratio=None if dp is None else float(dp),
        sources=cite,
        opening_force_coefficient_range=_pair(data.get("opening_force_coefficient_range")),
        projected_diameter_ratio_range=_pair(data.get("projected_diameter_ratio_range")),
        alternatives=alts,
        low_speed_fill_constant=None if low is None else float(low),
        reference_area=str(data.get("reference_area", "nominal")),
        assumed=tuple(str(f) for f in data.get("assumed", ())),
    )


@cache
def _types() -> dict[str, CanopyType]:
    return {key: _entry(key, data) for key, data in _raw()["canopies"].items()}


def type_keys() -> tuple[str, ...]:
    """Every catalogue key, in file order."""
    return tuple(_types())


def all_types() -> tuple[CanopyType, ...]:
    """Every catalogue entry, in file order."""
    return tuple(_types().values())


def lookup(type_key: str) -> CanopyType:
    """The catalogue entry for ``type_key`` (e.g. "flat-circular").

    Raises InputError naming the valid types when the key is unknown.
    """
    types = _types()
    if type_key not in types:
        raise InputError("canopy.type", type_key, "unknown canopy type; valid: "
                         + ", ".join(types))
    return types[type_key]


def assumed_supplied(case: Case) -> tuple[str, ...]:
    """The canopy keys the catalogue filled in ``case`` with a value that is parafill's
    assumption, not a published one (the type's ``assumed`` fields)."""
    check_type(case, Case, "case", "a parafill.Case")
    if case.canopy.type is None:
        return ()
    entry = lookup(case.canopy.type)
    return tuple(k for k in entry.assumed if k in case.catalogue_supplied)


def assumption_note(case: Case) -> str | None:
    """The note every result that uses an assumed catalogue value carries (None when
    the case uses none; :func:`parafill.catalogue.fill.catalogue_values`)."""
    check_type(case, Case, "case", "a parafill.Case")
    return catalogue_values(case).assumption_note


# The input edge's fill (catalogue.fill reads the entries above).
from .fill import catalogue_values, fill_arrays, fill_case  # noqa: E402

#: The former name of :func:`parafill.catalogue.fill.fill_case`.
fill_from_catalogue = fill_case
