"""The coefficients of scipy's DOP853 (Dormand-Prince 8(5,3); Hairer, Norsett and Wanner,
Solving ODEs I, 2nd ed., Sec. II.10) for the compiled kernels, without importing
``scipy.integrate``.

The kernels take scipy's own numbers, so that they step exactly as ``solve_ivp(method=
"DOP853")`` does. scipy keeps them in ``scipy/integrate/_ivp/dop853_coefficients.py``,
a module of numpy arrays only; importing it the normal way first imports the whole of
``scipy.integrate`` (about 0.4 s, a tenth of a 300,000-row batch run), so the file is
loaded on its own. Where it is not at that place (another scipy layout), the normal
import is used. tests/test_dop853.py checks the arrays against ``scipy.integrate.DOP853``.
"""

from __future__ import annotations

import importlib.util
from functools import lru_cache
from pathlib import Path
from types import ModuleType

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@lru_cache(maxsize=1)
def _module() -> ModuleType:
    spec = importlib.util.find_spec("scipy")
    origin = spec.origin if spec is not None else None
    if origin is not None:
        path = Path(origin).parent / "integrate" / "_ivp" / "dop853_coefficients.py"
        if path.is_file():
            file_spec = importlib.util.spec_from_file_location(
                "parafill.solve._scipy_dop853_coefficients", path)
            if file_spec is not None and file_spec.loader is not None:
                module = importlib.util.module_from_spec(file_spec)
                file_spec.loader.exec_module(module)
                return module
    from scipy.integrate._ivp import dop853_coefficients

    return dop853_coefficients


def tableau() -> tuple[FloatArray, ...]:
    """(A, B, C, E3, E5): DOP853.A, .B, .C, .E3 and .E5 of scipy.integrate."""
    m = _module()
    n = int(m.N_STAGES)
    return tuple(np.ascontiguousarray(a, dtype=np.float64)
                 for a in (m.A[:n, :n], m.B, m.C[:n], m.E3, m.E5))


def dense_tableau() -> tuple[FloatArray, ...]:
    """(A_EXTRA, C_EXTRA, D): DOP853's three extra stages and its 7th-order interpolant."""
    m = _module()
    n = int(m.N_STAGES)
    return tuple(np.ascontiguousarray(a, dtype=np.float64)
                 for a in (m.A[n + 1:], m.C[n + 1:], m.D))
