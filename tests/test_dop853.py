"""The kernels' DOP853 coefficients are scipy's own (loaded without scipy.integrate)."""

import subprocess
import sys

import numpy as np

from parafill.solve import dop853


def test_the_tableau_is_scipys_dop853() -> None:
    from scipy.integrate import DOP853

    for ours, theirs in zip(dop853.tableau(), (DOP853.A, DOP853.B, DOP853.C, DOP853.E3,
                                               DOP853.E5), strict=True):
        assert ours.shape == np.shape(theirs)
        assert np.array_equal(ours, theirs)
    for ours, theirs in zip(dop853.dense_tableau(), (DOP853.A_EXTRA, DOP853.C_EXTRA,
                                                     DOP853.D), strict=True):
        assert np.array_equal(ours, theirs)


def test_the_kernels_load_without_scipy_integrate() -> None:
    code = ("import sys; import parafill.solve.mass_balance.numba_kernel, "
            "parafill.solve.trajectory.kernel; print('scipy.integrate' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    assert done.stdout.strip() == "False"
