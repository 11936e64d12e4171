"""Animations (GIF, MP4) and ParaView files of the flutter mode and of limit cycles.

Coarse lattices and few frames keep each test to a few seconds. The ParaView files are read
back by an independent reader: the VTK XML format parsed with xml.etree, its base64 and zlib
data blocks decoded here (not by meshio, which wrote them).
"""

from __future__ import annotations

import base64
import math
import shutil
import xml.etree.ElementTree as ET
import zlib
from pathlib import Path

import numpy as np
import pytest

from flagflutter.case import Case
from flagflutter.case.build import case_with
from flagflutter.errors import InputError
from flagflutter.viz.animation import animate_flutter, animate_lco, check_animation_path, gif_frames

COARSE = {"lattice.chordwise": 12, "lattice.wake_rows": 12, "lattice.spanwise": 3}


@pytest.fixture(scope="module")
def linear():
    from flagflutter.linear.flutter import run_flutter
    from flagflutter.linear.system import build_model

    case = case_with(Case(), **COARSE)
    model = build_model(case)
    return case, model, run_flutter(case, model=model, speed_range=(5.0, 60.0), points=12)


@pytest.fixture(scope="module")
def lco_run(linear):
    from flagflutter.cubic.lco import run_lco

    case, model, flutter = linear
    return run_lco(case, speed_ratio=1.05, duration=0.3, model=model, flutter=flutter,
                   aero="full")


@pytest.fixture(scope="module")
def large():
    from flagflutter.large_amplitude.limit_cycle import run_large_amplitude_lco

    case = case_with(Case(), **{"lattice.chordwise": 8, "lattice.wake_rows": 8,
                                "lattice.spanwise": 2})
    return case, run_large_amplitude_lco(case, 30.0, duration=0.03, initial_amplitude=0.05)


# -- an independent reader of the VTU files -------------------------------------------------


def _decode(da: ET.Element, header: np.dtype) -> np.ndarray:
    """A base64, zlib-compressed VTK XML DataArray (VTK's block layout) as a flat array."""
    dtype = {"Float64": "<f8", "Float32": "<f4", "Int64": "<i8", "Int32": "<i4",
             "UInt8": "u1"}[da.get("type")]
    text = "".join(da.text.split())
    first = np.frombuffer(base64.b64decode(text[:12])[: header.itemsize], header)[0]
    nh = (3 + int(first)) * header.itemsize
    cut = 4 * math.ceil(nh / 3)
    head = np.frombuffer(base64.b64decode(text[:cut])[:nh], header)
    data = base64.b64decode(text[cut:])
    out, pos = [], 0
    for size in head[3:]:
        out.append(zlib.decompress(data[pos:pos + int(size)]))
        pos += int(size)
    return np.frombuffer(b"".join(out), dtype)


def read_vtu(path: Path) -> dict:
    root = ET.parse(path).getroot()
    header = np.dtype("<u8" if root.get("header_type") == "UInt64" else "<u4")
    piece = root.find(".//Piece")
    arrays = {da.get("Name", "Points"): _decode(da, header) for da in piece.iter("DataArray")}
    return {"points": int(piece.get("NumberOfPoints")), "cells": int(piece.get("NumberOfCells")),
            **arrays}


def read_pvd(path: Path) -> list[tuple[float, Path]]:
    root = ET.parse(path).getroot()
    return [(float(d.get("timestep")), path.parent / d.get("file")) for d in root.iter("DataSet")]


# -- animations ------------------------------------------------------------------------------


def test_flutter_gif_has_the_frames_asked(linear, tmp_path):
    case, _, flutter = linear
    path = tmp_path / "mode.gif"
    info = animate_flutter(flutter, case, path, frames=6, dpi=40)
    # exact: GIF magic bytes and one GIF frame per drawn frame (Pillow reads it back)
    assert path.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    assert gif_frames(path) == 6 == info.frames
    assert info.bytes == path.stat().st_size < 2_000_000  # a small file, well under 2 MB


def test_lco_gifs_of_both_models(lco_run, large, linear, tmp_path):
    for case, result, name in ((linear[0], lco_run, "cubic"), (*large, "large")):
        path = tmp_path / f"{name}.gif"
        animate_lco(result, case, path, frames=5, dpi=40)
        assert path.read_bytes()[:3] == b"GIF"
        assert gif_frames(path) == 5  # exact: five distinct records in the window


@pytest.mark.skipif(shutil.which("ffmpeg") is None, reason="ffmpeg is not installed")
def test_flutter_mp4(linear, tmp_path):
    case, _, flutter = linear
    path = tmp_path / "mode.mp4"
    animate_flutter(flutter, case, path, frames=4, dpi=40)
    assert path.read_bytes()[4:8] == b"ftyp"  # exact: the ISO media file box


def test_bad_animation_paths_are_refused(tmp_path):
    (tmp_path / "file").write_text("")
    for bad in ("x.png", "file/x.gif"):
        with pytest.raises(InputError, match="--animate"):
            check_animation_path(tmp_path / bad)


def test_flutter_motion_is_the_mode(linear):
    from flagflutter.viz.motion import flutter_motion

    case, _, flutter = linear
    m = flutter_motion(flutter, case, frames=8, amplitude=0.1)
    # the trailing edge at t = 0 is 0.1 Re(phi(1)) = 0.1 (the mode's tip is normalised to 1)
    assert m.plate_z[0, -1] == pytest.approx(0.1, abs=1e-12)
    # the wake starts where the trailing edge is (continuity of the drawn sheet), every frame
    assert np.max(np.abs(m.wake_z[:, 0] - m.plate_z[:, -1])) < 1e-12


# -- ParaView --------------------------------------------------------------------------------


def test_flutter_mode_circulation_convects_in_the_wake(linear):
    # The mode's wake: Gamma_w(i+1) = Gamma_wi / z (convection one element a step) with
    # |z| = 1 at U_f: each wake vortex is the previous one delayed by dt. Round-off only.
    from flagflutter.viz.lattice_states import flutter_circulation

    case, model, flutter = linear
    lat = model.lattice
    g = flutter_circulation(model, flutter).reshape(lat.spanwise, lat.rows)[:, lat.chordwise:]
    z = np.exp(2j * math.pi * flutter.flutter_frequency_hz
               * model.time_step(flutter.flutter_speed_m_s))
    assert np.max(np.abs(g[:, 1:-1] / g[:, :-2] - 1 / z)) < 1e-9


def test_flutter_paraview_read_back(linear, tmp_path):
    from flagflutter.viz.lattice_states import flutter_circulation
    from flagflutter.viz.paraview import write_flutter_paraview

    case, model, flutter = linear
    path = write_flutter_paraview(tmp_path / "mode.pvd", case, flutter, model=model, frames=5)
    steps = read_pvd(path)
    assert len(steps) == 5  # exact: one file a frame
    lat = model.lattice
    gamma = 0.1 * flutter_circulation(model, flutter)
    for t, file in steps:
        v = read_vtu(file)
        assert v["cells"] == lat.n_gamma  # every vortex of body and wake, one cell each
        assert v["points"] == (lat.rows + 1) * (lat.spanwise + 1)
        want = np.real(gamma * np.exp(2j * math.pi * flutter.flutter_frequency_hz * t))
        # the written circulation is the mode's (to the 9 digits of the .pvd's time stamp)
        assert np.max(np.abs(v["circulation"] - want)) < 1e-6 * np.max(np.abs(gamma))


def test_march_circulation_replays_the_march(linear, lco_run):
    # The replayed aerodynamic state at the last record must equal the march's own final
    # state (MarchResult.aero_state): the same recursion, so round-off only.
    from flagflutter.viz.lattice_states import march_circulation

    case, model, _ = linear
    h = lco_run.history
    got = march_circulation(model, lco_run, np.array([h.t.size - 1]))[0]
    want = lco_run.speed_m_s * model.lattice.dx * (model.aero.basis @ h.aero_state)
    assert np.max(np.abs(got - want)) <= 1e-9 * np.max(np.abs(want))


def test_lco_paraview_read_back(linear, lco_run, tmp_path):
    from flagflutter.viz.lattice_states import march_circulation
    from flagflutter.viz.motion import window
    from flagflutter.viz.paraview import write_lco_paraview

    case, model, _ = linear
    path = write_lco_paraview(tmp_path / "lco.pvd", case, lco_run, model=model, frames=4)
    steps = read_pvd(path)
    idx = window(lco_run.history.t, lco_run.frequency_hz, 2.0, 4)
    assert len(steps) == idx.size == 4
    gamma = march_circulation(model, lco_run, idx)
    for (t, file), k, g in zip(steps, idx, gamma, strict=True):
        v = read_vtu(file)
        assert t == pytest.approx(lco_run.history.t[k], rel=1e-8)  # 9 digits in the .pvd
        assert v["cells"] == model.lattice.n_gamma
        np.testing.assert_allclose(v["circulation"], g, rtol=0, atol=1e-12 * np.abs(g).max())


def test_large_amplitude_paraview_read_back(large, tmp_path):
    from flagflutter.viz.lattice_states import replay_rings
    from flagflutter.viz.paraview import write_lco_paraview

    case, result = large
    path = write_lco_paraview(tmp_path / "la.pvd", case, result, frames=4)
    steps = read_pvd(path)
    m = result.march
    k_last = m.t.size - 1
    assert steps[-1][0] == pytest.approx(m.t[k_last], rel=1e-8)
    state = replay_rings(case, result, np.array([k_last - 1, k_last]))
    lat = case.lattice
    v = read_vtu(steps[-1][1])
    n_body, n_wake = lat.chordwise * lat.spanwise, lat.wake_rows * lat.spanwise
    assert v["cells"] == n_body + n_wake
    assert v["points"] == (lat.chordwise + 1 + lat.wake_rows + 1) * (lat.spanwise + 1)
    np.testing.assert_array_equal(v["circulation"][:n_body], state[1].gamma.ravel())
    np.testing.assert_array_equal(v["circulation"][n_body:], state[1].wake_gamma.ravel())
    # the replay follows the march: the last body station is the march's trailing edge
    # + dx/4 (round-off), and the shed ring has the trailing-edge ring's previous strength
    dx = case.chord / lat.chordwise
    te = state[1].body_corners[-1, 0]
    assert te[0] == pytest.approx(case.support.length + case.plate.length * m.tip_x_over_l[-1]
                                  + 0.25 * dx, abs=1e-12)
    assert te[2] == pytest.approx(case.plate.length * m.tip_w_over_l[-1], abs=1e-12)
    np.testing.assert_array_equal(state[1].wake_gamma[0], state[0].gamma[-1])
