"""Every DOP853 step of the compiled (numba) kernels, written out from the tableau of
:mod:`parafill.solve.dop853` by this module rather than by hand: one generator, pasted
into each kernel's module between the markers ``# BEGIN GENERATED DOP853 STEPS`` and
``# END GENERATED DOP853 STEPS`` (numba caches machine code only for functions in a
source file).

Two forms:

- for a kernel whose state and rates are tuples of scalars (the mass-balance kernel,
  solve.mass_balance.numba_steps), :func:`step_source`: one expression per component
  (a kernel on tuples keeps its state in registers); its expressions keep the order of
  the sums of the hand-written step it replaced (the earlier stages' sum times h, then
  the last stage's term), so its numbers did not change;
- for a kernel whose state and stage rates are arrays, :func:`array_source`: the step,
  the error norm and the dense output, a loop over the integrated components with each
  sum written out over the tableau's nonzero entries in column order, which is the
  order in which a loop over a whole row of the tableau adds them (a zero term adds
  nothing), so a loop and this code give the same numbers; for the drag-area-growth
  kernel (solve.trajectory.kernel_dop853, :data:`TRAJECTORY_STEPS`) and the generic
  step the two-body kernel inlines (solve.dop853_step, :data:`GENERIC_STEPS`).

tests/test_dop853.py checks that every pasted section is what this module generates
now; after a change here, regenerate them all with

    python -m parafill.solve.dop853_codegen

The arrays the generated code reads (``_A``, ``_B``, ``_C``, ``_E3``, ``_E5`` of
:func:`parafill.solve.dop853.tableau`; ``_AX``, ``_CX``, ``_DD`` of
:func:`parafill.solve.dop853.dense_tableau`), ``njit``, ``math`` and the kernel's own
functions are the module's.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .dop853 import N_STAGES, dense_tableau, tableau

BEGIN = "# BEGIN GENERATED DOP853 STEPS (parafill.solve.dop853_codegen; do not edit)"
END = "# END GENERATED DOP853 STEPS"
_WIDTH = 96


@dataclass(frozen=True)
class StepSpec:
    """One step function: its name, the rates function it calls (rates(form, P, u,
    *state) -> tuple), the state components it integrates (n_state, of a state tuple
    of ``size``), those in the error estimates (n_error), and its docstring."""

    name: str
    rates: str
    n_state: int
    n_error: int
    size: int
    doc: str


def _wrap(head: str, terms: list[str], indent: str) -> list[str]:
    """head + " + ".join(terms), broken after a " +" to stay within _WIDTH."""
    lines, line = [], head
    for k, term in enumerate(terms):
        piece = term if k == 0 else " + " + term
        if len(line) + len(piece) > _WIDTH and line.strip():
            lines.append(line + (" +" if k else ""))
            line = indent + term
        else:
            line += piece
    lines.append(line)
    return lines


def _stage_argument(s: int, i: int, A: np.ndarray) -> list[str]:
    """The state argument i of stage s: y[i] + h * (sum of the earlier stages) + a * the
    previous stage."""
    earlier = [f"_A[{s}, {j}] * k{j}[{i}]" for j in range(s - 1) if A[s, j] != 0.0]
    last = f"a * k{s - 1}[{i}]"
    if not earlier:
        return [f"            y[{i}] + {last},"]
    lines = _wrap(f"            y[{i}] + h * (", earlier, "                     ")
    lines[-1] += f") + {last},"
    return lines


def step_source(spec: StepSpec) -> str:
    """The source of one step function (module docstring)."""
    A, B, _, E3, E5 = tableau()
    comps = range(spec.n_state)
    out = ["@njit(**_JIT)",
           f"def {spec.name}(form: int, P: Any, u: float, y: Any, h: float,",
           "        k0: Any) -> tuple[Any, Any, Any, Any]:",
           f'    """{spec.doc}"""']
    for s in range(1, N_STAGES):
        out.append(f"    a = h * _A[{s}, {s - 1}]")
        out.append(f"    k{s} = {spec.rates}(form, P, u + _C[{s}] * h,")
        for i in comps:
            out += _stage_argument(s, i, A)
        out[-1] = out[-1][:-1] + ")"
    b_terms = [k for k in range(N_STAGES) if B[k] != 0.0]
    out.append("    y_new = (")
    for i in comps:
        out += _wrap(f"        y[{i}] + h * (", [f"_B[{k}] * k{k}[{i}]" for k in b_terms],
                     "                     ")
        out[-1] += "),"
    out.append("    )")
    args = ", ".join(f"y_new[{i}]" for i in comps)
    out.append(f"    k12 = {spec.rates}(form, P, u + h, {args})")
    for name, E in (("e5", E5), ("e3", E3)):
        terms = [k for k in range(N_STAGES + 1) if E[k] != 0.0]
        out.append(f"    {name} = (")
        for i in range(spec.n_error):
            out += _wrap("        ", [f"_{name.upper()}[{k}] * k{k}[{i}]" for k in terms],
                         "        ")
            out[-1] += ","
        out.append("    )")
    if spec.n_state == spec.size:
        out.append("    return y_new, k12, e5, e3")
    else:
        pad = ", 0.0" * (spec.size - spec.n_state)
        y_full = ", ".join(f"y_new[{i}]" for i in comps) + pad
        k_full = ", ".join(f"k12[{i}]" for i in comps) + pad
        out.append(f"    return ({y_full}), ({k_full}), e5, e3")
    return "\n".join(out) + "\n"


#: The mass-balance kernel's steps (solve.mass_balance.numba_steps).
MASS_BALANCE_STEPS: tuple[StepSpec, ...] = (
    StepSpec("step5", "rates5", 5, 3, 5,
             "One DOP853 step of length h from (u, y), k0 = rates5 at (u, y): (y(u + h), "
             "the\n    rates there, and the 5th- and 3rd-order error estimates of p, V, s)."),
    StepSpec("step3", "rates3", 3, 3, 5,
             "step5 for (p, V, s) only: y, k0 and the two results y(u + h) and its rates "
             "are\n    5-tuples as in step5, their last two entries (q, W) unused (y, k0) or "
             "zero."),
)


@dataclass(frozen=True)
class ArraySpec:
    """The step, error norm and dense output of a kernel whose state and stage rates are
    arrays (y (n,), K (16, n): rows 0-12 a step's stages, 13-15 the dense output's):
    the three functions' names and parameter lists, their decorator, the rates call
    (a format with {t}, {y} and {row}: it writes dy/dt at (t, y) into K[row]), the
    integrated components (``for c in range(nc)``, index ``index`` of c; ``count``:
    the line that sets nc, or "" where nc is a parameter) and the docstrings."""

    names: tuple[str, str, str]
    params: tuple[str, str, str]
    decorator: str
    rates: str
    index: str
    count: str
    docs: tuple[str, str, str]


def _signature(decorator: str, name: str, params: str, returns: str, doc: str) -> list[str]:
    """The decorator, the def line(s) (broken after a comma to stay within _WIDTH) and
    the docstring."""
    lines, line = [decorator], f"def {name}("
    pieces = params.split(", ")
    for k, piece in enumerate(pieces):
        piece += ", " if k < len(pieces) - 1 else f") -> {returns}:"
        if len(line) + len(piece.rstrip()) > _WIDTH:
            lines.append(line.rstrip())
            line = "        "
        line += piece
    return [*lines, line, f'    """{doc}"""']


def _weighted(head: str, weights: np.ndarray, weight: str, tail: str) -> list[str]:
    """head + the sum of weight.format(k) * K[k, i] over the nonzero weights, in the
    order of k, + tail (wrapped)."""
    terms = [f"{weight.format(k)} * K[{k}, i]" for k in np.flatnonzero(weights)]
    lines = _wrap(head, terms, "                ")
    lines[-1] += tail
    return lines


def _each(spec: ArraySpec, body: list[str]) -> list[str]:
    """body (indented 8) over the integrated components."""
    return ["    for c in range(nc):", f"        i = {spec.index}", *body]


def array_source(spec: ArraySpec) -> str:
    """The step, the error norm and the dense output of ``spec`` (module docstring):
    the sums run over the tableau's nonzero entries in the order of its columns."""
    A, B, _, E3, E5 = tableau()
    AX, _, DD = dense_tableau()
    step, error, dense = spec.names
    count = [f"    {spec.count}"] if spec.count else []
    out = _signature(spec.decorator, step, spec.params[0], "None", spec.docs[0]) + count
    for s in range(1, N_STAGES):
        out += _each(spec, _weighted("        tmp[i] = y[i] + h * (", A[s, :s],
                                     f"_A[{s}, {{}}]", ")"))
        out.append("    " + spec.rates.format(t=f"t + _C[{s}] * h", y="tmp", row=s))
    out += ["    for i in range(y.shape[0]):", "        ynew[i] = y[i]"]
    out += _each(spec, _weighted("        ynew[i] = y[i] + h * (", B, "_B[{}]", ")"))
    out.append("    " + spec.rates.format(t="t + h", y="ynew", row=N_STAGES))
    out += ["", ""]
    out += _signature(spec.decorator, error, spec.params[1], "float", spec.docs[1])
    out += ["    e5n = 0.0", "    e3n = 0.0"]
    out += _each(spec, [*_weighted("        a5 = (", E5, "_E5[{}]", ")"),
                        *_weighted("        a3 = (", E3, "_E3[{}]", ")"),
                        "        sc = atol[i] + rtol * max(abs(y[i]), abs(ynew[i]))",
                        "        e5n += (a5 / sc) ** 2", "        e3n += (a3 / sc) ** 2"])
    out += ["    if e5n == 0.0 and e3n == 0.0:", "        return 0.0",
            "    d = e5n + 0.01 * e3n", "    if not math.isfinite(d):",
            "        return math.inf", "    return abs(h) * e5n / math.sqrt(d * y.shape[0])",
            "", ""]
    out += _signature(spec.decorator, dense, spec.params[2], "None", spec.docs[2]) + count
    for r in range(3):
        out += _each(spec, _weighted("        tmp[i] = y0[i] + h * (", AX[r],
                                     f"_AX[{r}, {{}}]", ")"))
        out.append("    " + spec.rates.format(t=f"t0 + _CX[{r}] * h", y="tmp",
                                              row=N_STAGES + 1 + r))
    out += ["    for i in range(y0.shape[0]):", "        for r in range(7):",
            "            D[r, i] = 0.0", "        D[7, i] = y0[i]"]
    body = ["        dy = y1[i] - y0[i]", "        D[0, i] = dy",
            "        D[1, i] = h * K[0, i] - dy",
            "        D[2, i] = 2.0 * dy - h * (K[12, i] + K[0, i])"]
    for r in range(4):
        body += _weighted(f"        D[{3 + r}, i] = h * (", DD[r], f"_DD[{r}, {{}}]", ")")
    out += _each(spec, body)
    out += ["    D[8, 0] = t0", "    D[8, 1] = h"]
    return "\n".join(out) + "\n"


#: The drag-area-growth trajectory kernel's functions (solve.trajectory.kernel_dop853):
#: straight down it integrates 3 of its 5 components (_ORDER[:nc], nc = _components(cur)).
TRAJECTORY_STEPS = ArraySpec(
    names=("_step", "_err", "_make_dense"),
    params=("P: Any, cur: Any, t: float, y: Any, h: float, K: Any, ynew: Any, tmp: Any, "
            "bx: Any, bc: Any",
            "K: Any, h: float, y: Any, ynew: Any, atol: Any, rtol: float, nc: int",
            "P: Any, cur: Any, t0: float, y0: Any, h: float, y1: Any, K: Any, D: Any, "
            "tmp: Any, bx: Any, bc: Any"),
    decorator="@njit(**_JIT)",
    rates="_rates(P, cur, {t}, {y}, K, {row}, bx, bc)",
    index="_ORDER[c]",
    count="nc = _components(cur)",
    docs=("One DOP853 step from (t, y), K[0] = rates at (t, y): ynew, K[1:13] (tmp: a\n"
          "    work vector; the components outside _ORDER[:nc] keep their value).",
          "scipy DOP853's error norm of the step (<= 1: accept), over _ORDER[:nc]\n"
          "    (dop853_step.error_norm).",
          "The dense output of the accepted step (t0, y0) -> (t0 + h, y1), as scipy's\n"
          "    DOP853 builds it: K (16, 5) holds the step's 13 stage rates and gets the 3 "
          "extra\n    ones; D (10, 5) gets the interpolant (rows 0-6), y0 (row 7), (t0, h) "
          "(row 8)."),
)

#: The generic step of :mod:`parafill.solve.dop853_step` (any right-hand side, passed in
#: and inlined; the integrated components comps[:nc]).
GENERIC_STEPS = ArraySpec(
    names=("step", "error_norm", "make_dense"),
    params=("rates: Any, args: Any, t: float, y: Any, h: float, K: Any, ynew: Any, "
            "tmp: Any, comps: Any, nc: int",
            "K: Any, h: float, y: Any, ynew: Any, atol: Any, rtol: float, comps: Any, "
            "nc: int",
            "rates: Any, args: Any, t0: float, y0: Any, h: float, y1: Any, K: Any, D: Any, "
            "tmp: Any, comps: Any, nc: int"),
    decorator='@njit(inline="always", **JIT)',
    rates="rates(args, {t}, {y}, K, {row})",
    index="comps[c]",
    count="",
    docs=("One DOP853 step of length h from (t, y), K[0] = rates at (t, y): ynew (the\n"
          "    8th-order solution) and K[1:13] (K[12]: the rates at (t + h, ynew)); tmp: "
          "a work\n    vector of the state's size (its entries outside comps[:nc] are "
          "left as they are).",
          "scipy DOP853's error norm of the step (<= 1: accept), over comps[:nc]:\n"
          "    |h| e5 / sqrt(n (e5 + 0.01 e3)), n the state's size, e5 and e3 the scaled "
          "sums of\n    squares of the 5th- and 3rd-order estimates, scale atol_i + rtol "
          "max(|y_i|, |ynew_i|);\n    0 where both estimates are 0, inf where they are "
          "not finite.",
          "The dense output of the accepted step (t0, y0) -> (t0 + h, y1), as scipy's\n"
          "    DOP853 builds it: K gets the 3 extra stages (rows 13-15); D (10, n) the\n"
          "    interpolant (rows 0-6, zero outside comps[:nc]), y0 (row 7), (t0, h) "
          "(row 8)."),
)


def bodies() -> dict[str, str]:
    """The generated text of each module that has a section, by module name."""
    return {
        "parafill.solve.mass_balance.numba_steps":
            "\n\n".join(step_source(s) for s in MASS_BALANCE_STEPS),
        "parafill.solve.trajectory.kernel_dop853": array_source(TRAJECTORY_STEPS),
        "parafill.solve.dop853_step": array_source(GENERIC_STEPS),
    }


def section(module: str = "parafill.solve.mass_balance.numba_steps") -> str:
    """The generated section of ``module`` (a key of :func:`bodies`), markers included."""
    return f"{BEGIN}\n\n\n{bodies()[module]}\n\n{END}\n"


def pasted(text: str) -> str:
    """The generated section of a module's text (ValueError without the markers)."""
    start, end = text.index(BEGIN), text.index(END)
    return text[start:end + len(END)] + "\n"


def module_path(module: str) -> Path:
    """The source file of ``module`` (a parafill module), beside this one."""
    root = Path(__file__).resolve().parents[2]
    return root.joinpath(*module.split(".")).with_suffix(".py")


def main() -> None:
    """Replace the generated section of every module of :func:`bodies` with the current
    one (the file is rewritten only where it changed)."""
    for module in bodies():
        file = module_path(module)
        text = file.read_text(encoding="utf-8")
        new = text.replace(pasted(text), section(module))
        if new != text:
            file.write_text(new, encoding="utf-8")
            print(f"regenerated {file}")


if __name__ == "__main__":
    main()
