"""Models stage, JC-p side: card from cards_dir, options passed through, jcp_warnings."""
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from vppdic.config import ModelsConfig
from vppdic.models import jcp
from vppdic.stages.models import run_models

CARDS = Path(__file__).resolve().parents[2] / "vppdic" / "cards"


def _ingest(path, vacuum_kPa):
    d = np.linspace(0, 60.0, 30)
    ds = xr.Dataset({"displacement_mm": ("sample", d, {"units": "mm"}),
                     "load_N": ("sample", 0.5 * d, {"units": "N"})})
    ds.attrs.update(ingest_status="ok", test_id="T-J", vacuum_kPa=vacuum_kPa, width_mm=120.0, height_mm=40.0,
                    length_mm=580.0, support_span_mm=480.0, load_span_mm=240.0)
    ds.to_netcdf(path, engine="h5netcdf")
    return path


@pytest.mark.parametrize("vac, n_warnings", [(23.0, 1), (52.0, 0), (91.0, 0)])
def test_out_of_range_vacuum_is_warned_in_root_attrs(tmp_path, vac, n_warnings):
    cfg = ModelsConfig.from_mapping({"n_curve_points": 6, "jcp_n_fibres": 20})
    out = run_models(_ingest(tmp_path / "in.nc", vac), tmp_path / "out.nc", config=cfg,
                     cards_dir=CARDS)
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        warnings = json.loads(ds.attrs["jcp_warnings"])
    assert isinstance(warnings, list) and len(warnings) == n_warnings
    if n_warnings:
        assert "34-101 kPa" in warnings[0] and "23 kPa" in warnings[0]


def test_stage_reads_the_card_of_its_cards_dir_and_passes_options(tmp_path):
    cards = tmp_path / "cards"
    shutil.copytree(CARDS, cards)
    text = (cards / "jcp.yaml").read_text().replace("fitted_vacuum_kPa: [34.0, 101.0]",
                                                     "fitted_vacuum_kPa: [60.0, 101.0]")
    (cards / "jcp.yaml").write_text(text)
    cfg = ModelsConfig.from_mapping({"n_curve_points": 6, "jcp_n_fibres": 20,
                                     "jcp_prestress": True, "jcp_transition_pc_kPa": 2.0,
                                     "jcp_transition_pt_kPa": 5.0})
    out = run_models(_ingest(tmp_path / "in.nc", 52.0), tmp_path / "out.nc", config=cfg,
                     cards_dir=cards)
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        warnings = json.loads(ds.attrs["jcp_warnings"])
        assert len([w for w in warnings if "60-101 kPa" in w]) == 1  # 52 kPa is outside 60-101
        np.testing.assert_array_equal(ds.attrs["jcp_transition_kPa"], [2.0, 5.0])
        card = jcp.load_card(cards / "jcp.yaml")
        ref = jcp.load_displacement(ds["displacement_mm"].values, card=card, E_MPa=5.0,
                                    vacuum_kPa=52.0, n_fibres=20, prestress=True,
                                    transition_kPa=(2.0, 5.0), width_mm=120, height_mm=40,
                                    support_span_mm=480, load_span_mm=240)
        np.testing.assert_allclose(ds["jcp_load_N"].values, ref, rtol=1e-12)


def test_fe_curve_that_ends_early_is_warned_and_the_regularised_one_is_complete(tmp_path):
    # band 2/5 kPa alone at 52 kPa: the inviscid FE path folds near 21 mm on a 20 mm mesh
    # (docs/jcp.md); with models.jcp_fe_viscosity_s = 0 the curve ends there and is warned
    base = {"n_curve_points": 6, "jcp_solver": "fe", "jcp_mesh_mm": 20.0,
            "jcp_transition_pc_kPa": 2.0, "jcp_transition_pt_kPa": 5.0}
    cfg = ModelsConfig.from_mapping({**base, "jcp_fe_viscosity_s": 0.0})
    out = run_models(_ingest(tmp_path / "in.nc", 52.0), tmp_path / "out.nc", config=cfg,
                     cards_dir=CARDS)
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        warnings = json.loads(ds.attrs["jcp_warnings"])
        p = ds["jcp_load_N"].values
        d = ds["displacement_mm"].values
        assert ds.attrs["jcp_fe_viscosity_s"] == 0.0
    assert np.isnan(p[-1]) and np.isfinite(p[0])
    end = d[np.isfinite(p)].max()
    assert [w for w in warnings if f"ends at {end:g} mm of {d.max():g} mm" in w
            and "fe solver" in w and "jcp_fe_viscosity_s" in w]
    # default: the Duvaut-Lions regularisation follows the path past the fold to the end
    out = run_models(tmp_path / "in.nc", tmp_path / "out2.nc", config=ModelsConfig.from_mapping(
        base), cards_dir=CARDS)
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert np.all(np.isfinite(ds["jcp_load_N"].values))
        assert not [w for w in json.loads(ds.attrs["jcp_warnings"]) if "ends at" in w]
        assert ds.attrs["jcp_fe_viscosity_s"] == 1.0


@pytest.mark.parametrize("solver", ["fibre", "fe"])
def test_narrow_transition_band_is_warned_a_wide_one_is_not(tmp_path, solver):
    # a band narrower than 2 (R- - R+)/3 at the largest midspan plastic strain of the curve
    # is a softening, ill-posed material: warned in jcp_warnings, with the limit stored
    for band, warned in (((2.0, 5.0), True), ((100.0, 250.0), False)):
        cfg = ModelsConfig.from_mapping({"n_curve_points": 6, "jcp_n_fibres": 40,
                                         "jcp_solver": solver, "jcp_mesh_mm": 20.0,
                                         "jcp_transition_pc_kPa": band[0],
                                         "jcp_transition_pt_kPa": band[1]})
        out = run_models(_ingest(tmp_path / "in.nc", 52.0), tmp_path / f"{band[0]}.nc",
                         config=cfg, cards_dir=CARDS)
        with xr.open_dataset(out, engine="h5netcdf") as ds:
            found = [w for w in json.loads(ds.attrs["jcp_warnings"]) if "stability limit" in w]
            limit = float(ds.attrs["jcp_transition_limit_kPa"])
            eb = float(ds.attrs["jcp_max_plastic_strain"])
        law = jcp.UniaxialLaw.at(52.0, 5.0, card=jcp.load_card(CARDS / "jcp.yaml"),
                                 transition_kPa=band)
        assert 0.005 < eb < 0.3  # plastic at 60 mm
        assert limit == pytest.approx(jcp.band_stability_limit_kPa(law, eb), rel=1e-12)
        assert bool(found) == warned and (limit > sum(band)) == warned
        if warned:  # the message names the band, the limit and the plastic strain
            assert "PC + PT = 7 kPa" in found[0] and f"{limit:.3g} kPa" in found[0]


def test_bad_card_names_file_and_field(tmp_path):
    bad = tmp_path / "jcp.yaml"
    bad.write_text((CARDS / "jcp.yaml").read_text().replace("fitted_vacuum_kPa: [34.0, 101.0]",
                                                            "fitted_vacuum_kPa: [101.0, 34.0]"))
    with pytest.raises(ValueError, match="fitted_vacuum_kPa"):
        jcp.load_card(bad)
