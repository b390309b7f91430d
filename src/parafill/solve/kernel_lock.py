"""One lock for the compiled (numba, ``parallel=True``) kernels, and their schedule.

The kernels release the interpreter lock (``nogil=True``), so the batch runs the Python
side of one chunk (parsing, warnings, the result table) on one thread while another
chunk's kernel runs (:func:`parafill.many.distributed.imap_chunks`). Each kernel already
spreads over every core, and two parallel regions at once would only oversubscribe
them (and numba's workqueue threading layer refuses concurrent launches), so callers
hold :data:`KERNEL_LOCK` for the length of a kernel call: one kernel at a time.

:func:`parallel_region` holds the lock and hands the loop's cases to the threads in
blocks (``numba.set_parallel_chunksize``) rather than one equal share each: a case's
cost varies more than tenfold (light payloads, long fills), and rows sorted by an
input, as a sweep's are, made the two halves of a run cost 0.374 and 0.244 s of CPU
(mass-balance kernel, 1e5 cases sorted by mass), so one thread idled for a fifth of the
run. On random rows the two schedules measured the same (docs/performance.md).
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager

#: Held by every call of a compiled parallel kernel.
KERNEL_LOCK = threading.Lock()


@contextmanager
def parallel_region(block: int) -> Iterator[None]:
    """Hold :data:`KERNEL_LOCK`; parallel loops started in it hand out ``block`` cases at
    a time (numba's chunk size, restored afterwards)."""
    import numba

    with KERNEL_LOCK:
        old = numba.set_parallel_chunksize(block)
        try:
            yield
        finally:
            numba.set_parallel_chunksize(old)
