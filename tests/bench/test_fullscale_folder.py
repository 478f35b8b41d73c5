"""The full-scale benchmark's shortened test folders must pass ingest like a lab folder."""
import xarray as xr

from vppdic.bench.folders import subset_folder
from vppdic.stages.ingest import ingest_test
from vppdic.testing.raw_folder import write_example_folder


def test_subset_folder_is_ingested_with_its_first_frames(tmp_path):
    full = write_example_folder(tmp_path / "full", n_frames=6)
    dest = subset_folder(full, tmp_path / "tests" / "f3", 3)
    with xr.open_dataset(ingest_test(dest, tmp_path / "f3.nc")) as ds:
        assert ds.sizes["frame"] == 3
        assert ds.attrs["test_id"] == "f3"
    assert not any(item.is_symlink() for item in dest.rglob("*"))
