"""Every public function, called with arguments of a wrong type, raises an InputError (a
ValueError) naming the field and the value, never a TypeError or AttributeError from
deep inside. Public: ``parafill.__all__`` and the ``__all__`` of the public packages
(the ones the API reference documents with their own ``__all__``)."""

from __future__ import annotations

import importlib
import inspect
import warnings
from collections.abc import Callable
from typing import Any

import pytest
from pydantic import BaseModel

from parafill.errors import InputError

PUBLIC_MODULES = (
    "parafill", "parafill.io", "parafill.records", "parafill.calibrate",
    "parafill.catalogue", "parafill.interop.openrocket", "parafill.interop.rocketpy",
    "parafill.report", "parafill.plotting", "parafill.solve.mass_balance",
    "parafill.solve.trajectory", "parafill.solve.two_body", "parafill.records.formats",
)


class Wrong:
    """A value of no type any parameter accepts."""

    def __repr__(self) -> str:
        return "<a wrong value>"


def public_callables() -> list[tuple[str, Callable[..., Any]]]:
    """(module.name, callable) of every function and input model in the modules'
    ``__all__`` (result containers, plain dataclasses, are not inputs: left out)."""
    found: dict[str, Callable[..., Any]] = {}
    for module_name in PUBLIC_MODULES:
        module = importlib.import_module(module_name)
        for name in module.__all__:
            obj = getattr(module, name)
            is_model = isinstance(obj, type) and issubclass(obj, BaseModel)
            if inspect.isfunction(obj) or is_model:
                found.setdefault(f"{obj.__module__}.{obj.__qualname__}", obj)
    return sorted(found.items())


def wrong_arguments(fn: Callable[..., Any]) -> tuple[list[Any], dict[str, Any]] | None:
    """Every required parameter a Wrong (positional ones by position), else the first
    parameter alone; None for a function without parameters."""
    params = [p for p in inspect.signature(fn).parameters.values()
              if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    if not params:
        return None
    required = [p for p in params if p.default is p.empty]
    chosen = required or params[:1]
    args = [Wrong() for p in chosen if p.kind != p.KEYWORD_ONLY]
    kwargs = {p.name: Wrong() for p in chosen if p.kind == p.KEYWORD_ONLY}
    return args, kwargs


CALLABLES = public_callables()


def test_the_walk_finds_the_public_functions() -> None:
    names = {name.rsplit(".", 1)[1] for name, _ in CALLABLES}
    assert {"predict", "solve_mass_balance", "run_sweep", "read_case", "find_events",
            "write_report", "fill_case", "Case"} <= names
    assert len(CALLABLES) > 40


@pytest.mark.parametrize(("name", "fn"), CALLABLES, ids=[n for n, _ in CALLABLES])
def test_a_wrong_type_is_an_input_error_naming_the_field(
        name: str, fn: Callable[..., Any], tmp_path: Any,
        monkeypatch: pytest.MonkeyPatch) -> None:
    call = wrong_arguments(fn)
    if call is None:
        pytest.skip(f"{name} takes no arguments")
    args, kwargs = call
    monkeypatch.chdir(tmp_path)  # a function that writes, writes nothing outside
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(InputError) as info:
            fn(*args, **kwargs)
    assert isinstance(info.value, ValueError)
    assert isinstance(info.value.field, str) and info.value.field, name
    assert "<a wrong value>" in str(info.value) or "Wrong" in str(info.value), str(info.value)
