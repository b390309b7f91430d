"""Read and write case files (TOML). Units are parsed here and nowhere else."""

from __future__ import annotations

import math
import tomllib
from os import PathLike
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from ..catalogue.fill import fill_case
from ..errors import InputError
from ..inputs import (
    Canopy,
    Case,
    Deployment,
    Design,
    Drogue,
    ModelOptions,
    Payload,
    ReefingStage,
    Riser,
    ThreeStage,
    Wind,
    nearest,
)
from .fields import CASE_ONLY_FIELDS, FIELDS, LANDING_UNCERTAIN, UNIT_FIELDS, resolve
from .units import pure_number, to_si

_SECTIONS = ("canopy", "payload", "deployment", "model", "three_stage", "wind", "drogue",
             "reefing", "riser", "design", "uncertainty")
_DISTRIBUTION_PARAMS = ("mean", "std", "low", "high", "mode", "median")


#: The largest case file read [bytes] (a case is a few hundred bytes).
MAX_CASE_FILE_BYTES = 1_000_000


def read_case(path: str | Path) -> Case:
    """Read a TOML case file into a validated :class:`Case` (SI).

    UTF-8, with or without a byte-order mark. Anything else (a directory, a binary
    or non-UTF-8 file, TOML nested too deeply, a file over
    :data:`MAX_CASE_FILE_BYTES`) is an InputError naming the file.
    """
    if isinstance(path, bytes) or not isinstance(path, str | PathLike):
        raise InputError("case file", path, "must be a path (str or pathlib.Path), not "
                         f"the {type(path).__name__} {path!r}")
    p = Path(path)
    if p.is_dir():
        raise InputError("case file", str(p), "is a directory, not a case file")
    try:
        with p.open("rb") as f:
            raw = f.read(MAX_CASE_FILE_BYTES + 1)
    except FileNotFoundError:
        raise InputError("case file", str(p), "does not exist") from None
    except OSError as exc:
        raise InputError("case file", str(p),
                         f"cannot be read ({exc.strerror or exc})") from None
    if len(raw) > MAX_CASE_FILE_BYTES:
        raise InputError("case file", str(p), f"is larger than {MAX_CASE_FILE_BYTES} bytes; "
                         "a case file is a short TOML text")
    text = decode_case_text(raw, str(p))
    data = parse_case_text(text, str(p))
    data.setdefault("name", p.stem)
    return case_from_dict(data)


def decode_case_text(raw: bytes, where: str) -> str:
    """UTF-8 text of a case file (a leading byte-order mark is dropped)."""
    if b"\x00" in raw:
        raise InputError("case file", where, "is a binary file, not a TOML text")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError("case file", where, f"is not UTF-8 text (byte {exc.start}: "
                         f"{raw[exc.start:exc.start + 1]!r}); save it as UTF-8") from None


def parse_case_text(text: str, where: str = "case") -> dict[str, Any]:
    """The TOML text as a dict; InputError (not a traceback) for anything unreadable."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError("case file", where, f"is not valid TOML ({exc})") from None
    except RecursionError:
        raise InputError("case file", where, "is nested too deeply to be a case file "
                         "(arrays or tables inside each other hundreds of levels deep)") from None


#: The model class of each case-file table.
_MODELS: dict[str, type[BaseModel]] = {
    "canopy": Canopy, "payload": Payload, "deployment": Deployment, "model": ModelOptions,
    "three_stage": ThreeStage, "riser": Riser, "design": Design, "wind": Wind,
    "drogue": Drogue}

#: Keys written only when they differ from their default: they belong to the two-body
#: method, and a case that does not use them reads as it did before they existed.
_WRITTEN_WHEN_SET: frozenset[str] = frozenset({
    "payload.drag_area", "deployment.snatch_velocity", "model.two_body_inflation"})


def check_keys(data: Any) -> None:
    """Unknown keys first, before anything else is checked: each is reported as
    unknown, with the nearest valid key (difflib), not as some other key missing."""
    if not isinstance(data, dict):
        raise InputError("case", data, "must be a table")
    top = ("name", *_SECTIONS)
    for key in data:
        if key not in top:
            raise InputError(str(key), data[key], "unknown section or key" + (
                nearest(key, top) or f"; valid: {', '.join(top)}"))
    for section, model in _MODELS.items():
        if section in data:
            _check_table(data[section], section, model.model_fields)
    stages = data.get("reefing", [])
    if not isinstance(stages, list):
        raise InputError("reefing", stages, "must be an array of tables ([[reefing]])")
    for i, stage in enumerate(stages):
        _check_table(stage, f"reefing[{i}]", ReefingStage.model_fields)
    table = data.get("uncertainty", {})
    if not isinstance(table, dict):
        raise InputError("uncertainty", table, "must be a table of distributions")
    for key in table:
        _uncertain_spec(key)


def _check_table(table: Any, where: str, valid: Any) -> None:
    if not isinstance(table, dict):
        raise InputError(where, table, f"must be a table ([{where.split('[')[0]}])")
    for key in table:
        if key not in valid:
            raise InputError(f"{where}.{key}", table[key], "unknown key" + (
                nearest(key, valid) or f"; valid: {', '.join(valid)}"))




def _uncertain_spec(key: str) -> Any:
    if key in LANDING_UNCERTAIN:
        return CASE_ONLY_FIELDS[key]
    try:
        spec = resolve(key)
    except InputError:
        shorts = [p.rsplit(".", 1)[-1] for p in FIELDS if not p.startswith("reefing.")]
        raise InputError(f"uncertainty.{key}", None, "unknown key: not a numeric case key"
                         + (nearest(key, shorts) or f"; valid: {', '.join(shorts)}")) from None
    if spec.path.startswith("reefing."):
        raise InputError(f"uncertainty.{key}", None, "reefing stages cannot be dispersed")
    return spec


def _section_to_si(section: str, table: Any, field_prefix: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in table.items():
        spec = UNIT_FIELDS.get(f"{section}.{key}")
        if spec is None and section == "drogue":  # a drogue's canopy keys
            spec = UNIT_FIELDS.get(f"canopy.{key}")
        out[key] = value if spec is None else to_si(spec, value, f"{field_prefix}.{key}")
    return out


def _uncertainty_to_si(table: dict[str, Any]) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for key, dist in table.items():
        spec = _uncertain_spec(key)
        if not isinstance(dist, dict):
            raise InputError(f"uncertainty.{key}", dist, "must be a table like "
                             "{ distribution = \"normal\", mean = ..., std = ... }")
        entry: dict[str, Any] = {}
        for pk, pv in dist.items():
            where = f"uncertainty.{key}.{pk}"
            if pk in _DISTRIBUTION_PARAMS:
                entry[pk] = to_si(spec, pv, where)
            elif pk == "sigma":  # of ln X: a pure number whatever the input's unit
                entry[pk] = pure_number(pv, where)
            else:
                entry[pk] = pv
        out[spec.path] = entry
    return out


def case_from_dict(data: dict[str, Any]) -> Case:
    """A :class:`Case` from a nested dict as read from TOML (numbers SI, strings with units)."""
    check_keys(data)
    out: dict[str, Any] = {}
    if "name" in data:
        out["name"] = data["name"]
    for section in _MODELS:
        if section in data:
            out[section] = _section_to_si(section, data[section], section)
    if "reefing" in data:
        out["reefing"] = tuple(_section_to_si("reefing", st, f"reefing[{i}]")
                               for i, st in enumerate(data["reefing"]))
    if "uncertainty" in data:
        out["uncertainty"] = _uncertainty_to_si(data["uncertainty"])
    try:
        case = Case(**out)
    except InputError as exc:
        raise _as_written(exc, data) from None
    return _apply_catalogue(case)


def _as_written(exc: InputError, data: dict[str, Any]) -> InputError:
    """The error with the value as the user wrote it (e.g. "-3 ft"), not its SI form."""
    node: Any = data
    for part in exc.field.replace("[", ".").replace("]", "").split("."):
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, list) and part.isdigit() and int(part) < len(node):
            node = node[int(part)]
        else:
            return exc
    spec = UNIT_FIELDS.get(exc.field)
    if not isinstance(node, str) or spec is None:  # not a unit string: shown as given
        return exc
    unit = f" {spec.unit}" if spec.unit else ""
    return InputError(exc.field, node, f"{exc.valid} (read as {exc.value!r}{unit})")


def _apply_catalogue(case: Case) -> Case:
    """The input edge: every catalogue value a method may need filled into the case
    (:func:`parafill.catalogue.fill.fill_case`)."""

    return fill_case(case)


def case_to_toml(case: Case) -> str:
    """The case as TOML that :func:`case_from_dict` reads back to an equal case: SI
    numbers (units in comments), ``[[reefing]]`` stages and ``[uncertainty]``;
    values the catalogue filled are left out (``type`` brings them back) and a
    drag area derived from ``drag_coefficient`` is not written."""
    if not isinstance(case, Case):
        raise InputError("case", type(case).__name__, "must be a parafill.inputs.Case")
    lines = [f"name = {toml_string(case.name)}", ""]
    dump = case.model_dump(exclude_none=True)
    supplied = set(case.catalogue_supplied)
    for section in _MODELS:
        if section == "wind" and case.wind == Wind():
            continue
        defaults = _MODELS[section].model_fields
        table = {k: v for k, v in dump.get(section, {}).items()
                 if not (section == "canopy" and k in supplied)
                 and not (f"{section}.{k}" in _WRITTEN_WHEN_SET
                          and v == defaults[k].default)}
        if not table:
            continue
        lines.append(f"[{section}]")
        for key, value in table.items():
            spec = UNIT_FIELDS.get(f"{section}.{key}")
            unit = f"  # {spec.unit}" if spec is not None and spec.unit else ""
            lines.append(f"{key} = {toml_value(value)}{unit}")
        lines.append("")
    for stage in dump.get("reefing", ()):
        lines.append("[[reefing]]")
        lines.extend(f"{k} = {toml_value(v)}" for k, v in stage.items())
        lines.append("")
    if case.uncertainty:
        lines.append("[uncertainty]")
        for path, entry in case.uncertainty.items():
            inner = ", ".join(f"{k} = {toml_value(v)}" for k, v in entry.items())
            lines.append(f"{toml_string(path)} = {{ {inner} }}")
        lines.append("")
    return "\n".join(lines)


def toml_string(text: str) -> str:
    """``text`` as a TOML basic string (quotes, backslashes, control characters escaped)."""
    out = []
    for ch in text:
        if ch in '"\\':
            out.append("\\" + ch)
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def toml_value(value: Any) -> str:
    """A TOML literal for a case value (text, boolean or finite number)."""
    if isinstance(value, str):
        return toml_string(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float) and math.isfinite(value):
        return repr(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise InputError("case", value, "cannot be written as TOML (not text or a finite number)")
