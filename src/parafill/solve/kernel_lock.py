"""One lock for the compiled (numba, ``parallel=True``) kernels.

The kernels release the interpreter lock (``nogil=True``), so the batch runs the Python
side of one chunk (parsing, warnings, the result table) on one thread while another
chunk's kernel runs (:func:`parafill.many.distributed.imap_chunks`). Each kernel already
spreads over every core, and two parallel regions at once would only oversubscribe
them (and numba's workqueue threading layer refuses concurrent launches), so callers
hold :data:`KERNEL_LOCK` for the length of a kernel call: one kernel at a time.
"""

from __future__ import annotations

import threading

#: Held by every call of a compiled parallel kernel.
KERNEL_LOCK = threading.Lock()
