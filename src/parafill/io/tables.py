"""Table files: CSV, TSV and Parquet, read whole or in blocks, written complete or not at all.

Reading (:func:`read_table`, :func:`iter_table_blocks`): in CSV and TSV only an
empty cell is "not given"; a literal ``nan``, ``inf``, ``true`` or a date is read as
text (so validation names it) rather than as a number. A row with more or fewer
fields than the header does not stop the read: it becomes a row with no values
and its message in the ``error`` column (:data:`ERROR_COLUMN`), in its place, and
the batch layer passes that message through as the row's error. CSV is parsed by
pyarrow's reader where pyarrow imports (several times faster than pandas'), by
pandas otherwise; Parquet needs pyarrow.

Streaming: :func:`iter_table_blocks` cuts a CSV file into blocks of whole records
(a quoted field may hold the delimiter or a newline) and parses each on its own,
so memory depends on the block size, not on the file.

Writing (:func:`write_table`, :func:`table_writer`): through
:func:`parafill.io.atomic.atomic_path`, so an error or Ctrl-C leaves the old file
or nothing; the target is checked (not an input, not a directory or device, in a
writable directory) before anything is computed by :func:`check_table_output`.
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import InputError
from .atomic import atomic_path, check_output

#: Table formats by file suffix.
SUFFIXES: dict[str, str] = {".csv": "csv", ".tsv": "tsv", ".parquet": "parquet"}
#: The column a malformed row's message is put in (and the batch's error column).
ERROR_COLUMN = "error"
_DELIMITERS = {"csv": ",", "tsv": "\t"}
#: Bytes read at a time while cutting a file into blocks.
READ_BYTES = 1 << 22
_BOM = b"\xef\xbb\xbf"
_NEVER = "\x00never\x00"  # a true/false/timestamp spelling no cell has: no such inference


def table_format(path: str | os.PathLike[str], field: str = "file") -> str:
    """'csv', 'tsv' or 'parquet' by the suffix of ``path``; Parquet also checks pyarrow."""
    suffix = Path(path).suffix.lower()
    if suffix not in SUFFIXES:
        raise InputError(field, str(path), "must end in .csv, .tsv or .parquet")
    fmt = SUFFIXES[suffix]
    if fmt == "parquet" and not have_pyarrow():
        raise InputError(field, str(path), "Parquet needs pyarrow (pip install pyarrow), "
                         "or use .csv")
    return fmt


def have_pyarrow() -> bool:
    try:
        import pyarrow  # noqa: F401
        import pyarrow.csv  # noqa: F401
    except ImportError:
        return False
    return True


def check_table_output(path: str | os.PathLike[str], inputs: Iterable[str | os.PathLike[str]] = (),
                       field: str = "-o") -> Path:
    """The output path, checked before any work: a table suffix, not one of ``inputs``
    (the same file or a link to it), writable (:func:`parafill.io.atomic.check_output`)."""
    table_format(path, field)
    target = check_output(path, inputs, field=field)
    probe_writable(target.parent if str(target.parent) else Path("."), str(path), field)
    return target


def probe_writable(directory: Path, shown: str, field: str) -> None:
    """Create and remove a temporary file in ``directory``: the one test of "can a
    file be written there" that permissions alone do not answer (a read-only file
    system, /proc, a root process ignoring modes). InputError naming why not."""
    import tempfile

    try:
        fd, name = tempfile.mkstemp(prefix=".parafill-probe.", dir=directory)
    except OSError as exc:
        raise InputError(field, shown, "a path in a directory files can be written in",
                         f"cannot create a file in {directory} ({exc.strerror or exc})",
                         ) from None
    os.close(fd)
    os.unlink(name)


# ----------------------------------------------------------------------------- reading
def _check_input(path: Path, field: str) -> str:
    fmt = table_format(path, field)
    if not path.exists():
        raise InputError(field, str(path), "does not exist")
    if not path.is_file():
        raise InputError(field, str(path), "must be a file", "it is a directory"
                         if path.is_dir() else "it is not a regular file")
    if not os.access(path, os.R_OK):
        raise InputError(field, str(path), "must be readable", "no permission to read it")
    return fmt


def read_header(path: str | os.PathLike[str], field: str = "cases file") -> list[str]:
    """The column names of a table file (checked: exists, readable, has a header)."""
    p = Path(path)
    fmt = _check_input(p, field)
    if fmt == "parquet":
        import pyarrow.parquet as pq

        try:
            return list(pq.ParquetFile(p).schema_arrow.names)
        except (OSError, ValueError) as exc:
            raise InputError(field, str(p), f"cannot be read as Parquet ({exc})") from None
    with p.open("rb") as f:
        header, _ = _read_record(f)
    return _parse_header(header, fmt, p, field)


def _parse_header(header: bytes, fmt: str, path: Path, field: str) -> list[str]:
    try:
        text = header.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(field, str(path), "must be UTF-8 text (its first line is not)",
                         ) from None
    if any(ord(ch) < 0x20 and ch not in "\t\r\n" for ch in text):
        raise InputError(field, str(path), "must be a text table (its first line holds "
                         "binary data, e.g. NUL bytes)")
    rows = list(csv.reader(io.StringIO(text), delimiter=_DELIMITERS[fmt]))
    names = rows[0] if rows else []
    if not names or all(not n.strip() for n in names):
        raise InputError(field, str(path), "must start with a header line of column names")
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise InputError(field, str(path), f"has the column {twice[0]!r} more than once")
    return names


def _read_record(f: Any) -> tuple[bytes, int]:
    """The first record of a binary file (the header; it may span lines inside quotes),
    a UTF-8 byte-order mark dropped, and the lines it took."""
    line = f.readline()
    lines = 1
    while line.count(b'"') % 2:
        more = f.readline()
        if not more:
            break
        line += more
        lines += 1
    if line.startswith(_BOM):
        line = line[len(_BOM):]
    return line, lines


def read_table(path: str | os.PathLike[str], field: str = "cases file") -> pd.DataFrame:
    """A whole CSV, TSV or Parquet file as a DataFrame (malformed rows: see the module)."""
    blocks = list(iter_table_blocks(path, rows=None, field=field))
    if len(blocks) == 1:
        return blocks[0]
    return pd.concat(blocks, axis=0, ignore_index=True)


def prefetch(blocks: Iterable[pd.DataFrame], ahead: int = 2) -> Prefetched:
    """``blocks`` read on a background thread, up to ``ahead`` blocks ahead (the
    parsing releases the GIL, so it overlaps the computation); its errors are raised
    here, in order. The reading starts at the call, before the first block is asked
    for (so it overlaps whatever the caller does first, e.g. importing the kernels).
    Closing the iterator (or dropping it) stops the thread."""
    return Prefetched(blocks, ahead)


class Prefetched:
    """The iterator :func:`prefetch` returns: a reader thread filling a bounded queue."""

    def __init__(self, blocks: Iterable[pd.DataFrame], ahead: int) -> None:
        import queue
        import threading

        self._items: queue.Queue[tuple[str, Any]] = queue.Queue(maxsize=ahead)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._produce, args=(blocks,),
                                        name="parafill-reader", daemon=True)
        self._thread.start()

    def _produce(self, blocks: Iterable[pd.DataFrame]) -> None:
        import queue

        def put(item: tuple[str, Any]) -> bool:
            while not self._stop.is_set():
                try:
                    self._items.put(item, timeout=0.1)
                    return True
                except queue.Full:
                    continue
            return False

        try:
            for block in blocks:
                if not put(("block", block)):
                    return
            put(("end", None))
        except BaseException as exc:  # handed to the consumer, raised there
            put(("error", exc))

    def __iter__(self) -> Prefetched:
        return self

    def __next__(self) -> pd.DataFrame:
        if self._stop.is_set():
            raise StopIteration
        kind, value = self._items.get()
        if kind == "block":
            return value
        self.close()
        if kind == "error":
            raise value
        raise StopIteration

    def close(self) -> None:
        """Stop the reader thread (the blocks not yet taken are dropped)."""
        self._stop.set()

    def __del__(self) -> None:
        self._stop.set()


def iter_table_blocks(path: str | os.PathLike[str], rows: int | None,
                      field: str = "cases file") -> Iterator[pd.DataFrame]:
    """The rows of a table file in blocks of about ``rows`` rows (None: one block);
    each block's index counts rows from the start of the file. At least one block (an
    empty one for a header without rows), so a header is always seen."""
    p = Path(path)
    fmt = _check_input(p, field)
    if fmt == "parquet":
        yield from _parquet_blocks(p, rows, field)
        return
    start = 0
    for first_line, header, data in _csv_chunks(p, rows):
        frame = _parse_block(header, data, fmt, first_line, p, field)
        frame.index = pd.RangeIndex(start, start + len(frame))
        start += len(frame)
        yield frame


def _parquet_blocks(path: Path, rows: int | None, field: str) -> Iterator[pd.DataFrame]:
    import pyarrow.parquet as pq

    try:
        pf = pq.ParquetFile(path)
        if rows is None:
            yield pf.read().to_pandas()
            return
        start, seen = 0, False
        for batch in pf.iter_batches(batch_size=rows):
            frame = batch.to_pandas()
            frame.index = pd.RangeIndex(start, start + len(frame))
            start += len(frame)
            seen = True
            yield frame
        if not seen:
            yield pf.schema_arrow.empty_table().to_pandas()
    except (OSError, ValueError) as exc:
        raise InputError(field, str(path), f"cannot be read as Parquet ({exc})") from None


def _csv_chunks(path: Path, rows: int | None) -> Iterator[tuple[int, bytes, bytes]]:
    """(first line number, header, bytes of whole records) blocks of ``rows`` records.

    A record ends at a newline outside quotes: where the count of '"' so far is even
    (RFC 4180 doubles a quote inside a quoted field, which keeps the parity)."""
    with path.open("rb") as f:
        header, header_lines = _read_record(f)
        line = header_lines + 1
        if rows is None:  # one block: the rest of the file
            yield line, header, f.read()
            return
        buf = b""
        emitted = False
        while True:
            data = f.read(READ_BYTES)
            if not data:
                break
            buf += data
            ends = _record_ends(buf)
            if ends.size < rows:
                continue
            cut = ends[rows - 1::rows]
            begin = 0
            for end in cut.tolist():
                block = buf[begin:end + 1]
                yield line, header, block
                emitted = True
                line += block.count(b"\n")
                begin = end + 1
            buf = buf[begin:]
        if buf.strip() or not emitted:
            yield line, header, buf


def _record_ends(buf: bytes) -> np.ndarray:
    """Positions of the newlines in ``buf`` that end a record."""
    arr = np.frombuffer(buf, dtype=np.uint8)
    newlines = np.flatnonzero(arr == 10)
    if buf.find(b'"') < 0:
        return newlines
    quotes = np.cumsum(arr == 34)
    return newlines[quotes[newlines] % 2 == 0]


def _parse_block(header: bytes, data: bytes, fmt: str, first_line: int, path: Path,
                 field: str) -> pd.DataFrame:
    """One block of records as a DataFrame; malformed rows as rows with an error."""
    names = _parse_header(header, fmt, path, field)
    if have_pyarrow():
        frame = _parse_arrow(header + data, fmt, path, field, first_line)
        if frame is not None:
            return frame
    return _parse_slow(names, data, fmt, first_line, path, field)


def _parse_arrow(text: bytes, fmt: str, path: Path, field: str,
                 first_line: int) -> pd.DataFrame | None:
    """pyarrow's reader on a header and records; None if a row is malformed (the slow
    reader then places each one's message)."""
    import pyarrow as pa
    import pyarrow.csv as pa_csv

    malformed: list[Any] = []

    def on_bad(row: Any) -> str:
        malformed.append(row)
        return "skip"

    try:
        table = pa_csv.read_csv(
            io.BytesIO(text),
            read_options=pa_csv.ReadOptions(use_threads=False,
                                            block_size=min(max(len(text) + 1, 1 << 20), 1 << 30)),
            parse_options=pa_csv.ParseOptions(delimiter=_DELIMITERS[fmt],
                                              newlines_in_values=True,
                                              invalid_row_handler=on_bad),
            convert_options=pa_csv.ConvertOptions(
                null_values=[""], strings_can_be_null=True, quoted_strings_can_be_null=True,
                true_values=[_NEVER], false_values=[_NEVER], timestamp_parsers=[_NEVER]),
        )
        if malformed:
            return None
        return _to_pandas(table)
    except (pa.ArrowInvalid, UnicodeDecodeError) as exc:
        if "conversion error" in str(exc):  # types inferred on a first 1 GB: pandas reads it
            return _pandas_csv(io.BytesIO(text), fmt, path, field)
        return _unreadable(exc, path, field, first_line)


def _unreadable(exc: Exception, path: Path, field: str, first_line: int) -> Any:
    message = str(exc).split("\n")[0]
    if "UTF8" in message or "utf-8" in message.lower():
        raise InputError(field, str(path), "must be UTF-8 text", f"lines from {first_line} on "
                         f"are not ({message})") from None
    raise InputError(field, str(path), f"cannot be read from line {first_line} on "
                     f"({message})") from None


def _to_pandas(table: Any) -> pd.DataFrame:
    """Numbers stay numbers; a float column holding a literal NaN (text 'nan' in the
    file: arrow's null is the empty cell) and every other type become text."""
    import pyarrow as pa
    import pyarrow.compute as pc

    columns = []
    for col in table.columns:
        kind = col.type
        if pa.types.is_floating(kind) and pc.any(pc.is_nan(col)).as_py():
            col = pc.cast(col, pa.string())
        elif not (pa.types.is_integer(kind) or pa.types.is_floating(kind)
                  or pa.types.is_string(kind) or pa.types.is_large_string(kind)
                  or pa.types.is_null(kind)):
            col = pc.cast(col, pa.string())
        columns.append(col)
    return pa.table(columns, names=table.column_names).to_pandas()


def _parse_slow(names: list[str], data: bytes, fmt: str, first_line: int, path: Path,
                field: str) -> pd.DataFrame:
    """Python's csv reader: each record checked for its field count; good records are
    parsed as a table, each malformed one becomes a row with its message."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        return _unreadable(exc, path, field, first_line)
    reader = csv.reader(io.StringIO(text, newline=""), delimiter=_DELIMITERS[fmt])
    good: list[list[str]] = []
    good_at: list[int] = []
    bad: dict[int, str] = {}
    position = 0
    line_before = 0
    try:
        for record in reader:
            line = first_line + line_before
            line_before = reader.line_num
            if not record:  # a blank line, skipped as by the fast reader
                continue
            if len(record) == len(names):
                good.append(record)
                good_at.append(position)
            else:
                bad[position] = (f"line {line} of {path.name} has {len(record)} fields where "
                                 f"the header has {len(names)}; this row was not read")
            position += 1
    except csv.Error as exc:
        raise InputError(field, str(path), f"cannot be read near line "
                         f"{first_line + reader.line_num} ({exc})") from None
    buffer = io.StringIO()
    writer = csv.writer(buffer, delimiter=_DELIMITERS[fmt], lineterminator="\n")
    writer.writerow(names)
    writer.writerows(good)
    frame = _parse_good(buffer.getvalue().encode(), fmt, names, path, field, first_line)
    frame.index = pd.Index(good_at)
    errors = pd.DataFrame({ERROR_COLUMN: list(bad.values())}, index=pd.Index(list(bad)),
                          dtype=object)
    if ERROR_COLUMN not in frame.columns:
        frame[ERROR_COLUMN] = pd.Series([None] * len(frame), index=frame.index, dtype=object)
    both = pd.concat([frame, errors], axis=0).sort_index()
    return both.reset_index(drop=True)


def _parse_good(text: bytes, fmt: str, names: list[str], path: Path, field: str,
                first_line: int) -> pd.DataFrame:
    if have_pyarrow():
        frame = _parse_arrow(text, fmt, path, field, first_line)
        if frame is not None:
            return frame
    return _pandas_csv(io.BytesIO(text), fmt, path, field)


def _pandas_csv(source: Any, fmt: str, path: Path, field: str) -> pd.DataFrame:
    """pandas' reader (no pyarrow), with the same conventions."""
    try:
        frame = pd.read_csv(source, sep=_DELIMITERS[fmt], keep_default_na=False,
                            na_values=[""])
    except (ValueError, pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise InputError(field, str(path), f"cannot be read ({str(exc).splitlines()[0]})",
                         ) from None
    return frame


# ----------------------------------------------------------------------------- writing
def write_table(frame: pd.DataFrame, path: str | os.PathLike[str],
                inputs: Iterable[str | os.PathLike[str]] = (), field: str = "-o") -> Path:
    """Write ``frame`` as CSV, TSV or Parquet (by the suffix), complete or not at all."""
    target = check_table_output(path, inputs, field)
    fmt = table_format(target, field)
    with atomic_path(target, field=field) as tmp:
        if fmt == "parquet":
            frame.to_parquet(tmp, index=False)
        else:
            with tmp.open("wb") as out:
                _append(frame, out, fmt, header=True)
    return target


@contextmanager
def table_writer(path: str | os.PathLike[str], inputs: Iterable[str | os.PathLike[str]] = (),
                 field: str = "-o") -> Iterator[Callable[[pd.DataFrame], None]]:
    """A function that appends blocks to a CSV or TSV table; the file appears (renamed
    from a temporary file beside it) only when the block ends without an exception.
    Every block is written with the columns of the first. The writing runs on one
    background thread (pyarrow's writer releases the GIL), at most two blocks behind,
    so it overlaps the computation of the next block; its errors surface at the next
    append or at the end."""
    from concurrent.futures import Future, ThreadPoolExecutor

    target = check_table_output(path, inputs, field)
    fmt = table_format(target, field)
    if fmt == "parquet":
        raise InputError(field, str(path), "a streamed table must be .csv or .tsv")
    columns: list[str] = []
    pending: list[Future[None]] = []
    with atomic_path(target, field=field) as tmp, tmp.open("wb") as out, \
            ThreadPoolExecutor(max_workers=1, thread_name_prefix="parafill-writer") as pool:
        def write(frame: pd.DataFrame, header: bool) -> None:
            _append(frame, out, fmt, header=header)

        def append(frame: pd.DataFrame) -> None:
            while len(pending) >= 2:
                pending.pop(0).result()
            if not columns:
                columns.extend(str(c) for c in frame.columns)
                pending.append(pool.submit(write, frame, True))
            else:
                pending.append(pool.submit(write, frame.reindex(columns=columns), False))

        try:
            yield append
            for future in pending:
                future.result()
        finally:  # on an error or Ctrl-C: the queued writes are dropped, the file removed
            for future in pending:
                future.cancel()


def _append(frame: pd.DataFrame, out: Any, fmt: str, header: bool) -> None:
    """``frame`` as CSV/TSV onto the binary file ``out``: pyarrow's writer (about 10x
    pandas', same round-tripped floats) when it can type every column, else pandas."""
    table = _arrow_table(frame)
    if table is None:
        out.write(frame.to_csv(index=False, header=header, sep=_DELIMITERS[fmt],
                               lineterminator="\n").encode())
        return
    import pyarrow.csv as pa_csv

    pa_csv.write_csv(table, out, write_options=pa_csv.WriteOptions(
        include_header=header, delimiter=_DELIMITERS[fmt]))


def _arrow_table(frame: pd.DataFrame) -> Any:
    """``frame`` as a pyarrow Table, or None (no pyarrow, or a column of mixed types)."""
    if not have_pyarrow():
        return None
    import pyarrow as pa

    try:
        return pa.Table.from_pandas(frame, preserve_index=False)
    except (pa.ArrowException, ValueError, TypeError):
        return None
