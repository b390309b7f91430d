"""Shared fixtures and markers of the test suite.

- ``random_cases``: a function ``(n, seed) -> DataFrame`` of batch rows inside the
  seed model's validity range (seeded, so a failure is reproducible).
- ``cli``: runs ``parafill ARGS`` through the real ``main()`` in the test's process and
  returns a :class:`CliRun` (exit code, stdout, stderr).
- ``@pytest.mark.requires_shared_data("openrocket/x.ork", ...)``: skips the test, naming
  the missing file, where the shared data folder (flight logs, OpenRocket designs; never
  in the repository) does not hold it. The folder is ``$PARAFILL_SHARED_DATA``, else the
  first ``shared/data`` found beside the repository or above it. The ``shared_data``
  fixture gives its path.
- ``@pytest.mark.slow``: a reference solve or a large run; ``pytest -m "not slow"`` is
  the quick run before a commit (README, "Test commands"). Besides the tests marked in
  their files, :data:`SLOW` lists the heaviest of the rest by name (measured with
  ``--durations``), so that the quick run stays under 3 minutes on 2 cores.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
import pytest
from case_rows import random_case_frame  # tests/ is on sys.path under pytest

REPOSITORY = Path(__file__).resolve().parents[1]

#: Test functions (every parametrization) marked slow here: the heaviest of the suite
#: outside the files that mark their own, from ``pytest -m "not slow" --durations=60``
#: (CLI runs of the fits, real logs, kernel-against-solver comparisons, the browser).
#: CI runs them all; a name that no longer exists in its file fails the collection.
SLOW: dict[str, tuple[str, ...]] = {
    "test_batch.py": (
        "test_batch_equals_one_by_one_on_random_cases",
        "test_per_row_methods_and_catalogue_rows_match_predict",
    ),
    "test_batch_default_methods.py": (
        "test_a_named_row_by_row_method_runs",
    ),
    "test_batch_stream.py": (
        "test_no_row_is_parsed_with_the_collector_paused",
    ),
    "test_batch_warnings.py": (
        "test_a_batch_row_carries_the_flags_predict_gives",
    ),
    "test_calibrate_intervals.py": (
        "test_prometheus_calibrate_intervals_warnings_and_montecarlo",
        "test_reconstruct_refuses_an_unconverged_fit",
    ),
    "test_calibrate_two_body.py": (
        "test_acceleration_record_recovers_the_riser_and_the_growth",
        "test_calibrate_gives_the_shared_riser_stiffness",
        "test_force_record_and_the_fitted_case",
    ),
    "test_dop853.py": (
        "test_the_generic_step_is_solve_ivps",
    ),
    "test_fast_mass_balance.py": (
        "test_batch_equals_one_by_one",
        "test_numba_restatement_matches_models",
    ),
    "test_fill_constant_convention.py": (
        "test_cpas_n_gives_the_same_opening_as_the_converted_parafill_n",
    ),
    "test_mass_balance.py": (
        "test_heavier_payload_fills_sooner",
    ),
    "test_methods.py": (
        "test_predict_on_the_reefing_example_runs_the_rest_and_names_the_missing_key",
        "test_the_array_runners_equal_the_one_case_path_on_random_cases",
    ),
    "test_notebook.py": (
        "test_example_notebook_runs",
    ),
    "test_openrocket.py": (
        "test_gzipped_and_plain_xml_read_like_the_zip",
        "test_report_has_a_section_per_deployment_with_its_flight_state",
    ),
    "test_openrocket_sequence.py": (
        "test_cli_json_and_table_show_the_sequence",
    ),
    "test_reconstruct_cli.py": (
        "test_bad_input_one_line_exit_2_nothing_written",
        "test_calibrate_bad_tests_file",
        "test_calibrate_shared_parameters_and_montecarlo",
        "test_json_shape_and_fitted_case_reproduces_the_test",
        "test_table_output",
    ),
    "test_records_events.py": (
        "test_clipped_samples_per_time_and_in_the_trace",
        "test_generic_record_spike_is_never_the_peak",
    ),
    "test_records_formats.py": (
        "test_altitude_only_log_gives_deployment_speed_and_descent_rates",
        "test_cli_bad_event_and_format",
        "test_cli_without_a_case_reports_accelerations_only",
    ),
    "test_records_ravenfip.py": (
        "test_cli_reads_it_by_header_and_by_format",
    ),
    "test_report.py": (
        "test_reefed_case_cli",
    ),
    "test_report_browser.py": (
        "test_prints_to_pdf",
        "test_screenshot",
    ),
    "test_trajectory_kernel.py": (
        "test_kernel_matches_the_one_case_solver_on_random_cases",
        "test_kernel_matches_the_one_case_solver_to_the_ends_of_the_ranges",
    ),
    "test_trajectory_steady.py": (
        "test_the_kernel_and_the_one_case_solver_end_the_same_runs",
    ),
    "test_two_body_kernel.py": (
        "test_the_kernel_equals_the_one_case_solver",
    ),
    "test_two_body_logs.py": (
        "test_cats_100_hz_spike_is_not_a_point_mass_snatch",
        "test_prometheus_10_hz_cannot_show_the_riser",
    ),
    "test_validate.py": (
        "test_cli_table_and_figure",
    ),
}


def shared_data_dir() -> Path:
    """The shared data folder: $PARAFILL_SHARED_DATA, else the first ``shared/data``
    beside the repository or above it (a worktree one level deeper finds it too); the
    path beside the repository when there is none (then every file in it is absent)."""
    if os.environ.get("PARAFILL_SHARED_DATA"):
        return Path(os.environ["PARAFILL_SHARED_DATA"])
    for parent in REPOSITORY.parents:
        candidate = parent / "shared" / "data"
        if candidate.is_dir():
            return candidate
    return REPOSITORY.parent / "shared" / "data"


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers", "requires_shared_data(*paths): skip, naming the file, where the shared "
        "data folder lacks one of paths (relative to it)")


@pytest.hookimpl(tryfirst=True)  # before -m "not slow" deselects by the marks
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    seen: dict[str, set[str]] = {}
    for item in items:
        name = getattr(item, "originalname", item.name)
        seen.setdefault(item.path.name, set()).add(name)
        if name in SLOW.get(item.path.name, ()):
            item.add_marker(pytest.mark.slow)
    if config.option.keyword or any("::" in str(arg) for arg in config.args):
        return  # a part of a file was asked for: its other tests are not collected
    for file, names in SLOW.items():
        if file in seen and not set(names) <= seen[file]:
            raise pytest.UsageError(f"tests/conftest.py SLOW names tests {file} lacks: "
                                    f"{sorted(set(names) - seen[file])}")


def pytest_runtest_setup(item: pytest.Item) -> None:
    for mark in item.iter_markers("requires_shared_data"):
        root = shared_data_dir()
        for rel in mark.args:
            if not (root / rel).exists():
                pytest.skip(f"shared data absent: {root / rel} (set PARAFILL_SHARED_DATA "
                            "to the folder holding it)")


@pytest.fixture
def shared_data() -> Path:
    """The shared data folder (see :func:`shared_data_dir`)."""
    return shared_data_dir()


@pytest.fixture
def random_cases() -> Callable[[int, int], pd.DataFrame]:
    """``random_cases(n, seed)``: :func:`case_rows.random_case_frame`."""
    return random_case_frame


@dataclass(frozen=True)
class CliRun:
    """What one ``parafill`` run gave: exit code, stdout and stderr."""

    code: int
    out: str
    err: str


@pytest.fixture
def cli(capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> Callable[..., CliRun]:
    """``cli("predict", "case.toml", ...)`` or ``cli([...])``: the real ``main()`` (so
    an input error is one line on stderr and exit 2), in the current directory."""
    from parafill.cli import main

    def run(*args: str | Path | list[str | Path]) -> CliRun:
        argv = [str(a) for a in (args[0] if len(args) == 1 and isinstance(args[0], list)
                                 else args)]
        capsys.readouterr()  # what the test printed before is not this run's
        monkeypatch.setattr(sys, "argv", ["parafill", *argv])
        code = 0
        try:
            main()
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        out = capsys.readouterr()
        return CliRun(code, out.out, out.err)

    return run
