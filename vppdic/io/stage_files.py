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

import json
import os
from pathlib import Path
from typing import NamedTuple


class Kind(NamedTuple):
    """How a stage's result file is recognised and where it comes from."""
    made_by: str                      #: command (or Snakemake target) that writes it
    attrs: tuple[str, ...] = ()       #: root attributes it always has
    variables: tuple[str, ...] = ()   #: variables it always has

    def missing(self, attrs, variables) -> list[str]:
        """What of this kind's marks a file's root ``attrs`` and ``variables`` lack."""
        return ([f"attribute {a!r}" for a in self.attrs if a not in attrs]
                + [f"variable {v!r}" for v in self.variables if v not in variables])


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
    "compare": Kind("vppdic compare DIC.nc INGEST.nc OUT.nc (results/compare/<test>.nc)",
                    variables=("du_px", "davis_u_px")),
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
    missing = spec.missing(ds.attrs, ds.variables)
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


#: the report's HDF5 file (not a per-test netCDF file, so not in :data:`KINDS`)
REPORT = Kind("vppdic report TESTS... --out OUT.h5 (results/report/table_vi.h5)",
              attrs=("tests_used_json",), variables=("table_vi",))


def is_result_file(path: str | os.PathLike, kind: str | Kind) -> bool:
    """Whether ``path`` is an HDF5 file with what every ``kind`` result has (root attributes
    and variables of :data:`KINDS`, or :data:`REPORT`). Reads the root only."""
    import h5py

    spec = KINDS[kind] if isinstance(kind, str) else kind
    try:
        with h5py.File(path, "r") as f:
            return not spec.missing(f.attrs, f)
    except (OSError, ValueError):
        return False


def recorded_test_folders(paths, depth: int = 4) -> list[Path]:
    """The raw test folders the result files ``paths`` were made from.

    An ingest result names its folder (root attribute ``test_folder``); any other result names
    its own input files (``input_sha256_json``), which are followed back, ``depth`` files at
    most, to the ingest file. Files and folders that are missing or unreadable are skipped
    (a stage's own opening of its inputs reports them)."""
    import h5py

    found: list[Path] = []
    seen: set[str] = set()
    todo = [(str(p), 0) for p in paths if p is not None and str(p) != ""]
    while todo:
        name, level = todo.pop()
        if name in seen or level > depth:
            continue
        seen.add(name)
        try:
            with h5py.File(name, "r") as f:
                folder = f.attrs.get("test_folder")
                sources = f.attrs.get("input_sha256_json")
        except (OSError, ValueError):
            continue
        if folder is not None:
            folder = folder.decode() if isinstance(folder, bytes) else str(folder)
            if folder and Path(folder).is_dir():
                found.append(Path(folder).resolve())
            continue
        try:
            names = list(json.loads(sources)) if sources is not None else []
        except (TypeError, ValueError):
            names = []
        todo += [(n, level + 1) for n in names if n.endswith((".nc", ".h5"))]
    return found


def _raw_guard(p: Path, target: Path, folders) -> None:
    """Refuse ``target`` inside one of the raw test ``folders`` or, in the layout
    ``raw/<campaign>/<test>``, inside that ``raw`` folder (a ``raw`` folder higher up, e.g.
    a project living under ``/data/raw/``, is not taken for it)."""
    for folder in folders:
        folder = Path(folder).resolve()
        root = folder.parent.parent  # raw/<campaign>/<test>: the raw data folder itself
        for g in [folder] + ([root] if root.name == "raw" else []):
            if target.is_relative_to(g):
                what = "the raw test folder" if g == folder else "the raw data folder"
                raise ValueError(f"{p}: lies inside {what} {g}; nothing under raw data is "
                                 f"written: give an output outside it (e.g. "
                                 f"results/<stage>/<test>.nc)")


def _writable_parent(p: Path) -> None:
    """Refuse ``p`` when the folder it goes in cannot be made or written: its nearest
    existing ancestor is a file, or a folder this user may not write."""
    up = p.parent
    while not up.exists() and up != up.parent:
        up = up.parent
    if not up.is_dir():
        raise ValueError(f"{p}: cannot be written: {up} is a file, not a folder")
    if not os.access(up, os.W_OK | os.X_OK):
        raise ValueError(f"{p}: cannot be written: no write permission in {up}")


def check_output_path(out: str | os.PathLike, inputs=(), raw_folder=None,
                      kind: str | Kind | None = None) -> Path:
    """Refuse, before any work, an output path a stage must not write (``ValueError``).

    Refused: an existing folder (the result is a file); any of the stage's own ``inputs``
    (they would be replaced by the result); a path whose folder cannot be made or written;
    a path inside a raw test folder or, in the
    layout ``raw/<campaign>/<test>``, inside that ``raw`` folder - the folder ``raw_folder``
    of an ingestion, and the folders the ``inputs`` were made from
    (:func:`recorded_test_folders`), so that nothing under raw data is ever written; and,
    when ``kind`` is given, an existing file that is not an earlier result of that kind (a
    mistyped path must not replace a load log, a frame or any other file). Returns ``out``
    as a Path.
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
    folders = ([raw_folder] if raw_folder is not None else []) + recorded_test_folders(inputs)
    _raw_guard(p, target, folders)
    _writable_parent(p)
    if kind is not None and p.exists() and not is_result_file(p, kind):
        name = kind if isinstance(kind, str) else "report"
        raise ValueError(f"{p}: exists and is not an earlier {name} result file; it is not "
                         f"replaced: remove it yourself or give another output path")
    return p


def check_output_folder(folder: str | os.PathLike, inputs=()) -> Path:
    """Refuse, before any work, a figures folder that is an existing file or lies inside the
    raw data the ``inputs`` were made from (as :func:`check_output_path`)."""
    p = Path(folder)
    if p.exists() and not p.is_dir():
        raise ValueError(f"{p}: exists and is not a folder; expected the folder for the "
                         f"figures")
    _raw_guard(p, p.resolve(), recorded_test_folders(inputs))
    _writable_parent(p / "figure.png")
    return p
