"""The README's Python snippets run as written (in order, in one namespace, in an empty
directory), and the README states exactly what .ci/run runs."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def python_blocks(text: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", text, re.S)


def test_the_readme_has_python_snippets() -> None:
    assert len(python_blocks(README)) >= 2


def test_the_readme_python_snippets_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {"__name__": "__readme__"}
    for i, block in enumerate(python_blocks(README)):
        code = compile(block, f"README.md python block {i + 1}", "exec")
        exec(code, namespace)  # noqa: S102 - the README's own code


INSTALL = 'pip install -e ".[test,lint,docs,dyna]" -c constraints.txt'


def test_ci_installs_as_the_readme_says_from_exact_pins() -> None:
    """.ci/run and the README install the same way, from constraints.txt, and the lint
    and type tools are pinned exactly there and in the ``lint`` extra."""
    import tomllib

    assert INSTALL in (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert INSTALL in README[:README.index("Test commands")]
    pins = {}
    for line in (ROOT / "constraints.txt").read_text(encoding="utf-8").splitlines():
        if line and not line.startswith("#"):
            name, _, version = line.partition("==")
            assert version, f"constraints.txt: {line!r} is not an exact pin"
            pins[name.lower().replace("_", "-")] = version
    extra = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    lint = extra["project"]["optional-dependencies"]["lint"]
    for requirement in lint:
        name, _, version = requirement.partition("==")
        assert version, f"lint extra: {requirement!r} is not pinned exactly"
        assert pins[name.lower()] == version, name


def test_the_readme_states_what_ci_runs() -> None:
    """Every check .ci/run runs after installing appears verbatim in the README, and
    the checks include lint, types, the suite, the doctests, a numba-less pass and the
    kernel tests with numba's compiler off, all under coverage with a floor."""
    script = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    lines = [line.strip() for line in script.splitlines()]
    steps = lines[lines.index(INSTALL) + 1:]
    steps = [s for s in steps if s and not s.startswith("#")]
    section = README[README.index("Test commands"):]
    for step in steps:
        assert step in section, step
    text = "\n".join(steps)
    for needed in ("ruff check", "mypy", "lint-imports", "python -m pytest -n 2 --cov ",
                   "--doctest-modules", "PARAFILL_NO_NUMBA=1", "NUMBA_DISABLE_JIT=1",
                   "--cov-append", "--cov-fail-under="):
        assert needed in text + "\n", needed


def test_the_no_numba_switch_selects_the_numpy_backend(monkeypatch: pytest.MonkeyPatch) -> None:
    from parafill.solve.mass_balance import batch

    monkeypatch.setenv(batch.NO_NUMBA_ENV, "1")
    assert not batch.numba_available()
    monkeypatch.setenv(batch.NO_NUMBA_ENV, "0")
    try:
        import numba  # noqa: F401
    except ImportError:
        pytest.skip("numba is not installed")
    assert batch.numba_available()
