"""Every file parafill writes is complete or absent.

:func:`atomic_path` yields a temporary path beside the target; the caller writes
the whole file there, and only when the block ends without an exception is it
renamed into place (``os.replace``, atomic on one file system). An error or
Ctrl-C inside the block removes the temporary file and leaves the old target, if
any, untouched. :func:`check_output` refuses, before any work is done, a target
that cannot be written or that is one of the inputs.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

from ..errors import InputError

#: Targets whose writing an interrupt (Ctrl-C, SIGTERM: not an error) abandoned, so
#: that the command can say which files it did not write.
ABANDONED: set[Path] = set()

#: The topmost directory each :func:`make_directory` call created, so that a command
#: that fails removes what it made (:func:`remove_made_directories`): none is left
#: behind, empty or holding part of the output.
MADE_DIRECTORIES: list[Path] = []


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return a.resolve() == b.resolve()


def check_output(target: str | os.PathLike[str], inputs: Iterable[str | os.PathLike[str]] = (),
                 field: str = "output") -> Path:
    """The target as a Path, or InputError naming why it cannot be written.

    Refused: a path that resolves to one of ``inputs`` (the same file, a link to
    it), an existing directory or other non-regular file (a device such as
    /dev/full), a parent that is missing, not a directory or not writable.
    """
    path = Path(target)
    for src in inputs:
        src_path = Path(src)
        if src_path.exists() and path.exists() and _same_file(path, src_path):
            raise InputError(field, str(path), f"a path that is not the input {src_path}",
                             "writing there would destroy the input; choose another name")
        if not path.exists() and path.resolve() == src_path.resolve():
            raise InputError(field, str(path), f"a path that is not the input {src_path}")
    if path.exists() and not path.is_file():
        kind = "a directory" if path.is_dir() else "not a regular file"
        raise InputError(field, str(path), "a regular file path", f"it is {kind}")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.exists():
        raise InputError(field, str(path), "a path in an existing directory",
                         f"{parent} does not exist")
    if not parent.is_dir():
        raise InputError(field, str(path), "a path in an existing directory",
                         f"{parent} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(field, str(path), "a path in a writable directory",
                         f"no permission to write in {parent}")
    return path


@contextmanager
def atomic_path(target: str | os.PathLike[str], field: str = "output") -> Iterator[Path]:
    """Yield a temporary path beside ``target``; rename it onto ``target`` on success.

    The temporary file keeps the target's suffix (so writers that pick a format
    from the suffix still work). On any exception, KeyboardInterrupt included,
    it is removed and the exception propagates; an OSError while writing or
    renaming becomes an InputError naming the target.
    """
    path = check_output(target, field=field)
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=f".part{path.suffix}",
                                        dir=path.parent if str(path.parent) else ".")
    except OSError as exc:  # e.g. a read-only file system that os.access did not show
        raise InputError(field, str(path), "a writable file path",
                         f"cannot create a file beside it: {exc.strerror or exc}") from None
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        # mkstemp makes the file 0600; give it the old file's mode, or the umask's default
        if path.exists():
            os.chmod(tmp, path.stat().st_mode & 0o7777)
        else:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise InputError(field, str(path), "a writable file path",
                         f"writing failed: {exc.strerror or exc}") from exc
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if not isinstance(exc, Exception):
            ABANDONED.add(path)
        raise


def write_text_atomic(target: str | os.PathLike[str], text: str, field: str = "output") -> Path:
    """Write ``text`` (UTF-8) to ``target`` through :func:`atomic_path`."""
    with atomic_path(target, field=field) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(target)


def write_bytes_atomic(target: str | os.PathLike[str], data: bytes, field: str = "output") -> Path:
    """Write ``data`` to ``target`` through :func:`atomic_path`."""
    with atomic_path(target, field=field) as tmp:
        tmp.write_bytes(data)
    return Path(target)


def check_new_directory(target: str | os.PathLike[str], field: str = "output") -> Path:
    """``target`` as a Path if a directory can be created there (it does not exist, or is
    an empty directory, in an existing writable directory); else an InputError."""
    path = Path(target)
    if path.exists() and not (path.is_dir() and not any(path.iterdir())):
        raise InputError(field, str(path), "a directory that does not exist yet (or is empty)",
                         "parafill does not write into a directory that holds files")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(field, str(path), "a path in an existing directory",
                         f"{parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(field, str(path), "a path in a writable directory",
                         f"no permission to write in {parent}")
    return path


@contextmanager
def atomic_directory(target: str | os.PathLike[str], field: str = "output") -> Iterator[Path]:
    """Yield a new empty directory beside ``target``; rename it onto ``target`` when the
    block ends without an exception, so ``target`` is complete or absent.

    ``target`` must not exist, or be an empty directory (it is replaced); its parent must
    be a writable directory. On any exception the temporary directory is removed.
    """
    import shutil

    path = check_new_directory(target, field)
    parent = path.parent if str(path.parent) else Path(".")
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".part", dir=parent))
    except OSError as exc:
        raise InputError(field, str(path), "a writable directory path",
                         f"cannot create a directory beside it: {exc.strerror or exc}") from None
    try:
        yield tmp
        os.chmod(tmp, 0o777 & ~_umask())
        if path.exists():
            path.rmdir()
        os.rename(tmp, path)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise InputError(field, str(path), "a writable directory path",
                         f"writing failed: {exc.strerror or exc}") from exc
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def make_directory(target: str | os.PathLike[str], field: str = "output") -> Path:
    """``target`` as a directory for output files, created (with missing parents) if
    absent; the topmost directory made is kept in :data:`MADE_DIRECTORIES`, so a
    command that fails can remove it. InputError when ``target`` is a file or cannot
    be created."""
    path = Path(target)
    if path.is_dir():
        return path
    if path.exists():
        raise InputError(field, str(path), "a directory", "it is a file")
    top = path
    for parent in path.parents:
        if parent.exists():
            break
        top = parent
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(field, str(path), "a directory parafill can create",
                         f"{exc.strerror or exc}") from None
    MADE_DIRECTORIES.append(top)
    return path


def remove_made_directories() -> None:
    """Remove every directory :func:`make_directory` made since the list was last
    cleared, with what was written in it (a command failed: nothing it made stays)."""
    import shutil

    while MADE_DIRECTORIES:
        shutil.rmtree(MADE_DIRECTORIES.pop(), ignore_errors=True)
