"""Sobol' sensitivity indices of a case's results over its ``[uncertainty]`` inputs.

Variance-based global sensitivity (Sobol' 2001; the estimators of Saltelli et al.
2010, as SALib implements them, Herman and Usher 2017): for an output Y and an input
X_i, the first-order index S1_i = V[E(Y | X_i)] / V(Y) is the share of Y's variance
that X_i explains alone, and the total index ST_i = E[V(Y | X_~i)] / V(Y) the share it
takes part in, alone or with others (ST_i >= S1_i; ST_i - S1_i is its interactions).
Each index comes with a 95 % bootstrap half-width (``*_conf``).

The design is Saltelli's: ``base`` points of a scrambled Sobol' sequence (a power of 2)
in the unit cube of 2d dimensions give the matrices A, B and the d matrices A_B^(i),
``base`` (d + 2) cases in all (SALib's ``SALib.sample.sobol.sample``). Each unit
coordinate u is mapped to its input through the inverse distribution function of the
input's ``[uncertainty]`` entry (:func:`inverse_cdf`), so every distribution
:mod:`parafill.many.montecarlo` samples can be used, not only SALib's own.

Outputs (:func:`run_sensitivity`): every method's ``fill_time_s`` and
``altitude_loss_m`` (the height lost to steady descent, on arrays:
:mod:`parafill.many.batch_descent`), the design load ``design_load_N`` (the safety
factor times the peak force of the method the design-load rule picks, case by case:
:mod:`parafill.design`) and ``design_load_altitude_loss_m``, the height lost by that
method. The estimators need every case solved: an output with a
sample that failed, or that does not vary, is listed in ``not_analysed`` with why,
not given indices. The check against an exact answer is in the tests (the Ishigami
function, whose indices are known in closed form; docs/descent.md).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray
from scipy import stats

from .. import governing
from ..errors import InputError
from ..inputs import Case
from ..io.fields import FIELDS
from .batch import ERROR_COLUMN, run_batch
from .batch_input import out_of_range
from .montecarlo import check_uncertainty, new_seed
from .sweep import base_row

FloatArray = NDArray[np.float64]
#: One input: its distribution's name and checked parameters (SI).
Distribution = tuple[str, Mapping[str, float]]

#: The name of the design-load output.
LARGEST_PEAK = "design_load_N"
#: The name of the output of the design-load method's height lost.
DESIGN_HEIGHT = "design_load_altitude_loss_m"
#: Per-method result keys analysed.
METHOD_KEYS: tuple[str, ...] = ("fill_time_s", "altitude_loss_m")
#: Index names, in the order printed.
INDICES: tuple[str, ...] = ("S1", "S1_conf", "ST", "ST_conf")
#: Bootstrap resamples for the confidence half-widths.
RESAMPLES = 100
#: The most base samples (the design holds base (d + 2) cases in memory).
MAX_BASE = 2**20


def inverse_cdf(name: str, params: Mapping[str, float], u: FloatArray) -> FloatArray:
    """The quantiles at ``u`` (in (0, 1)) of one ``[uncertainty]`` distribution: normal
    (mean, std), uniform (low, high), lognormal (median, sigma of ln X) or triangular
    (low, mode, high), as :mod:`parafill.many.montecarlo` defines them."""
    p = params
    if name == "normal":
        return np.asarray(stats.norm.ppf(u, loc=p["mean"], scale=p["std"]), dtype=float)
    if name == "uniform":
        return p["low"] + u * (p["high"] - p["low"])
    if name == "lognormal":
        return np.asarray(p["median"] * np.exp(p["sigma"] * stats.norm.ppf(u)), dtype=float)
    if name == "triangular":
        width = p["high"] - p["low"]
        return np.asarray(stats.triang.ppf(u, (p["mode"] - p["low"]) / width, loc=p["low"],
                                           scale=width), dtype=float)
    raise InputError("distribution", name, "must be normal, uniform, lognormal or triangular")


def check_base(base: int) -> int:
    """``base`` checked: a whole power of 2 from 2 to :data:`MAX_BASE`."""
    if isinstance(base, bool) or not isinstance(base, int | np.integer) or base < 2 \
            or base > MAX_BASE or int(base) & (int(base) - 1):
        raise InputError("--samples", base, "with --sensitivity, the number of base samples "
                         f"N must be a power of 2 from 2 to {MAX_BASE} (Sobol' sequences; "
                         "N (d + 2) cases are run), e.g. 256 or 1024")
    return int(base)


def sobol_design(distributions: Sequence[Distribution], base: int, seed: int) -> FloatArray:
    """Saltelli's design for first and total indices: ``base`` (d + 2) rows, one column
    per input, in the inputs' own units (SI)."""
    from SALib.sample import sobol as sobol_sample

    base = check_base(base)
    d = len(distributions)
    if d < 1:
        raise InputError("uncertainty", None, "needs at least one uncertain input")
    problem = {"num_vars": d, "names": [f"x{i}" for i in range(d)], "bounds": [[0, 1]] * d}
    unit = sobol_sample.sample(problem, base, calc_second_order=False, seed=int(seed))
    # a scrambled Sobol' point lies inside the open cube; 0 or 1 would be an infinite
    # quantile of a normal input, so the (measure-zero) faces are moved in by 1e-12
    unit = np.clip(unit, 1e-12, 1.0 - 1e-12)
    return np.column_stack([inverse_cdf(name, p, unit[:, i])
                            for i, (name, p) in enumerate(distributions)])


def sobol_indices(names: Sequence[str], outputs: Mapping[str, FloatArray], seed: int
                  ) -> tuple[dict[str, dict[str, dict[str, float]]], dict[str, str]]:
    """Sobol' indices of each output (values on a :func:`sobol_design`, in its row order)
    over the inputs ``names``: ({output: {input: {S1, S1_conf, ST, ST_conf}}},
    {output: why it was not analysed})."""
    from SALib.analyze import sobol as sobol_analyze

    problem = {"num_vars": len(names), "names": list(names)}
    indices: dict[str, dict[str, dict[str, float]]] = {}
    skipped: dict[str, str] = {}
    for output, values in outputs.items():
        y = np.asarray(values, dtype=float)
        bad = int((~np.isfinite(y)).sum())
        if bad:
            skipped[output] = (f"{bad} of {y.size} cases have no value (failed or out of "
                               "range); Sobol' estimators need every case")
            continue
        if np.ptp(y) <= 1e-12 * max(1.0, float(np.max(np.abs(y)))):
            skipped[output] = "does not vary over the samples (no variance to share out)"
            continue
        si = sobol_analyze.analyze(problem, y, calc_second_order=False,
                                   num_resamples=RESAMPLES, seed=int(seed))
        indices[output] = {name: {key: float(si[key][i]) for key in INDICES}
                           for i, name in enumerate(names)}
    return indices, skipped


def sobol_of_function(func: Callable[[FloatArray], FloatArray],
                      distributions: Mapping[str, Distribution], base: int, seed: int
                      ) -> dict[str, dict[str, float]]:
    """Sobol' indices of ``func`` (rows of inputs -> one output each) over
    ``distributions`` (name -> distribution): {input: {S1, S1_conf, ST, ST_conf}}."""
    design = sobol_design(list(distributions.values()), base, seed)
    indices, skipped = sobol_indices(list(distributions), {"y": func(design)}, seed)
    if skipped:
        raise InputError("function", skipped["y"], "cannot be analysed")
    return indices["y"]


@dataclass(frozen=True)
class SensitivityResult:
    """A Sobol' analysis of one case.

    base_samples N, runs N (d + 2), seed: as run; inputs: the dispersed dotted paths;
    indices: output -> input -> {S1, S1_conf, ST, ST_conf} [-]; not_analysed: output
    -> why; peak_force_methods: the methods the design load is chosen from (rule:
    :data:`parafill.design.RULE`); table: every case's inputs and results;
    failed: cases with an error; out_of_range: path -> cases outside its valid range.
    """

    base_samples: int
    runs: int
    seed: int
    inputs: tuple[str, ...]
    indices: dict[str, dict[str, dict[str, float]]]
    not_analysed: dict[str, str]
    peak_force_methods: tuple[str, ...]
    table: pd.DataFrame
    failed: int
    out_of_range: dict[str, int]

    def to_dict(self) -> dict[str, Any]:
        """The JSON object: settings, then ``sobol``: output -> input -> indices."""
        out: dict[str, Any] = {
            "base_samples": self.base_samples, "runs": self.runs, "seed": self.seed,
            "inputs": list(self.inputs), "failed_samples": self.failed,
            "out_of_range": dict(self.out_of_range),
            "design_load_rule": governing.RULE,
            "design_load_methods": list(self.peak_force_methods),
            "sobol": self.indices,
        }
        if self.not_analysed:
            out["not_analysed"] = dict(self.not_analysed)
        return out


def sensitivity_outputs(table: pd.DataFrame) -> tuple[dict[str, FloatArray], tuple[str, ...]]:
    """The analysed outputs of a batch table: each method's METHOD_KEYS (methods with a
    value in some case), the governing peak force and its method's height lost; and
    the methods the peak is chosen among."""
    outputs: dict[str, FloatArray] = {}
    for key in METHOD_KEYS:
        for col in table.columns:
            method, _, k = str(col).partition(".")
            if method == "design_load":
                continue
            values = pd.to_numeric(table[col], errors="coerce").to_numpy(dtype=float)
            if k == key and np.isfinite(values).any():
                outputs[str(col)] = values
    peak_methods = tuple(str(c).partition(".")[0] for c in table.columns
                         if str(c).partition(".")[2] == governing.KEY
                         and not str(c).startswith("design_load.")
                         and pd.to_numeric(table[c], errors="coerce").notna().any())
    for name, col in ((LARGEST_PEAK, "design_load.design_load_N"),
                      (DESIGN_HEIGHT, "design_load.altitude_loss_m")):
        if col in table.columns and pd.to_numeric(table[col], errors="coerce").notna().any():
            outputs[name] = pd.to_numeric(table[col], errors="coerce").to_numpy(dtype=float)
    return outputs, peak_methods


def run_sensitivity(
    case: Case,
    base: int,
    seed: int | None = None,
    methods: Iterable[str] | None = None,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    chunk_size: int | None = None,
    progress: bool = False,
) -> SensitivityResult:
    """Sobol' indices of ``case``'s results over its ``[uncertainty]`` inputs, from
    ``base`` (a power of 2) base samples: base (d + 2) cases run through
    :func:`parafill.many.batch.run_batch` (``seed``: None = fresh, reported)."""
    base = check_base(base)
    seed = new_seed() if seed is None else seed
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InputError("--seed", seed, "must be a whole number >= 0")
    dispersions = check_uncertainty(case)
    paths = list(dispersions)
    design = sobol_design([(case.uncertainty[p]["distribution"], dispersions[p])
                           for p in paths], base, int(seed))
    row = base_row(case, paths)
    frame = pd.DataFrame({col: [value] * len(design) for col, value in row.items()})
    for i, path in enumerate(paths):
        frame[FIELDS[path].column] = design[:, i]
    table = run_batch(frame, methods, workers=workers, scheduler=scheduler,
                      chunk_size=chunk_size, progress=progress, descent=("altitude_loss_m",))
    outputs, peak_methods = sensitivity_outputs(table)
    indices, skipped = sobol_indices(paths, outputs, int(seed))
    outside = {p: int(out_of_range(p, design[:, i]).sum()) for i, p in enumerate(paths)}
    return SensitivityResult(
        base_samples=base, runs=len(design), seed=int(seed), inputs=tuple(paths),
        indices=indices, not_analysed=skipped, peak_force_methods=peak_methods, table=table,
        failed=int(table[ERROR_COLUMN].notna().sum()), out_of_range=outside)
