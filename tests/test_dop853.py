"""The DOP853 tableau (Hairer and Wanner's published coefficients) and the generic
compiled step (parafill.solve.dop853_step) against the method's order conditions and
against scipy's solve_ivp(method="DOP853")."""

import math
import subprocess
import sys

import numpy as np
import pytest

from parafill.solve import dop853

A16, C16 = dop853.full_matrix()


def test_row_sums_of_a_are_the_nodes() -> None:
    assert np.allclose(A16.sum(axis=1), C16, rtol=0.0, atol=2e-15)
    A, B, C, _, _ = dop853.tableau()
    assert np.allclose(A.sum(axis=1), C, rtol=0.0, atol=2e-15)
    AX, CX, _ = dop853.dense_tableau()
    assert np.allclose(AX.sum(axis=1), CX, rtol=0.0, atol=2e-15)


@pytest.mark.parametrize("k", range(1, 9))
def test_quadrature_conditions_up_to_order_8(k: int) -> None:
    """sum_i b_i c_i^(k-1) = 1/k for k = 1..8 (the bushy-tree conditions of order 8)."""
    _, B, C, _, _ = dop853.tableau()
    assert math.isclose(float(B @ C ** (k - 1)), 1.0 / k, rel_tol=0.0, abs_tol=1e-14)


@pytest.mark.parametrize("k", range(1, 8))
def test_tall_tree_conditions_up_to_order_8(k: int) -> None:
    """b^T A^(k-1) c^0 = 1/k! and b^T A c^(k-2) = 1/(k (k-1)): two more families of the
    order conditions of Hairer, Norsett and Wanner Sec. II.2 (an error in one
    coefficient breaks them)."""
    A, B, C, _, _ = dop853.tableau()
    ones = np.ones_like(C)
    v = ones
    for _ in range(k - 1):
        v = A @ v
    assert math.isclose(float(B @ v), 1.0 / math.factorial(k), rel_tol=0.0, abs_tol=1e-14)
    if k >= 2:
        assert math.isclose(float(B @ (A @ C ** (k - 2))), 1.0 / (k * (k - 1)), rel_tol=0.0,
                            abs_tol=1e-14)


def test_the_error_estimates_are_of_lower_order() -> None:
    """E5 = b - b^ of a 5th-order method: its weights annihilate c^0..c^4 (orders 1-5)
    but not c^7; E3 of the 3rd-order one: c^0..c^2."""
    _, _, C, E3, E5 = dop853.tableau()
    c13 = np.append(C, 1.0)
    for k in range(5):
        assert abs(float(E5 @ c13**k)) < 1e-13
    assert abs(float(E5 @ c13**7)) > 1e-6
    for k in range(3):
        assert abs(float(E3 @ c13**k)) < 1e-13


def test_the_tableau_equals_scipys_arrays() -> None:
    """Hairer and Wanner's digits give the very doubles scipy's DOP853 steps with."""
    from scipy.integrate import DOP853

    for ours, theirs in zip(dop853.tableau(), (DOP853.A, DOP853.B, DOP853.C, DOP853.E3,
                                               DOP853.E5), strict=True):
        assert ours.shape == np.shape(theirs)
        assert np.allclose(ours, theirs, rtol=1e-15, atol=1e-16)
    for ours, theirs in zip(dop853.dense_tableau(), (DOP853.A_EXTRA, DOP853.C_EXTRA,
                                                     DOP853.D), strict=True):
        assert np.allclose(ours, theirs, rtol=1e-15, atol=1e-16)


numba = pytest.importorskip("numba")
dop = pytest.importorskip("parafill.solve.dop853_step")


@numba.njit(cache=False)
def _oscillator(args, t, y, K, s):  # type: ignore[no-untyped-def]
    """y'' = -w^2 y - c y' + a sin(t) (args = (w, c, a)), and a decaying third state."""
    w, c, a = args
    K[s, 0] = y[1]
    K[s, 1] = -w * w * y[0] - c * y[1] + a * math.sin(t)
    K[s, 2] = -0.5 * y[2] * y[0]


@numba.njit(cache=False)
def _one_step(args, t, y, h, atol, rtol):  # type: ignore[no-untyped-def]
    """One generic step of length h from (t, y): (y_new, K, error norm, dense state at
    t + h/3, first step solve_ivp would choose towards t + 10)."""
    n = y.size
    ynew, tmp = np.empty(n), np.empty(n)
    K, D = np.zeros((16, n)), np.zeros((10, n))
    comps = np.arange(n)
    _oscillator(args, t, y, K, 0)
    h0 = dop.initial_step(_oscillator, args, t, y, t + 10.0, K, atol, rtol, tmp, n)
    dop.step(_oscillator, args, t, y, h, K, ynew, tmp, comps, n)
    err = dop.error_norm(K, h, y, ynew, atol, rtol, comps, n)
    dop.make_dense(_oscillator, args, t, y, h, ynew, K, D, tmp, comps, n)
    return ynew, K, err, dop.dense_state(D, t + h / 3.0, np.empty(n)), h0


@pytest.mark.parametrize("args", [(3.0, 0.0, 0.0), (7.0, 0.4, 2.0), (0.5, 2.0, 5.0)])
@pytest.mark.parametrize("h", [0.25, 0.6])
def test_the_generic_step_is_solve_ivps(args: tuple[float, float, float], h: float) -> None:
    """One step, its error norm, its dense output and the first step equal scipy's
    DOP853 (rk_step, _estimate_error_norm, its dense output, select_initial_step) to
    round-off. (Whole runs agree to their tolerance, not step for step: where a step's
    error estimate is at round-off, as on a first tiny step, the order of the sums
    decides whether it is accepted.)"""
    from scipy.integrate._ivp.rk import DOP853, rk_step

    w, c, a = args

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        return np.array([y[1], -w * w * y[0] - c * y[1] + a * math.sin(t),
                         -0.5 * y[2] * y[0]])

    t0, y0 = 0.3, np.array([1.0, -0.5, 2.0])
    rtol, atol = 1e-6, np.full(3, 1e-9)
    solver = DOP853(rhs, t0, y0, t0 + 10.0, rtol=rtol, atol=atol)
    h0_ref = solver.h_abs
    y_ref, f_ref = rk_step(rhs, t0, y0, solver.f, h, solver.A, solver.B, solver.C, solver.K)
    ynew, K, err, mid, h0 = _one_step(args, t0, y0, h, atol, rtol)
    assert math.isclose(h0, h0_ref, rel_tol=1e-13)
    assert np.allclose(ynew, y_ref, rtol=1e-13, atol=1e-14)
    # the weights of stages 9-12 add up to ~100 in size: their round-off is relative
    # to the largest stage
    assert np.max(np.abs(K[:13] - solver.K)) < 1e-12 * np.max(np.abs(solver.K))
    scale = atol + np.maximum(np.abs(y0), np.abs(y_ref)) * rtol
    # the estimate cancels: its last digits follow the order of the sums
    assert math.isclose(err, solver._estimate_error_norm(solver.K, h, scale), rel_tol=1e-7)
    assert err > 1e-5  # well above round-off (1e-16 of the stages): it means something
    solver.t_old, solver.t, solver.y_old, solver.y, solver.f = t0, t0 + h, y0, y_ref, f_ref
    solver.h_previous = h
    dense = solver._dense_output_impl()
    assert np.allclose(mid, dense(t0 + h / 3.0), rtol=1e-13, atol=1e-14)


def test_the_kernels_load_without_scipy_integrate() -> None:
    code = ("import sys; import parafill.solve.mass_balance.numba_kernel, "
            "parafill.solve.trajectory.kernel, parafill.solve.two_body.kernel; "
            "print('scipy.integrate' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    assert done.stdout.strip() == "False"


def test_no_scipy_file_is_read_by_path() -> None:
    """The tableau is parafill's own: the module reads no file."""
    import inspect

    source = inspect.getsource(dop853)
    assert "spec_from_file_location" not in source and "open(" not in source


@pytest.mark.parametrize("module", ["parafill.solve.mass_balance.numba_steps",
                                    "parafill.solve.trajectory.kernel_dop853",
                                    "parafill.solve.dop853_step"])
def test_every_compiled_step_is_the_generated_one(module: str) -> None:
    """The written-out DOP853 steps of the compiled kernels (mass balance, drag-area
    growth, the generic step of the two-body kernel) are what
    parafill.solve.dop853_codegen generates from the tableau now (not edited by hand)."""
    import importlib
    from pathlib import Path

    from parafill.solve import dop853_codegen as codegen

    path = Path(importlib.import_module(module).__file__ or "")
    assert path == codegen.module_path(module)
    text = path.read_text(encoding="utf-8")
    assert codegen.pasted(text) == codegen.section(module)
    assert text.count(codegen.BEGIN) == 1


def test_the_tableau_is_stepped_only_by_generated_code() -> None:
    """The modules of src/ that read the tableau: the generator, the modules with a
    generated section (whose hand-written rest reads no stage weight), and the numpy
    batch of the mass-balance model (vectorised over cases, not a compiled kernel)."""
    from pathlib import Path

    from parafill.solve import dop853_codegen as codegen

    root = Path(codegen.__file__).resolve().parents[1]
    generated = {codegen.module_path(m) for m in codegen.bodies()}
    allowed = {*generated, root / "solve" / "dop853.py", root / "solve" / "dop853_codegen.py",
               root / "solve" / "mass_balance" / "batch_ode.py"}
    readers = {p for p in root.rglob("*.py") if "tableau()" in p.read_text(encoding="utf-8")}
    assert readers <= allowed and generated <= readers
    for path in generated:
        text = path.read_text(encoding="utf-8")
        rest = text.replace(codegen.pasted(text), "")
        for name in ("_A[", "_B[", "_E3[", "_E5[", "_AX[", "_DD["):
            assert name not in rest, (path, name)
