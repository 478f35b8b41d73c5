"""Synth stage, CLI and scene files: the raw-layout folder of the common brief."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import tifffile
import xarray as xr
import yaml

from vppdic.cli import main
from vppdic.stages.synth import is_synthetic_render, render_scene
from vppdic.synth import logs
from vppdic.synth.scene import Scene, load_scene

from synth_specs import BEAM, make

ROOT = Path(__file__).resolve().parents[2]
SCENES = sorted((ROOT / "vppdic" / "scenes").glob("*.yaml"))


@pytest.mark.parametrize("path", SCENES, ids=lambda p: p.stem)
def test_every_scene_file_validates(path):
    s = load_scene(path)
    assert s.name == path.stem
    assert s.n_frames >= 1


def test_demo_and_fullscale_scenes_are_as_specified():
    for p in (23, 52, 75, 91):
        s = load_scene(ROOT / "vppdic" / "scenes" / f"demo-S50-{p}kPa.yaml")
        assert s.shape == (320, 800) and s.n_frames == 25 and s.specimen["vacuum_kPa"] == p
        assert s.specimen["height_mm"] / s.pixel_size_mm == 200
        assert s.test.crosshead_mm(s.frame_times_s[-1]) == pytest.approx(90.0)
    f = load_scene(ROOT / "vppdic" / "scenes" / "fullscale-S50-91kPa.yaml")
    assert f.shape == (2048, 2448) and f.pixel_size_mm == 0.051 and f.n_frames == 541


def test_bad_scene_is_rejected_naming_the_field(tmp_path):
    with pytest.raises(ValueError, match="camera"):
        Scene(make(camera={"width_px": "wide"}))
    with pytest.raises(ValueError, match="effects"):
        Scene(make(effects=[{"kind": "noise", "percent": 1}]))


def test_render_scene_writes_the_raw_layout(tmp_path):
    scene = tmp_path / "beam.yaml"
    scene.write_text(yaml.safe_dump(make(BEAM, name="beam-test")))
    out = render_scene(scene, tmp_path / "synthetic" / "beam-test", threads=1)
    m = yaml.safe_load((out / "manifest.yaml").read_text())
    assert list(m)[:4] == ["test_id", "specimen", "vacuum_kPa", "geometry"]
    assert m["test_id"] == "beam-test" and m["vacuum_kPa"] == 52.0
    assert m["images"] == {"folder": "images", "pattern": "*.tif", "count": 3}
    assert set(m["roi"]) == {"x_min_px", "x_max_px", "y_min_px", "y_max_px"}
    assert m["pressure_log"] == {"file": "pressure.csv", "quantity": "kPa"}
    assert [ln["name"] for ln in m["video_gauge"]["lines"]] == ["top", "middle", "bottom"]
    imgs = sorted((out / "images").glob("*.tif"))
    assert [p.name for p in imgs] == ["frame_0000.tif", "frame_0001.tif", "frame_0002.tif"]
    img = tifffile.imread(imgs[2])
    assert img.dtype == np.uint8 and img.shape == (120, 160)
    np.testing.assert_array_equal(img, Scene(make(BEAM)).to_camera(Scene(make(BEAM)).render_frame(2)))
    # load log: Bluehill-like block, quoted numbers with thousands separators where > 999
    text = (out / "load.csv").read_text()
    head, body = text.split("\n\n", 1)
    assert body.startswith("Time,Extension,Load\n(s),(mm),(N)\n")
    log = pd.read_csv(out / "load.csv", skiprows=len(head.splitlines()) + 1, thousands=",").iloc[1:].astype(float)
    assert logs.load_log_csv([1234.5], [0.5], [2.0], {}).splitlines()[-1] == '"1,234.500","0.50000","2.0000"'
    t, ext, load = (log[c].to_numpy() for c in ("Time", "Extension", "Load"))
    truth = xr.open_dataset(out / "truth.nc", engine="h5netcdf")
    assert ext.max() == pytest.approx(90.0)
    hold = (t >= 540) & (t <= 545)
    assert np.ptp(ext[hold]) == 0 and hold.sum() >= 10
    assert load.max() == pytest.approx(float(truth["load_N"].max()), abs=0.3)
    assert abs(load[-1]) < 0.3  # unloaded
    p = pd.read_csv(out / "pressure.csv")
    assert list(p.columns) == ["Time (s)", "Vacuum (kPa)"] and abs(p["Vacuum (kPa)"].mean() - 52) < 0.1
    vg = pd.read_csv(out / "videogauge.csv")
    assert list(vg.columns) == ["Time (s)", "Top strain", "Middle strain", "Bottom strain"]
    for v in ("u", "v", "exx", "eyy", "exy", "crosshead_mm", "load_N", "moment_Nmm", "curvature_per_mm",
              "neutral_axis_mm", "thinning_mm", "top_strain", "bottom_strain", "curve_tangent_EI_Nmm2"):
        assert "units" in truth[v].attrs, v
    assert truth.attrs["EI_i_Nmm2"] == 32e5 and truth.attrs["EI_p_fitted_Nmm2"] == pytest.approx(7.3e5, rel=1e-6)
    assert np.all(truth["u"].isel(frame=0) == 0)
    # video gauge = exact strain between the gauge points plus 1e-4 noise
    k = Scene(make(BEAM)).test.kinematics(540.0)
    row = vg.loc[vg["Time (s)"] == 540.0].iloc[0]
    assert row["Top strain"] == pytest.approx(-k.curvature_per_mm * (15 - k.neutral_axis_mm), abs=6e-4)
    assert not list(tmp_path.glob("synthetic/.*"))  # no temporary folder left behind


def test_cli_renders_a_scene(tmp_path):
    scene = tmp_path / "t.yaml"
    scene.write_text(yaml.safe_dump(make(name="tiny")))
    assert main(["synth", str(scene), "--out", str(tmp_path / "o")]) == 0
    assert (tmp_path / "o" / "manifest.yaml").is_file()
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(make(camera={"n_frames": 0})))
    assert main(["synth", str(bad), "--out", str(tmp_path / "x")]) == 2
    assert not (tmp_path / "x").exists()


def test_a_render_replaces_only_a_new_empty_or_earlier_render_folder(tmp_path, monkeypatch, capsys):
    from vppdic.testing.raw_folder import write_example_folder

    scene = tmp_path / "t.yaml"
    scene.write_text(yaml.safe_dump(make(name="tiny")))
    lab = write_example_folder(tmp_path / "raw" / "lab" / "S50-91kPa-01")
    before = {p: p.read_bytes() for p in lab.rglob("*") if p.is_file()}
    assert main(["synth", str(scene), "--out", str(lab)]) == 2
    assert "exists and is not an earlier synthetic render" in capsys.readouterr().err
    assert {p: p.read_bytes() for p in lab.rglob("*") if p.is_file()} == before  # untouched
    assert not list(lab.parent.glob(".*"))  # nothing rendered beside it either
    (tmp_path / "a-file").write_text("x")
    with pytest.raises(ValueError, match=r"a-file: is a file; expected the folder"):
        render_scene(scene, tmp_path / "a-file")
    (tmp_path / "empty").mkdir()
    out = render_scene(scene, tmp_path / "empty")
    first = (out / "truth.nc").stat().st_mtime_ns
    assert render_scene(scene, out) == out  # an earlier render is replaced
    assert (out / "truth.nc").stat().st_mtime_ns >= first and (out / "manifest.yaml").is_file()
    # what Snakemake leaves of an earlier render before re-running it: the declared outputs
    # removed, an undeclared videogauge.csv kept; the workflow owns that folder
    for name in ("manifest.yaml", "load.csv", "pressure.csv", "truth.nc"):
        (out / name).unlink()
    with pytest.raises(ValueError, match=r"exists and is not an earlier synthetic render"):
        render_scene(scene, out)
    assert render_scene(scene, out, owned=True) == out and is_synthetic_render(out)
    monkeypatch.chdir(out)
    with pytest.raises(ValueError, match=r"is the working folder or holds it"):
        render_scene(scene, ".", owned=True)
    with pytest.raises(ValueError, match=r"is the working folder or holds it"):
        render_scene(scene, tmp_path)
