"""Strain and profiles stages on exact analytic beam sequences (files in, files out)."""
from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from vppdic.config import StrainConfig
from vppdic.io import write_dataset
from vppdic.stages.strain import run_profiles, run_strain
from vppdic.status import Status
from strain_cases import beam_sequence, ingest_dataset

H, P = 40.0, 0.05
KAPPA = np.array([0.0, 1e-4, 2e-4, 3e-4, 4e-4])
YNA = np.array([0.0, 0.5, 1.0, 2.0, 3.0])
EYY = np.array([0.0, -5e-4, -1e-3, -1.5e-3, -2e-3])


@pytest.fixture(scope="module")
def stage_files(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("stage")
    raw = tmp / "raw-test"  # the test folder the video-gauge log lives in; results beside it
    raw.mkdir()
    dic, ox, oy = beam_sequence(kappa=KAPPA, y_na=YNA, eyy=EYY, p=P)
    (raw / "vg.csv").write_text("Time (s),Top strain\n" + "\n".join(
        f"{t},{float(-k * (15.0 - yn) * 1.05)!r}" for t, k, yn in zip(range(5), KAPPA, YNA)) + "\n")
    manifest = {"video_gauge": {"file": "vg.csv", "time_column": "Time (s)", "lines": [
        {"name": "top", "column": "Top strain", "y_mm": 15.0, "x_from_mm": -25.0,
         "x_to_mm": 25.0}]}}
    ing = ingest_dataset(5, p=P, ox=ox, oy=oy, manifest=manifest, test_folder=str(raw))
    write_dataset(dic, tmp / "dic.nc", config={})
    write_dataset(ing, tmp / "ingest.nc", config={})
    cfg = StrainConfig()
    run_strain(tmp / "dic.nc", tmp / "strain.nc", config=cfg)
    run_profiles(tmp / "strain.nc", tmp / "dic.nc", tmp / "ingest.nc", tmp / "profiles.nc",
                 config=cfg, figures_dir=tmp / "figures")
    with xr.open_dataset(tmp / "strain.nc", engine="h5netcdf") as s, \
            xr.open_dataset(tmp / "profiles.nc", engine="h5netcdf") as pr:
        return tmp, s.load(), pr.load()


def test_strain_file_contract(stage_files):
    _, s, _ = stage_files
    assert s.exx.dims == ("frame", "y", "x")
    for name in ("exx", "eyy", "exy", "valid", "status"):
        assert name in s and "units" in s[name].attrs
    assert s.attrs["window_points"] == 9 and s.attrs["vsg_px"] == 89.0
    assert s.attrs["measure"] == "small"
    assert "config_json" in s.attrs


def test_profiles_recover_exact_kinematics(stage_files):
    _, _, pr = stage_files
    assert pr.exx_profile.dims == ("frame", "height")
    assert np.all(np.diff(pr.height.values) > 0)
    st = pr.neutral_axis_status.values
    assert st[0] == Status.FLAT_PROFILE and np.isnan(pr.neutral_axis_mm.values[0])
    assert (st[1:] == Status.OK).all()
    np.testing.assert_allclose(pr.neutral_axis_mm.values[1:], YNA[1:], atol=1e-8)
    np.testing.assert_allclose(pr.curvature_per_mm.values, KAPPA, rtol=1e-9, atol=1e-13)
    np.testing.assert_allclose(pr.top_strain.values, -KAPPA * (H / 2 - YNA), atol=1e-11)
    np.testing.assert_allclose(pr.bottom_strain.values, -KAPPA * (-H / 2 - YNA), atol=1e-11)
    np.testing.assert_allclose(pr.thinning_integral_mm.values, -EYY * H, atol=1e-11)
    np.testing.assert_allclose(pr.thinning_edges_mm.values, -EYY * H, atol=1e-10)
    np.testing.assert_allclose(pr.frame_load_N.values, 5.0 * np.arange(5))
    a = (480.0 - 240.0) / 2
    np.testing.assert_allclose(pr.moment_Nmm.values, 0.5 * 5.0 * np.arange(5) * a)
    for name, var in pr.data_vars.items():
        assert "units" in var.attrs, name


def test_virtual_extensometer_and_video_gauge(stage_files):
    _, _, pr = stage_files
    assert list(pr.gauge.values) == ["top"]
    np.testing.assert_allclose(pr.gauge_strain.values[:, 0], -KAPPA * (15.0 - YNA), atol=1e-12)
    # the export was written as 1.05 x truth: relative error = 1/1.05 - 1 where |strain| >= 1e-3
    rel = pr.gauge_relative_error.values[:, 0]
    big = np.abs(KAPPA * (15.0 - YNA)) * 1.05 >= 1e-3
    np.testing.assert_allclose(rel[big], 1 / 1.05 - 1, rtol=1e-9)
    assert np.isnan(rel[~big]).all()
    assert pr.gauge_median_abs_relative_error.values[0] == pytest.approx(1 - 1 / 1.05)


def test_figures_written(stage_files):
    tmp, _, _ = stage_files
    for name in ("beam-test_strain_maps.png", "beam-test_profiles.png"):
        f = tmp / "figures" / name
        assert f.exists() and f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_thinning_with_bottom_edge_zone(tmp_path):
    """A 4 mm bottom-edge thinning zone (steeper than any strain window resolves): both
    estimators within 5e-3 mm of the exact height loss (issue target 0.01 mm)."""
    zone = np.array([0.0, 0.2, 0.8])
    dic, ox, oy = beam_sequence(kappa=KAPPA[:3], y_na=YNA[:3], eyy=EYY[:3], p=P,
                                zone_mm=zone, margin_mm=0.6)
    from vppdic.stages.strain import compute_profiles
    s = __import__("vppdic.strain", fromlist=["strain_field"]).strain_field(dic)
    out = compute_profiles(s, dic, height_mm=H, pixel_size_mm=P, origin_x_px=ox,
                           origin_y_px=oy, config=StrainConfig())
    truth = -EYY[:3] * H + zone
    np.testing.assert_allclose(out.thinning_edges_mm.values, truth, atol=5e-3)
    np.testing.assert_allclose(out.thinning_integral_mm.values, truth, atol=5e-3)
    np.testing.assert_allclose(out.thinning_difference_mm.values,
                               out.thinning_edges_mm.values - out.thinning_integral_mm.values)


def test_cli_commands_match_stage(stage_files, tmp_path):
    from vppdic.cli import main
    tmp, s, pr = stage_files
    assert main(["strain", str(tmp / "dic.nc"), str(tmp_path / "s.nc")]) == 0
    assert main(["profiles", str(tmp_path / "s.nc"), str(tmp / "dic.nc"), str(tmp / "ingest.nc"),
                 str(tmp_path / "p.nc")]) == 0
    with xr.open_dataset(tmp_path / "p.nc", engine="h5netcdf") as again:
        np.testing.assert_array_equal(again.curvature_per_mm.values, pr.curvature_per_mm.values)
    assert main(["strain", str(tmp / "dic.nc"), str(tmp_path / "x.nc"), "--window", "8"]) == 2


def test_edge_subsets_crossing_the_face_are_masked():
    """Rows whose 25 px subsets reach past +-h/2 see the background: corrupt them and check
    that they are masked (exact kinematics back) and that without the mask they would bias."""
    from vppdic.stages.strain import compute_profiles
    from vppdic.strain.frames import mask_off_face
    from vppdic.strain import face_rows, strain_field
    dic, ox, oy = beam_sequence(kappa=KAPPA[:3], y_na=YNA[:3], eyy=EYY[:3], p=P, margin_mm=0.2)
    rows = face_rows(dic.y.values, subset_px=25, pixel_size_mm=P, origin_y_px=oy, height_mm=H)
    Y = -(dic.y.values - oy) * P
    np.testing.assert_array_equal(rows, np.abs(Y) + 12 * P <= H / 2 + 1e-9)
    assert 0 < (~rows).sum() < 6
    bad = dic.copy(deep=True)
    bad["v"].values[:, ~rows & (Y > 0), :] += 0.3  # background drag on the top straddlers
    masked = mask_off_face(bad, height_mm=H, pixel_size_mm=P, origin_y_px=oy)
    assert (masked.status.values[:, ~rows, :] == Status.MASKED).all()
    assert np.isnan(masked.v.values[:, ~rows, :]).all()
    truth = -EYY[:3] * H
    for flag, ok in ((True, True), (False, False)):
        cfg = StrainConfig(mask_edge_subsets=flag)
        src = masked if flag else bad
        out = compute_profiles(strain_field(src), bad, height_mm=H, pixel_size_mm=P,
                               origin_x_px=ox, origin_y_px=oy, config=cfg)
        err = np.abs(out.thinning_edges_mm.values - truth).max()
        assert (err < 1e-9) if ok else (err > 1e-2)
        if ok:
            np.testing.assert_allclose(out.neutral_axis_mm.values[1:], YNA[1:3], atol=1e-8)


def test_chunked_strain_equals_one_pass(stage_files, tmp_path):
    tmp, s, _ = stage_files
    run_strain(tmp / "dic.nc", tmp_path / "chunked.nc", config=StrainConfig(), frames_per_chunk=2)
    with xr.open_dataset(tmp_path / "chunked.nc", engine="h5netcdf") as c:
        for name in ("exx", "eyy", "exy", "valid", "status"):
            np.testing.assert_array_equal(c[name].values, s[name].values)
        assert c.attrs["vsg_px"] == s.attrs["vsg_px"]


def test_videogauge_input_function(tmp_path):
    from types import SimpleNamespace

    from vppdic.campaign import TestSource
    from vppdic.dag_inputs import videogauge_inputs_for
    lab = tmp_path / "lab"
    lab.mkdir()
    (lab / "manifest.yaml").write_text("video_gauge: {file: vg.csv}\n")
    tests = {"a": TestSource("a", str(lab)), "s": TestSource("s", str(lab), scene="s")}
    wc = SimpleNamespace(test="a")
    assert videogauge_inputs_for(tests, wc) == []  # named but missing: ingest reports it
    (lab / "vg.csv").write_text("Time (s)\n")
    assert videogauge_inputs_for(tests, wc) == [str(lab / "vg.csv")]
    assert videogauge_inputs_for(tests, SimpleNamespace(test="s")) == []


def test_chunked_profiles_equal_one_pass(stage_files, tmp_path):
    tmp, _, pr = stage_files
    run_profiles(tmp / "strain.nc", tmp / "dic.nc", tmp / "ingest.nc", tmp_path / "p.nc",
                 config=StrainConfig(), frames_per_chunk=2)
    with xr.open_dataset(tmp_path / "p.nc", engine="h5netcdf") as c:
        for name in pr.data_vars:
            # batch sizes change numpy's summation order: equal to rounding
            np.testing.assert_allclose(c[name].values, pr[name].values, rtol=1e-12, atol=1e-15,
                                       err_msg=name)
        np.testing.assert_array_equal(c.gauge_x_to_mm.values, pr.gauge_x_to_mm.values)


def test_command_line_values_of_zero_are_refused_not_replaced_by_the_default(stage_files,
                                                                             capsys):
    from vppdic.cli import main

    tmp, _, _ = stage_files
    for argv, field in [
        (["strain", "--config", "", "--window", "0", str(tmp / "dic.nc"), str(tmp / "w0.nc")],
         "window_points"),
        (["profiles", "--config", "", "--band-mm", "0", str(tmp / "strain.nc"),
          str(tmp / "dic.nc"), str(tmp / "ingest.nc"), str(tmp / "b0.nc")], "band_mm"),
    ]:
        assert main(argv) == 2, argv
        assert field in capsys.readouterr().err
    assert not (tmp / "w0.nc").exists() and not (tmp / "b0.nc").exists()


def test_a_window_larger_than_the_grid_can_hold_is_refused(stage_files):
    tmp, s, _ = stage_files
    ny, nx = s.sizes["y"], s.sizes["x"]
    big = 2 * max(ny, nx) + 1
    with pytest.raises(ValueError, match=rf"window of {big} x {big} points needs .* the DIC grid "
                                         rf"has only {ny} x {nx} points"):
        run_strain(tmp / "dic.nc", tmp / "big.nc", config=StrainConfig(window_points=big))
    assert not (tmp / "big.nc").exists()
    # the largest window that fits the grid still gives strains
    w = min(ny, nx) - (1 - min(ny, nx) % 2)
    run_strain(tmp / "dic.nc", tmp / "fits.nc", config=StrainConfig(window_points=w))
    with xr.open_dataset(tmp / "fits.nc", engine="h5netcdf") as f:
        assert np.isfinite(f.exx.values).any()
