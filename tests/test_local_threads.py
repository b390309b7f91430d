"""The batch in this process: chunks on two threads, results in order, errors at their
chunk's turn, one kernel at a time, and the compiled kernels release the interpreter."""

from __future__ import annotations

import threading

import numpy as np
import pandas as pd
import pytest

from parafill.many import distributed
from parafill.many.batch import run_batch


def _frames(n: int) -> list[pd.DataFrame]:
    return [pd.DataFrame({"k": [k]}) for k in range(n)]


#: The longest any test here waits for another thread (a bound against a hang, never
#: a measured time: every wait ends as soon as the other thread has done its part).
WAIT_S = 60.0


def test_chunks_come_back_in_order_whatever_their_time() -> None:
    done = [threading.Event() for _ in range(10)]
    order: list[int] = []

    def fn(frame: pd.DataFrame) -> pd.DataFrame:
        k = int(frame["k"].iloc[0])
        if k % 2 == 0 and k + 1 < 9:  # even chunks finish after the next one
            assert done[k + 1].wait(WAIT_S), f"chunk {k + 1} never ran beside chunk {k}"
        order.append(k)
        done[k].set()
        return frame.assign(thread=threading.current_thread().name)

    out = list(distributed.imap_chunks(fn, _frames(9)))
    assert order[:2] == [1, 0]  # finished out of order, yielded in order
    assert [int(f["k"].iloc[0]) for f in out] == list(range(9))
    names = {f["thread"].iloc[0] for f in out}
    assert all(name.startswith("parafill-chunk") for name in names)
    assert len(names) == distributed.LOCAL_THREADS


def test_at_most_two_chunks_run_at_once_and_an_error_stops_the_rest() -> None:
    running, peak, started = [0], [0], []
    lock = threading.Lock()
    together = threading.Barrier(distributed.LOCAL_THREADS, timeout=WAIT_S)

    def fn(frame: pd.DataFrame) -> pd.DataFrame:
        k = int(frame["k"].iloc[0])
        with lock:
            started.append(k)
            running[0] += 1
            peak[0] = max(peak[0], running[0])
        if k < distributed.LOCAL_THREADS:
            together.wait()  # the first chunks run at once (BrokenBarrierError if not)
        with lock:
            running[0] -= 1
        if k == 3:
            raise ValueError("chunk 3")
        return frame

    got = []
    with pytest.raises(ValueError, match="chunk 3"):
        for frame in distributed.imap_chunks(fn, _frames(50)):
            got.append(int(frame["k"].iloc[0]))
    assert got == [0, 1, 2]
    assert peak[0] == distributed.LOCAL_THREADS
    assert max(started) <= 3 + distributed.LOCAL_THREADS  # the rest never started


def test_threaded_batch_equals_one_chunk_at_a_time(monkeypatch: pytest.MonkeyPatch) -> None:
    r = np.random.default_rng(5)
    n = 120
    frame = pd.DataFrame({
        "nominal_diameter_m": r.uniform(1.0, 20.0, n),
        "canopy_type": r.choice(np.array(["flat-circular", "ringslot", "conical"]), n),
        "mass_kg": r.uniform(5.0, 2000.0, n),
        "velocity_m_s": r.uniform(10.0, 140.0, n),
        "effective_porosity": r.uniform(0.0, 0.2, n),
    })
    threaded = run_batch(frame, chunk_size=17)
    monkeypatch.setattr(distributed, "LOCAL_THREADS", 1)
    single = run_batch(frame, chunk_size=17)
    pd.testing.assert_frame_equal(threaded, single)


def test_the_compiled_kernels_release_the_interpreter_lock() -> None:
    pytest.importorskip("numba")
    from parafill.solve.mass_balance import numba_kernel
    from parafill.solve.trajectory import kernel

    for dispatcher in (numba_kernel.solve_all, kernel.solve_all):
        assert dispatcher.targetoptions.get("nogil") is True
        assert dispatcher.targetoptions.get("parallel") is True


def test_the_kernel_schedule_changes_no_number(monkeypatch: pytest.MonkeyPatch) -> None:
    """Blocks handed out as threads finish (parallel_region) give the numbers the equal
    shares do, bit for bit, on rows sorted by mass (a sweep's order); the chunk size is
    restored afterwards."""
    import numba

    from parafill.solve.mass_balance import batch as fmb
    from parafill.solve.mass_balance import numba_kernel

    r = np.random.default_rng(4)
    n = 600
    mass = np.sort(np.exp(r.uniform(np.log(0.5), np.log(5000.0), n)))
    d0 = np.exp(r.uniform(np.log(0.5), np.log(40.0), n))
    args = (d0, d0 * r.uniform(0.7, 1.5, n), r.uniform(0.4, 0.9, n) * np.pi / 4 * d0**2,
            r.uniform(0.0, 0.3, n), mass, 1.225 * r.uniform(0.2, 1.0, n),
            r.uniform(5.0, 150.0, n))
    before = numba.get_parallel_chunksize()
    blocks = fmb.fill_time_many(*args, backend="numba")
    assert numba.get_parallel_chunksize() == before
    monkeypatch.setattr(numba_kernel, "PARALLEL_BLOCK", 0)  # numba's equal shares
    shares = fmb.fill_time_many(*args, backend="numba")
    for k in blocks:
        np.testing.assert_array_equal(blocks[k], shares[k])
