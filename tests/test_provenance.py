import json

import h5py
import numpy as np
import pytest
import xarray as xr

import vppdic
from vppdic.io import atomic_path, read_provenance, sha256_file, write_dataset


def test_provenance_roundtrip(tmp_path):
    src = tmp_path / "in.bin"
    src.write_bytes(b"abc")
    ds = xr.Dataset({"load": ("t", np.arange(3.0), {"units": "N", "long_name": "load"})})
    out = write_dataset(ds, tmp_path / "out.nc", config={"dic": {"subset_px": 25}}, inputs=[src])
    prov = read_provenance(out)
    assert prov["vppdic_version"] == vppdic.__version__
    assert prov["config"] == {"dic": {"subset_px": 25}}
    # sha256 of b"abc" is a published test vector
    assert prov["input_sha256"][str(src)] == \
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    assert sha256_file(src) == prov["input_sha256"][str(src)]
    assert prov["created_utc"].endswith("+00:00")
    back = xr.open_dataset(out, engine="h5netcdf")
    np.testing.assert_array_equal(back["load"].values, [0, 1, 2])
    with h5py.File(out) as fh:  # readable without xarray
        assert json.loads(fh.attrs["config_json"])["dic"]["subset_px"] == 25


def test_atomic_write_leaves_nothing_when_writer_raises(tmp_path):
    target = tmp_path / "result.nc"
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_bytes(b"half a file")
            raise RuntimeError("crash mid-write")
    assert list(tmp_path.iterdir()) == []


def test_atomic_write_keeps_old_file_on_failure(tmp_path):
    target = tmp_path / "result.txt"
    target.write_text("good")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("bad")
            raise RuntimeError
    assert target.read_text() == "good"
    assert [p.name for p in tmp_path.iterdir()] == ["result.txt"]


def test_atomic_write_flushes_the_file_before_the_rename_and_the_folder_after(tmp_path, monkeypatch):
    """The data reach the disk before the final name points at them, and the rename itself
    is flushed: a power cut leaves the old file or the whole new one."""
    import os
    import vppdic.io.provenance as prov

    events = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd):
        st = os.fstat(fd)
        events.append(("fsync", "dir" if os.path.stat.S_ISDIR(st.st_mode) else st.st_size))
        real_fsync(fd)

    def replace(src, dst):
        events.append(("replace", os.path.basename(dst)))
        real_replace(src, dst)

    monkeypatch.setattr(prov.os, "fsync", fsync)
    monkeypatch.setattr(prov.os, "replace", replace)
    target = tmp_path / "result.txt"
    with atomic_path(target) as tmp:
        tmp.write_bytes(b"x" * 1234)
    assert events == [("fsync", 1234), ("replace", "result.txt"), ("fsync", "dir")]
    assert target.read_bytes() == b"x" * 1234


def test_write_dataset_requires_units(tmp_path):
    ds = xr.Dataset({"u": ("x", np.zeros(2))})
    with pytest.raises(ValueError, match="without a 'units' attr: \\['u'\\]"):
        write_dataset(ds, tmp_path / "x.nc", config={})
    assert not (tmp_path / "x.nc").exists()


def test_atomic_write_gives_ordinary_permissions(tmp_path):
    import os
    target = tmp_path / "r.txt"
    with atomic_path(target) as tmp:
        tmp.write_text("x")
    umask = os.umask(0)
    os.umask(umask)
    assert (target.stat().st_mode & 0o777) == (0o666 & ~umask)
