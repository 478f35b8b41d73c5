"""Models stage: results/models/<test>.nc from an ingest file and the cards."""
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from vppdic.config import ModelsConfig
from vppdic.io import read_provenance
from vppdic.models import jcp, vppb
from vppdic.stages.models import run_models

CARDS = Path(__file__).resolve().parents[2] / "vppdic" / "cards"


def _ingest(path, vacuum_kPa=91.0, d_max=90.0, load_span_mm=240.0):
    d = np.linspace(0, d_max, 50)
    ds = xr.Dataset({"displacement_mm": ("sample", d, {"units": "mm"}),
                     "load_N": ("sample", 0.5 * d, {"units": "N"}),
                     "time_s": ("sample", d * 6.0, {"units": "s"})})
    ds.attrs.update(ingest_status="ok", test_id="T-01", vacuum_kPa=vacuum_kPa, width_mm=120.0, height_mm=40.0,
                    length_mm=580.0, support_span_mm=480.0, load_span_mm=load_span_mm)
    ds.to_netcdf(path, engine="h5netcdf")
    return path


def test_models_stage_writes_both_curves(tmp_path):
    cfg = ModelsConfig.from_mapping({"n_curve_points": 40, "jcp_n_fibres": 60})
    out = run_models(_ingest(tmp_path / "in.nc"), tmp_path / "out.nc", config=cfg,
                     cards_dir=CARDS)
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        d = ds["displacement_mm"].values
        assert d[0] == 0 and d[-1] == pytest.approx(90.0) and d.size == 40
        ref = vppb.load_displacement(d, width_mm=120, height_mm=40, support_span_mm=480,
                                     load_span_mm=240, E_MPa=6.8e6 / 6.4e5, q_star_kPa=63.0,
                                     n_nodes=cfg.vppb_n_nodes)
        np.testing.assert_allclose(ds["vppb_load_N"].values, ref, rtol=1e-12)
        ref_j = jcp.load_displacement(d, card=jcp.load_card(CARDS / "jcp.yaml"), width_mm=120, height_mm=40, support_span_mm=480,
                                      load_span_mm=240, E_MPa=6.8e6 / 6.4e5, vacuum_kPa=91.0,
                                      n_fibres=60)
        np.testing.assert_allclose(ds["jcp_load_N"].values, ref_j, rtol=1e-10)
        assert ds.attrs["E_MPa"] == pytest.approx(10.625)
        assert ds.attrs["q_star_kPa"] == 63.0
        assert ds.attrs["vppb_ultimate_load_N"] == pytest.approx(100.8)
        assert ds["jcp_midspan_stress_MPa"].shape == (5, 60)
        for name, var in ds.variables.items():
            assert "units" in var.attrs, name
        mid = ds["vppb_midspan_deflection_mm"].values
        assert np.all(mid[1:] > d[1:])  # midspan deflects more than the load points
    prov = read_provenance(out)
    names = " ".join(prov["input_sha256"])
    assert "in.nc" in names and "vppb.yaml" in names and "beams.yaml" in names
    assert prov["config"]["models"]["n_curve_points"] == 40


def test_models_stage_interpolates_between_table_rows(tmp_path):
    cfg = ModelsConfig.from_mapping({"n_curve_points": 5, "jcp_n_fibres": 20,
                                     "q_star_source": "mohr-coulomb"})
    out = run_models(_ingest(tmp_path / "in.nc", vacuum_kPa=63.5, d_max=30.0), tmp_path / "o.nc",
                     config=cfg, cards_dir=CARDS)
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert ds.attrs["E_MPa"] == pytest.approx(6.25, rel=1e-12)  # midway 52-75 kPa
        expected_q = vppb.q_star_mohr_coulomb_kPa(63.5, phi_deg=16.5, cohesion_kPa=0.009)
        assert ds.attrs["q_star_kPa"] == pytest.approx(float(expected_q), rel=1e-12)


def test_models_stage_rejects_incomplete_ingest(tmp_path):
    path = _ingest(tmp_path / "in.nc")
    ds = xr.open_dataset(path, engine="h5netcdf").load()
    del ds.attrs["vacuum_kPa"]
    ds.to_netcdf(tmp_path / "bad.nc", engine="h5netcdf")
    with pytest.raises(ValueError, match="vacuum_kPa"):
        run_models(tmp_path / "bad.nc", tmp_path / "o.nc", config=ModelsConfig(), cards_dir=CARDS)


def test_models_stage_missing_ingest_names_the_fix(tmp_path):
    with pytest.raises(ValueError, match="ingest"):
        run_models(tmp_path / "none.nc", tmp_path / "o.nc", config=ModelsConfig(), cards_dir=CARDS)
