"""Monte Carlo dispersions: sample the uncertain inputs, solve every sample.

The case's ``[uncertainty]`` table (read by :mod:`parafill.io.case_file`, numbers in
the key's SI unit) declares one distribution per input:

- ``normal``: ``mean``, ``std`` (> 0);
- ``uniform``: ``low`` < ``high``;
- ``lognormal``: ``median`` (> 0) and ``sigma`` (> 0), the standard deviation of
  the natural log, so ln X ~ N(ln median, sigma^2);
- ``triangular``: ``low`` <= ``mode`` <= ``high``, ``low`` < ``high``.

Samples are drawn with :func:`numpy.random.default_rng` (PCG64) from ``seed``, one
input after another in the table's order, before any work is shared out, so the
same seed gives the same samples and the same numbers locally, with ``workers``
or on a Dask cluster. A sample outside its input's valid range is not clipped: its
row gets an ``error`` and it is counted in ``out_of_range``. Statistics are over
the samples each method solved: mean, standard deviation (ddof = 1) and the
percentiles P1, P5, P50, P95, P99 (numpy's linear interpolation).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from .. import inputs
from ..display import montecarlo_html
from ..errors import InputError, check_type
from ..inputs import Case
from ..io.fields import FIELDS, LANDING_UNCERTAIN
from . import landing
from .batch import ERROR_COLUMN, run_batch
from .batch_input import out_of_range
from .stats import statistics
from .sweep import PLOTTED_KEYS, base_row

FloatArray = NDArray[np.float64]
Sampler = Callable[[np.random.Generator, Mapping[str, float], int], FloatArray]

#: Error messages kept as examples in a report.
ERROR_EXAMPLES: int = 3


def _normal(rng: np.random.Generator, p: Mapping[str, float], n: int) -> FloatArray:
    return rng.normal(p["mean"], p["std"], n)


def _uniform(rng: np.random.Generator, p: Mapping[str, float], n: int) -> FloatArray:
    return rng.uniform(p["low"], p["high"], n)


def _lognormal(rng: np.random.Generator, p: Mapping[str, float], n: int) -> FloatArray:
    return rng.lognormal(math.log(p["median"]), p["sigma"], n)


def _triangular(rng: np.random.Generator, p: Mapping[str, float], n: int) -> FloatArray:
    return rng.triangular(p["low"], p["mode"], p["high"], n)


#: distribution name -> its sampler (the parameters each takes, and their checks, are
#: inputs.DISTRIBUTIONS and inputs.check_distribution: a Case checks [uncertainty]).
SAMPLERS: dict[str, Sampler] = {
    "normal": _normal,
    "uniform": _uniform,
    "lognormal": _lognormal,
    "triangular": _triangular,
}


def check_distribution(path: str, entry: Mapping[str, Any]) -> dict[str, float]:
    """The checked numeric parameters of one ``[uncertainty]`` entry
    (:func:`parafill.inputs.check_distribution`, named by the key's short name as in a
    case file); InputError names ``uncertainty.<key>.<param>``."""
    short = FIELDS[path].short if path in FIELDS else path
    return inputs.check_distribution(short, dict(entry))


def check_uncertainty(case: Case, landing: bool = False) -> dict[str, dict[str, float]]:
    """Every ``[uncertainty]`` entry of ``case`` checked: dotted path -> parameters.
    landing: the wind (``wind.speed``, ``wind.direction``) may be dispersed too (it acts
    on the landing pass, :mod:`parafill.many.landing`, not on the batch)."""
    if not case.uncertainty:
        raise InputError("uncertainty", None, "the case has no [uncertainty] table; add one "
                         "entry per uncertain input, e.g. effective_porosity = "
                         "{ distribution = \"normal\", mean = 0.046, std = 0.005 }")
    out = {}
    for path, entry in case.uncertainty.items():
        if landing and path in LANDING_UNCERTAIN:
            out[path] = inputs.check_distribution(path, dict(entry))
            continue
        if path in LANDING_UNCERTAIN:
            raise InputError(f"uncertainty.{path}", entry, "the wind acts on the descent "
                             "only: a Monte Carlo run disperses it for the landing spread, "
                             "not this analysis")
        if path not in FIELDS or path.startswith("reefing."):
            raise InputError(f"uncertainty.{path}", entry, "not a numeric case key of a "
                             "batch row (reefing stages cannot be dispersed)")
        out[path] = check_distribution(path, entry)
    return out


def new_seed() -> int:
    """A fresh seed from the operating system's entropy (report it to reproduce a run)."""
    return int(np.random.SeedSequence().entropy)  # type: ignore[arg-type]


#: Most samples one run draws: at about 2 KB a sample with every method's results, 4 GB
#: of the machine's memory; percentiles P1/P99 are resolved to 1e-3 long before.
MAX_SAMPLES: int = 2_000_000


def sample_frame(case: Case, samples: int, seed: int) -> pd.DataFrame:
    """``samples`` rows: the case with each uncertain input drawn from its distribution
    (the wind's draws, which no batch row carries, are in :func:`draw_samples`)."""
    return draw_samples(case, samples, seed)[0]


def draw_samples(case: Case, samples: int, seed: int
                 ) -> tuple[pd.DataFrame, dict[str, FloatArray]]:
    """(the batch rows, the wind's draws: path -> values), every input drawn in the
    ``[uncertainty]`` table's order from one generator. The rows carry no wind: the
    fills fly in still air (docs/descent.md) and the landing pass applies it."""
    if isinstance(samples, bool) or not isinstance(samples, int | np.integer) or samples < 2:
        raise InputError("--samples", samples, "must be a whole number >= 2")
    if samples > MAX_SAMPLES:
        raise InputError("--samples", samples, f"must be at most {MAX_SAMPLES:,}: the samples "
                         "and their results are held in memory (about 2 KB a sample with "
                         "every method)", "for more, run several seeds and pool them")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InputError("--seed", seed, "must be a whole number >= 0")
    dispersions = check_uncertainty(case, landing=True)
    row = base_row(case.model_copy(update={"wind": inputs.Wind()}),
                   [p for p in dispersions if p in FIELDS])
    rng = np.random.default_rng(int(seed))
    frame = pd.DataFrame({col: [value] * samples for col, value in row.items()})
    wind: dict[str, FloatArray] = {}
    for path, params in dispersions.items():
        sampler = SAMPLERS[case.uncertainty[path]["distribution"]]
        values = sampler(rng, params, int(samples))
        if path in FIELDS:
            frame[FIELDS[path].column] = values
        else:
            wind[path] = values
    return frame, wind


@dataclass(frozen=True)
class MonteCarloResult:
    """A Monte Carlo run.

    samples, seed: as run; table: every sample's inputs and results (one row each,
    as :func:`parafill.many.batch.run_batch`); stats: method -> result key -> {"n", "mean",
    "std", "p1", "p5", "p50", "p95", "p99"} in the key's unit (fill_time_s [s],
    peak_force_N [N]); out_of_range: dotted path -> samples outside that input's valid
    range; failed: samples with an error (any cause); error_examples: a few messages.
    """

    samples: int
    seed: int
    uncertainty: dict[str, dict[str, Any]]
    table: pd.DataFrame
    stats: dict[str, dict[str, dict[str, float]]]
    out_of_range: dict[str, int]
    failed: int
    error_examples: tuple[str, ...]
    #: The landing spread (parafill.many.landing.spread; None: no ground, no wind).
    landing: dict[str, Any] | None = None

    def _repr_html_(self) -> str:
        """Jupyter's display: the statistics table (parafill.display.montecarlo_html)."""
        return montecarlo_html(self)

    def to_dict(self) -> dict[str, Any]:
        """The JSON object: run settings, failures, then one entry per method."""
        out: dict[str, Any] = {
            "samples": self.samples,
            "seed": self.seed,
            "uncertainty": self.uncertainty,
            "failed_samples": self.failed,
            "out_of_range": dict(self.out_of_range),
        }
        if self.error_examples:
            out["error_examples"] = list(self.error_examples)
        out.update(self.stats)
        if self.landing is not None:
            out["landing"] = self.landing
        return out


def summarise(table: pd.DataFrame) -> dict[str, dict[str, dict[str, float]]]:
    """Statistics of fill_time_s and peak_force_N for every method in ``table``."""
    out: dict[str, dict[str, dict[str, float]]] = {}
    for col in table.columns:
        method, _, key = str(col).partition(".")
        if key in PLOTTED_KEYS:
            values = pd.to_numeric(table[col], errors="coerce").to_numpy(dtype=float)
            out.setdefault(method, {})[key] = statistics(values)
    # a method with no value in any sample did not apply (e.g. Eq 22 without lambda_g);
    # samples where an applicable method failed are counted in failed_samples
    return {m: keys for m, keys in out.items() if any(k["n"] for k in keys.values())}


def run_montecarlo(
    case: Case,
    samples: int,
    seed: int | None = None,
    methods: Iterable[str] | None = None,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    chunk_size: int | None = None,
    progress: bool = False,
    landing_method: str | None = None,
) -> MonteCarloResult:
    """Draw ``samples`` cases from ``case.uncertainty`` (``seed``: None = fresh, reported)
    and run ``methods`` on them (see :func:`parafill.many.batch.run_batch`). With a
    ground or a dispersed wind, every sample also descends to the landing
    (:mod:`parafill.many.landing`) by its design-load method, or ``landing_method``."""
    check_type(case, Case, "case", "a parafill.Case with an [uncertainty] table")
    seed = new_seed() if seed is None else seed
    frame, wind = draw_samples(case, samples, seed)
    table = run_batch(frame, methods, workers=workers, scheduler=scheduler,
                      chunk_size=chunk_size, progress=progress)
    drawn = {p: frame[FIELDS[p].column].to_numpy(float) for p in case.uncertainty
             if p in FIELDS}
    spread = None
    if landing.wanted(case):
        spread = _landing(case, table, {**drawn, **wind}, landing_method)
    errors = table[ERROR_COLUMN].dropna()
    outside = {path: int(out_of_range(path, values).sum()) for path, values in drawn.items()}
    outside.update({path: int(_wind_out_of_range(path, values).sum())
                    for path, values in wind.items()})
    return MonteCarloResult(
        samples=int(samples), seed=int(seed), uncertainty=dict(case.uncertainty), table=table,
        stats=summarise(table), out_of_range=outside, failed=int(errors.size),
        error_examples=tuple(str(e) for e in errors.iloc[:ERROR_EXAMPLES]),
        landing=spread,
    )


def _wind_out_of_range(path: str, values: FloatArray) -> NDArray[np.bool_]:
    """The wind's draws outside the case's valid range (inputs.Wind)."""
    if path == "wind.speed":
        return ~((values >= 0.0) & (values <= 200.0))
    return ~((values >= -360.0) & (values <= 360.0))


def _landing(case: Case, table: pd.DataFrame, drawn: Mapping[str, FloatArray],
             method: str | None) -> dict[str, Any]:
    """The landing pass (parafill.many.landing): its columns added to ``table``, its
    spread returned."""
    ran = [str(c).partition(".")[0] for c in table.columns
           if str(c).partition(".")[2] == "fill_time_s"]
    design = (list(table["design_load.method"]) if "design_load.method" in table.columns
              else [None] * len(table))
    methods = []
    for i, chosen in enumerate(design):
        first = method if method is not None else chosen if isinstance(chosen, str) else None
        others = [m for m in ran if m != first
                  and np.isfinite(pd.to_numeric(table[f"{m}.fill_time_s"].iloc[i],
                                                errors="coerce"))]
        methods.append(([first] if first else []) + others)
    # a row's error may name a method that did not run while others did: every row
    # with a method to try is landed
    ok = np.ones(len(table), dtype=bool)
    columns = landing.landing_columns(case, drawn, methods, ok)
    for col, values in columns.items():
        table[col] = values
    out = landing.spread(table)
    out["rule"] = ("the method given" if method is not None
                   else "each sample's design-load method (parafill.design), else the "
                   "first other method that lands")
    return out
