"""Pressure log reader, frame timing and synchronisation to the load log."""
import numpy as np
import pytest

from vppdic.io import read_pressure_log
from vppdic.io.sync import (SyncError, frame_times_from_rate, frame_times_from_stamps,
                            interpolate_at_frames)


def write(tmp_path, text, name="pressure.csv"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def test_kpa_log(tmp_path):
    df = read_pressure_log(write(tmp_path, "Time (s),Vacuum (kPa)\n0,91.0\n1,90.5\n2,91.2\n"))
    np.testing.assert_array_equal(df["time_s"], [0, 1, 2])
    np.testing.assert_array_equal(df["pressure_kPa"], [91.0, 90.5, 91.2])


def test_other_pressure_unit_converted(tmp_path):
    df = read_pressure_log(write(tmp_path, "Time (min),Vacuum (mbar)\n0,910\n1,905\n"))
    np.testing.assert_array_equal(df["time_s"], [0, 60])
    np.testing.assert_allclose(df["pressure_kPa"], [91.0, 90.5], rtol=1e-15)


def test_volts_with_calibration(tmp_path):
    path = write(tmp_path, "Time (s),Signal (V)\n0,4.55\n1,4.0\n")
    df = read_pressure_log(path, quantity="volts", slope_kPa_per_V=20.0, offset_kPa=-1.0)
    np.testing.assert_allclose(df["pressure_kPa"], [20 * 4.55 - 1, 79.0], rtol=1e-15)
    with pytest.raises(ValueError, match=r"quantity='volts' needs slope_kPa_per_V"):
        read_pressure_log(path, quantity="volts")


def test_pressure_errors(tmp_path):
    path = write(tmp_path, "Time (s),Vacuum (kPa)\n0,91\n1,191\n")
    with pytest.raises(ValueError) as info:
        read_pressure_log(path)
    assert str(info.value) == (f"{path}: line 3: column 'Vacuum': vacuum 191 kPa; expected a gauge "
                               "vacuum between 0 and 101.325 kPa (check the unit or the calibration)")
    path = write(tmp_path, "Time (s),Signal (V)\n0,1\n", name="v.csv")
    with pytest.raises(ValueError) as info:
        read_pressure_log(path)
    assert str(info.value) == (f"{path}: line 1: no pressure column; found 'Time' (s), 'Signal' (V); "
                               "expected a column with a unit among atm, bar, kpa, mbar, mmhg, mpa, "
                               "pa, psi, torr")
    path = write(tmp_path, "Time (s),Vacuum (kPa)\n1,91\n0,91\n", name="t.csv")
    with pytest.raises(ValueError, match="line 3: time goes backwards from 1 s"):
        read_pressure_log(path)
    path = write(tmp_path, "Time (s),Vacuum (kPa)\n", name="e.csv")
    with pytest.raises(ValueError, match="no data rows after the header .line 1.; the pressure log is empty"):
        read_pressure_log(path)


def test_frame_times():
    np.testing.assert_allclose(frame_times_from_rate(4, 2.0, 10.0), [10, 10.5, 11, 11.5])
    np.testing.assert_allclose(frame_times_from_stamps(np.array([5.0, 6.5, 9.0]), 1.0), [1, 2.5, 5])
    np.testing.assert_allclose(frame_times_from_stamps(np.array([5.0, 6.5])), [5, 6.5])


def test_interpolation_is_exact_on_linear_logs():
    t = np.linspace(0, 10, 11)
    ft = np.array([0.0, 0.25, 3.3, 9.99, 10.0])
    np.testing.assert_allclose(interpolate_at_frames(t, 3 * t + 1, ft), 3 * ft + 1, rtol=1e-14)


def test_log_must_cover_frames():
    t = np.linspace(0, 10, 11)
    with pytest.raises(SyncError) as info:
        interpolate_at_frames(t, t, np.arange(13.0), source="load.csv")
    assert str(info.value) == ("load.csv covers 0..10 s but frames 11, 12 (2 of 13) lie at 11 s "
                               "and beyond, the frames span 0..12 s; expected the log to cover every "
                               "frame (check camera.first_frame_time_s / frame_rate_Hz or the "
                               "timestamps, or whether the log was cut short)")
    with pytest.raises(SyncError, match="frames 0 "):
        interpolate_at_frames(t + 1, t, np.arange(5.0))


def test_video_gauge_reader(tmp_path):
    from vppdic.io import read_video_gauge

    spec = {"file": "vg.csv", "time_column": "Time (min)", "strain_unit": "ustrain",
            "lines": [{"name": "top", "column": "Top strain", "y_mm": 15.0, "x_from_mm": -40.0,
                       "x_to_mm": 40.0}]}
    path = write(tmp_path, "Time (min),Top strain,Other\n0,0,1\n1,-500,2\n2,,3\n", name="vg.csv")
    df = read_video_gauge(path, spec)
    np.testing.assert_array_equal(df["time_s"], [0, 60])
    np.testing.assert_allclose(df["top"], [0, -5e-4], rtol=1e-15)
    assert df.attrs["dropped_rows"] == 1
    spec["lines"][0]["column"] = "Bottom strain"
    with pytest.raises(ValueError) as info:
        read_video_gauge(path, spec)
    assert str(info.value) == (f"{path}: line 1: no column 'Bottom strain' (manifest "
                               "video_gauge.lines.0.column); the header has: 'Time', 'Top strain', 'Other'")


def test_a_video_gauge_header_unit_must_agree_with_the_manifest(tmp_path, caplog):
    from vppdic.io import read_video_gauge

    spec = {"file": "vg.csv", "time_column": "Time (s)", "strain_unit": "1",
            "lines": [{"name": "top", "column": "Top strain", "y_mm": 15.0, "x_from_mm": -40.0,
                       "x_to_mm": 40.0}]}
    path = write(tmp_path, "Time (s),Top strain (%)\n0,0\n1,-0.5\n2,\n3,-1.5\n", name="vg.csv")
    with pytest.raises(ValueError) as info:
        read_video_gauge(path, spec)
    assert str(info.value) == (f"{path}: line 1: column 'Top strain': the header gives the unit "
                               f"'%' but the manifest's video_gauge.strain_unit is '1' "
                               f"(video_gauge.lines.0.column); expected them to agree (set "
                               f"strain_unit: '%' if the header is right)")
    spec["strain_unit"] = "%"
    with caplog.at_level("WARNING"):
        df = read_video_gauge(path, spec)
    np.testing.assert_allclose(df["top"], [0, -5e-3, -1.5e-2], rtol=1e-15)
    assert df.attrs["dropped_lines"] == [4]
    assert "dropped 1 row(s) with an empty/NaN value (lines 4)" in caplog.text
    path = write(tmp_path, "Time (s),Top strain (mV)\n0,0\n1,2\n", name="vg2.csv")
    with pytest.raises(ValueError, match=r"column 'Top strain': unknown strain unit 'mV'"):
        read_video_gauge(path, spec)
    path = write(tmp_path, "Time (s),Top strain (\u00b5\u03b5)\n0,0\n1,-500\n", name="vg3.csv")
    np.testing.assert_allclose(read_video_gauge(path, dict(spec, strain_unit="ustrain"))["top"],
                               [0, -5e-4], rtol=1e-15)
