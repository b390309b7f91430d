"""The riser-material catalogue: tubular nylon webbing, nylon cord and braided Kevlar
cord, each number with its citation.

The data live in ``risers.toml`` (a data file, in the style of ``canopies.toml``).
:func:`riser_material` gives one :class:`RiserMaterial`; :func:`riser_materials` gives
them all. The two-body method (:mod:`parafill.solve.two_body`) takes a riser's
stiffness from it as EA = rated load / elongation at rated load.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from typing import Any

from ..errors import InputError
from ..inputs import nearest

__all__ = ["DEFAULT_LINE_MATERIAL", "LBF_N", "RiserMaterial", "riser_material",
           "riser_materials", "riser_sources"]

#: The cord assumed for the suspension lines when a case gives no riser stiffness (the
#: two-body method, docs/two-body.md): MIL-C-5040H type III nylon.
DEFAULT_LINE_MATERIAL: str = "nylon-cord-type-iii"

#: One pound-force in newtons (exact: 0.45359237 kg x 9.80665 m/s^2).
LBF_N: float = 4.4482216152605

#: Numeric fields of an entry, in display order.
NUMERIC_FIELDS = ("rated_load_lbf", "elongation_at_rated_load", "elongation_at_break")


@dataclass(frozen=True)
class RiserMaterial:
    """One catalogue entry.

    key: catalogue key ("tubular-nylon-1-inch"); name: display name; rated_load_N [N]
    the rated (minimum breaking) strength; elongation_at_rated_load [-] the strain at
    it; elongation_at_break [-]; note: what the entry assumes; sources: field ->
    citation text; rated_load_lbf [lbf]: the rated load as printed.
    """

    key: str
    name: str
    rated_load_N: float
    elongation_at_rated_load: float
    elongation_at_break: float
    note: str = ""
    sources: dict[str, str] = field(default_factory=dict)
    rated_load_lbf: float = 0.0

    @property
    def stiffness_N(self) -> float:
        """EA [N] = rated load / elongation at rated load (a secant stiffness)."""
        return self.rated_load_N / self.elongation_at_rated_load


@cache
def _raw() -> dict[str, Any]:
    text = resources.files(__package__).joinpath("risers.toml").read_text(encoding="utf-8")
    return tomllib.loads(text)


def riser_sources() -> dict[str, str]:
    """Citation key -> full citation text."""
    return dict(_raw()["sources"])


@cache
def _materials() -> dict[str, RiserMaterial]:
    refs = riser_sources()
    out = {}
    for key, data in _raw()["materials"].items():
        cite = {f: refs[c] for f, c in data.get("cite", {}).items()}
        out[key] = RiserMaterial(
            key=key, name=str(data["name"]),
            rated_load_N=float(data["rated_load_lbf"]) * LBF_N,
            elongation_at_rated_load=float(data["elongation_at_rated_load"]),
            elongation_at_break=float(data["elongation_at_break"]),
            note=str(data.get("note", "")), sources=cite,
            rated_load_lbf=float(data["rated_load_lbf"]))
    return out


def riser_materials() -> tuple[RiserMaterial, ...]:
    """Every entry, in file order."""
    return tuple(_materials().values())


def riser_material(key: str) -> RiserMaterial:
    """The entry ``key``; InputError (field riser.material) naming the valid keys."""
    found = _materials()
    if key not in found:
        raise InputError("riser.material", key, "unknown riser material; valid: "
                         + ", ".join(found) + nearest(key, found))
    return found[key]
