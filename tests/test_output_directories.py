"""Every command that writes into a directory it makes leaves nothing behind when it
fails: a disk that fills at the first file's rename (ENOSPC, as a real full disk) ends
the command with one line and exit 2, and neither the directory nor any parent it made
exists afterwards. An existing directory is kept (only the files are atomic there)."""

from __future__ import annotations

import errno
import os
import types
from collections.abc import Callable
from pathlib import Path

import pytest
from test_bad_input_corpus import C9
from test_bad_input_probe import _record
from test_openrocket import TIMES, branch_xml, chute_xml, ork_xml, sim_xml, write_ork

import parafill.io.atomic as atomic

MC_CASE = C9 + '\n[uncertainty]\nmass = { distribution = "normal", mean = 90.72, std = 5.0 }\n'


@pytest.fixture
def disk_full(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """parafill.io.atomic's os.replace fails as on a full disk; the targets it was
    asked for are listed (so a test knows the write was reached)."""
    asked: list[str] = []

    def replace(src: str, dst: str) -> None:
        asked.append(str(dst))
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(dst))

    fake = types.SimpleNamespace(**{k: getattr(os, k) for k in dir(os) if not k.startswith("__")})
    fake.replace = replace
    monkeypatch.setattr(atomic, "os", fake)
    return asked


def _ork(folder: Path) -> Path:
    comps = chute_xml("Main", "m1", cd="0.8", diameter=1.5, event="altitude", altitude=100.0)
    events = [(1.25, "apogee", "r"), (3.6, "recoverydevicedeployment", "m1")]
    return write_ork(folder / "r.ork", ork_xml(comps, sim_xml("Flight A", branch_xml(
        events, TIMES))))


def _calibrate(folder: Path) -> list[str]:
    _record(folder)
    (folder / "tests.toml").write_text('methods = ["pflanz"]\n[[test]]\nrecord = "rec.csv"\n'
                                       'case = "case.toml"\n', encoding="utf-8")
    return ["calibrate", "tests.toml", "-o"]


def _reconstruct(folder: Path) -> list[str]:
    _record(folder)
    return ["reconstruct", "rec.csv", "--case", "case.toml", "--method", "pflanz", "--plot"]


def _case(text: str, *args: str) -> Callable[[Path], list[str]]:
    def make(folder: Path) -> list[str]:
        (folder / "case.toml").write_text(text, encoding="utf-8")
        return list(args)
    return make


COMMANDS: dict[str, Callable[[Path], list[str]]] = {
    "calibrate -o": _calibrate,
    "reconstruct --plot": _reconstruct,
    "openrocket -o": lambda folder: ["openrocket", str(_ork(folder)), "-o"],
    "montecarlo --plot": _case(MC_CASE, "montecarlo", "case.toml", "-n", "8", "--seed", "1",
                               "-m", "mass_balance", "--plot"),
    "sweep --plot": _case(C9, "sweep", "case.toml", "--vary", "velocity=60:80:3", "-m",
                          "three_stage", "--plot"),
    "plot": _case(C9, "plot", "case.toml", "-o"),
}


@pytest.mark.parametrize("command", list(COMMANDS))
def test_a_failed_write_leaves_no_directory_behind(
        command: str, tmp_path: Path, disk_full: list[str], cli: Callable[..., object],
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    args = COMMANDS[command](tmp_path)
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    # calibrate, reconstruct and openrocket want the parent to exist; the figures make it
    target = "made/deeper" if command in ("montecarlo --plot", "sweep --plot", "plot") \
        else "made"
    run = cli(*args, target)
    assert run.code == 2, run.err  # type: ignore[attr-defined]
    last = run.err.strip().splitlines()[-1]  # type: ignore[attr-defined]
    assert last.startswith("parafill: error: ") and "no space left" in last.lower(), last
    assert any("made" in target for target in disk_full), "the write was never reached"
    assert not (tmp_path / "made").exists()
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before


def test_an_existing_directory_is_kept_when_the_write_fails(
        tmp_path: Path, disk_full: list[str], cli: Callable[..., object],
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "figs").mkdir()
    (tmp_path / "figs" / "mine.txt").write_text("a user's file\n", encoding="utf-8")
    args = _case(C9, "sweep", "case.toml", "--vary", "velocity=60:80:3", "-m", "three_stage",
                 "--plot")(tmp_path)
    run = cli(*args, "figs")
    assert run.code == 2  # type: ignore[attr-defined]
    assert [p.name for p in (tmp_path / "figs").iterdir()] == ["mine.txt"]


def test_a_command_that_succeeds_keeps_the_directory_it_made(
        tmp_path: Path, cli: Callable[..., object], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    args = _case(C9, "sweep", "case.toml", "--vary", "velocity=60:80:3", "-m", "three_stage",
                 "--plot")(tmp_path)
    run = cli(*args, "made/deeper")
    assert run.code == 0, run.err  # type: ignore[attr-defined]
    assert sorted(p.name for p in (tmp_path / "made" / "deeper").iterdir())
    assert not atomic.MADE_DIRECTORIES or all(p.exists() for p in atomic.MADE_DIRECTORIES)


def test_a_report_into_a_missing_directory_is_refused_before_the_work(
        tmp_path: Path, cli: Callable[..., object], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    _case(C9)(tmp_path)
    run = cli("report", "case.toml", "-o", "made/r.html")
    assert run.code == 2 and "-o" in run.err  # type: ignore[attr-defined]
    assert not (tmp_path / "made").exists()
