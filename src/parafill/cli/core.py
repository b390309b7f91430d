"""``parafill predict``, ``parafill example``, ``parafill plot`` and ``parafill canopies``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console

from ..catalogue import all_types, sources
from ..errors import InputError
from ..io import read_case
from ..io.atomic import check_output, write_text_atomic
from ..io.units import check_system
from ..methods import check_names, names
from .output import print_json, print_prediction, user_text

UnitsOption = Annotated[str, typer.Option("--units", help="Display units: si or us.")]


def _method_names() -> str:
    return ", ".join(names())


MethodsOption = Annotated[list[str] | None, typer.Option(
    "--method", "-m", help=f"Method to run (repeatable; default: every one): {_method_names()}.")]


def check_units(units: str) -> str:
    """``units`` if it is a display system ('si' or 'us'); InputError otherwise."""
    return check_system(units)


def predict_cmd(
    case_file: Annotated[Path, typer.Argument(help="Case file (TOML).")],
    json_out: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    units: UnitsOption = "si",
    method: MethodsOption = None,
    histories: Annotated[Path | None, typer.Option(
        "--histories", help="Also write every method's time histories (.csv or .parquet; "
        "docs/report.md).")] = None,
) -> None:
    """Every method that can run on a case file; for each one that cannot, why not."""
    check_units(units)
    if histories is not None:  # refuse a bad output path before the work

        check_output(histories, [case_file], "--histories")
    pred = _predict_some(read_case(case_file), method)
    if histories is not None:
        from ..report import write_histories

        write_histories(pred, histories, inputs=[case_file])
    _show(with_design_load(pred), json_out, units)


def with_design_load(pred: Any) -> dict[str, Any]:
    """pred.to_dict() with the top-level "design_load" (parafill.design) where a method
    that ran gives a peak force."""
    from ..design import design_dict

    data: dict[str, Any] = pred.to_dict()
    load = design_dict(pred)
    if load is not None:
        data["design_load"] = load
    return data


def _predict_some(case: Any, methods: list[str] | None) -> Any:
    """predict(case, methods); an InputError when no method could run (exit 2)."""
    from ..pipeline import predict

    pred = predict(case, check_names(methods or None))
    if not pred.results:
        reasons = "; ".join(f"{k}: {why}" for k, why in pred.skipped.items())
        raise InputError("case", case.name, f"no method can run on it ({reasons})")
    return pred


def _show(data: dict[str, Any], json_out: bool, units: str) -> None:
    if json_out:
        print_json(data)
    else:
        print_prediction(data, Console(), units)


def example_cmd(
    name: Annotated[str, typer.Argument(help="Example name: c9 (the seed paper's C-9).")],
    toml: Annotated[bool, typer.Option("--toml", help="Print the example's case file.")] = False,
    output: Annotated[Path | None, typer.Option(
        "-o", "--output", help="With --toml: write the case file here instead of printing "
        "it (complete or not at all).")] = None,
    json_out: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    units: UnitsOption = "si",
) -> None:
    """Run a worked example (c9: the seed paper's C-9 at 20,000 ft)."""
    from ..examples import example_case, example_text


    check_units(units)
    if output is not None and not toml:
        raise InputError("-o", str(output), "is for the case file: give it with --toml")
    if toml:
        text = example_text(name)
        if output is None:
            print(text, end="")
        else:
            write_text_atomic(output, text, field="-o")
            print(output)
        return
    from ..pipeline import predict
    from ..solve.mass_balance import solve_mass_balance

    case = example_case(name)
    data = predict(case).to_dict()
    steps = solve_mass_balance(case, search="paper-steps")
    data["mass_balance"]["paper_steps_fill_time_s"] = steps.fill_time_s
    _show(data, json_out, units)


def plot_cmd(
    case_file: Annotated[Path, typer.Argument(help="Case file (TOML).")],
    out_dir: Annotated[
        Path, typer.Option("-o", "--out", help="Directory for the PNG files.")
    ] = Path("."),
    trial: Annotated[
        list[float] | None,
        typer.Option("--trial", help="Trial fill times [s] for the volume figure (repeatable)."),
    ] = None,
) -> None:
    """PNG figures of the methods that ran: the seed model's velocity, canopy volume for
    trial t_f and force (when it runs), and every method's force and velocity overlaid."""
    from ..plotting import check_trials, write_core_figures
    from ..plotting.common import check_targets, prepare_dir
    from ..plotting.mass_balance import CORE_FIGURES
    from ..plotting.methods import OVERLAYS, write_overlays

    check_trials(trial)
    case = read_case(case_file)
    out = prepare_dir(out_dir)
    check_targets([out / name for name in CORE_FIGURES]
                  + [out / f"{stem}.png" for _, _, stem in OVERLAYS], (case_file,))
    pred = _predict_some(case, None)
    paths = []
    if "mass_balance" in pred.results:
        paths += write_core_figures(pred.case, out, trial, inputs=(case_file,))
    elif trial:
        raise InputError("--trial", trial, "the volume figure needs the seed model, which "
                         f"did not run: {pred.skipped.get('mass_balance')}")
    paths += write_overlays(pred, out, inputs=(case_file,))
    for p in paths:
        print(p)
    for key, why in pred.skipped.items():
        print(f"{key} not drawn: {why}")


def canopies_cmd(
    json_out: Annotated[bool, typer.Option("--json", help="Print the catalogue as JSON.")] = False,
) -> None:
    """The canopy catalogue: C_D0, C_x, fill constant n, growth exponent j, L_s/D0, D_p/D0."""
    from rich.table import Table


    types = all_types()
    if json_out:
        print_json({"canopies": {t.key: t.to_dict() for t in types}, "sources": sources()})
        return

    def num(value: float | None) -> str:
        return "-" if value is None else f"{value:g}"

    table = Table(title="Canopy catalogue (C_D0 on S0 = pi D0^2/4; - : not published)",
                  title_justify="left")
    for heading in ("type", "C_D0 range", "C_D0 used", "C_x", "n", "j", "L_s/D0", "D_p/D0"):
        table.add_column(heading, justify="left" if heading == "type" else "right")
    for t in types:
        lo, hi = t.drag_coefficient_range
        table.add_row(t.key, f"{lo:g}-{hi:g}", num(t.drag_coefficient),
                      num(t.opening_force_coefficient), num(t.fill_constant),
                      num(t.growth_exponent), num(t.line_length_ratio),
                      num(t.projected_diameter_ratio))
    console = Console()
    console.print(table)
    console.print("[dim]Every number's citation: parafill canopies --json (per field), "
                  "docs/catalogue.md.[/dim]")
    for key, text in sources().items():
        console.print(f"[dim]{user_text(key)}: {user_text(text)}[/dim]")


def register(app: typer.Typer) -> None:
    app.command("predict")(predict_cmd)
    app.command("example")(example_cmd)
    app.command("plot")(plot_cmd)
    app.command("canopies")(canopies_cmd)
