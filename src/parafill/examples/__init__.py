"""Worked examples shipped with parafill, as case files."""

from __future__ import annotations

from importlib import resources

from ..errors import InputError
from ..inputs import Case
from ..io.case_file import case_from_dict

EXAMPLES = {"c9": "c9.toml"}


def example_text(name: str) -> str:
    """The TOML text of a shipped example."""
    if name not in EXAMPLES:
        raise InputError("example", name, f"unknown example; available: {', '.join(EXAMPLES)}")
    return resources.files(__package__).joinpath(EXAMPLES[name]).read_text(encoding="utf-8")


def example_case(name: str) -> Case:
    """The shipped example as a validated :class:`parafill.inputs.Case`."""
    import tomllib

    data = tomllib.loads(example_text(name))
    return case_from_dict(data)
