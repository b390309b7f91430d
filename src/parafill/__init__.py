"""parafill: parachute inflation - fill time, fill distance and opening loads.

Quick start::

    import parafill
    case = parafill.example_case("c9")            # or parafill.read_case("c9.toml")
    pred = parafill.predict(case)                 # every method that can run
    pred.results["mass_balance"].fill_time_s
    parafill.solve_mass_balance(case).velocity_m_s

The public API: cases (:class:`Case` and its parts, :func:`read_case`,
:func:`example_case`), :func:`predict` and :class:`Prediction`, the one-case solvers
(:func:`solve_mass_balance`, :func:`solve_trajectory`), many cases (:func:`run_batch`,
:func:`run_sweep` with :func:`vary`, :func:`run_montecarlo`), the method registry
(:data:`METHODS`, :class:`Method`), the result types and the errors. Every name but
the errors is imported on first use (``import parafill`` costs milliseconds; the
names pull in pydantic, pandas, scipy and the compiled kernels). Everything inside
is SI; units are parsed at the edge.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .errors import InputError, NoFillError, ParafillError, SolverError

if TYPE_CHECKING:
    from .examples import example_case, example_text
    from .inputs import Canopy, Case, Deployment, ModelOptions, Payload, ReefingStage, ThreeStage
    from .io import read_case
    from .many.batch import run_batch
    from .many.montecarlo import MonteCarloResult, run_montecarlo
    from .many.sweep import run_sweep, vary
    from .methods import REGISTRY as METHODS
    from .methods import Method
    from .pipeline import Prediction, predict
    from .results import (
        DragAreaGrowthResult,
        EmpiricalResult,
        KnackeResult,
        MassBalanceResult,
        MethodResult,
        PflanzResult,
        ReefStageResult,
        ThreeStageResult,
    )
    from .solve.mass_balance import MassBalanceSettings, solve_mass_balance
    from .solve.trajectory import TrajectorySettings, solve_trajectory

__version__ = "0.1.0"

#: Public names imported on first use, name -> (module, its name there): ``import
#: parafill`` itself loads only the errors, so ``python -m parafill`` starts without
#: pydantic, scipy or the solvers until a command needs them.
_LAZY: dict[str, tuple[str, str]] = {
    **{name: ("parafill.examples", name) for name in ("example_case", "example_text")},
    **{name: ("parafill.inputs", name) for name in (
        "Canopy", "Case", "Deployment", "ModelOptions", "Payload", "ReefingStage",
        "ThreeStage")},
    "read_case": ("parafill.io", "read_case"),
    "METHODS": ("parafill.methods", "REGISTRY"),
    "Method": ("parafill.methods", "Method"),
    "Prediction": ("parafill.pipeline", "Prediction"),
    "predict": ("parafill.pipeline", "predict"),
    **{name: ("parafill.results", name) for name in (
        "DragAreaGrowthResult", "EmpiricalResult", "KnackeResult", "MassBalanceResult",
        "MethodResult", "PflanzResult", "ReefStageResult", "ThreeStageResult")},
    "MassBalanceSettings": ("parafill.solve.mass_balance", "MassBalanceSettings"),
    "solve_mass_balance": ("parafill.solve.mass_balance", "solve_mass_balance"),
    "run_batch": ("parafill.many.batch", "run_batch"),
    "run_sweep": ("parafill.many.sweep", "run_sweep"),
    "vary": ("parafill.many.sweep", "vary"),
    "run_montecarlo": ("parafill.many.montecarlo", "run_montecarlo"),
    "MonteCarloResult": ("parafill.many.montecarlo", "MonteCarloResult"),
    "solve_trajectory": ("parafill.solve.trajectory", "solve_trajectory"),
    "TrajectorySettings": ("parafill.solve.trajectory", "TrajectorySettings"),
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        value = getattr(importlib.import_module(module), attr)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'parafill' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})


__all__ = [
    "METHODS", "Canopy", "Case", "Deployment", "DragAreaGrowthResult", "EmpiricalResult",
    "InputError", "KnackeResult", "MassBalanceResult", "MassBalanceSettings", "Method",
    "MethodResult", "ModelOptions", "MonteCarloResult", "NoFillError", "ParafillError",
    "Payload", "PflanzResult", "Prediction", "ReefStageResult", "ReefingStage",
    "SolverError", "ThreeStage", "ThreeStageResult", "TrajectorySettings", "example_case",
    "example_text", "predict", "read_case", "run_batch", "run_montecarlo", "run_sweep",
    "solve_mass_balance", "solve_trajectory", "vary",
]
