"""Files written by batch, sweep and Monte Carlo are complete or absent, never an input;
malformed rows are their own error; every output is checked before any work."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from parafill.cli import app
from parafill.errors import InputError
from parafill.io import tables
from parafill.many import batch as many_batch
from parafill.many.distributed import LOCAL_THREADS

C9_TOML = Path(__file__).parents[1] / "src/parafill/examples/c9.toml"
MC_TOML = """
[canopy]
nominal_diameter = 8.5344
suspension_line_length = 8.5344
drag_area = 54.4412
effective_porosity = 0.046
[payload]
mass = 90.72
[deployment]
velocity = 80.772
density_ratio = 1.0
[uncertainty]
mass = { distribution = "normal", mean = 90.72, std = 5.0 }
"""


def run(args: list[str]):
    return CliRunner().invoke(app, args)


def one_line_input_error(result, field: str) -> str:
    """The CLI result is the InputError main() prints as one line and exit 2."""
    assert isinstance(result.exception, InputError), result.output
    message = str(result.exception)
    assert field in message and "\n" not in message
    return message


@pytest.fixture
def cases_csv(tmp_path, random_cases) -> Path:
    path = tmp_path / "cases.csv"
    random_cases(30, seed=3).to_csv(path, index=False)
    return path


# ----------------------------------------------------------------------------- the input
def test_output_that_is_the_input_is_refused_before_reading(cases_csv, tmp_path):
    before = cases_csv.read_bytes()
    one_line_input_error(run(["batch", str(cases_csv), "-o", str(cases_csv)]), "-o")
    link = tmp_path / "link.csv"
    link.symlink_to(cases_csv)
    one_line_input_error(run(["batch", str(cases_csv), "-o", str(link), "-m", "three_stage"]),
                         "-o")
    one_line_input_error(run(["batch", str(link), "-o", str(cases_csv)]), "-o")
    assert cases_csv.read_bytes() == before


def ragged_file(path: Path, rows: int, bad: dict[int, str], random_cases) -> pd.DataFrame:
    """A CSV of ``rows`` random cases where the rows in ``bad`` get one field more
    ('more') or one fewer ('fewer'); returns the frame as written for the good rows."""
    frame = random_cases(rows, seed=11)
    lines = frame.to_csv(index=False).splitlines()
    for i, kind in bad.items():
        lines[i + 1] = lines[i + 1] + ",7" if kind == "more" else lines[i + 1].rsplit(",", 1)[0]
    path.write_text("\n".join(lines) + "\n")
    return frame


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])  # streamed / in memory
def test_a_ragged_row_is_that_rows_error(tmp_path, suffix, random_cases):
    src = tmp_path / "ragged.csv"
    bad = {57: "more", 58: "fewer", 131: "more"}
    frame = ragged_file(src, 150, bad, random_cases)
    out = tmp_path / f"out{suffix}"
    result = run(["batch", str(src), "-o", str(out), "-m", "mass_balance", "-m", "three_stage",
                  "--chunk-size", "40"])  # several blocks; the bad rows in the second/fourth
    assert result.exit_code == 0, result.output
    table = pd.read_csv(out) if suffix == ".csv" else pd.read_parquet(out)
    assert len(table) == 150
    errors = table["error"]
    for i in bad:
        assert f"line {i + 2} of ragged.csv has" in errors[i], errors[i]
        assert np.isnan(table["mass_balance.fill_time_s"][i])
    good = [i for i in range(150) if i not in bad]
    reference = many_batch.run_batch(frame.iloc[good], ["mass_balance", "three_stage"])
    np.testing.assert_allclose(table["mass_balance.fill_time_s"].to_numpy()[good],
                               reference["mass_balance.fill_time_s"].to_numpy(), rtol=1e-12)
    assert table["error"].notna().sum() == len(bad) + reference["error"].notna().sum()


def test_reader_keeps_quoted_newlines_and_names_non_utf8(tmp_path):
    path = tmp_path / "q.csv"
    path.write_text('name,mass_kg\n"two\nlines, and a comma",5\nplain,6\n')
    for rows in (None, 1):
        frame = pd.concat(list(tables.iter_table_blocks(path, rows)))
        assert frame["name"].tolist() == ["two\nlines, and a comma", "plain"]
        assert frame["mass_kg"].tolist() == [5, 6]
    path.write_bytes(b"name,mass_kg\n\xff\xfe,5\n")
    with pytest.raises(InputError, match="UTF-8"):
        tables.read_table(path)


# ----------------------------------------------------------------------------- the output
def test_an_error_or_ctrl_c_mid_stream_leaves_the_old_file(cases_csv, tmp_path, monkeypatch):
    out = tmp_path / "out.csv"
    out.write_text("old results\n")
    real = many_batch.run_chunk
    calls = {"n": 0}

    def interrupted(frame, methods, warning_text=False, **options):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return real(frame, methods, warning_text, **options)

    monkeypatch.setattr(many_batch, "run_chunk", interrupted)
    result = run(["batch", str(cases_csv), "-o", str(out), "-m", "three_stage",
                  "--chunk-size", "5"])
    # chunks run two at a time (many.distributed.LOCAL_THREADS): the next may have started
    assert 3 <= calls["n"] < 3 + LOCAL_THREADS and result.exit_code != 0
    assert out.read_text() == "old results\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cases.csv", "out.csv"]


def test_unknown_column_leaves_the_old_output_untouched(tmp_path, random_cases):
    src, out = tmp_path / "c.csv", tmp_path / "out.csv"
    frame = random_cases(4, seed=1)
    frame["nominal_diamter_m"] = 1.0
    frame.to_csv(src, index=False)
    out.write_bytes(b"x" * 1000)
    message = one_line_input_error(run(["batch", str(src), "-o", str(out)]), "column")
    assert "nominal_diamter_m" in message
    assert out.read_bytes() == b"x" * 1000


def _unwritable(tmp_path: Path) -> dict[str, Path]:
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    targets = {"a directory": tmp_path, "under a file": blocker / "out.csv"}
    if Path("/dev/full").exists():
        targets["a device"] = Path("/dev/full")
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    if not os.access(locked, os.W_OK):  # root ignores modes
        targets["no permission"] = locked / "out.csv"
    return targets


def test_unwritable_outputs_are_refused_before_any_work(cases_csv, tmp_path, monkeypatch):
    def no_work(*args, **kwargs):
        raise AssertionError("computed before the output was checked")

    monkeypatch.setattr(many_batch, "run_chunk", no_work)
    for why, target in _unwritable(tmp_path).items():
        for args, field in (
                (["batch", str(cases_csv), "-o", str(target)], "-o"),
                (["sweep", str(C9_TOML), "--vary", "velocity=40:80:3", "-o", str(target)], "-o"),
                (["sweep", str(C9_TOML), "--vary", "velocity=40:80:3", "--plot", str(target)],
                 "--plot"),
                (["montecarlo", str(C9_TOML), "-n", "4", "--samples-out", str(target)],
                 "--samples-out"),
                (["montecarlo", str(C9_TOML), "-n", "4", "--plot", str(target)], "--plot")):
            if field == "--plot" and why == "a directory":
                continue  # a directory is what --plot wants
            result = run(args)
            assert isinstance(result.exception, InputError), (why, args, result.output)
            assert field in str(result.exception), (why, str(result.exception))


def test_figures_and_samples_are_written_whole(tmp_path):
    case = tmp_path / "mc.toml"
    case.write_text(MC_TOML)
    figs, samples = tmp_path / "figs", tmp_path / "samples.tsv"
    result = run(["montecarlo", str(case), "-n", "20", "--seed", "1", "-m", "mass_balance",
                  "--plot", str(figs), "--samples-out", str(samples)])
    assert result.exit_code == 0, result.output
    pngs = sorted(figs.iterdir())
    assert [p.name for p in pngs] == ["montecarlo_mass_balance_fill_time_s.png",
                                      "montecarlo_mass_balance_peak_force_N.png"]
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in pngs)
    table = pd.read_csv(samples, sep="\t")
    assert len(table) == 20 and table["mass_balance.fill_time_s"].notna().all()
    assert not [p for p in tmp_path.rglob("*.part*")]


def test_sigint_mid_stream_leaves_the_old_file(tmp_path, random_cases):
    """A real Ctrl-C (SIGINT to the CLI process) while a stream is being written."""
    import signal
    import subprocess
    import sys

    src, out = tmp_path / "big.csv", tmp_path / "out.csv"
    frame = random_cases(40, seed=5)
    pd.concat([frame] * 500, ignore_index=True).to_csv(src, index=False)  # 20 000 rows
    out.write_text("old results\n")
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1] / "src"),
           "PARAFILL_NO_NUMBA": "1"}  # the numpy path: slow enough to be interrupted
    proc = subprocess.Popen([sys.executable, "-m", "parafill", "batch", str(src), "-o",
                             str(out), "-m", "mass_balance", "--chunk-size", "200"],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    def writing() -> bool:  # rows in the temporary file beside the target
        for part in tmp_path.glob(".out.csv.*"):
            try:
                if part.stat().st_size > 0:
                    return True
            except FileNotFoundError:  # renamed into place: the run ended
                pass
        return False

    for _ in range(1200):  # a bounded count of waits on the process, no clock read
        if writing() or proc.poll() is not None:
            break
        try:
            proc.wait(timeout=0.05)
        except subprocess.TimeoutExpired:
            pass
    assert writing(), "the run never started writing"
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=60)
    assert proc.returncode != 0
    assert out.read_text() == "old results\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["big.csv", "out.csv"]


def test_tsv_and_parquet_inputs_stream_like_csv(tmp_path, random_cases):
    frame = random_cases(30, seed=8)
    frame.to_csv(tmp_path / "c.csv", index=False)
    frame.to_csv(tmp_path / "c.tsv", index=False, sep="\t")
    frame.to_parquet(tmp_path / "c.parquet", index=False)
    outputs = {}
    for name in ("c.csv", "c.tsv", "c.parquet"):
        out = tmp_path / f"out_{name.split('.')[1]}.csv"
        result = run(["batch", str(tmp_path / name), "-o", str(out), "-m", "mass_balance",
                      "--chunk-size", "7"])
        assert result.exit_code == 0, result.output
        outputs[name] = pd.read_csv(out)
    pd.testing.assert_frame_equal(outputs["c.csv"], outputs["c.tsv"])
    pd.testing.assert_frame_equal(outputs["c.csv"], outputs["c.parquet"])
    assert outputs["c.csv"]["mass_balance.fill_time_s"].notna().all()


def test_bad_table_files_are_one_line_errors(tmp_path, random_cases):
    text = random_cases(1, seed=1).to_csv(index=False)
    files = {"dup.csv": b"mass_kg,mass_kg\n1,2\n", "empty.csv": b"",
             "binary.csv": b"\x89PNG\r\n\x1a\n" + bytes(range(256)) * 8, "dir.csv": None}
    for name, data in files.items():
        path = tmp_path / name
        if data is None:
            path.mkdir()
        else:
            path.write_bytes(data)
        one_line_input_error(run(["batch", str(path), "-o", str(tmp_path / "o.csv")]),
                             "cases file")
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + text.encode())
    result = run(["batch", str(bom), "-o", str(tmp_path / "o.csv"), "-m", "mass_balance"])
    assert result.exit_code == 0, result.output
    assert pd.read_csv(tmp_path / "o.csv")["mass_balance.fill_time_s"].notna().all()
    assert not (tmp_path / "o.parquet").exists()


def test_a_monte_carlo_whose_every_sample_fails_is_an_error(tmp_path):
    case = tmp_path / "mc.toml"
    case.write_text(MC_TOML.replace('mass = { distribution = "normal", mean = 90.72, std = 5.0 }',
                                    'mass = { distribution = "normal", mean = -90.0, std = 1.0 }'))
    samples = tmp_path / "s.csv"
    result = run(["montecarlo", str(case), "-n", "8", "--seed", "2", "-m", "mass_balance",
                  "--samples-out", str(samples)])
    message = one_line_input_error(result, "every sample failed")
    assert "payload.mass" in message
    assert pd.read_csv(samples)["error"].notna().all()


def test_a_binary_cases_file_is_named_as_binary(tmp_path) -> None:
    import pytest

    from parafill.errors import InputError
    from parafill.io.tables import read_header

    path = tmp_path / "cases.csv"
    path.write_bytes(b"\x00\x01\x02" * 100)
    with pytest.raises(InputError, match="binary data"):
        read_header(path)
