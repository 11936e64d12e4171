"""The lattice and its wake over time for ParaView: one .vtu a step (meshio) and a .pvd index.

``F.pvd`` is a ParaView collection (time steps in s) of ``F/F_0000.vtu``, ... Each VTU holds
the vortex lattice as quadrilateral cells, points in m (SI), with the cell arrays

* ``circulation``: the element's vortex strength, m^2/s: the horseshoe strength of the planar
  linear lattice (:mod:`flagflutter.aero.uvlm`, the aerodynamic state), or the ring strength
  of the large-amplitude 3D lattice (:mod:`flagflutter.aero.nonlinear.rings3d`);
* ``wake``: 0 on the support and plate, 1 in the wake.

Linear model: the planar lattice (element k of strip j between x = k dx and (k + 1) dx,
strip-major, as the aerodynamic state) with, for display, the plate's vertical deflection
applied and the wake drawn on the trailing edge's path convected at U; the flutter mode over
one period (scaled to a trailing-edge amplitude), or the records of a march. Large-amplitude
model: the deformed ring lattice and its wake, corners and strengths as the lattice has them.

The VTU files are written by meshio (VTK's XML format, data base64-encoded and zlib-compressed:
ParaView, VTK's XML reader, or any XML parser with base64 and zlib read them); the .pvd index,
a list of (time, file) in XML, is written with :mod:`xml.etree`.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from flagflutter.case import Case
from flagflutter.errors import InputError
from flagflutter.paths import check_output
from flagflutter.viz.motion import window

__all__ = ["PARAVIEW_HINT", "Step", "check_paraview_path", "write_flutter_paraview",
           "write_lco_paraview", "write_series"]

Array = NDArray[np.float64]
PARAVIEW_HINT = "pip install meshio (or pip install flagflutter, which declares it)"


@dataclass(frozen=True)
class Step:
    """One time step: points (P, 3) m, quads (C, 4) point indices, cell arrays (C,)."""

    time: float
    points: Array
    quads: NDArray[np.intp]
    cell_data: dict[str, Array]


def _meshio():
    try:
        import meshio
    except ImportError:  # pragma: no cover - meshio is a declared dependency
        raise InputError(f"--paraview: needs the meshio package ({PARAVIEW_HINT})") from None
    return meshio


def check_paraview_path(path: Path, option: str = "--paraview") -> Path:
    """Refuse a name not ending in .pvd, a path that cannot be written or a file where the
    steps' folder goes, before any computation (:func:`flagflutter.paths.check_output`)."""
    path = Path(path)
    check_output(path, option, (".pvd",))
    check_output(path.with_suffix(""), option, folder=True)
    _meshio()
    return path


def write_series(path: Path, steps: Sequence[Step]) -> Path:
    """Write ``path`` (.pvd) and one .vtu a step in the folder ``path`` without its suffix."""
    meshio = _meshio()
    path = check_paraview_path(Path(path), "path")
    folder = path.with_suffix("")
    folder.mkdir(parents=True, exist_ok=True)
    root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    coll = ET.SubElement(root, "Collection")
    for k, st in enumerate(steps):
        name = f"{folder.name}_{k:04d}.vtu"
        mesh = meshio.Mesh(st.points, [("quad", np.asarray(st.quads, dtype=np.int64))],
                           cell_data={n: [np.asarray(v, dtype=float)]
                                      for n, v in st.cell_data.items()})
        meshio.write(folder / name, mesh, file_format="vtu")  # binary, zlib-compressed
        ET.SubElement(coll, "DataSet", timestep=f"{st.time:.9g}", group="", part="0",
                      file=f"{folder.name}/{name}")
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)
    return path


# -- the linear model's planar lattice --------------------------------------------------------


def _linear_grid(case: Case, lattice, z_stations: Array) -> tuple[Array, NDArray[np.intp]]:
    """Points and quads of the planar lattice with heights z (rows + 1,) m at x = i dx."""
    rows = lattice.rows
    half = 0.5 * case.plate.width
    y = np.linspace(-half, half, 2) if lattice.is_2d else lattice.y_edges
    x = np.arange(rows + 1) * lattice.dx
    pts = np.empty((y.size, rows + 1, 3))
    pts[:, :, 0] = x[None, :]
    pts[:, :, 1] = y[:, None]
    pts[:, :, 2] = z_stations[None, :]
    strips = y.size - 1
    j, k = np.meshgrid(np.arange(strips), np.arange(rows), indexing="ij")  # strip-major cells
    p0 = (j * (rows + 1) + k).ravel()
    quads = np.stack([p0, p0 + 1, p0 + rows + 2, p0 + rows + 1], axis=1)
    return pts.reshape(-1, 3), quads


def _wake_flag(lattice) -> Array:
    strips = 1 if lattice.is_2d else lattice.spanwise
    return np.tile((np.arange(lattice.rows) >= lattice.chordwise).astype(float), strips)


def _body_heights(case: Case, lattice, shapes_q: NDArray) -> NDArray:
    """Heights (k, rows + 1) m of the body stations from modal coordinates (k, n)."""
    from flagflutter.structure.modes import mode_shapes

    length, l0 = case.plate.length, case.support.length
    x = np.arange(lattice.rows + 1) * lattice.dx
    on = (x > l0) & (x <= case.chord + 1e-12)
    out = np.zeros((shapes_q.shape[0], x.size), dtype=shapes_q.dtype)
    phi = mode_shapes(shapes_q.shape[1], (x[on] - l0) / length, 0)
    out[:, on] = length * (shapes_q @ phi)
    return out, x


def write_flutter_paraview(path: Path, case: Case, result, *, model=None, frames: int = 24,
                           amplitude: float = 0.1) -> Path:
    """The flutter mode over one period (trailing-edge w/L = ``amplitude``) as a .pvd series.

    ``model``: the case's operators (built if not given); the circulations are the mode's
    aerodynamic states (:func:`~flagflutter.viz.lattice_states.flutter_circulation`).
    """
    from flagflutter.linear.system import build_model
    from flagflutter.viz.lattice_states import flutter_circulation

    if result.flutter_speed_m_s is None:
        raise InputError("--paraview: no flutter mode to write (no flutter in the speed range)")
    model = model if model is not None else build_model(case)
    lattice = model.lattice
    gamma = amplitude * flutter_circulation(model, result)
    u, f = float(result.flutter_speed_m_s), float(result.flutter_frequency_hz)
    n = model.n_modes
    z_body, x = _body_heights(case, lattice, (amplitude * np.asarray(result.mode_vector)[n:])[None])
    tip = z_body[0, np.nonzero(x <= case.chord + 1e-12)[0][-1]]
    beyond = x > case.chord + 1e-12
    z_body[0, beyond] = tip * np.exp(-2j * math.pi * f * (x[beyond] - case.chord) / u)
    t = np.arange(frames) / (frames * f)
    flag = _wake_flag(lattice)
    steps = []
    for tk in t:
        ph = np.exp(2j * math.pi * f * tk)
        pts, quads = _linear_grid(case, lattice, np.real(z_body[0] * ph))
        steps.append(Step(float(tk), pts, quads, {"circulation": np.real(gamma * ph),
                                                   "wake": flag}))
    return write_series(path, steps)


def write_lco_paraview(path: Path, case: Case, result, *, model=None, frames: int = 24,
                       periods: float = 2.0) -> Path:
    """The last ``periods`` periods of a run, cubic or large-amplitude, as a .pvd series."""
    if hasattr(result, "march"):
        return _write_rings(path, case, result, frames=frames, periods=periods)
    from flagflutter.linear.system import build_model
    from flagflutter.viz.lattice_states import march_circulation

    model = model if model is not None else build_model(case)
    lattice = model.lattice
    h = result.history
    idx = window(h.t, result.frequency_hz, periods, frames)
    gamma = march_circulation(model, result, idx)
    z_body, x = _body_heights(case, lattice, h.q[idx])
    beyond = x > case.chord + 1e-12
    shed = h.t[idx][:, None] - (x[beyond] - case.chord)[None, :] / result.speed_m_s
    z_body[:, beyond] = case.plate.length * np.interp(shed, h.t, h.tip)
    flag = _wake_flag(lattice)
    steps = []
    for j, k in enumerate(idx):
        pts, quads = _linear_grid(case, lattice, z_body[j])
        steps.append(Step(float(h.t[k]), pts, quads, {"circulation": gamma[j], "wake": flag}))
    return write_series(path, steps)


# -- the large-amplitude model's ring lattice -------------------------------------------------


def ring_step(time_s: float, state, dx: float) -> Step:
    """A :class:`RingState` as a step: body rings (N x m), then wake rings (W x m), chord-major.

    The wake's last, semi-infinite ring is drawn one element long.
    """
    body = np.asarray(state.body_corners)
    wake = np.asarray(state.wake_corners)
    extra = wake[-1:].copy()
    extra[..., 0] += dx
    wake = np.concatenate([wake, extra])
    cells, pts, values, flags = [], [], [], []
    offset = 0
    for grid, g, flag in ((body, state.gamma, 0.0), (wake, state.wake_gamma, 1.0)):
        rows, cols = grid.shape[0] - 1, grid.shape[1] - 1
        k, j = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
        p0 = (k * (cols + 1) + j).ravel() + offset
        cells.append(np.stack([p0, p0 + cols + 1, p0 + cols + 2, p0 + 1], axis=1))
        pts.append(grid.reshape(-1, 3))
        values.append(np.asarray(g, dtype=float).ravel())
        flags.append(np.full(rows * cols, flag))
        offset += grid.shape[0] * grid.shape[1]
    return Step(float(time_s), np.vstack(pts), np.vstack(cells),
                {"circulation": np.concatenate(values), "wake": np.concatenate(flags)})


def _write_rings(path: Path, case: Case, result, *, frames: int, periods: float) -> Path:
    from flagflutter.viz.lattice_states import replay_rings

    m = result.march
    if m is None:
        raise InputError("--paraview: this result has no march history")
    idx = window(np.asarray(m.t), result.frequency_hz, periods, frames)
    states = replay_rings(case, result, idx)
    dx = case.chord / case.lattice.chordwise
    return write_series(path, [ring_step(float(m.t[k]), st, dx) for k, st in zip(idx, states,
                                                                              strict=True)])
