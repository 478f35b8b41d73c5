"""Opening the result file of an earlier stage as the input of the next one.

A stage run from the command line may be handed a path that does not exist, a file that is
not netCDF-4 at all, or the result of another stage (a DIC file where the ingest file was
meant). Each of these raises a ``ValueError`` that names the file, what was expected and the
command that makes it, instead of an h5py or ``KeyError`` traceback (the ``vppdic`` command
prints it as one line).

Each kind of file is recognised by a root attribute or variable that only that stage writes
(:data:`KINDS`); a failed ingest (root attributes only, ``ingest_status = "failed"``) is still
an ingest file.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import NamedTuple


class Kind(NamedTuple):
    """How a stage's result file is recognised and where it comes from."""
    made_by: str                      #: command (or Snakemake target) that writes it
    attrs: tuple[str, ...] = ()       #: root attributes it always has
    variables: tuple[str, ...] = ()   #: variables it always has


#: kind -> how it is recognised and which command writes it
KINDS: dict[str, Kind] = {
    "ingest": Kind("vppdic ingest TEST_DIR OUT.nc (results/ingest/<test>.nc)",
                   attrs=("ingest_status",)),
    "dic": Kind("vppdic dic INGEST.nc OUT.nc (results/dic/<test>.nc)",
                variables=("u", "v", "status")),
    "strain": Kind("vppdic strain DIC.nc OUT.nc (results/strain/<test>.nc)",
                   variables=("exx", "eyy", "exy")),
    "profiles": Kind("vppdic profiles STRAIN.nc DIC.nc INGEST.nc OUT.nc "
                     "(results/profiles/<test>.nc)",
                     variables=("moment_Nmm", "curvature_per_mm")),
    "stiffness": Kind("vppdic stiffness INGEST.nc PROFILES.nc OUT.nc "
                      "(results/stiffness/<test>.nc)",
                      variables=("status_i_ld", "status_p_ld")),
    "models": Kind("vppdic models INGEST.nc OUT.nc (results/models/<test>.nc)",
                   variables=("vppb_load_N", "jcp_load_N")),
}


def open_stage_file(path: str | os.PathLike, kind: str):
    """Open ``path`` (lazily, read-only, h5netcdf engine) as a ``kind`` result file.

    Returns the ``xarray.Dataset`` (use it in a ``with`` block). Raises ``ValueError`` naming
    the file if it is missing, unreadable as netCDF-4 / HDF5, or lacks what every file of that
    kind has (:data:`KINDS`).
    """
    import xarray as xr

    spec = KINDS[kind]
    p = Path(path)
    if not p.is_file():
        where = "is a folder" if p.is_dir() else "not found"
        raise ValueError(f"{p}: {where}; expected the {kind} result file, made by "
                         f"{spec.made_by}")
    try:
        ds = xr.open_dataset(p, engine="h5netcdf")
    except (OSError, ValueError) as exc:
        raise ValueError(f"{p}: not a readable netCDF-4 file ({exc}); expected the {kind} "
                         f"result file, made by {spec.made_by}") from exc
    missing = ([f"attribute {a!r}" for a in spec.attrs if a not in ds.attrs]
               + [f"variable {v!r}" for v in spec.variables if v not in ds.variables])
    if missing:
        ds.close()
        raise ValueError(f"{p}: not {_article(kind)} {kind} result file (no {', '.join(missing)}); give the "
                         f"file made by {spec.made_by}")
    return ds


def _article(word: str) -> str:
    return "an" if word[:1] in "aeiou" else "a"
