"""A criticality map: the `branches` analysis in a study."""

from __future__ import annotations

import pytest

pytest.importorskip("xarray")


def test_branches_study_maps_criticality(tmp_path):
    """Over two thicknesses, both nonlinearities are subcritical (l1 > 0) and curvature alone
    supercritical (l1 < 0), as the single runs of tests/test_branches.py; every point ok."""
    from flagflutter.study import sweep

    study = tmp_path / "crit.toml"
    study.write_text(
        'analysis = "branches"\ncase = "paper"\n[options]\naero = "rom"\nharmonics = 2\n'
        'max-points = 4\nstability = "no"\n[grid]\n"plate.thickness" = [0.3e-3, 0.39e-3]\n'
        'nonlinearity = ["full", "stiffness"]\n'
    )
    ds = sweep(study, tmp_path / "out", workers=1)
    assert (ds["status"].values == "ok").all()
    l1 = ds["lyapunov_coefficient_per_s"]
    assert (l1.sel(nonlinearity="full") > 0).all()
    assert (l1.sel(nonlinearity="stiffness") < 0).all()
    assert set(ds["criticality"].sel(nonlinearity="full").values) == {"subcritical"}
