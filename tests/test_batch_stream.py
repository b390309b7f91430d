"""The plumbing of a streamed ``parafill batch``: the text columns parsed the same
whatever type the reader gave them, a key with no column, a writer that fails mid-run,
the garbage collector paused and restored, the documented default chunk size."""

from __future__ import annotations

import gc

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from parafill.case_arrays import CaseArrays
from parafill.cli import app
from parafill.cli.batch import _collector_for_a_run
from parafill.errors import InputError, ParafillError
from parafill.io import tables
from parafill.io.case_file import case_from_dict
from parafill.many.batch import DEFAULT_CHUNK_SIZE
from parafill.many.batch_input import parse_chunk


def _typed_frame(random_cases) -> pd.DataFrame:
    frame = random_cases(12, seed=21).drop(columns=["drag_area_m2",
                                                    "suspension_line_length_m"])
    frame["canopy_type"] = ["ringslot", "conical", None, "no-such-canopy", "ringslot",
                            "flat-circular", None, "hemispherical", "conical", "1",
                            "ringslot", "conical"]
    return frame


def _same_chunk(a: CaseArrays, b: CaseArrays) -> None:
    assert dict(a.errors) == dict(b.errors)
    assert a.values.keys() == b.values.keys()
    for path in a.values:
        np.testing.assert_array_equal(a.values[path], b.values[path], err_msg=path)
    for path in a.text:
        assert a.text[path].tolist() == b.text[path].tolist(), path
    for path in a.given_text:
        assert a.given_text[path].tolist() == b.given_text[path].tolist(), path
    assert a.catalogue_supplied.keys() == b.catalogue_supplied.keys()
    for key in a.catalogue_supplied:
        np.testing.assert_array_equal(a.catalogue_supplied[key], b.catalogue_supplied[key])
    for name in ("low_speed_fill_constant", "riser_rated_load", "assumption_note"):
        np.testing.assert_array_equal(getattr(a.filled, name), getattr(b.filled, name))


def test_text_columns_parse_the_same_as_str_or_object(random_cases):
    """A text column read as pandas' str dtype (pyarrow) or as Python objects gives the
    same chunk: the catalogue fill, the unknown type and the rows with no type."""
    as_str = _typed_frame(random_cases).astype({"canopy_type": "str", "added_mass": "str"})
    as_object = _typed_frame(random_cases).astype({"canopy_type": object, "added_mass": object})
    assert isinstance(as_str["canopy_type"].dtype, pd.StringDtype)
    assert as_object["canopy_type"].dtype == object
    chunk = parse_chunk(as_str)
    _same_chunk(chunk, parse_chunk(as_object))
    assert "unknown canopy type" in chunk.errors[3][0]
    assert "unknown canopy type" in chunk.errors[9][0]  # "1" is a name, not a number
    filled = chunk.catalogue_supplied["drag_area"]
    assert filled.tolist() == [isinstance(t, str) and t not in ("no-such-canopy", "1")
                               for t in _typed_frame(random_cases)["canopy_type"]]


def test_a_text_column_the_reader_typed_as_numbers_is_read_as_text(random_cases):
    """added_mass given as 1, 2 (a CSV reader makes that an integer column): each row's
    message is its Case's, for the text '1' or '2'."""
    frame = random_cases(4, seed=22)
    frame["added_mass"] = [1, 2, 1, 2]
    chunk = parse_chunk(frame)
    for i in range(4):
        with pytest.raises(ParafillError) as exc:
            case_from_dict(chunk.row_dict(i))
        assert chunk.given_text["model.added_mass"][i] == str(frame["added_mass"][i])
        assert chunk.errors[i] == [str(exc.value)]


def test_a_required_key_with_no_column_is_every_rows_error(random_cases):
    frame = random_cases(5, seed=23).drop(columns=["velocity_m_s"])
    chunk = parse_chunk(frame)
    for i in range(5):
        assert len(chunk.errors[i]) == 1 and "deployment.velocity" in chunk.errors[i][0]
    assert not chunk.active.any()


def test_a_writer_failure_mid_stream_leaves_the_old_file(tmp_path, monkeypatch, random_cases):
    """The writing runs on its own thread, behind the computation: an error there (a
    full disk) surfaces as one InputError, the old output stays and no part file is
    left."""
    src, out = tmp_path / "cases.csv", tmp_path / "out.csv"
    random_cases(40, seed=24).to_csv(src, index=False)
    out.write_text("old results\n")
    real = tables._append
    calls = {"n": 0}

    def failing(frame, stream, fmt, header):
        calls["n"] += 1
        if calls["n"] == 3:
            raise OSError(28, "No space left on device")
        return real(frame, stream, fmt, header)

    monkeypatch.setattr(tables, "_append", failing)
    result = CliRunner().invoke(app, ["batch", str(src), "-o", str(out), "-m",
                                      "three_stage", "--chunk-size", "5"])
    assert calls["n"] >= 3 and result.exit_code != 0
    assert isinstance(result.exception, InputError)
    assert "No space left on device" in str(result.exception)
    assert out.read_text() == "old results\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cases.csv", "out.csv"]


def test_a_reader_failure_mid_stream_leaves_the_old_file(tmp_path, monkeypatch, random_cases):
    """The reading runs ahead on its own thread: bytes that are not UTF-8 in a later
    block stop the run with the reader's one-line error, after earlier blocks were
    solved and written to the part file; the old output stays, no part file is left."""
    src, out = tmp_path / "cases.csv", tmp_path / "out.csv"
    random_cases(40, seed=25).to_csv(src, index=False)
    lines = src.read_bytes().splitlines(keepends=True)
    lines[30] = lines[30].replace(b",", b",\xff\xfe", 1)
    src.write_bytes(b"".join(lines))
    out.write_text("old results\n")
    real = tables._append
    written: list[int] = []

    def counted(frame, stream, fmt, header):
        written.append(len(frame))
        return real(frame, stream, fmt, header)

    monkeypatch.setattr(tables, "_append", counted)
    result = CliRunner().invoke(app, ["batch", str(src), "-o", str(out), "-m",
                                      "three_stage", "--chunk-size", "5"])
    assert isinstance(result.exception, InputError), result.output
    assert "UTF-8" in str(result.exception)
    assert written  # blocks before the bad one had gone to the part file
    assert out.read_text() == "old results\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cases.csv", "out.csv"]


def test_the_collector_is_paused_until_settled_and_restored():
    assert gc.isenabled()
    with _collector_for_a_run() as settled:
        assert not gc.isenabled()
        settled()
        assert gc.isenabled() and gc.get_freeze_count() > 0
        settled()  # once only
        assert gc.isenabled()
    assert gc.isenabled()
    with pytest.raises(KeyboardInterrupt), _collector_for_a_run():
        assert not gc.isenabled()
        raise KeyboardInterrupt
    assert gc.isenabled()
    gc.disable()  # a caller that had it off gets it back off
    try:
        with _collector_for_a_run() as settled:
            settled()
            assert not gc.isenabled()
        assert not gc.isenabled()
    finally:
        gc.enable()


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])  # streamed, and in memory
def test_no_row_is_parsed_with_the_collector_paused(tmp_path, monkeypatch, suffix, random_cases):
    """The collector is paused only while the modules load: a row's garbage (the
    reference cycles of a failed validation) is collected, never frozen."""
    from parafill.many import batch as many_batch

    src = tmp_path / "cases.csv"
    frame = random_cases(12, seed=26)
    frame.loc[3, "mass_kg"] = -1.0
    frame.to_csv(src, index=False)
    real = many_batch.parse_chunk
    states: list[bool] = []

    def watched(*args, **kwargs):
        states.append(gc.isenabled())
        return real(*args, **kwargs)

    monkeypatch.setattr(many_batch, "parse_chunk", watched)
    result = CliRunner().invoke(app, ["batch", str(src), "-o", str(tmp_path / f"o{suffix}"),
                                      "-m", "mass_balance", "--chunk-size", "5"])
    assert result.exit_code == 0, result.output
    assert states and all(states)
    assert gc.isenabled()


def test_the_help_gives_the_default_chunk_size():
    result = CliRunner().invoke(app, ["batch", "--help"])
    assert result.exit_code == 0
    assert f"default: {DEFAULT_CHUNK_SIZE}" in " ".join(result.output.split())


def test_the_reader_starts_at_the_call_reads_ahead_boundedly_and_stops_on_close() -> None:
    """prefetch reads before the first block is asked for (beside the kernels' loading),
    at most ``ahead`` blocks (plus the one waiting to be queued), raises the reader's
    error at its turn, and close() stops the thread. No sleep: the reader is blocked on
    its full queue (nothing takes from it), so what it made is exact; the waits are
    bounds against a hang, not measured."""
    import threading

    made: list[int] = []
    more = threading.Condition()

    def blocks(n: int, fail_at: int | None = None):  # type: ignore[no-untyped-def]
        for k in range(n):
            if k == fail_at:
                raise InputError("cases file", "x.csv", "cannot be read from line 3 on")
            with more:
                made.append(k)
                more.notify_all()
            yield pd.DataFrame({"k": [k]})

    def made_at_least(count: int) -> bool:
        with more:
            return more.wait_for(lambda: len(made) >= count, timeout=60.0)

    reader = tables.prefetch(blocks(100), ahead=3)
    # nothing asked for yet: three blocks queued and the fourth waiting to go in
    assert made_at_least(4)
    assert len(made) == 4 and reader._items.full()  # and no further: the queue is full
    assert int(next(reader)["k"].iloc[0]) == 0
    assert made_at_least(5)  # the room taken: one more read
    reader.close()
    reader._thread.join(timeout=60.0)
    assert not reader._thread.is_alive()  # close() stopped the reader
    assert len(made) == 5
    with pytest.raises(StopIteration):
        next(reader)

    made.clear()
    failing = tables.prefetch(blocks(5, fail_at=2), ahead=2)
    assert [int(b["k"].iloc[0]) for b in (next(failing), next(failing))] == [0, 1]
    with pytest.raises(InputError, match="line 3"):
        next(failing)
