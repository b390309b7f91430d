"""The solver's results read back: the FSI fill time and peak riser force, SI.

Readers of LS-DYNA's ASCII outputs, in the layouts LSTC's binout-to-ASCII translator
``l2a`` prints them (the solver writes the same files):

- ``nodout``: per state a line `` n o d a l   p r i n t   o u t   f o r   t i m e  s t e p``
  with the cycle (%8d) and ``( at time%14.7E )``, a heading line, then per node
  ``%9d%13.4E`` and eleven ``%12.4E``: x, y, z displacement, velocity, acceleration and
  x, y, z coordinate; a block headed ``x-rot`` holds rotations and is skipped.
- ``secforc``: per state and section three lines: ``%12d%15.5E`` (section id, time) then
  ``%15.4E%12.4E%12.4E%12.4E`` (x, y, z force, magnitude); the moments; the centroid
  and area.

``binout`` and, failing both, ``d3plot`` are read through lasso-python (the
``parafill[dyna-binout]`` extra) when the ASCII files are absent. The fill time is the
seed's: the first time the canopy's volume reaches the full volume V_max
(docs/seed-model.md); the volume and the projected diameter come from the monitored
canopy nodes (``parafill-dyna.json``).
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...errors import InputError
from .deck import META_FILE
from .geometry import closed_volume, projected_diameter

Array = NDArray[np.float64]
_NODOUT_STATE = re.compile(r"n o d a l\s+p r i n t\s+o u t\s+f o r\s+t i m e\s+s t e p\s*(\d+)"
                           r"\s*\(\s*at time\s*([-+0-9.Ee]+)\s*\)")
#: Fixed widths of a nodout row: id, then 12 values.
_NODOUT_WIDTHS = (9, 13) + (12,) * 11


@dataclass(frozen=True)
class NodalHistory:
    """time [s] (states,); ids (nodes,); coordinates, velocity, acceleration [m, m/s,
    m/s^2] (states, nodes, 3)."""

    time: Array
    ids: NDArray[np.int64]
    coordinates: Array
    velocity: Array
    acceleration: Array

    def index(self, node_id: int) -> int:
        where = np.flatnonzero(self.ids == node_id)
        if not where.size:
            raise InputError("nodout", node_id, "the node is not in the nodal history")
        return int(where[0])


def _fixed(line: str, widths: tuple[int, ...]) -> list[str]:
    out, pos = [], 0
    for w in widths:
        out.append(line[pos:pos + w])
        pos += w
    return out


def read_nodout(path: str | Path) -> NodalHistory:
    """The translational nodal history of an ASCII ``nodout`` file."""
    where = str(path)
    try:
        text = Path(path).read_text(encoding="latin-1")
    except OSError as exc:
        raise InputError("nodout", where, f"cannot be read ({exc.strerror or exc})") from None
    blocks: list[tuple[float, list[int], list[list[float]]]] = []
    state_time: float | None = None
    block: tuple[float, list[int], list[list[float]]] | None = None
    for line in text.splitlines():
        m = _NODOUT_STATE.search(line)
        if m:
            state_time, block = float(m.group(2)), None
            continue
        low = line.lower()
        if "nodal point" in low:
            block = None
            if "x-disp" in low and state_time is not None:
                block = (state_time, [], [])
                blocks.append(block)
            continue
        if block is None or not line.strip():
            continue
        fields = _fixed(line, _NODOUT_WIDTHS)
        try:
            nid, values = int(fields[0]), [float(f) for f in fields[1:]]
        except ValueError:
            raise InputError("nodout", where, "has a row that is not the nodout layout: "
                             f"{line[:60]!r}") from None
        block[1].append(nid)
        block[2].append(values)
    if not blocks or not blocks[0][1]:
        raise InputError("nodout", where, "holds no nodal states (is it a nodout file?)")
    ids = blocks[0][1]
    for t, b_ids, _ in blocks:
        if b_ids != ids[:len(b_ids)]:
            raise InputError("nodout", where, f"lists other nodes at time {t:g} s than at "
                             "the first state")
    whole = [b for b in blocks if len(b[1]) == len(ids)]  # the last may be cut short
    data = np.asarray([b[2] for b in whole], dtype=float)
    return NodalHistory(time=np.asarray([b[0] for b in whole]), ids=np.asarray(ids),
                        coordinates=data[:, :, 9:12], velocity=data[:, :, 3:6],
                        acceleration=data[:, :, 6:9])


@dataclass(frozen=True)
class SectionForces:
    """time [s] (states,); force [N] (states, 3) and its magnitude (states,) of one
    cross-section."""

    time: Array
    force: Array
    magnitude: Array


def read_secforc(path: str | Path, section: int) -> SectionForces:
    """Force history of cross-section ``section`` in an ASCII ``secforc`` file."""
    widths = (12, 15, 15, 12, 12, 12)
    out: list[list[float]] = []
    where = str(path)
    try:
        lines = Path(path).read_text(encoding="latin-1").splitlines()
    except OSError as exc:
        raise InputError("secforc", where, f"cannot be read ({exc.strerror or exc})") from None
    for line in lines:
        head = line[:12].strip()
        if not head.isdigit() or int(head) != section:
            continue
        try:
            values = [float(f) for f in _fixed(line, widths)[1:]]
        except ValueError:
            continue
        out.append(values)
    if not out:
        raise InputError("secforc", where, f"holds no force of cross-section {section}")
    a = np.asarray(out)
    return SectionForces(time=a[:, 0], force=a[:, 1:4], magnitude=a[:, 4])


def _binout(directory: Path, section: int) -> tuple[NodalHistory | None, SectionForces | None]:
    """nodout and secforc from ``binout*`` through lasso-python, when installed.

    The variable names are those the solver stores and l2a reads (``/nodout``: ids, time,
    x_coordinate, x_velocity, x_acceleration, ...; ``/secforc``: ids, time, x_force, ...,
    total_force); lasso's ``Binout.read(dir, variable)`` gives them per state."""
    try:
        from lasso.dyna import Binout
    except ImportError:
        raise InputError("dyna-results", str(directory), "has a binout but no ASCII nodout; "
                         "reading binout needs lasso-python",
                         "pip install 'parafill[dyna-binout]'") from None
    b = Binout(str(directory / "binout*"))
    tops = b.read()
    nodal = None
    if "nodout" in tops:
        def xyz(name: str) -> Array:
            return np.stack([np.asarray(b.read("nodout", f"{a}_{name}"), float)
                             for a in "xyz"], axis=-1)

        nodal = NodalHistory(time=np.asarray(b.read("nodout", "time"), float),
                             ids=np.asarray(b.read("nodout", "ids"), np.int64),
                             coordinates=xyz("coordinate"), velocity=xyz("velocity"),
                             acceleration=xyz("acceleration"))
    forces = None
    if "secforc" in tops:
        ids = np.atleast_1d(np.asarray(b.read("secforc", "ids"), np.int64))
        col = int(np.flatnonzero(ids == section)[0]) if np.any(ids == section) else 0

        def column(name: str) -> Array:
            data = np.asarray(b.read("secforc", name), float)
            return data[:, col] if data.ndim == 2 else data

        forces = SectionForces(time=np.asarray(b.read("secforc", "time"), float),
                               force=np.stack([column(f"{a}_force") for a in "xyz"], axis=-1),
                               magnitude=column("total_force"))
    return nodal, forces


def _d3plot(directory: Path) -> NodalHistory:
    """The nodes' history from ``d3plot`` through lasso-python's ``D3plot``.

    lasso gives the state block the d3plot header calls displacements (IU) as
    ``node_displacement``; whether a file holds displacements or current coordinates is
    told from the first state (the coordinates at t = 0 are the initial ones). Velocities
    and accelerations are taken from the file when written, else differentiated."""
    try:
        from lasso.dyna import ArrayType, D3plot
    except ImportError:
        raise InputError("dyna-results", str(directory), "has only a d3plot; reading it needs "
                         "lasso-python", "pip install 'parafill[dyna-binout]'") from None
    arrays = D3plot(str(directory / "d3plot")).arrays
    time = np.asarray(arrays[ArrayType.global_timesteps], float)
    initial = np.asarray(arrays[ArrayType.node_coordinates], float)
    block = np.asarray(arrays[ArrayType.node_displacement], float)
    scale = max(1.0, float(np.abs(initial).max()))
    is_coordinates = np.allclose(block[0], initial, atol=1e-6 * scale) \
        and not np.allclose(initial, 0.0)
    xyz = block if is_coordinates else initial[None] + block

    def rate(name: str, values: Array) -> Array:
        given = arrays.get(name)
        if given is not None:
            return np.asarray(given, float)
        return np.gradient(values, time, axis=0) if len(time) > 1 else np.zeros_like(values)

    velocity = rate(ArrayType.node_velocity, xyz)
    return NodalHistory(time=time, ids=np.asarray(arrays[ArrayType.node_ids], np.int64),
                        coordinates=xyz, velocity=velocity,
                        acceleration=rate(ArrayType.node_acceleration, velocity))


@dataclass(frozen=True)
class FsiResult:
    """The FSI run's fill time [s] (None when the volume never reached V_max), peak riser
    force [N] and its time [s], and the histories [s, m^3, m, N, m/s]."""

    fill_time_s: float | None
    peak_force_N: float
    peak_force_time_s: float
    full_volume_m3: float
    max_volume_m3: float
    force_source: str
    time_s: Array = field(repr=False)
    volume_m3: Array = field(repr=False)
    projected_diameter_m: Array = field(repr=False)
    velocity_m_s: Array = field(repr=False)
    force_time_s: Array = field(repr=False)
    force_N: Array = field(repr=False)

    def to_dict(self) -> dict[str, Any]:
        return {"fill_time_s": self.fill_time_s, "peak_force_N": self.peak_force_N,
                "peak_force_time_s": self.peak_force_time_s,
                "full_volume_m3": self.full_volume_m3, "max_volume_m3": self.max_volume_m3,
                "force_source": self.force_source}


def first_crossing(time: Array, values: Array, level: float) -> float | None:
    """The first time [s] ``values`` reaches ``level`` (linear between samples), or None."""
    above = np.flatnonzero(values >= level)
    if not above.size:
        return None
    i = int(above[0])
    if i == 0:
        return float(time[0])
    v0, v1 = float(values[i - 1]), float(values[i])
    return float(time[i - 1] + (level - v0) / (v1 - v0) * (time[i] - time[i - 1]))


def read_meta(directory: str | Path) -> dict[str, Any]:
    path = Path(directory) / META_FILE
    try:
        meta: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError("DIR", str(directory), f"must hold the {META_FILE} that parafill dyna "
                         f"wrote ({exc})") from None
    if meta.get("format") != "parafill-dyna 1":
        raise InputError(str(path), meta.get("format"), "is not a parafill-dyna 1 description")
    return meta


def read_results(directory: str | Path, full_volume: float | None = None) -> FsiResult:
    """The FSI fill time and riser force from the solver's outputs in ``directory``."""
    d = Path(directory)
    meta = read_meta(d)
    section = int(meta["riser_section"])
    nodal: NodalHistory | None = None
    forces: SectionForces | None = None
    if (d / "secforc").is_file():
        forces = read_secforc(d / "secforc", section)
    if (d / "nodout").is_file():
        nodal = read_nodout(d / "nodout")
    elif list(d.glob("binout*")):
        nodal, binout_forces = _binout(d, section)
        forces = forces or binout_forces
    if nodal is None and (d / "d3plot").is_file():
        nodal = _d3plot(d)
    if nodal is None:
        raise InputError("DIR", str(d), "holds no nodal history (nodout, binout or d3plot): "
                         "run the solver in it first (README.md there says how)")
    v_max = float(meta["full_volume_m3"] if full_volume is None else full_volume)
    grid = [[nodal.index(n) for n in row] for row in meta["monitor_grid"]]
    confluence = nodal.index(int(meta["confluence_node"]))
    volume = np.empty(len(nodal.time))
    diameter = np.empty(len(nodal.time))
    for s in range(len(nodal.time)):
        pts = nodal.coordinates[s]
        axis = pts[[row[0] for row in grid]].mean(axis=0) - pts[confluence]
        volume[s] = closed_volume(pts, grid)
        diameter[s] = projected_diameter(pts, grid, axis)
    speed = np.linalg.norm(nodal.velocity[:, confluence, :], axis=1)
    if forces is not None:
        f_t, f_n, source = forces.time, forces.magnitude, "secforc (lines at the confluence)"
    else:
        mass = float(meta["payload_mass_kg"])
        acc = np.linalg.norm(nodal.acceleration[:, confluence, :], axis=1)
        f_t, f_n, source = nodal.time, mass * acc, "payload mass x acceleration (nodal history)"
    k = int(np.argmax(f_n))
    return FsiResult(
        fill_time_s=first_crossing(nodal.time, volume, v_max), peak_force_N=float(f_n[k]),
        peak_force_time_s=float(f_t[k]), full_volume_m3=v_max,
        max_volume_m3=float(volume.max()), force_source=source, time_s=nodal.time,
        volume_m3=volume, projected_diameter_m=diameter, velocity_m_s=speed,
        force_time_s=f_t, force_N=f_n)


def compare(fsi: FsiResult, prediction: Any) -> dict[str, Any]:
    """The FSI run beside every method that ran: fill time and peak force, and their
    ratio to the FSI's (None where either is missing)."""
    rows: dict[str, Any] = {"fsi": fsi.to_dict()}
    for key, res in prediction.results.items():
        t = getattr(res, "fill_time_s", None)
        f = getattr(res, "peak_force_N", None)
        rows[key] = {
            "fill_time_s": t, "peak_force_N": f,
            "peak_force_time_s": getattr(res, "peak_force_time_s", None),
            "fill_time_over_fsi": None if t is None or not fsi.fill_time_s
            else float(t) / fsi.fill_time_s,
            "peak_force_over_fsi": None if f is None or not fsi.peak_force_N or not math.isfinite(f)
            else float(f) / fsi.peak_force_N}
    return rows
