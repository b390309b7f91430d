"""Layering: which of parafill's own modules are imported inside functions, and why.

The import-linter contracts in pyproject.toml (``lint-imports``) keep the top-level
modules in layers and free of cycles, imports inside functions included
(docs/architecture.md). An import of parafill's own module belongs at the top of its
module unless start-up time needs it inside a function: this file pins every one left
inside a function, with its reason, so a new one is a decision (list it here with why)
and one moved to the top is taken off the list. The reasons are measured
(docs/architecture.md, "Lazy imports"): ``parafill --help`` loads no pandas, pyarrow,
scipy, numba, matplotlib or pint (checked below), and the command line's start-up
imports the registry and the input types, not a command's own machinery.
"""

from __future__ import annotations

import ast
import importlib.util
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "parafill"

#: Third-party packages the command line's start-up must not load (each costs tens to
#: hundreds of milliseconds; numba's kernels seconds when they compile).
HEAVY = ("pandas", "pyarrow", "scipy", "numba", "llvmlite", "matplotlib", "pint", "dask",
         "SALib", "ambiance", "rocketpy", "defusedxml")

START_UP = ("a command's own machinery, loaded when the command runs: the command line's "
            "start-up (parafill --help) imports the registry and the input types only")
RELEASE = ("the release phase's integration, loaded when a case that starts at release is "
           "checked: the command line's start-up does not need it")
PANDAS = "the module imports pandas and pyarrow, which start-up does not load"
SCIPY = "the module imports scipy (the model chain), which start-up does not load"
KERNEL = ("a compiled kernel: numba, imported when the batch runs and only where numba is "
          "installed and wanted (PARAFILL_NO_NUMBA)")
PACKAGE_INIT = "the package's __init__ imports its modules, which import its own types from it"
MERGED_LAST = ("not moved yet: written inside the function by the work merged last (the "
               "height lost on arrays, the output directories, the catalogue fill)")
NOT_YET = ("not moved yet: its module is being reworked (the catalogue looked up at the input "
           "edge only, the two-body solver)")

#: (importing module, imported module) -> why the import is inside a function.
LAZY: dict[tuple[str, str], str] = {
    # not moved yet (merged last)
    ('parafill.cli.reconstruct', 'parafill.io.atomic'): MERGED_LAST,
    ('parafill.cli.validate', 'parafill.io.atomic'): MERGED_LAST,
    ('parafill.many.batch', 'parafill.atmosphere'): MERGED_LAST,
    ('parafill.many.batch', 'parafill.many.batch_descent'): MERGED_LAST,
    ('parafill.many.batch_descent', 'parafill.height'): MERGED_LAST,
    ('parafill.many.batch_descent', 'parafill.methods'): MERGED_LAST,
    ('parafill.many.batch_descent', 'parafill.solve.descent_arrays'): MERGED_LAST,
    ('parafill.many.batch_descent', 'parafill.solve.fill_end'): MERGED_LAST,
    ('parafill.many.batch_input', 'parafill.catalogue.fill'): MERGED_LAST,
    ('parafill.plotting.many', 'parafill.io.atomic'): MERGED_LAST,
    ('parafill.solve.descent_arrays', 'parafill.atmosphere'): MERGED_LAST,
    ('parafill.solve.descent_arrays', 'parafill.errors'): MERGED_LAST,
    ('parafill.solve.descent_arrays', 'parafill.solve.descent'): MERGED_LAST,
    ('parafill.solve.descent_arrays', 'parafill.solve.descent_kernel'): MERGED_LAST,
    ('parafill.solve.descent_arrays', 'parafill.solve.kernel_lock'): MERGED_LAST,
    ('parafill.solve.descent_arrays', 'parafill.solve.mass_balance.batch'): MERGED_LAST,
    ('parafill.solve.mass_balance.arrays', 'parafill.solve.fill_end'): MERGED_LAST,
    # the command line's start-up
    ("parafill.cli.batch", "parafill.cli.kernels_notice"): START_UP,
    ("parafill.cli.batch", "parafill.cli.landing"): START_UP,
    ("parafill.cli.core", "parafill.examples"): START_UP,
    ("parafill.cli.envelope", "parafill.governing"): START_UP,
    ("parafill.inputs", "parafill.release"): RELEASE,
    ("parafill.solve.trajectory.many", "parafill.solve.kernel_lock"): START_UP,
    ("parafill.cli.batch", "parafill.design"): START_UP,
    ("parafill.cli.batch", "parafill.many.stats"): START_UP,
    ("parafill.cli.compare", "parafill.design"): START_UP,
    ("parafill.cli.compare", "parafill.plotting.methods"): START_UP,
    ("parafill.cli.core", "parafill.design"): START_UP,
    ("parafill.cli.core", "parafill.plotting"): START_UP,
    ("parafill.cli.core", "parafill.plotting.common"): START_UP,
    ("parafill.cli.core", "parafill.plotting.mass_balance"): START_UP,
    ("parafill.cli.core", "parafill.plotting.methods"): START_UP,
    ("parafill.cli.core", "parafill.report"): START_UP,
    ("parafill.cli.core", "parafill.solve.mass_balance"): START_UP,
    ("parafill.cli.dyna", "parafill.interop.dyna.deck"): START_UP,
    ("parafill.cli.dyna", "parafill.interop.dyna.figures"): START_UP,
    ("parafill.cli.dyna", "parafill.interop.dyna.model"): START_UP,
    ("parafill.cli.dyna", "parafill.interop.dyna.results"): START_UP,
    ("parafill.cli.openrocket", "parafill.design"): START_UP,
    ("parafill.cli.openrocket", "parafill.report"): START_UP,
    ("parafill.cli.output", "parafill.design"): START_UP,
    ("parafill.cli.report", "parafill.report"): START_UP,
    ("parafill.cli.validate", "parafill.openings"): START_UP,
    ("parafill.cli.validate", "parafill.plotting.validation"): START_UP,
    ("parafill.methods", "parafill.solve.mass_balance"): START_UP,
    ("parafill.methods", "parafill.solve.mass_balance.arrays"): START_UP,
    # pandas and pyarrow
    ("parafill.cli", "parafill.many.distributed"): PANDAS,
    ("parafill.cli.batch", "parafill.io.tables"): PANDAS,
    ("parafill.cli.batch", "parafill.many.batch"): PANDAS,
    ("parafill.cli.batch", "parafill.many.distributed"): PANDAS,
    ("parafill.cli.batch", "parafill.many.montecarlo"): PANDAS,
    ("parafill.cli.batch", "parafill.many.sensitivity"): PANDAS,
    ("parafill.cli.batch", "parafill.many.sweep"): PANDAS,
    ("parafill.cli.batch", "parafill.plotting.many"): PANDAS,
    ("parafill.cli.envelope", "parafill.many.envelope"): PANDAS,
    ("parafill.cli.envelope", "parafill.many.sweep"): PANDAS,
    ("parafill.cli.envelope", "parafill.plotting.many"): PANDAS,
    ("parafill.cli.reconstruct", "parafill.calibrate.methods"): PANDAS,
    ("parafill.cli.reconstruct", "parafill.calibrate.multi"): PANDAS,
    ("parafill.cli.reconstruct", "parafill.calibrate.output"): PANDAS,
    ("parafill.cli.reconstruct", "parafill.calibrate.plot"): PANDAS,
    ("parafill.cli.reconstruct", "parafill.records"): PANDAS,
    ("parafill.cli.reconstruct", "parafill.records.events"): PANDAS,
    ("parafill.cli.reconstruct", "parafill.records.formats"): PANDAS,
    ("parafill.cli.reconstruct", "parafill.records.formats.baro"): PANDAS,
    ("parafill.cli.reconstruct", "parafill.records.select"): PANDAS,
    ("parafill.cli.report", "parafill.many.envelope"): PANDAS,
    ("parafill.cli.report", "parafill.many.sweep"): PANDAS,
    ("parafill.report.envelope", "parafill.plotting.many"): PANDAS,
    # scipy
    ("parafill.cli.compare", "parafill.pipeline"): SCIPY,
    ("parafill.cli.core", "parafill.pipeline"): SCIPY,
    ("parafill.cli.dyna", "parafill.pipeline"): SCIPY,
    ("parafill.cli.openrocket", "parafill.interop.openrocket"): SCIPY,
    ("parafill.cli.report", "parafill.pipeline"): SCIPY,
    ("parafill.interop._ork_sequence", "parafill.pipeline"): SCIPY,
    ("parafill.many.envelope", "parafill.pipeline"): SCIPY,
    ("parafill.many.landing", "parafill.pipeline"): SCIPY,
    ("parafill.openings", "parafill.pipeline"): SCIPY,
    ("parafill.report.histories", "parafill.pipeline"): SCIPY,
    # the compiled kernels
    ("parafill.solve.mass_balance.batch", "parafill.solve.mass_balance.numba_kernel"): KERNEL,
    ("parafill.solve.trajectory.many", "parafill.solve.trajectory.kernel"): KERNEL,
    # a package's __init__ and its modules
    ("parafill.records.formats", "parafill.records.formats.altos"): PACKAGE_INIT,
    ("parafill.records.formats", "parafill.records.formats.baro"): PACKAGE_INIT,
    ("parafill.records.formats", "parafill.records.formats.blueraven"): PACKAGE_INIT,
    ("parafill.records.formats", "parafill.records.formats.cats"): PACKAGE_INIT,
    ("parafill.records.formats", "parafill.records.formats.ravenfip"): PACKAGE_INIT,
    # not moved yet
    ("parafill.calibrate.output", "parafill.io.case_file"): NOT_YET,
    ("parafill.inputs", "parafill.atmosphere"): NOT_YET,
    ("parafill.interop.dyna.model", "parafill.atmosphere"): NOT_YET,
    ("parafill.interop.dyna.model", "parafill.solve.mass_balance"): NOT_YET,
    ("parafill.many.batch", "parafill.design"): NOT_YET,
    ("parafill.many.batch", "parafill.many.distributed"): NOT_YET,
    ("parafill.many.batch", "parafill.methods"): NOT_YET,
    ("parafill.many.batch", "parafill.solve.mass_balance.batch"): NOT_YET,
    ("parafill.many.batch", "parafill.warning_codes"): NOT_YET,
    ("parafill.many.batch_input", "parafill.io.case_file"): NOT_YET,
    ("parafill.many.batch_input", "parafill.io.units"): NOT_YET,
    ("parafill.report.html", "parafill"): NOT_YET,
    ("parafill.report.html", "parafill.design"): NOT_YET,
    ("parafill.report.html", "parafill.io.fields"): NOT_YET,
    ("parafill.report.html", "parafill.methods"): NOT_YET,
    ("parafill.report.html", "parafill.pipeline"): NOT_YET,
    ("parafill.report.html", "parafill.report.envelope"): NOT_YET,
    ("parafill.solve.descent", "parafill.atmosphere"): NOT_YET,
    ("parafill.solve.handbook", "parafill.solve.mass_balance"): NOT_YET,
    ("parafill.solve.two_body.many", "parafill.solve.kernel_lock"): NOT_YET,
    ("parafill.solve.two_body.many", "parafill.solve.two_body.kernel"): NOT_YET,
    ("parafill.solve.two_body.many", "parafill.solve.two_body.one_case"): NOT_YET,
    ("parafill.solve.two_body.setup", "parafill.solve.mass_balance"): NOT_YET,
}


def _module_name(path: Path) -> tuple[str, bool]:
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    is_package = parts[-1] == "__init__"
    return ".".join(parts[:-1] if is_package else parts), is_package


def _absolute(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = module.split(".")
    if not is_package:
        base = base[:-1]
    base = base[:len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _is_module(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except ImportError:
        return False


def _visit(node: ast.AST, in_function: bool, module: str, is_package: bool,
           found: set[tuple[str, str]]) -> None:
    for child in ast.iter_child_nodes(node):
        if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
            for other in child.orelse:
                _visit(other, in_function, module, is_package, found)
            continue
        if in_function and isinstance(child, ast.ImportFrom):
            target = _absolute(module, is_package, child)
            if target.split(".")[0] == "parafill":
                for alias in child.names:
                    sub = f"{target}.{alias.name}"
                    found.add((module, sub if _is_module(sub) else target))
        elif in_function and isinstance(child, ast.Import):
            found.update((module, a.name) for a in child.names
                         if a.name.split(".")[0] == "parafill")
        inside = in_function or isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef
                                           | ast.Lambda)
        _visit(child, inside, module, is_package, found)


def function_level_imports() -> set[tuple[str, str]]:
    """(importing module, imported module) of every import of a parafill module inside
    a function (not under ``if TYPE_CHECKING:``)."""
    found: set[tuple[str, str]] = set()
    for path in sorted(SRC.rglob("*.py")):
        module, is_package = _module_name(path)
        _visit(ast.parse(path.read_text(encoding="utf-8")), False, module, is_package, found)
    return found


def test_every_import_inside_a_function_is_listed_with_its_reason() -> None:
    found = function_level_imports()
    new = sorted(found - set(LAZY))
    moved = sorted(set(LAZY) - found)
    assert not new, f"imports inside functions not listed in LAZY (list them with why): {new}"
    assert not moved, f"listed in LAZY but no longer inside a function (take them off): {moved}"


def test_the_scanner_finds_an_import_inside_a_function() -> None:
    """The scanner itself: an import in a function body is found, one at the top or
    under TYPE_CHECKING is not (here on this package's own release module)."""
    found = function_level_imports()
    assert ("parafill.openings", "parafill.pipeline") in found  # openings._rows
    assert not any(m == "parafill.release" for m, _ in found)  # all at its top


def _loaded(code: str) -> list[str]:
    out = subprocess.run([sys.executable, "-c", code + "\nimport sys\nprint(' '.join("
                          "sorted(sys.modules)))"], capture_output=True, text=True, check=True)
    return out.stdout.split()


def test_the_command_line_starts_without_the_heavy_packages() -> None:
    """``import parafill.cli`` (what ``parafill --help`` runs) loads none of HEAVY: the
    imports kept inside functions for start-up keep them out."""
    loaded = _loaded("import parafill.cli")
    assert "parafill.methods" in loaded and "typer" in loaded  # the start-up it needs
    heavy = sorted({m.split(".")[0] for m in loaded} & set(HEAVY))
    assert heavy == [], heavy


def test_import_parafill_loads_the_errors_only() -> None:
    loaded = _loaded("import parafill")
    assert sorted(m for m in loaded if m.startswith("parafill")) == ["parafill",
                                                                     "parafill.errors"]
