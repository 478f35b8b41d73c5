"""Report stage on small hand-made result files: h5py-only reading, units, Table VI recomputed
from the stored per-test curves."""
import h5py
import numpy as np
import pytest
import xarray as xr

from vppdic.config import ReportConfig, StiffnessConfig
from vppdic.io import write_dataset
from vppdic.stages.report import run_report
from vppdic.stages.stiffness import run_stiffness


def _files(tmp_path, test, vacuum, stiff_factor):
    d = np.linspace(0, 90, 600)
    p = 40 * np.tanh(d / 25) * (vacuum / 91)
    ing = xr.Dataset({"displacement_mm": ("sample", d, {"units": "mm"}),
                      "load_N": ("sample", p, {"units": "N"})},
                     attrs={"ingest_status": "ok", "test_id": test, "vacuum_kPa": vacuum,
                            "support_span_mm": 480.0, "load_span_mm": 240.0})
    dm = np.linspace(0, 90, 200)
    pm = 40 * np.tanh(dm / 25) * (vacuum / 91)
    mod = xr.Dataset({"displacement_mm": ("point", dm, {"units": "mm"}),
                      "vppb_load_N": ("point", pm * stiff_factor, {"units": "N"}),
                      "jcp_load_N": ("point", pm * 0.5, {"units": "N"})})
    n = 5
    prof = xr.Dataset({k: ("frame", np.linspace(0, 1, n), {"units": u}) for k, u in
                       [("frame_load_N", "N"), ("neutral_axis_mm", "mm"), ("thinning_edges_mm", "mm"),
                        ("thinning_integral_mm", "mm"), ("curvature_per_mm", "1/mm")]})
    prof["moment_Nmm"] = ("frame", np.linspace(0, 2000.0, n), {"units": "N mm"})
    prof["curvature_per_mm"] = ("frame", np.linspace(0, 1e-3, n), {"units": "1/mm"})
    paths = {}
    for stage, ds in (("ingest", ing), ("models", mod), ("profiles", prof)):
        paths[stage] = tmp_path / stage / f"{test}.nc"
        write_dataset(ds, paths[stage], config={})
    paths["stiffness"] = tmp_path / "stiffness" / f"{test}.nc"
    run_stiffness(paths["ingest"], paths["profiles"], paths["stiffness"], config=StiffnessConfig())
    return [str(paths[k]) for k in ("ingest", "models", "stiffness", "profiles")]


def test_report_roundtrip(tmp_path):
    specs = [("t23a", 23.0, 1.2), ("t23b", 23.0, 1.1), ("t91", 91.0, 1.05)]
    cols = list(zip(*[_files(tmp_path, *s) for s in specs]))
    out = tmp_path / "report" / "table_vi.h5"
    run_report(*cols, str(out), config=ReportConfig(), figures_dir=str(tmp_path / "fig"),
               cards_dir=str(tmp_path / "nocards"), full_config={"report": {}})
    with h5py.File(out, "r") as fh:
        def check_units(name, obj):
            if isinstance(obj, h5py.Dataset):
                assert "units" in obj.attrs, name
        fh.visititems(check_units)
        assert "vppdic_version" in fh.attrs and "input_sha256_json" in fh.attrs
        models = [m.decode() for m in fh["table_vi/model"][()]]
        vac = list(fh["table_vi/vacuum_kPa"][()])
        avg = fh["table_vi/average_error_pct"][()]
        mx = fh["table_vi/maximum_error_pct"][()]
        # independent recomputation from the stored curves
        for i, model in enumerate(models):
            key = model.lower().replace("-", "")
            for j, v in enumerate(vac):
                tests = [t for t, vv, _ in specs if vv == v]
                a = [np.mean(np.abs(fh[f"tests/{t}/{key}_error_pct"][()])) for t in tests]
                m = [np.max(np.abs(fh[f"tests/{t}/{key}_error_pct"][()])) for t in tests]
                assert avg[i, j] == pytest.approx(np.mean(a), rel=1e-12)
                assert mx[i, j] == pytest.approx(np.mean(m), rel=1e-12)
        j23 = vac.index(23.0)
        assert avg[models.index("VPPB"), j23] == pytest.approx(15.0, abs=0.01)
        assert avg[models.index("JC-p"), j23] == pytest.approx(50.0, abs=0.01)
        assert "kinematics/t91/neutral_axis_mm" in fh
        t2 = fh["table_ii"]
        assert list(t2["vacuum_kPa"][()]) == [23.0, 91.0]
        # P = 40 tanh(d/25) v/91: initial slope k = 1.6 v/91 N/mm -> EI = k a^2 (3L - 4a) / 12
        k = 1.6 * np.array([23.0, 91.0]) / 91
        np.testing.assert_allclose(t2["EI_i_ld_mean_Nmm2"][()], k * 120**2 * (3 * 480 - 480) / 12,
                                   rtol=0.02)
        # 5 frames: too few, not counted; stored as the fill value, never as NaN
        mk = t2["EI_i_mk_mean_Nmm2"]
        assert np.all(mk[()] == mk.attrs["_FillValue"]) and mk.attrs["n_missing"] == 2
        assert t2["EI_i_ld_std_Nmm2"][()][1] == 0.0  # one test at 91 kPa: spread 0 (as Table VI)

        def no_nan(name, obj):
            if isinstance(obj, h5py.Dataset) and obj.dtype.kind == "f":
                assert not np.isnan(obj[()]).any(), name
        fh.visititems(no_nan)
    for fig in ("load_displacement.png", "moment_curvature.png", "load_displacement_models.png"):
        assert (tmp_path / "fig" / fig).stat().st_size > 1000
    assert (tmp_path / "report" / "table_vi.md").read_text().count("VPPB") == 2
    assert (tmp_path / "fig" / "error_along_deformation.png").stat().st_size > 1000
    assert not list((tmp_path / "report").glob("*.tmp"))


def test_report_with_cards_has_sensitivity_paper_tables_and_warnings(tmp_path):
    import json
    specs = [("t23", 23.0, 1.2), ("t91", 91.0, 1.05)]
    files = [_files(tmp_path, *s) for s in specs]
    # a models file that carries JC-p warnings (the attribute of the models stage)
    with xr.open_dataset(files[0][1], engine="h5netcdf") as ds:
        mod = ds.load()
    mod.attrs["jcp_warnings"] = json.dumps(["vacuum 23 kPa lies outside Table V's fitted range"])
    write_dataset(mod, files[0][1], config={})
    cols = list(zip(*files))
    out = tmp_path / "report" / "table_vi.h5"
    from vppdic import resources
    cards = resources.cards_dir()
    run_report(*cols, str(out), config=ReportConfig(), figures_dir=str(tmp_path / "fig"),
               cards_dir=str(cards), full_config={"report": {}})
    with h5py.File(out, "r") as fh:
        g = fh["sensitivity"]
        spans = list(g["support_span_mm"][()])
        assert {480.0, 520.0, 540.0} <= set(spans)
        readings = [r.decode() for r in g["ei_p_reading"][()]]
        assert set(readings) == {"secant", "tangent"}
        models = [m.decode() for m in g["model"][()]]
        assert g["average_error_pct"].shape == (len(spans), 2, len(models), 4)
        assert np.all(np.isfinite(g["maximum_error_pct"][()]))
        assert np.all(g["maximum_error_pct"][()] >= g["average_error_pct"][()])
        # the virtual beams are calibrated: the secant at 90 mm gives Table II's EI_p
        j = readings.index("secant")
        i = spans.index(520.0)
        ei_factor = 130.0**2 * (3 * 520 - 4 * 130) / 12
        np.testing.assert_allclose(g["beam_end_load_N"][()][i, j] / 90 * ei_factor,
                                   [4.7e5, 7.3e5, 1.06e6, 1.33e6], rtol=1e-9)
        gap = fh["sensitivity/jcp_gap/jcp_over_beam"][()]
        assert gap.shape == (4, 4) and np.all((gap > 0) & (gap < 1))
        cmp6 = fh["paper/table_vi"]
        assert "paper_average_error_pct" in cmp6 and "maximum_difference_pp" in cmp6
        k = [m.decode() for m in cmp6["model"][()]].index("VPPB")
        assert cmp6["average_difference_pp"][()][k] == pytest.approx(
            cmp6["average_error_pct"][()][k] - cmp6["paper_average_error_pct"][()][k])
        assert "Flexural Models for Vacuum-Packed Particles" in fh["paper"].attrs["source"]
        warn = json.loads(fh.attrs["jcp_warnings_json"])
        assert warn["t23"] == ["vacuum 23 kPa lies outside Table V's fitted range"] and warn["t91"] == []
    index = (tmp_path / "report" / "index.md").read_text()
    for text in ("Table VI beside the paper", "Table II beside the paper", "JC-p reproduction gap",
                 "outside Table V's fitted range", "Sensitivity"):
        assert text in index
    assert (tmp_path / "fig" / "sensitivity_span_reading.png").stat().st_size > 1000
