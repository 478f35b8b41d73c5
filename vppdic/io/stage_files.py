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
        raise ValueError(f"{p}: not {_article(kind)} {kind} result file (no "
                         f"{', '.join(missing)}); give the file made by {spec.made_by}")
    return ds


def load_stage_file(path: str | os.PathLike, kind: str):
    """:func:`open_stage_file`, read into memory and the file closed."""
    with open_stage_file(path, kind) as ds:
        return ds.load()


def _article(word: str) -> str:
    return "an" if word[:1] in "aeiou" else "a"


def check_output_path(out: str | os.PathLike, inputs=(), raw_folder=None) -> Path:
    """Refuse, before any work, an output path a stage must not write (``ValueError``).

    Refused: an existing folder (the result is a file), any of the stage's own ``inputs``
    (they would be replaced by the result), and for ingestion a path inside the raw test
    folder ``raw_folder`` or, in the layout ``raw/<campaign>/<test>``, inside that ``raw``
    folder (nothing under ``raw/`` is ever written; a ``raw`` folder higher up, e.g. the
    project living under ``/data/raw/``, is not taken for it). Returns ``out`` as a Path.
    """
    p = Path(out)
    if p.is_dir():
        raise ValueError(f"{p}: is a folder; expected the path of the output file (e.g. "
                         f"{p / '<test>.nc'})")
    target = p.resolve()
    for src in inputs:
        if src is not None and str(src) != "" and Path(src).resolve() == target:
            raise ValueError(f"{p}: is also an input of this stage; give another output path "
                             f"(the input would be replaced by the result)")
    if raw_folder is not None:
        folder = Path(raw_folder).resolve()
        root = folder.parent.parent  # raw/<campaign>/<test>: the raw data folder itself
        guarded = [folder] + ([root] if root.name == "raw" else [])
        for g in guarded:
            if target.is_relative_to(g):
                what = "the raw test folder" if g == folder else "the raw data folder"
                raise ValueError(f"{p}: lies inside {what} {g}; nothing under raw data is "
                                 f"written: give an output outside it (e.g. "
                                 f"results/ingest/<test>.nc)")
    return p
