"""Owner-less array views for the compiled (numba) kernels.

Every call that takes an array increfs and decrefs its owner (an atomic operation
each). In the drag-area growth kernel, with six arrays a call, the right-hand sides
spent more time on reference counts than on arithmetic; in the parallel mass-balance
loop every case's views of the shared input and output arrays touched the same owner
from both threads. Inside a case the kernels therefore work on views without an owner
(numba.carray over the same memory, whose reference counts are no-ops): the owners are
the caller's arrays and a work vector per case, alive for the whole case.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import carray, njit, types
from numba.core import cgutils
from numba.core import config as numba_config
from numba.extending import intrinsic

_JIT: dict[str, Any] = {"cache": True, "error_model": "numpy"}


@intrinsic
def _address(typingctx: Any, addr: Any) -> Any:
    """An integer address as a void pointer (for numba.carray)."""
    sig = types.voidptr(addr)

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        return builder.inttoptr(args[0], cgutils.voidptr_t)

    return sig, codegen


@njit(**_JIT)
def borrowed(a: Any) -> Any:
    """a (float64, C-contiguous) as a view without an owner: valid while a lives."""
    return carray(_address(a.ctypes.data), a.shape, np.float64)  # type: ignore[call-arg]


@njit(**_JIT)
def slab(work: Any, offset: int, shape: Any) -> Any:
    """An owner-less (shape) view of the float64 vector work from element offset
    (valid while work lives)."""
    return carray(_address(work.ctypes.data + 8 * offset), shape,  # type: ignore[call-arg]
                  np.float64)


# NUMBA_DISABLE_JIT=1 (CI's coverage run of the kernels' lines): no intrinsic runs in
# pure Python, so ordinary views of the same memory instead
if getattr(numba_config, "DISABLE_JIT", False):

    def borrowed(a: Any) -> Any:  # noqa: F811
        """a itself (pure Python: the view's owner costs nothing here)."""
        return a

    def slab(work: Any, offset: int, shape: Any) -> Any:  # noqa: F811
        """The (shape) view of work from element offset (pure Python)."""
        return work[offset:offset + int(np.prod(shape))].reshape(shape)
