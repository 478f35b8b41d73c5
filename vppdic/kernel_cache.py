"""numba's on-disk kernel cache, kept consistent with the sources it was compiled from.

numba checks a cached function against the modification time and size of the one file that
defines it, and nothing else. A kernel compiles in the jitted functions it calls from other
modules (the IC-GN kernel in ``dic/icgn.py`` contains the interpolation of ``dic/interp.py``)
and freezes the module-level constants it reads (status codes, law parameters). After an edit
or a ``git pull`` that changes only such a module, numba would load the old machine code of
the kernels that use it: the old arithmetic, silently. A wheel install rewrites every file,
so this is the problem of source checkouts and editable installs.

:func:`check`, run when :mod:`vppdic` is imported (before any kernel is loaded), hashes the
contents of :data:`KERNEL_SOURCES` - every module with cached kernels and every package module
they import directly - and compares the digest with the stamp left next to the cache (one
stamp per cache: beside the sources, or in ``NUMBA_CACHE_DIR`` when that is set). If they
differ, every cached kernel of the package is removed, so numba compiles afresh and caches the
new code; the new stamp is written. The comparison costs about 2 ms; a fresh checkout
only writes the stamp.
"""
from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

try:  # serialises concurrent imports (workflow jobs starting together); POSIX only
    import fcntl
except ImportError:  # pragma: no cover - Windows: removal and stamp are idempotent anyway
    fcntl = None

PACKAGE = Path(os.path.abspath(os.path.dirname(__file__)))  # as numba names the folder
#: modules with cached numba kernels, then the package modules they import directly
#: (paths relative to the package; a test keeps this list equal to what the sources say)
KERNEL_SOURCES = (
    "bench/dic.py", "dic/checks.py", "dic/icgn.py", "dic/interp.py", "dic/quality.py",
    "dic/warmstart.py", "models/fe_return.py", "models/fibre.py", "models/jcp_update.py",
    "synth/render.py", "testing/dic_images.py",
    "dic/__init__.py", "dic/guess.py", "mechanics/fourpoint.py", "models/jcp_law.py",
    "status.py", "testing/__init__.py",
)
STAMP = "kernel-sources.sha256"


def sources_digest(root: Path = PACKAGE, sources=KERNEL_SOURCES) -> str:
    """sha256 over the names and contents of ``sources`` (a missing file counts as such)."""
    h = hashlib.sha256()
    for rel in sources:
        h.update(rel.encode() + b"\0")
        try:
            h.update((Path(root) / rel).read_bytes())
        except OSError:
            h.update(b"<missing>")
        h.update(b"\0")
    return h.hexdigest()


def _numba_folder(base: str, folder: str) -> Path:
    """The folder numba caches a source folder's kernels in under ``NUMBA_CACHE_DIR=base``:
    ``<folder name>_<sha1 of its absolute path>``."""
    return Path(base) / f"{os.path.basename(folder)}_{hashlib.sha1(folder.encode()).hexdigest()}"


def cached_files(root: Path = PACKAGE, sources=KERNEL_SOURCES) -> list[Path]:
    """numba's cache files for the modules under ``root``: ``**/__pycache__/*.nbi, *.nbc``,
    or with ``NUMBA_CACHE_DIR`` set the folder numba names after each source folder there
    (:func:`_numba_folder`)."""
    base = os.environ.get("NUMBA_CACHE_DIR")
    if not base:
        return sorted(Path(root).rglob("__pycache__/*.nb[ic]"))
    folders = {os.path.dirname(os.path.abspath(Path(root) / rel)) for rel in sources}
    found = []
    for folder in sorted(folders):
        found += sorted(_numba_folder(base, folder).glob("*.nb[ic]"))
    return found


def stamp_path(root: Path = PACKAGE) -> Path:
    """Where the digest of the sources behind a cache is kept: beside the cache it describes,
    in ``root/__pycache__/`` or, with ``NUMBA_CACHE_DIR`` set, in the folder numba uses there
    for ``root`` itself. One stamp per cache, so that a process run with ``NUMBA_CACHE_DIR``
    (a test, a benchmark) neither trusts nor empties the cache beside the sources, and the
    other way round."""
    base = os.environ.get("NUMBA_CACHE_DIR")
    if not base:
        return Path(root) / "__pycache__" / STAMP
    return _numba_folder(base, os.path.abspath(root)) / STAMP


def _stamp_is(stamp: Path, digest: str) -> bool:
    try:
        return stamp.read_text().strip() == digest
    except OSError:
        return False


def check(root: Path = PACKAGE, sources=KERNEL_SOURCES) -> int:
    """Remove the cached kernels of ``root`` (:func:`cached_files`) if ``sources`` changed
    since the stamp of that cache (:func:`stamp_path`) was written, then write the stamp.
    Returns the number of cache files removed: 0 when the stamp matches, or when the folder
    cannot be written (a read-only install, where numba keeps its cache elsewhere)."""
    root = Path(root)
    stamp = stamp_path(root)
    digest = sources_digest(root, sources)
    if _stamp_is(stamp, digest):
        return 0
    try:
        stamp.parent.mkdir(parents=True, exist_ok=True)
        lock = open(stamp.parent / "kernel-sources.lock", "a")
    except OSError:
        return 0
    removed = 0
    with lock:
        if fcntl is not None:
            fcntl.flock(lock, fcntl.LOCK_EX)
        if _stamp_is(stamp, digest):  # another process has just done it
            return 0
        for path in cached_files(root, sources):
            try:
                path.unlink()
                removed += 1
            except FileNotFoundError:
                pass
        tmp = stamp.with_name(f"{stamp.name}.{os.getpid()}.tmp")
        try:
            tmp.write_text(digest + "\n")
            os.replace(tmp, stamp)
        except OSError:
            pass
    return removed


def module_names(sources=KERNEL_SOURCES) -> list[str]:
    """The import names of ``sources`` (``dic/icgn.py`` -> ``vppdic.dic.icgn``,
    ``dic/__init__.py`` -> ``vppdic.dic``)."""
    names = []
    for rel in sources:
        parts = rel[:-3].split("/")
        if parts[-1] == "__init__":
            parts = parts[:-1]
        names.append(".".join([__package__ or "vppdic", *parts]))
    return names


def compile_counts(sources=KERNEL_SOURCES) -> dict[str, int]:
    """How many kernels this process has loaded from numba's cache (``kernels_loaded``) and
    how many it compiled (``kernels_compiled``), counted per function and signature over the
    jitted functions of the already imported modules of ``sources`` (nothing is imported).
    A timing whose ``kernels_compiled`` is above 0 includes compile time."""
    from numba.core.dispatcher import Dispatcher

    seen, loaded, compiled = set(), 0, 0
    for name in module_names(sources):
        module = sys.modules.get(name)
        for obj in vars(module).values() if module is not None else ():
            if isinstance(obj, Dispatcher) and id(obj) not in seen:
                seen.add(id(obj))
                loaded += sum(obj.stats.cache_hits.values())
                compiled += sum(obj.stats.cache_misses.values())
    return {"kernels_loaded": loaded, "kernels_compiled": compiled}
