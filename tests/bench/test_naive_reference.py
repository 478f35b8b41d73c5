"""The full-scale benchmark's machine-speed reference: the naive matcher on the test's frames."""
import numpy as np
import pytest
import xarray as xr

from vppdic.bench.dic_speed import H, SEARCH
from vppdic.bench.naive_reference import _frame_paths, naive_seconds_per_frame, ratio_line
from vppdic.testing.raw_folder import write_example_folder


def _dic_grid(path, xs, ys):
    xr.Dataset(coords={"x": ("x", np.asarray(xs)), "y": ("y", np.asarray(ys))}).to_netcdf(path)
    return path


def test_reference_times_the_sampled_frames_on_the_points_that_fit(tmp_path):
    test = write_example_folder(tmp_path / "t", n_frames=12, shape=(60, 90))
    assert [p.name for p in _frame_paths(test)][9:] == ["frame_9.tif", "frame_10.tif",
                                                       "frame_11.tif"]
    reach = H + SEARCH  # 16 px: a window centred closer to an edge than this does not fit
    xs = [reach - 1, reach, 45, 90 - reach - 1, 90 - reach]
    ys = [reach, 30, 60 - reach - 1, 60 - reach]
    ref = naive_seconds_per_frame(test, _dic_grid(tmp_path / "dic.nc", xs, ys), 12, samples=4)
    assert ref["points"] == 3 * 3
    assert ref["frames_sampled"] == [1, 4, 8, 11]
    assert 0 < ref["naive_s_min"] <= ref["naive_s_per_frame"] <= ref["naive_s_max"]
    line = ratio_line(ref, dic_seconds=2.0, n_frames=100)
    assert f"x naive {ref['naive_s_per_frame'] * 100 / 2.0:.2f}" in line


def test_reference_on_a_folder_without_frames_names_the_folder(tmp_path):
    test = write_example_folder(tmp_path / "t", n_frames=3)
    for p in (test / "images").iterdir():
        p.unlink()
    with pytest.raises(ValueError, match="images"):
        naive_seconds_per_frame(test, _dic_grid(tmp_path / "dic.nc", [20], [20]), 3)


def test_machine_reference_uses_the_largest_dic_run_and_states_its_ratio(tmp_path, capsys):
    from types import SimpleNamespace as R

    from vppdic.bench.naive_reference import machine_reference
    for n in (3, 5):
        write_example_folder(tmp_path / "tests" / f"f{n}", n_frames=n, shape=(60, 90))
        (tmp_path / "dic").mkdir(exist_ok=True)
        _dic_grid(tmp_path / "dic" / f"f{n}.nc", [30, 40], [30])
    results = [R(stage="dic", status="ok", frames=3, seconds=1.0),
               R(stage="dic", status="ok", frames=5, seconds=2.0),
               R(stage="dic", status="failed", frames=9, seconds=0.0),
               R(stage="strain", status="ok", frames=5, seconds=1.0)]
    ref = machine_reference(results, tmp_path, samples=2)
    assert ref["dic_frames"] == 5 and ref["frames_sampled"] == [1, 4] and ref["points"] == 2
    assert ref["dic_x_naive"] == ref["naive_s_per_frame"] * 5 / 2.0
    assert "x naive" in capsys.readouterr().out
    assert machine_reference(results, tmp_path, samples=0) is None
    assert machine_reference(results[3:], tmp_path, samples=2) is None
