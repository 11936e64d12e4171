"""In-vacuo modes of the plate (flagflutter.linear.natural_modes): frequencies, shapes,
backbones, CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import simpson
from typer.testing import CliRunner

from flagflutter.case import Case, case_with
from flagflutter.cli import app
from flagflutter.linear.natural_modes import ModesResult, run_modes
from flagflutter.structure import BackboneCoefficient

# Tang, Yamamoto & Dowell (2003), Sec. 4: computed natural frequencies of the paper's plate.
PAPER_FREQUENCIES_HZ = (4.57, 28.62, 80.15)
# The model notes (/work/shared/docs/model-notes.md, Sec. 1) say that E = 72 GPa reproduces the
# paper's computed frequencies to 0.2 % (the paper prints them to 3-4 digits and does not say how
# it rounded its inputs); 0.5 % leaves room for that without hiding a wrong formula: E = 7.2e9
# kgf/m^2 would be 1.2 % low and a wrong root or normalisation tens of per cent off.
PAPER_FREQUENCY_RTOL = 5e-3


@pytest.fixture(scope="module")
def result() -> ModesResult:
    return run_modes(Case())


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


# --- physics ---------------------------------------------------------------------------------


def test_default_case_frequencies_match_paper(result: ModesResult) -> None:
    """The paper's plate (Sec. 4): 4.57, 28.62, 80.15 Hz within 0.5 %."""
    assert result.frequencies_hz.shape == (3,)
    np.testing.assert_allclose(
        result.frequencies_hz, PAPER_FREQUENCIES_HZ, rtol=PAPER_FREQUENCY_RTOL
    )


def test_default_argument_is_paper_case(result: ModesResult) -> None:
    """run_modes() with no case uses the built-in paper case."""
    np.testing.assert_array_equal(run_modes().frequencies_hz, result.frequencies_hz)


def test_frequencies_consistent_with_roots_and_time_scale(result: ModesResult) -> None:
    """f = lambda^2 / (2 pi tau), omega_nondim = lambda^2, and the case's D, m_p, tau."""
    plate = Case().plate
    np.testing.assert_allclose(result.roots, [1.8751040687, 4.6940911330, 7.8547574382], rtol=1e-10)
    np.testing.assert_allclose(result.omega_nondim, result.roots**2, rtol=1e-15)
    np.testing.assert_allclose(
        result.frequencies_hz, result.roots**2 / (2 * np.pi * result.time_scale_s), rtol=1e-15
    )
    assert result.time_scale_s == pytest.approx(plate.time_scale, rel=1e-15)
    assert result.bending_stiffness_n_m == pytest.approx(plate.bending_stiffness, rel=1e-15)
    assert result.mass_per_area_kg_m2 == pytest.approx(plate.mass_per_area, rel=1e-15)


def test_frequencies_scale_with_thickness(result: ModesResult) -> None:
    """D ~ h^3 and m_p ~ h make tau ~ 1/h, so doubling h doubles every frequency."""
    h = Case().plate.thickness
    thick = run_modes(case_with(Case(), **{"plate.thickness": 2.0 * h}))
    np.testing.assert_allclose(thick.frequencies_hz, 2.0 * result.frequencies_hz, rtol=1e-9)
    # nondimensional quantities do not depend on the plate's dimensions
    np.testing.assert_array_equal(thick.omega_nondim, result.omega_nondim)
    np.testing.assert_array_equal(thick.shapes, result.shapes)
    assert thick.backbone == result.backbone


def test_shapes(result: ModesResult) -> None:
    """Stations 0..1; phi(0) = 0, phi(1) = 2, unit mean square, mutually orthogonal."""
    assert result.x.shape == (101,)
    assert result.x[0] == 0.0 and result.x[-1] == 1.0
    np.testing.assert_allclose(np.diff(result.x), 0.01, rtol=1e-12)
    assert result.shapes.shape == (3, 101)
    np.testing.assert_allclose(result.shapes[:, 0], 0.0, atol=1e-13)
    np.testing.assert_allclose(result.shapes[:, -1], 2.0, rtol=1e-12)
    gram = simpson(result.shapes[:, None, :] * result.shapes[None, :, :], x=result.x, axis=-1)
    np.testing.assert_allclose(gram, np.eye(3), atol=1e-4)  # Simpson error at 101 points


def test_backbone_signs(result: ModesResult) -> None:
    """Mode 1 weakly hardening; mode 2 softening, its axial inertia beating its curvature."""
    assert all(isinstance(b, BackboneCoefficient) for b in result.backbone)
    assert [b.mode for b in result.backbone] == [1, 2, 3]
    for b in result.backbone:
        assert b.stiffness > 0.0 > b.inertia
        assert b.total == pytest.approx(b.stiffness + b.inertia, rel=1e-14)
    first, second = result.backbone[0], result.backbone[1]
    assert 0.0 < first.total < 0.1
    assert second.total < 0.0
    assert abs(second.inertia) > abs(second.stiffness)


def test_arrays_are_read_only(result: ModesResult) -> None:
    for name in ("frequencies_hz", "omega_nondim", "roots", "x", "shapes"):
        with pytest.raises(ValueError):
            getattr(result, name)[0] = 1.0


def test_station_count_and_validation() -> None:
    r = run_modes(Case(), n_stations=11)
    assert r.x.shape == (11,) and r.shapes.shape == (3, 11)
    with pytest.raises(ValueError, match="n_stations"):
        run_modes(Case(), n_stations=1)


# --- serialisation ---------------------------------------------------------------------------


def test_to_dict(result: ModesResult) -> None:
    """Required keys, backbone records of exactly stiffness/inertia/total, strict JSON."""
    d = result.to_dict()
    assert {"frequencies_hz", "backbone"} <= set(d)
    assert {"time_scale_s", "bending_stiffness_n_m", "mass_per_area_kg_m2"} <= set(d)
    assert "paper_frequencies_hz" not in d  # results stay pure
    assert d["frequencies_hz"] == result.frequencies_hz.tolist()
    assert [set(b) for b in d["backbone"]] == [{"stiffness", "inertia", "total"}] * 3
    for record, b in zip(d["backbone"], result.backbone, strict=True):
        assert record == {"stiffness": b.stiffness, "inertia": b.inertia, "total": b.total}
    assert json.loads(json.dumps(d, allow_nan=False)) == d


def test_to_dataset_netcdf_round_trip(result: ModesResult, tmp_path: Path) -> None:
    """The dataset carries the result with units and survives netCDF (scipy netcdf3 engine)."""
    xr = pytest.importorskip("xarray")
    pytest.importorskip("scipy")
    ds = result.to_dataset()
    assert ds.sizes == {"mode": 3, "x": 101}
    assert ds["shape"].dims == ("mode", "x")
    assert ds["frequency"].attrs["units"] == "Hz"
    for name in ds.variables:
        assert "units" in ds[name].attrs and "long_name" in ds[name].attrs, name
    np.testing.assert_array_equal(ds["frequency"].values, result.frequencies_hz)
    np.testing.assert_array_equal(ds["shape"].values, result.shapes)
    np.testing.assert_array_equal(ds["mode"].values, [1, 2, 3])
    np.testing.assert_array_equal(ds["backbone_total"].values, [b.total for b in result.backbone])
    path = tmp_path / "modes.nc"
    ds.to_netcdf(path, engine="scipy")
    with xr.open_dataset(path, engine="scipy") as back:
        back = back.load()
    xr.testing.assert_identical(back, ds)


# --- command line ----------------------------------------------------------------------------


def test_cli_modes_json(runner: CliRunner, result: ModesResult) -> None:
    """`flagflutter modes --json` prints exactly one JSON object: run_modes' to_dict()."""
    out = runner.invoke(app, ["modes", "--json"])
    assert out.exit_code == 0, out.stderr
    lines = out.stdout.strip().splitlines()
    assert len(lines) == 1
    data = json.loads(lines[0])
    assert isinstance(data, dict)
    assert data["frequencies_hz"] == result.frequencies_hz.tolist()  # exact JSON round trip
    assert data == result.to_dict()


def test_cli_modes_override(runner: CliRunner, result: ModesResult) -> None:
    """`--set model.modes=5` gives 5 frequencies; the first 3 are unchanged."""
    out = runner.invoke(app, ["modes", "--json", "--set", "model.modes=5"])
    assert out.exit_code == 0, out.stderr
    data = json.loads(out.stdout)
    assert len(data["frequencies_hz"]) == 5 and len(data["backbone"]) == 5
    np.testing.assert_allclose(data["frequencies_hz"][:3], result.frequencies_hz, rtol=1e-14)
    assert np.all(np.diff(data["frequencies_hz"]) > 0)


def test_cli_modes_human(runner: CliRunner) -> None:
    """Without --json the command prints tables that mention the frequencies."""
    out = runner.invoke(app, ["modes"])
    assert out.exit_code == 0, out.stderr
    assert "frequencies_hz" in out.stdout and "4.56" in out.stdout
