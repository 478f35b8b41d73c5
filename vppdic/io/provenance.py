"""Provenance stamped into the root attributes of every result file, and atomic writing.

Root attributes (all strings, so h5py alone reads them):
``vppdic_version``, ``git_commit`` (or "unknown"), ``config_json``, ``input_sha256_json``
(a JSON object path -> sha256), ``created_utc`` (ISO 8601), ``python_version``.
"""
from __future__ import annotations

import contextlib
import datetime as _dt
import hashlib
import json
import os
import platform
import subprocess
import tempfile
from pathlib import Path
from typing import Any, Iterable, Iterator, Mapping

import vppdic

_CHUNK = 1 << 22


def sha256_file(path: str | os.PathLike) -> str:
    """Hex sha256 of a file, read in 4 MiB chunks."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        while chunk := fh.read(_CHUNK):
            digest.update(chunk)
    return digest.hexdigest()


def git_commit(start: str | os.PathLike | None = None) -> str:
    """Commit of the source tree vppdic runs from (or of ``start``), else "unknown"."""
    where = Path(start) if start else Path(vppdic.__file__).resolve().parent
    try:
        out = subprocess.run(["git", "-C", str(where), "rev-parse", "HEAD"],
                             capture_output=True, text=True, timeout=5, check=True)
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def provenance_attrs(config: Mapping[str, Any] | None,
                     inputs: Iterable[str | os.PathLike] | Mapping[str, str] = ()) -> dict[str, str]:
    """Root attributes for a result file.

    ``inputs`` is either paths (hashed here) or an already computed mapping path -> sha256
    (e.g. image hashes recorded at ingestion, so that they are not hashed twice).
    """
    if isinstance(inputs, Mapping):
        hashes = {str(k): str(v) for k, v in inputs.items()}
    else:
        hashes = {str(p): sha256_file(p) for p in inputs}
    return {
        "vppdic_version": vppdic.__version__,
        "git_commit": git_commit(),
        "config_json": json.dumps(config or {}, sort_keys=True, default=str),
        "input_sha256_json": json.dumps(hashes, sort_keys=True),
        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "python_version": platform.python_version(),
    }


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` only on success.

    If the body raises, the temporary file is removed and ``path`` is left untouched, so a
    crash never leaves a half-written result that a later run would trust. The file is
    flushed to disk before the rename and the folder after it (:func:`_flush_to_disk`), so a
    power cut leaves either the old file or the complete new one under the final name.
    """
    target = Path(path)
    if target.is_dir():
        raise ValueError(f"{target}: is a folder; expected the path of the output file")
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp_path, 0o666 & ~umask)  # mkstemp makes 0600; results are ordinary files
    try:
        yield tmp_path
        _flush_to_disk(tmp_path)
        os.replace(tmp_path, target)
        _flush_to_disk(target.parent, folder=True)
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise


def _flush_to_disk(path: Path, *, folder: bool = False) -> None:
    """``fsync`` a file (its data, before the rename publishes it) or a ``folder`` (the rename
    itself). Without the first, a power cut shortly after the rename can leave the final
    name on a file of zero length on file systems that order metadata before data. Folders
    cannot be opened for it on every platform; there the rename is left to the system."""
    try:
        fd = os.open(path, os.O_RDONLY | (getattr(os, "O_DIRECTORY", 0) if folder else 0))
    except OSError:
        if folder:
            return
        raise
    try:
        os.fsync(fd)
    except OSError:
        if not folder:
            raise
    finally:
        os.close(fd)


def write_dataset(ds, path: str | os.PathLike, *, config: Mapping[str, Any] | None,
                  inputs: Iterable[str | os.PathLike] | Mapping[str, str] = ()) -> Path:
    """Write an ``xarray.Dataset`` as netCDF4 (h5netcdf engine) with provenance, atomically.

    Every data variable must carry a ``units`` attribute; a missing one raises ValueError.
    """
    missing = [name for name, var in ds.data_vars.items() if "units" not in var.attrs]
    if missing:
        raise ValueError(f"write_dataset({path}): variables without a 'units' attr: {missing}")
    ds = ds.copy()
    ds.attrs.update(provenance_attrs(config, inputs))
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf", invalid_netcdf=True)
    return Path(path)


def read_provenance(path: str | os.PathLike) -> dict[str, Any]:
    """Root provenance of a result file, with the JSON fields decoded (h5py only)."""
    import h5py

    with h5py.File(path, "r") as fh:
        attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in fh.attrs.items()}
    out = {k: (str(v) if not isinstance(v, str) else v) for k, v in attrs.items()
           if k in ("vppdic_version", "git_commit", "config_json", "input_sha256_json",
                    "created_utc", "python_version")}
    out["config"] = json.loads(out.pop("config_json", "{}"))
    out["input_sha256"] = json.loads(out.pop("input_sha256_json", "{}"))
    return out
