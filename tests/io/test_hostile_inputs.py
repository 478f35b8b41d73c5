"""Hostile-but-realistic raw folders: every case ends in an error naming the file, line or
field (never a traceback, never content of a file outside the test folder), or in a stored
plausibility warning. Each test asserts the message or the warning."""
from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

import vppdic.campaign as campaign_mod
from vppdic.campaign import (discover_campaign, frame_count, per_test_targets,
                             remove_leftover_temp)
from vppdic.testing.raw_folder import load_csv_text, write_example_folder
from vppdic.io.fingerprint import changed_files, folder_states
from vppdic.io.loadlog import read_load_log
from vppdic.io.manifest import (ManifestError, declared_files, declared_video_gauge,
                                load_manifest)
from vppdic.stages.ingest import ingest_test, run_ingest

SECRET = "root:x:0:0:SECRET-LINE-OUTSIDE:/root:/bin/bash"


def folder(tmp_path, name="T01", **kw):
    return write_example_folder(tmp_path / "raw" / "camp" / name, n_frames=kw.pop("n_frames", 4),
                                manifest_overrides={"test_id": name, **kw.pop("overrides", {})}, **kw)


def edit(f: Path, **sections):
    m = yaml.safe_load((f / "manifest.yaml").read_text())
    for k, v in sections.items():
        if isinstance(v, dict) and isinstance(m.get(k), dict):
            m[k].update(v)
        else:
            m[k] = v
    (f / "manifest.yaml").write_text(yaml.safe_dump(m, sort_keys=False))


def ingest_error(f: Path, tmp_path, **kw) -> str:
    with pytest.raises(ValueError) as info:
        ingest_test(f, tmp_path / "out" / f"{f.name}.nc", **kw)
    return str(info.value)


def outside_file(tmp_path) -> Path:
    p = tmp_path / "elsewhere" / "secret.csv"
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(SECRET + "\n")
    return p


def ingest_attrs(f: Path, tmp_path) -> dict:
    out = ingest_test(f, tmp_path / "out" / f"{f.name}.nc")
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        return dict(ds.attrs)


def warnings_of(f: Path, tmp_path) -> dict[str, str]:
    return {w["code"]: w["message"] for w in json.loads(ingest_attrs(f, tmp_path)["plausibility_warnings_json"])}


# --- security: paths confined to the test folder ------------------------------------------

@pytest.mark.parametrize("section, key, value", [
    ("load_log", "file", "../T02/load.csv"),
    ("pressure_log", "file", "../../../elsewhere/secret.csv"),
    ("load_log", "file", "/etc/passwd"),
    ("images", "folder", "../T02/images"),
])
def test_manifest_path_outside_the_folder_is_refused(tmp_path, section, key, value):
    outside_file(tmp_path)
    folder(tmp_path, "T02")
    f = folder(tmp_path)
    edit(f, **{section: {key: value}})
    msg = ingest_error(f, tmp_path)
    assert msg.startswith(f"{f}/manifest.yaml: field {section}.{key}: found {value!r}")
    assert "expected a" in msg and "inside" in msg
    assert SECRET not in msg and "root:" not in msg


def test_symlinked_log_and_frame_leading_outside_are_refused(tmp_path):
    secret = outside_file(tmp_path)
    f = folder(tmp_path)
    (f / "load.csv").unlink()
    (f / "load.csv").symlink_to(secret)
    msg = ingest_error(f, tmp_path)
    assert msg == (f"{f}/manifest.yaml: field load_log.file: found 'load.csv', which leads outside "
                   f"the test folder {f} (through a symbolic link); expected a file inside the test "
                   f"folder (copy the file into it)")
    g = folder(tmp_path, "T03")
    (g / "images" / "frame_3.tif").unlink()
    (g / "images" / "frame_3.tif").symlink_to(secret)
    msg = ingest_error(g, tmp_path)
    assert msg.startswith(f"{g}/manifest.yaml: field images.pattern: frame_3.tif is a symbolic "
                          f"link leading outside the test folder")
    assert SECRET not in msg


@pytest.mark.parametrize("section, key", [("video_gauge", "file"), ("camera", "timestamps_file")])
def test_optional_files_outside_are_refused(tmp_path, section, key):
    outside_file(tmp_path)
    f = folder(tmp_path)
    if section == "video_gauge":
        edit(f, video_gauge={"file": "../../../elsewhere/secret.csv", "time_column": "t",
                             "lines": [{"name": "top", "column": "x", "y_mm": 10.0,
                                        "x_from_mm": -10.0, "x_to_mm": 10.0}]})
    else:
        m = yaml.safe_load((f / "manifest.yaml").read_text())
        m["camera"] = {"pixel_size_mm": 0.05, "timestamps_file": "../../../elsewhere/secret.csv"}
        (f / "manifest.yaml").write_text(yaml.safe_dump(m))
    msg = ingest_error(f, tmp_path)
    assert f"field {section}.{key}: found '../../../elsewhere/secret.csv', which leads outside" in msg
    assert SECRET not in msg
    # the workflow's input functions do not list the outside file either
    assert not [p for p in declared_files(f) if "elsewhere" in p]
    assert declared_video_gauge(f) == []


def test_pattern_with_a_folder_part_is_refused(tmp_path):
    folder(tmp_path, "T02")
    f = folder(tmp_path)
    edit(f, images={"pattern": "../../T02/images/*.tif"})
    msg = ingest_error(f, tmp_path)
    assert msg == (f"{f}/manifest.yaml: field images.pattern: found '../../T02/images/*.tif'; "
                   f"expected a file-name pattern such as '*.tif' without a folder part (put the "
                   f"folder in images.folder)")


def test_billion_laughs_is_rejected_fast(tmp_path):
    f = folder(tmp_path)
    text = (f / "manifest.yaml").read_text().replace("notes: written by vppdic.testing.raw_folder\n", "")
    laughs = ['l0: &l0 "lol"'] + [f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 10) + "]" for i in range(1, 10)]
    (f / "manifest.yaml").write_text(text + "notes: x\n" + "\n".join(laughs) + "\n")
    t0 = time.perf_counter()
    msg = ingest_error(f, tmp_path)
    assert time.perf_counter() - t0 < 2.0
    line = text.count("\n") + 3
    assert msg == (f"{f}/manifest.yaml: line {line}: YAML alias '*l0'; expected plain values "
                   f"(anchors and aliases are not allowed in a lab file: write each value out)")


def test_oversized_manifest_is_rejected(tmp_path):
    f = folder(tmp_path)
    with open(f / "manifest.yaml", "a") as fh:
        fh.write("# " + "x" * 300_000 + "\n")
    assert ingest_error(f, tmp_path) == (f"{f}/manifest.yaml: larger than 256 KiB; expected a "
                                         f"small text manifest (is this the right file?)")


# --- a broken manifest fails its own test; the workflow's input functions never raise ------

@pytest.mark.parametrize("content, expected", [
    (b"test_id: T01\nvacuum_kPa: [91\n", "line 3: not valid YAML"),
    ("test_id: T01\n".encode("utf-16"), "the file is UTF-16 (little-endian) text; expected UTF-8"),
    (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "line 3: NUL bytes (a binary file, not text)"),
    (b"test_id: T01\nnotes: \xe9t\xe9\n", "line 2: byte b'\\xe9' is not UTF-8"),
])
def test_unreadable_manifest_fails_alone(tmp_path, content, expected):
    f = folder(tmp_path)
    (f / "manifest.yaml").write_bytes(content)
    assert expected in ingest_error(f, tmp_path)
    files = declared_files(f)  # every file of the folder instead, no exception
    assert str(f / "load.csv") in files and str(f / "images" / "frame_0.tif") in files
    assert declared_video_gauge(f) == []
    assert frame_count(campaign_mod.TestSource("T01", str(f))) == 1


def test_video_gauge_given_as_a_string(tmp_path):
    f = folder(tmp_path)
    edit(f, video_gauge="videogauge.csv")
    assert declared_video_gauge(f) == []
    assert ingest_error(f, tmp_path) == (f"{f}/manifest.yaml: field video_gauge: found "
                                         f"\"videogauge.csv\" (str); expected a mapping (its keys "
                                         f"indented on the lines below, as in the manifest example "
                                         f"of docs/raw-data.md)")


def test_run_ingest_records_a_failure_and_writes_a_stub(tmp_path):
    f = folder(tmp_path)
    edit(f, vacuum_kPa=120.0)
    rec = run_ingest(f, tmp_path / "o.nc", tmp_path / "o.json", test_id="T01")
    assert rec["status"] == "failed" and "field vacuum_kPa: found 120.0" in rec["error"]
    assert json.loads((tmp_path / "o.json").read_text()) == rec
    with xr.open_dataset(tmp_path / "o.nc", engine="h5netcdf") as ds:
        assert ds.attrs["ingest_status"] == "failed" and ds.attrs["ingest_error"] == rec["error"]


def test_campaign_discovery_reports_every_refused_folder(tmp_path):
    raw = tmp_path / "raw"
    write_example_folder(raw / "a" / "good", n_frames=2, manifest_overrides={"test_id": "good"})
    write_example_folder(raw / "a" / "S50 91kPa", n_frames=2)
    yml = write_example_folder(raw / "a" / "typo", n_frames=2)
    (yml / "manifest.yaml").rename(yml / "manifest.yml")
    (raw / "a" / "notes").mkdir()
    # the same manifest test_id in two folders (different vacuum)
    write_example_folder(raw / "a" / "S50-91-01", n_frames=2, manifest_overrides={"test_id": "S50-91-01"})
    write_example_folder(raw / "a" / "S50-91-01b", n_frames=2,
                         manifest_overrides={"test_id": "S50-91-01", "vacuum_kPa": 52.0})
    # the same folder name in two campaigns
    write_example_folder(raw / "a" / "twin", n_frames=2, manifest_overrides={"test_id": "twin"})
    write_example_folder(raw / "b" / "twin", n_frames=2, manifest_overrides={"test_id": "twin"})
    camp = discover_campaign("raw", ["*"], [], root=tmp_path)
    assert list(camp.tests) == ["good"]
    msgs = {p.folder: p.message for p in camp.problems}
    assert msgs["raw/a/S50 91kPa"].startswith("raw/a/S50 91kPa: folder name 'S50 91kPa' contains "
                                              "space; Snakemake cannot use it as a test name")
    assert msgs["raw/a/typo"] == "raw/a/typo: no manifest.yaml; found manifest.yml: rename it to manifest.yaml"
    assert msgs["raw/a/notes"].startswith("raw/a/notes: no manifest.yaml; it is not a test folder")
    both = "raw/a/S50-91-01 and raw/a/S50-91-01b"
    assert msgs["raw/a/S50-91-01b"] == (
        f"raw/a/S50-91-01b: test id 'S50-91-01' is claimed by 2 folders, {both}; expected one folder "
        f"per test id (folder name = manifest test_id): rename one")
    assert both in msgs["raw/a/S50-91-01"] and both in msgs["raw/a/S50-91-01b"]
    assert "raw/a/twin and raw/b/twin" in msgs["raw/a/twin"] and "raw/a/twin and raw/b/twin" in msgs["raw/b/twin"]


def test_test_id_differing_from_folder_name(tmp_path):
    f = folder(tmp_path, overrides={"test_id": "S50-52kPa-07"})
    assert ingest_error(f, tmp_path, test_id="T01") == (
        f"{f}/manifest.yaml: field test_id: found 'S50-52kPa-07'; expected the test folder's name "
        f"'T01' (results are named after the folder: rename the folder or correct test_id)")


def test_per_test_targets_do_not_claim_a_longer_id():
    targets = ["results/dic/A.nc", "results/dic/A_b.nc", "results/figures/A_profiles.png",
               "results/figures/A_b_profiles.png", "results/report/table_vi.h5",
               "results/compare/A.nc", "results/dic/r.nc"]
    assert per_test_targets(targets, ["A", "A_b", "r"], "A") == {
        "results/dic/A.nc", "results/figures/A_profiles.png", "results/compare/A.nc"}
    assert per_test_targets(targets, ["A", "A_b", "r"], "r") == {"results/dic/r.nc"}


# --- silent wrong results become errors naming the line or field --------------------------

def write_log(f: Path, rows: list[str]):
    head = ["Sample label,S50,", "", "Time,Extension,Load", "(s),(mm),(N)"]
    (f / "load.csv").write_text("\n".join(head + rows) + "\n", encoding="utf-8")
    return f / "load.csv"


def good_rows(n=60):
    t = np.round(np.linspace(0, 6, n), 3)
    return load_csv_text(t, 0.1 * t, 2.0 * 0.1 * t).splitlines()[6:]


def test_last_line_cut_inside_quotes(tmp_path):
    f = folder(tmp_path)
    rows = good_rows()
    rows[-1] = '"6.000","0.60000","1'
    path = write_log(f, rows)
    with pytest.raises(ValueError) as info:
        read_load_log(path)
    assert str(info.value) == (f"{path}: line 64: a quote opened in '\"6.000\",\"0.60000\",\"1' is never "
                               f"closed; expected every quoted field to end on its own line (the file "
                               f"was probably cut off mid-number: re-export or re-copy it)")


def test_unquoted_thousands_separator(tmp_path):
    f = folder(tmp_path)
    rows = good_rows()
    rows[10] = "1.017,0.10170,1,060.5"
    path = write_log(f, rows)
    with pytest.raises(ValueError) as info:
        read_load_log(path)
    assert str(info.value) == (f"{path}: line 15: 4 fields; expected 3 as in the header (line 3) - an "
                               f"unquoted thousands separator (e.g. 1,060.5) splits one number into two "
                               f"fields: export without digit grouping, or with quoted numbers")


def test_badly_grouped_quoted_number(tmp_path):
    f = folder(tmp_path)
    rows = good_rows()
    rows[5] = '"0.508","0.05080","10,60.5"'
    path = write_log(f, rows)
    with pytest.raises(ValueError) as info:
        read_load_log(path)
    assert str(info.value) == (f"{path}: line 10: column 'Load': '10,60.5' has digit grouping that is "
                               f"not in threes; expected a number like 1,424.86 or 1424.86 (decimal "
                               f"separator '.' in this file)")


@pytest.mark.parametrize("cell", ["inf", "1e400", "-Infinity"])
def test_infinite_cells(tmp_path, cell):
    f = folder(tmp_path)
    rows = good_rows()
    rows[3] = f'"0.305","0.03050",{cell}'
    path = write_log(f, rows)
    with pytest.raises(ValueError) as info:
        read_load_log(path)
    assert str(info.value) == (f"{path}: line 8: column 'Load': {cell!r} is not a finite number; "
                               f"expected a finite value (an overflow or 'inf' marks a broken export)")


def test_too_few_fields(tmp_path):
    f = folder(tmp_path)
    rows = good_rows()
    rows[7] = '"0.712","0.07120"'
    path = write_log(f, rows)
    with pytest.raises(ValueError) as info:
        read_load_log(path)
    assert str(info.value).startswith(f"{path}: line 12: 2 fields; expected 3 as in the header (line 3)")


def test_duplicate_manifest_key(tmp_path):
    f = folder(tmp_path)
    text = (f / "manifest.yaml").read_text()
    (f / "manifest.yaml").write_text(text + "vacuum_kPa: 52.0\n")
    first = text.splitlines().index("vacuum_kPa: 91.0") + 1
    last = text.count("\n") + 1
    assert ingest_error(f, tmp_path) == (f"{f}/manifest.yaml: line {last}: key 'vacuum_kPa' is given "
                                         f"twice (first on line {first}); expected each key once "
                                         f"(YAML would silently keep the last)")


@pytest.mark.parametrize("key, text, shown", [("first_frame_time_s", ".nan", "nan"),
                                              ("frame_rate_Hz", ".inf", "inf"),
                                              ("frame_rate_Hz", "1.0e+400", "inf")])
def test_non_finite_manifest_numbers(tmp_path, key, text, shown):
    f = folder(tmp_path)
    m = (f / "manifest.yaml").read_text()
    old = [ln for ln in m.splitlines() if ln.strip().startswith(f"{key}:")][0]
    (f / "manifest.yaml").write_text(m.replace(old, old.split(":")[0] + f": {text}"))
    assert ingest_error(f, tmp_path) == (f"{f}/manifest.yaml: field camera.{key}: found {shown}; "
                                         f"expected a finite number")


def test_frame_gap_with_count_lowered(tmp_path):
    f = folder(tmp_path, n_frames=5)
    (f / "images" / "frame_2.tif").unlink()
    edit(f, images={"count": 4})
    assert ingest_error(f, tmp_path) == (
        f"{f}/images: frame numbers 0..4 have 1 gap(s): missing 2; expected consecutive frames (a "
        f"missing frame shifts the time and load of every later frame). If frames were really "
        f"dropped, set images.allow_gaps: true and give camera.timestamps_file with each frame's time")
    edit(f, images={"allow_gaps": True})
    assert ingest_error(f, tmp_path).startswith(
        f"{f}/manifest.yaml: field images.allow_gaps: found true; expected camera.timestamps_file")
    (f / "frames.csv").write_text("file,time_s\n" + "".join(
        f"frame_{i}.tif,{float(i)}\n" for i in (0, 1, 3, 4)))
    m = yaml.safe_load((f / "manifest.yaml").read_text())
    m["camera"] = {"pixel_size_mm": 0.051, "timestamps_file": "frames.csv"}
    (f / "manifest.yaml").write_text(yaml.safe_dump(m))
    out = ingest_test(f, tmp_path / "gap.nc")
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        np.testing.assert_array_equal(ds["frame_time_s"], [0.0, 1.0, 3.0, 4.0])
        np.testing.assert_allclose(ds["frame_load_N"], 0.2 * np.array([0.0, 1.0, 3.0, 4.0]), atol=5e-5)


def test_infinite_frame_timestamp(tmp_path):
    f = folder(tmp_path, n_frames=3)
    (f / "frames.csv").write_text("file,time_s\nframe_0.tif,0\nframe_1.tif,inf\nframe_2.tif,2\n")
    m = yaml.safe_load((f / "manifest.yaml").read_text())
    m["camera"] = {"pixel_size_mm": 0.051, "timestamps_file": "frames.csv"}
    (f / "manifest.yaml").write_text(yaml.safe_dump(m))
    assert ingest_error(f, tmp_path) == (f"{f}/frames.csv: line 3: column 'time_s': 'inf' is not a "
                                         f"finite number; expected a finite value (an overflow or "
                                         f"'inf' marks a broken export)")


def test_file_edited_with_mtime_kept_is_named(tmp_path):
    import hashlib

    f = folder(tmp_path)
    files = declared_files(f)
    rec = folder_states(f, files)  # logs and manifest content-hashed, frames by state only
    assert "sha256" in rec["load.csv"] and "sha256" not in rec["images/frame_1.tif"]
    recorded_sha = {os.path.relpath(p, f): hashlib.sha256(Path(p).read_bytes()).hexdigest() for p in files}
    frame = f / "images" / "frame_1.tif"
    st = frame.stat()
    frame.write_bytes(frame.read_bytes()[::-1])
    os.utime(frame, ns=(st.st_atime_ns, st.st_mtime_ns))
    log_csv = f / "load.csv"
    st = log_csv.stat()
    log_csv.write_text(log_csv.read_text().replace("0.1000", "0.1100"))
    os.utime(log_csv, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert changed_files(f, rec, folder_states(f, files), frame_sha256=recorded_sha) == [
        f"{frame}: sha256 no longer matches the ingest record (file replaced with its old "
        f"modification time kept); re-ingesting the test",
        f"{log_csv}: content changed while its modification time was kept (sha256 differs from "
        f"the ingest record); re-ingesting the test"]


# --- compression-negative logs: one sign rule, oriented at ingest --------------------------

def test_compression_negative_log_is_oriented_and_warned(tmp_path):
    f = folder(tmp_path, n_frames=5)
    t = np.round(np.linspace(0.0, 5.0, 51), 3)
    (f / "load.csv").write_text(load_csv_text(t, -0.1 * t, -0.2 * t), encoding="utf-8")
    out = ingest_test(f, tmp_path / "neg.nc")
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        np.testing.assert_allclose(ds["frame_load_N"], 0.2 * np.arange(5.0), atol=5e-5)
        np.testing.assert_allclose(ds["frame_displacement_mm"], 0.1 * np.arange(5.0), atol=5e-6)
        assert json.loads(ds.attrs["load_log_signs_json"]) == {"displacement": -1.0, "load": -1.0}
        codes = {w["code"] for w in json.loads(ds.attrs["plausibility_warnings_json"])}
    assert {"load_sign", "displacement_sign"} <= codes


# --- weak cases: stored plausibility warnings ----------------------------------------------

def pressure(f: Path, values):
    t = np.linspace(0.0, 4.0, len(values))
    (f / "pressure.csv").write_text("Time (s),Vacuum (kPa)\n" + "".join(
        f"{a:.2f},{p:.3f}\n" for a, p in zip(t, values)))


def test_pressure_drift_during_loading(tmp_path):
    f = folder(tmp_path)
    pressure(f, np.linspace(91.0, 60.0, 9))
    w = warnings_of(f, tmp_path)
    assert w["pressure_drift"] == (f"{f}/pressure.csv: vacuum changed by 31.0 kPa during loading "
                                   f"(91.0 -> 60.0 kPa, range 60.0..91.0; band 5 kPa, "
                                   f"ingest.pressure_band_kPa): the test did not hold one vacuum level")


def test_logged_vacuum_differs_from_nominal(tmp_path):
    f = folder(tmp_path)
    pressure(f, np.full(9, 23.0))
    w = warnings_of(f, tmp_path)
    assert set(w) == {"vacuum_mismatch"}
    assert w["vacuum_mismatch"].startswith(f"{f}/pressure.csv: median vacuum during loading 23.0 kPa "
                                           f"differs from the manifest's vacuum_kPa = 91 kPa by 68.0 kPa")


def test_kN_header_over_values_in_N(tmp_path):
    f = folder(tmp_path)
    t = np.round(np.linspace(0.0, 4.0, 41), 3)
    text = load_csv_text(t, 0.1 * t, 2.6 * 0.1 * t * 10).replace("(s),(mm),(N)", "(s),(mm),(kN)")
    (f / "load.csv").write_text(text)
    w = warnings_of(f, tmp_path)
    assert "stiffness_range" in w
    assert "orders of magnitude off: check the units of the log (header units load 'kN'" in w["stiffness_range"]
    assert "is outside the expected 1e+05..1e+08 N mm^2" in w["stiffness_range"]


def test_plausible_example_has_no_warning(tmp_path):
    assert warnings_of(folder(tmp_path), tmp_path) == {}


def test_stray_appledouble_frame_is_named(tmp_path):
    f = folder(tmp_path)
    (f / "images" / "._frame_0.tif").write_bytes(b"\x00\x05\x16\x07" + b"\x00" * 60)
    w = warnings_of(f, tmp_path)
    assert w["hidden_files"].startswith(f"{f}/images: hidden file(s) matching images.pattern were not "
                                        f"taken as frames: ._frame_0.tif")
    edit(f, images={"count": 5})
    assert ingest_error(f, tmp_path).endswith(
        "expected 5 (manifest images.count) (missing frame numbers: 4); hidden files are not frames "
        "and were left out: ._frame_0.tif")


def test_utf16_excel_export_gets_utf16_advice(tmp_path):
    f = folder(tmp_path)
    text = (f / "load.csv").read_text().replace(",", "\t").replace('"', "")
    (f / "load.csv").write_bytes(text.encode("utf-16"))
    msg = ingest_error(f, tmp_path)
    assert msg == (f"{f}/load.csv: the file is UTF-16 text (e.g. Excel's 'Unicode Text' export), not "
                   f"UTF-8 or a code page; give its encoding (manifest load_log.encoding / "
                   f"pressure_log.encoding / video_gauge.encoding: utf-16) or re-export it as 'CSV UTF-8'")
    assert "cp1252" not in msg
    edit(f, load_log={"encoding": "utf-16"})
    ingest_test(f, tmp_path / "u16.nc")


def test_leftover_temp_files_are_removed(tmp_path):
    res = tmp_path / "results"
    (res / "dic").mkdir(parents=True)
    keep = res / "dic" / "T01.nc"
    keep.write_text("x")
    tmp = res / "dic" / ".T01.nc.k2j3h4.tmp"
    tmp.write_text("half")
    scene_tmp = res / "synthetic" / ".demo.tmp-4242"
    (scene_tmp / "images").mkdir(parents=True)
    removed = remove_leftover_temp(res)
    assert removed == sorted([str(tmp), str(scene_tmp)])
    assert keep.is_file() and not tmp.exists() and not scene_tmp.exists()


def test_manifest_missing_named(tmp_path):
    f = folder(tmp_path)
    (f / "manifest.yaml").unlink()
    with pytest.raises(ManifestError) as info:
        load_manifest(f)
    assert str(info.value).startswith(f"{f}/manifest.yaml: missing; expected a manifest.yaml")


def test_quoted_decimal_commas_in_a_comma_separated_log_are_refused(tmp_path):
    """A German-locale export with ',' between fields and decimal commas inside quotes:
    '"0,200"' is not 200 with a thousands separator (no grouped number starts with 0)."""
    f = folder(tmp_path)
    rows = [",".join('"' + c.strip('"').replace(".", ",") + '"' for c in r.split(","))
            for r in good_rows()]
    path = write_log(f, rows)
    with pytest.raises(ValueError) as info:
        read_load_log(path)
    assert str(info.value) == (f"{path}: line 5: column 'Time': '0,000' has a decimal comma, but "
                               f"the numbers of this file are read with decimal separator '.'; "
                               f"expected decimal points in a comma-separated file, or decimal "
                               f"commas with a ';' or tab delimiter")
    rows = good_rows()  # a real thousands separator in quotes is still read as one
    rows[10] = rows[10].rsplit(",", 1)[0] + ',"1,060.5"'
    assert read_load_log(write_log(f, rows))["load_N"].iloc[10] == 1060.5


def test_a_comma_in_a_text_column_does_not_make_the_numbers_decimal_comma(tmp_path):
    f = folder(tmp_path)
    head = ["Sample label;S50;", "", "Time;Extension;Load;Note", "(s);(mm);(N);"]
    t = np.round(np.linspace(0, 6, 60), 3)
    rows = [f"{a:.3f};{0.1 * a:.5f};{0.2 * a:.4f};" + ("unload, end" if k == 57 else "")
            for k, a in enumerate(t)]
    (f / "load.csv").write_text("\n".join(head + rows) + "\n", encoding="utf-8")
    log = read_load_log(f / "load.csv")
    np.testing.assert_allclose(log["time_s"], t)
    np.testing.assert_allclose(log["load_N"], np.round(0.2 * t, 4))


def test_two_data_tables_with_one_header_are_refused(tmp_path):
    """A multi-specimen export (or a run restarted into the same file): the reader must not
    keep the last table and file the first as metadata."""
    f = folder(tmp_path)
    rows = good_rows()
    path = write_log(f, rows + ["", "Specimen,2", "", "Time,Extension,Load", "(s),(mm),(N)"] + rows)
    with pytest.raises(ValueError) as info:
        read_load_log(path)
    assert str(info.value) == (f"{path}: line 3 and line {4 + len(rows) + 4}: two data tables with "
                               f"the same header 'Time, Extension, Load'; expected one table per "
                               f"file (a multi-specimen export or a restarted run: keep only this "
                               f"test's table)")


def test_a_manifest_symlinked_outside_the_folder_is_not_read(tmp_path):
    f = folder(tmp_path)
    elsewhere = tmp_path / "elsewhere" / "manifest.yaml"
    elsewhere.parent.mkdir()
    text = (f / "manifest.yaml").read_text().replace("test_id: T01", f"test_id: {SECRET}")
    elsewhere.write_text(text)
    (f / "manifest.yaml").unlink()
    (f / "manifest.yaml").symlink_to(elsewhere)
    msg = ingest_error(f, tmp_path)
    assert msg == (f"{f}/manifest.yaml: a symbolic link leading outside the test folder {f}; "
                   f"expected the test's own manifest inside the folder (copy it in)")
    assert SECRET not in msg


def test_dropped_rows_of_every_log_are_counted_in_the_ingest_file(tmp_path):
    f = folder(tmp_path)
    lines = (f / "pressure.csv").read_text().splitlines()
    lines[3] = lines[3].split(",")[0] + ","
    lines[5] = lines[5].split(",")[0] + ",NaN"
    (f / "pressure.csv").write_text("\n".join(lines) + "\n")
    a = ingest_attrs(f, tmp_path)
    assert (a["load_log_dropped_rows"], a["pressure_log_dropped_rows"],
            a["videogauge_dropped_rows"]) == (0, 2, 0)


@pytest.mark.parametrize("cut", ["stopped", "ms_header"])
def test_a_pressure_log_that_misses_the_test_is_warned(tmp_path, cut):
    f = folder(tmp_path, n_frames=4)
    lines = (f / "pressure.csv").read_text().splitlines()
    if cut == "stopped":  # the logger stopped after 1 s of a 3 s test
        lines = lines[:4]
    else:  # 'Time (ms)' over values in seconds: the log seems to end after 4.5 ms
        lines[0] = "Time (ms),Vacuum (kPa)"
    (f / "pressure.csv").write_text("\n".join(lines) + "\n")
    warnings = json.loads(ingest_attrs(f, tmp_path)["plausibility_warnings_json"])
    assert [w["code"] for w in warnings] == ["pressure_coverage"]
    assert warnings[0]["message"].startswith(f"{f}/pressure.csv: the pressure log covers ")
    assert "the frames span 0 .. 3 s" in warnings[0]["message"]


def test_nul_bytes_in_a_log_are_named_briefly(tmp_path):
    f = folder(tmp_path)
    text = (f / "load.csv").read_text()
    (f / "load.csv").write_text(text[:200] + "\x00" * 100 + text[200:])
    msg = ingest_error(f, tmp_path)
    assert "contains NUL bytes (binary content, 100 of them)" in msg and len(msg) < 300


def test_too_many_frames_name_the_likely_extras(tmp_path):
    f = folder(tmp_path, n_frames=4)
    (f / "images" / "frame_1 - Copy.tif").write_bytes((f / "images" / "frame_1.tif").read_bytes())
    msg = ingest_error(f, tmp_path)
    assert msg.endswith("found 5 files matching '*.tif'; expected 4 (manifest images.count) "
                        "(named unlike the others: frame_1 - Copy.tif)")
    (f / "images" / "frame_1 - Copy.tif").unlink()
    (f / "images" / "frame_4.tif").write_bytes((f / "images" / "frame_1.tif").read_bytes())
    assert ingest_error(f, tmp_path).endswith("(past the first 4 in order: frame_4.tif)")


def test_a_gap_in_the_pressure_log_is_warned_but_slow_sampling_is_not(tmp_path):
    from vppdic.io.plausibility import pressure_coverage_warnings

    frames = np.arange(0.0, 541.0)
    assert pressure_coverage_warnings(np.arange(0.0, 545.0, 30.0), frames, source="p") == []
    t = np.concatenate([np.arange(0.0, 20.0), np.arange(520.0, 545.0)])
    (w,) = pressure_coverage_warnings(t, frames, source="p")
    assert w["message"].startswith("p: the pressure log has a gap of 501 s; the frames span "
                                   "0 .. 540 s")


def test_a_footer_line_after_the_data_is_not_taken_for_the_header(tmp_path, caplog):
    f = folder(tmp_path)
    rows = good_rows()
    path = write_log(f, rows + ["End of test,2024-03-12 10:22"])
    with caplog.at_level("WARNING"):
        log = read_load_log(path)
    assert len(log) == len(rows) and log["time_s"].iloc[-1] == 6.0
    assert (f"1 line(s) of text after the data ignored as a footer (line {4 + len(rows) + 1}: "
            f"'End of test,2024-03-12 10:22')") in caplog.text
    with pytest.raises(ValueError, match=r"no data rows"):  # a header alone is still an error
        read_load_log(write_log(f, []))


def test_a_frame_copied_over_another_is_warned(tmp_path):
    f = folder(tmp_path, n_frames=4)
    (f / "images" / "frame_2.tif").write_bytes((f / "images" / "frame_1.tif").read_bytes())
    warnings = json.loads(ingest_attrs(f, tmp_path)["plausibility_warnings_json"])
    assert warnings == [{"code": "duplicate_frames", "message": (
        f"{f}/images: 1 frame(s) identical to an earlier one: frame_2.tif = frame_1.tif (a "
        f"copied frame or a symbolic link; the sequence does not advance there)")}]


def test_frames_inside_a_gap_of_the_load_log_are_warned(tmp_path):
    from vppdic.io.plausibility import load_gap_warnings

    t = np.round(np.arange(0.0, 10.01, 0.1), 3)
    frames = np.arange(0.0, 10.5, 1.0)
    assert load_gap_warnings(t, frames, source="l") == []  # steady 10 Hz, frames at 1 Hz
    holed = t[(t < 3.05) | (t > 6.95)]  # rows 3.1 .. 6.9 s dropped: frames 4, 5, 6 inside
    (w,) = load_gap_warnings(holed, frames, source="l")
    assert w == {"code": "load_log_gap", "message": (
        "l: the load log has a gap of 4 s (3 .. 7 s; it samples every 0.1 s) with 3 frame(s) "
        "inside: their load and displacement are interpolated across the gap, not measured")}
