"""The ``parafill`` command line (typer + rich). Thin: parse -> inputs -> solve -> print.

Every :class:`parafill.errors.ParafillError` and every usage error (an unknown
option, a bad flag value) becomes one line on stderr and exit code 2; help texts
are printed as written (no rich markup, so "[uncertainty]" shows). Warnings of
numpy and scipy (RuntimeWarning and their own classes) are not printed: what they
would say reaches the user as a result's warning or an error. Command groups live
in their own modules and register themselves on ``app``.
"""

from __future__ import annotations

import errno
import os
import sys
import warnings
from typing import Annotated, Any

import typer
from typer.exceptions import TyperException

from .. import __version__
from ..errors import ParafillError
from ..io.atomic import ABANDONED
from . import batch, compare, core, dyna, envelope, openrocket, reconstruct, report, validate
from .output import plain

app = typer.Typer(
    name="parafill",
    help="Parachute inflation: fill time, fill distance and opening loads.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
    rich_markup_mode=None,
)


def _version(value: bool) -> None:
    if value:
        print(f"parafill {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[bool, typer.Option(
        "--version", help="Print the version and exit.", is_eager=True,
        callback=_version)] = False,
) -> None:
    """Parachute inflation: fill time, fill distance and opening loads."""


for _module in (core, compare, batch, openrocket, report, validate, reconstruct, dyna,
                envelope):
    _module.register(app)

_original_showwarning = warnings.showwarning


def _inside(filename: str, packages: tuple[str, ...] = ("numpy", "scipy")) -> bool:
    """Whether ``filename`` is a file of one of ``packages`` (a warning raised there
    with a builtin class, such as lsoda's UserWarning, names the install path)."""
    parts = os.path.normpath(str(filename)).split(os.sep)
    return any(p in parts for p in packages)


def _missing_glyph(message: Any) -> bool:
    """matplotlib's "Glyph N (...) missing from font(s) ..." for a character (an emoji in
    a case name) its font cannot draw: the figure shows a box, nothing is wrong."""
    text = str(message)
    return text.startswith("Glyph ") and "missing from font" in text


def _show_warning(message: Any, category: type[Warning], filename: str, lineno: int,
                  file: Any = None, line: str | None = None) -> None:
    """Drop numpy/scipy warnings (their classes, or raised in their files),
    RuntimeWarnings and matplotlib's missing-glyph warnings; show any other warning."""
    package = category.__module__.split(".")[0]
    if issubclass(category, RuntimeWarning) or package in ("numpy", "scipy") \
            or _inside(filename) or _missing_glyph(message):
        return
    _original_showwarning(message, category, filename, lineno, file, line)


def _made_directories(remove: bool) -> None:
    """Forget (at the start) or remove (on a failure) the output directories the command
    made (parafill.io.atomic.make_directory): a failed command leaves none behind."""
    atomic = sys.modules.get("parafill.io.atomic")  # not loaded: no directory was made
    if atomic is not None:
        if remove:
            atomic.remove_made_directories()
        else:
            atomic.MADE_DIRECTORIES.clear()


def _fail(message: str, code: int = 2) -> None:
    _made_directories(remove=True)
    print(f"parafill: error: {plain(' '.join(message.split()))}", file=sys.stderr)
    sys.exit(code)


def _usage_error(exc: Any) -> None:
    """A usage error (unknown option, bad value, missing argument) as one line, exit 2."""
    ctx = getattr(exc, "ctx", None)
    if type(exc).__name__ == "NoArgsIsHelpError" and ctx is not None:
        print(ctx.get_help())
        sys.exit(2)
    message = exc.format_message() if hasattr(exc, "format_message") else str(exc)
    command = getattr(ctx, "command_path", None) or "parafill"
    _fail(f"{message} (see {command} --help)", int(getattr(exc, "exit_code", 2) or 2))


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so that every file being written is removed
    (as on Ctrl-C) before the process ends with 128 + 15."""


def _terminate(signum: int, frame: Any) -> None:
    raise Terminated


def _interrupted(how: str, code: int) -> None:
    """One line: the command stopped, and what it did not write (files it was writing
    are absent; an earlier file at such a path is as it was)."""
    _made_directories(remove=True)
    kept = ""
    if ABANDONED:
        paths = ", ".join(sorted(str(p) for p in ABANDONED))
        kept = f"; not written: {paths} (an earlier file there is kept as it was)"
    print(f"parafill: {how}{kept}", file=sys.stderr)
    import threading

    from ..many.distributed import CHUNK_THREAD

    if any(t.name.startswith(CHUNK_THREAD) and t.is_alive() for t in threading.enumerate()):
        # a chunk's compiled kernel is still running and cannot be stopped; its result
        # is not wanted and what was being written is already removed: end now
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)


def main() -> None:
    """Entry point of the ``parafill`` script and ``python -m parafill``."""
    import signal

    warnings.showwarning = _show_warning
    try:
        signal.signal(signal.SIGTERM, _terminate)
    except ValueError:  # not the main thread of the main interpreter
        pass
    _made_directories(remove=False)
    try:
        code = app(standalone_mode=False)
        if code == 130:  # typer turns Ctrl-C into exit code 130, silently
            _interrupted("interrupted", 130)
    except ParafillError as exc:
        _fail(str(exc))
    except TyperException as exc:  # typer's (vendored click) usage and parameter errors
        _usage_error(exc)
    except (typer.Abort, KeyboardInterrupt):
        _interrupted("interrupted", 130)
    except Terminated:
        _interrupted("terminated", 128 + signal.SIGTERM)
    except BrokenPipeError:  # stdout closed early (e.g. piped into head)
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(1)
    except RecursionError:
        _fail("the input is nested too deeply to be read")
    except OSError as exc:
        if exc.errno not in _USER_OS_ERRORS:
            _internal(exc)
        _fail(_os_message(exc))
    except Exception as exc:  # a defect, not an input error: one line, exit 3
        _internal(exc)
    sys.exit(code if isinstance(code, int) else 0)


#: OS errors a user's path or disk causes (exit 2, one line), not a defect.
_USER_OS_ERRORS = {errno.ENAMETOOLONG, errno.ENOSPC}


def _os_message(exc: OSError) -> str:
    name = str(exc.filename or "")
    shown = name if len(name) <= 60 else name[:57] + "..."
    if exc.errno == errno.ENAMETOOLONG:
        longest = max((len(p.encode("utf-8", "surrogateescape")) for p in name.split(os.sep)),
                      default=0)
        return (f"path {shown!r} is too long for the file system: a file or directory name "
                f"holds at most 255 bytes (its longest part has {longest})")
    return f"no space left on the device while writing {shown!r}" if shown else \
        "no space left on the device"


def _internal(exc: BaseException) -> None:
    if os.environ.get("PARAFILL_DEBUG"):
        raise exc
    _fail(f"internal error ({type(exc).__name__}: {exc}); please report it with the "
          "input that caused it (PARAFILL_DEBUG=1 shows the traceback)", 3)
