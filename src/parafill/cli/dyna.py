"""``parafill dyna CASE.toml -o DIR``: an LS-DYNA ALE/FSI inflation deck; and
``parafill dyna-results DIR``: the solver's results beside parafill's methods.
Presentation only; the work is :mod:`parafill.interop.dyna`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from ..io import read_case
from ..io.atomic import check_new_directory
from ..io.fields import FIELDS
from ..io.units import to_si
from .output import fmt, print_json, user_text


def _quantity(text: str | None, field: str, option: str) -> float | None:
    if text is None:
        return None

    return to_si(FIELDS[field], text, option)


def dyna_cmd(
    case_file: Annotated[Path, typer.Argument(help="Case file (TOML).")],
    out_dir: Annotated[Path, typer.Option("-o", "--out", help="Directory to write (must not "
                                          "exist or be empty); complete or not at all.")],
    mesh: Annotated[str, typer.Option("--mesh", help="coarse, medium or fine (ALE elements "
                                      "D0/16, D0/32, D0/64; docs/dyna.md).")] = "coarse",
    folded: Annotated[bool, typer.Option("--folded/--flat", help="Canopy at line stretch: "
                                         "pleated with the mouth closed (default) or the "
                                         "flat constructed disc.")] = True,
    end_time: Annotated[str | None, typer.Option("--end-time", help="End time (s, or a unit "
                                                 "string); default 1.5 x the seed model's "
                                                 "fill time.")] = None,
    gores: Annotated[int | None, typer.Option("--gores", help="Gore count (even); default "
                                              "from the 28 ft canopy's gore width.")] = None,
    vent: Annotated[str | None, typer.Option("--vent-diameter", help="Apex vent diameter "
                                             "(m or a unit string); default from "
                                             "canopy.geometric_porosity, else none.")] = None,
    fabric: Annotated[str, typer.Option("--fabric", help="Cloth: mil-c-7020-type-i, "
                                        "mil-c-7020-type-ii or mil-c-44378-type-i.")]
    = "mil-c-7020-type-i",
) -> None:
    """Write an explicit ALE/FSI LS-DYNA deck of the case (not run here; docs/dyna.md)."""
    from ..interop.dyna.deck import write_deck_dir
    from ..interop.dyna.model import build_model

    check_new_directory(out_dir, "-o")  # before the work (an existing file is refused)
    case = read_case(case_file)
    model = build_model(case, mesh=mesh, folded=folded,
                        end_time=_quantity(end_time, "reefing.disreef_time", "--end-time"),
                        gores=gores,
                        vent_diameter=_quantity(vent, "canopy.nominal_diameter",
                                                "--vent-diameter"),
                        fabric_key=fabric)
    path = write_deck_dir(model, out_dir)
    print(path / "model.k")
    print(f"{model.ale.elements} ALE elements, {len(model.canopy.triangles)} cloth elements; "
          f"end time {model.end_time:.4g} s (seed model's fill time {model.seed_fill_time:.4g} s)")
    print(f"not run here: see {path / 'README.md'} for how to run it")


def dyna_results_cmd(
    directory: Annotated[Path, typer.Argument(help="Directory written by parafill dyna, "
                                              "after the solver ran in it.")],
    case_file: Annotated[Path | None, typer.Option("--case", help="The case file, to lay "
                                                   "every method beside the FSI run.")] = None,
    json_out: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    plot: Annotated[Path | None, typer.Option("--plot", help="Directory for dyna_force.png "
                                              "and dyna_volume.png.")] = None,
) -> None:
    """The FSI fill time and peak riser force from the solver's outputs, beside the seed
    model's and every method's."""
    from ..interop.dyna.results import compare, read_meta, read_results

    meta = read_meta(directory)
    prediction = None
    full_volume = None
    if case_file is not None:
        from ..pipeline import predict

        case = read_case(case_file)
        prediction = predict(case)
        seed = prediction.results.get("mass_balance")
        full_volume = None if seed is None else seed.full_volume_m3
    fsi = read_results(directory, full_volume)
    if prediction is not None:
        rows = compare(fsi, prediction)
    else:
        rows = {"fsi": fsi.to_dict(),
                "mass_balance": {"fill_time_s": meta.get("seed_fill_time_s")}}
    if plot is not None:
        from ..interop.dyna.figures import write_figures

        inputs: tuple[Any, ...] = () if case_file is None else (case_file,)
        written = write_figures(fsi, prediction, plot, str(meta.get("case", "")), inputs)
        if not json_out:
            for p in written:
                print(p)
    if json_out:
        print_json({"case": meta.get("case"), "results": rows})
        return
    table = Table(title=f"{user_text(meta.get('case', ''))}: FSI (LS-DYNA) and parafill",
                  title_justify="left")
    for heading in ("", "fill time [s]", "peak force [N]", "at [s]"):
        table.add_column(heading, justify="left" if not heading else "right")
    for key, row in rows.items():
        table.add_row(key, *("-" if row.get(k) is None else fmt(row[k])
                             for k in ("fill_time_s", "peak_force_N", "peak_force_time_s")))
    console = Console()
    console.print(table)
    if fsi.fill_time_s is None:
        console.print(f"the FSI volume never reached V_max = {fsi.full_volume_m3:.4g} m^3 "
                      f"(largest {fsi.max_volume_m3:.4g} m^3)")


def register(app: typer.Typer) -> None:
    app.command("dyna")(dyna_cmd)
    app.command("dyna-results")(dyna_results_cmd)
