"""Stiffness stage end to end on files: ingest + profiles -> stiffness nc -> Table II, Figs. 3-4."""
import numpy as np
import pytest
import xarray as xr

from vppdic.config import StiffnessConfig
from vppdic.io import read_provenance
from vppdic.testing.reference_logs import SmoothOnsetSoftening, synthetic_log
from vppdic.report.stiffness_figures import plot_load_displacement, plot_moment_curvature
from vppdic.stages.stiffness import run_stiffness, table_ii
from vppdic.status import Status

L, LS, A = 480.0, 240.0, 120.0


def write_inputs(tmp_path, name, law, vacuum_kPa, seed, n_frames=40):
    t, d, p, truth = synthetic_log(law, noise_N=0.02, seed=seed)
    ing = xr.Dataset(
        {"time_s": ("sample", t, {"units": "s", "long_name": "time"}),
         "displacement_mm": ("sample", d, {"units": "mm", "long_name": "crosshead"}),
         "load_N": ("sample", p, {"units": "N", "long_name": "load"})},
        attrs=dict(ingest_status="ok", test_id=name, vacuum_kPa=vacuum_kPa, support_span_mm=L, load_span_mm=LS))
    ing_nc = tmp_path / f"ingest_{name}.nc"
    ing.to_netcdf(ing_nc, engine="h5netcdf")
    # DIC frames at uniform times over loading, hold and unloading
    idx = np.linspace(0, t.size - 1, n_frames).round().astype(int)
    m = 0.5 * truth["load_exact_N"][idx] * A
    rng = np.random.default_rng(seed + 100)
    kappa = law.curvature(m) + rng.normal(0, 5e-8, m.size)
    prof = xr.Dataset({"moment_Nmm": ("frame", m, {"units": "N mm"}),
                       "curvature_per_mm": ("frame", kappa, {"units": "1/mm"}),
                       "frame_displacement_mm": ("frame", d[idx], {"units": "mm"})})
    prof_nc = tmp_path / f"profiles_{name}.nc"
    prof.to_netcdf(prof_nc, engine="h5netcdf")
    return ing_nc, prof_nc


def test_stage_writes_both_sources_and_table_ii(tmp_path):
    laws = {23.0: SmoothOnsetSoftening(16e5, 2.4e5, 600.0, 50.0),
            91.0: SmoothOnsetSoftening(68e5, 6.5e5, 1700.0, 1700.0 / 12)}
    outs = []
    for vac, law in laws.items():
        for rep in range(2):
            name = f"T{vac:g}-{rep}"
            ing_nc, prof_nc = write_inputs(tmp_path, name, law, vac, seed=rep + int(vac),
                                           n_frames=150 if rep == 0 else 4)
            out = run_stiffness(ing_nc, prof_nc, tmp_path / "stiffness" / f"{name}.nc",
                                config=StiffnessConfig())
            outs.append(out)
            with xr.open_dataset(out, engine="h5netcdf") as ds:
                assert ds.attrs["test_id"] == name and ds.attrs["vacuum_kPa"] == vac
                assert float(ds["EI_i_ld_Nmm2"]) == pytest.approx(law.EI_i_Nmm2, rel=0.01)
                assert ds["window_i_ld_mm"].shape == (2,)
                assert int(ds["status_p_ld"]) == Status.OK
                for v in ds.data_vars.values():
                    assert "units" in v.attrs and "long_name" in v.attrs
                if rep == 0:
                    assert float(ds["EI_i_mk_Nmm2"]) == pytest.approx(law.EI_i_Nmm2, rel=0.02)
                    assert int(ds["status_i_mk"]) == Status.OK
                else:  # 4 DIC frames: NaN + flag, not an error
                    assert np.isnan(float(ds["EI_i_mk_Nmm2"]))
                    assert int(ds["status_i_mk"]) == Status.TOO_FEW_POINTS
            assert str(ing_nc) in read_provenance(out)["input_sha256"]
    table = table_ii(outs)
    assert list(table.index) == [23.0, 91.0]
    assert (table["n_tests"] == 2).all()
    for vac, law in laws.items():
        assert table.loc[vac, "EI_i_ld_mean_Nmm2"] == pytest.approx(law.EI_i_Nmm2, rel=0.01)
        assert table.loc[vac, "EI_i_ld_std_Nmm2"] < 0.01 * law.EI_i_Nmm2
        assert table.loc[vac, "EI_i_mk_n"] == 1
    f3 = plot_load_displacement(outs, tmp_path / "fig3.png")
    f4 = plot_moment_curvature(outs, tmp_path / "fig4.png")
    for f in (f3, f4):
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_missing_profiles_file_gives_nan_mk(tmp_path):
    law = SmoothOnsetSoftening(32e5, 3.6e5, 1100.0, 1100.0 / 12)
    ing_nc, _ = write_inputs(tmp_path, "T52", law, 52.0, seed=1)
    out = run_stiffness(ing_nc, tmp_path / "absent.nc", tmp_path / "s.nc", config=StiffnessConfig())
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert np.isnan(float(ds["EI_p_mk_Nmm2"]))
        assert int(ds["status_p_mk"]) == Status.TOO_FEW_POINTS
        assert np.isfinite(float(ds["EI_p_ld_Nmm2"]))


def test_cli_runs_the_stage(tmp_path):
    from vppdic.cli import main

    law = SmoothOnsetSoftening(48e5, 5.0e5, 1500.0, 125.0)
    ing_nc, prof_nc = write_inputs(tmp_path, "T75", law, 75.0, seed=2)
    out = tmp_path / "cli.nc"
    assert main(["stiffness", str(ing_nc), str(prof_nc), str(out), "--config", ""]) == 0
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert float(ds["EI_i_ld_Nmm2"]) == pytest.approx(48e5, rel=0.01)
