"""What an OpenRocket design says about the connection and the canopy's own mass.

The two-body method (docs/two-body.md) needs the riser between the canopy and the body
below it (``[riser]``: length, stiffness) and the canopy's mass (``canopy.mass``). An
``.ork`` design holds both, per recovery device:

- a ``<shockcord>`` component (OpenRocket's ``ShockCord``; saved by
  ``ShockCordSaver.java``) with ``<cordlength>`` [m] and a line ``<material>`` whose
  ``density`` attribute is its linear density [kg/m]. The cord is tied to no parachute
  in the file ("it functions only as a mass component", as the examples' comment
  says); parafill takes the shock cord that sits beside the parachute, in the same
  parent component (the same ``<subcomponents>``), as its riser;
- the ``<parachute>``'s ``<linecount>``, ``<linelength>`` [m] and ``<linematerial>``
  (linear density [kg/m]), its canopy ``<material>`` (areal density [kg/m^2]) and an
  optional ``<overridemass>`` [kg].

The parachute's mass is OpenRocket's: the override where the design gives one, else
``RecoveryDevice.getComponentMass`` (canopy area pi D^2/4 times the surface density)
plus ``Parachute.getComponentMass``'s lines (line count x line length x line density)
(OpenRocket source, core/src/main/java/info/openrocket/core/rocketcomponent/, the
two files). A shock cord's own mass (``ShockCord.getComponentMass``: density x length)
is part of the riser, not of the canopy, and stays in payload.mass only.

The riser's stiffness comes from the material's name where the name is a material of
parafill's riser-material catalogue (:data:`CATALOGUE_MATERIALS`, matched exactly, not
by likeness); OpenRocket gives no strength or elongation of its line materials, and no
stiffness was found published for the others (elastic cords, rubber bands, Kevlar
threads by size, Spectra lines, carpet thread). For those the case gets the cord's
length and no stiffness, and the two-body method's stated default applies; the output
says so. A parachute with no shock cord beside it gets no ``[riser]`` at all: the
connection is then the suspension lines (canopy.suspension_line_length from
``<linelength>``), the two-body method's default.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from xml.etree.ElementTree import Element

from ..errors import InputError
from ._ork_format import MAX_ORK_NUMBER, document_bytes

#: OpenRocket line-material names (as its material database spells them, compared with
#: runs of spaces collapsed and letters lower-cased) -> the riser-material catalogue
#: key of the same material. Only exact matches: a tubular nylon of another width or a
#: Kevlar cord of unknown rating is not mapped.
CATALOGUE_MATERIALS: dict[str, str] = {
    "tubular nylon (14 mm, 9/16 in)": "tubular-nylon-9-16-inch",
    "tubular nylon (25 mm, 1 in)": "tubular-nylon-1-inch",
}

#: ``--canopy-type`` value: the catalogue type the parachute's name names.
AUTO_CANOPY_TYPE = "auto"

#: Words of a parachute's name (lower-cased) -> the catalogue type they name; the
#: rocketry vendors' canopies, whose names say what they are.
NAMED_TYPES: tuple[tuple[str, str], ...] = (("elliptical", "elliptical"),
                                            ("toroidal", "toroidal"), ("iris", "toroidal"))


def canopy_type_for(name: str, default: str) -> tuple[str, str]:
    """The catalogue type of a parachute by its name ("Elliptical 12-Gore 42in" ->
    elliptical), else ``default``; and the note saying which and why."""
    lowered = name.lower()
    for word, key in NAMED_TYPES:
        if re.search(rf"\b{word}\b", lowered):
            return key, f"canopy.type {key!r}: its name says {word!r}"
    return default, (f"canopy.type {default!r}: its name names no catalogue type "
                     "(--canopy-type chooses one)")


#: The sentence stating what a shock cord of an unmapped material gets.
NO_STIFFNESS = ("no stiffness is published for this material (OpenRocket stores only "
                "its linear density): riser.stiffness is left to the two-body method's "
                "stated default")


@dataclass(frozen=True)
class Line:
    """A line material: name as saved, linear density [kg/m] (None when not given)."""

    name: str
    linear_density_kg_m: float | None


@dataclass(frozen=True)
class ShockCord:
    """One ``<shockcord>``: name, id, length_m [m], material."""

    name: str
    id: str
    length_m: float | None
    material: Line | None


@dataclass(frozen=True)
class ParachuteRecovery:
    """What the design says of one parachute's connection and mass.

    shock_cord: the cord beside it (None: none); line_count, line_length_m [m],
    line_material; mass_kg [kg] OpenRocket's component mass and mass_source
    ("override": the design's override; "computed": canopy area x surface density +
    lines x line density; None: no mass)."""

    parachute_id: str
    shock_cord: ShockCord | None
    line_count: int | None
    line_length_m: float | None
    line_material: Line | None
    mass_kg: float | None
    mass_source: str | None


def _material_key(name: str) -> str:
    return re.sub(r"\s+", " ", name).strip().lower()


def _float(text: str | None) -> float | None:
    """A number as OpenRocket writes it ("0.4", "auto 0.4"); None when absent, not a
    finite number or beyond MAX_ORK_NUMBER (the format reader reports those of the
    fields it reads)."""
    if text is None or not text.strip():
        return None
    try:
        value = float(text.strip().split()[-1])
    except ValueError:
        return None
    return value if math.isfinite(value) and abs(value) <= MAX_ORK_NUMBER else None


def _line(elem: Element | None) -> Line | None:
    if elem is None or not (elem.text or "").strip():
        return None
    return Line((elem.text or "").strip(), _float(elem.get("density")))


def _shock_cord(elem: Element) -> ShockCord:
    return ShockCord(name=(elem.findtext("name") or "Shock cord").strip(),
                     id=(elem.findtext("id") or "").strip(),
                     length_m=_float(elem.findtext("cordlength")),
                     material=_line(elem.find("material")))


def parachute_mass(elem: Element) -> tuple[float | None, str | None]:
    """OpenRocket's component mass of a ``<parachute>`` [kg] and where it came from."""
    override = _float(elem.findtext("overridemass"))
    if override is not None and override > 0:
        return override, "override"
    diameter = _float(elem.findtext("diameter"))
    surface = elem.find("material")
    areal = None if surface is None else _float(surface.get("density"))
    if diameter is None or areal is None:
        return None, None
    mass = math.pi * (diameter / 2.0) ** 2 * areal  # RecoveryDevice.getComponentMass
    count, length = _float(elem.findtext("linecount")), _float(elem.findtext("linelength"))
    line = _line(elem.find("linematerial"))
    if count and length and line is not None and line.linear_density_kg_m is not None:
        mass += count * length * line.linear_density_kg_m  # Parachute.getComponentMass
    return (mass, "computed") if mass > 0 else (None, None)


def _siblings(rocket: Element) -> Iterator[tuple[Element, list[Element]]]:
    """Each ``<parachute>`` with the components beside it (its ``<subcomponents>``)."""
    for parent in rocket.iter("subcomponents"):
        children = list(parent)
        for child in children:
            if child.tag == "parachute":
                yield child, children


def recovery_of(root: Element) -> dict[str, ParachuteRecovery]:
    """parachute id -> :class:`ParachuteRecovery`, from the parsed ``<openrocket>``."""
    rocket = root.find("rocket")
    out: dict[str, ParachuteRecovery] = {}
    if rocket is None:
        return out
    for chute, beside in _siblings(rocket):
        cords = [_shock_cord(e) for e in beside if e.tag == "shockcord"]
        count = _float(chute.findtext("linecount"))
        length = _float(chute.findtext("linelength"))
        mass, source = parachute_mass(chute)
        pid = (chute.findtext("id") or "").strip()
        out[pid] = ParachuteRecovery(
            parachute_id=pid, shock_cord=cords[0] if cords else None,
            line_count=None if count is None else int(count),
            line_length_m=length if length and length > 0 else None,
            line_material=_line(chute.find("linematerial")), mass_kg=mass,
            mass_source=source)
    return out


def read_recovery(path: str | Path) -> dict[str, ParachuteRecovery]:
    """:func:`recovery_of` an OpenRocket file (zip, gzip or plain XML), parsed with
    defusedxml (no entity, no external reference is resolved)."""
    import defusedxml.ElementTree as DET
    from defusedxml import DefusedXmlException

    data = document_bytes(path)
    try:
        root = DET.fromstring(data)
    except (DET.ParseError, DefusedXmlException) as exc:
        raise InputError("file", str(path), f"not a readable OpenRocket document ({exc})"
                         ) from None
    return recovery_of(root)


def case_keys(recovery: ParachuteRecovery | None, payload_mass_kg: float
              ) -> tuple[dict[str, Any], tuple[str, ...]]:
    """The case keys the design gives for the two-body method ("riser.length",
    "riser.material", "canopy.mass"; SI), and the notes saying where each came from
    or what is left to a default. payload_mass_kg: the mass the canopy hangs (the
    canopy's own mass must be less)."""
    if recovery is None:
        return {}, ()
    keys: dict[str, Any] = {}
    notes: list[str] = []
    cord = recovery.shock_cord
    if cord is None:
        lines = recovery.line_material.name if recovery.line_material else "not given"
        notes.append("no shock cord beside this parachute in the design: no [riser]; the "
                     "connection is the suspension lines (line material "
                     f"{lines!r}), the two-body method's stated default")
    elif cord.length_m is None or cord.length_m <= 0:
        notes.append(f"shock cord {cord.name!r} has no length in the design: no [riser]")
    else:
        keys["riser.length"] = cord.length_m
        material = cord.material.name if cord.material else None
        mapped = CATALOGUE_MATERIALS.get(_material_key(material)) if material else None
        if mapped is not None:
            keys["riser.material"] = mapped
            notes.append(f"riser: shock cord {cord.name!r}, {cord.length_m:g} m of "
                         f"{material!r} (riser-material catalogue: {mapped})")
        else:
            notes.append(f"riser: shock cord {cord.name!r}, {cord.length_m:g} m of "
                         f"{material or 'an unnamed material'!r}; {NO_STIFFNESS}")
    if recovery.mass_kg is not None:
        if recovery.mass_kg < payload_mass_kg:
            keys["canopy.mass"] = recovery.mass_kg
            how = ("the design's mass override" if recovery.mass_source == "override"
                   else "OpenRocket's component mass: canopy area x fabric density + lines")
            notes.append(f"canopy.mass = {recovery.mass_kg:.4g} kg ({how})")
        else:
            notes.append(f"the parachute's mass in the design, {recovery.mass_kg:.4g} kg, "
                         f"is not less than the mass it hangs ({payload_mass_kg:.4g} kg): "
                         "canopy.mass not set")
    return keys, tuple(notes)
