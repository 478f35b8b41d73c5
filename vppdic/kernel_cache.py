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
they import directly - and compares the digest with the stamp left next to the cache. If they
differ, every cached kernel of the package is removed, so numba compiles afresh and caches the
new code; the new stamp is written. The comparison costs about 2 ms; a fresh checkout
only writes the stamp.
"""
from __future__ import annotations

import hashlib
import os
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
    """sha256 over the names and contents of ``sources`` (a missing file counts as such) and
    the ``NUMBA_CACHE_DIR`` in use."""
    h = hashlib.sha256(os.environ.get("NUMBA_CACHE_DIR", "").encode() + b"\0")
    for rel in sources:
        h.update(rel.encode() + b"\0")
        try:
            h.update((Path(root) / rel).read_bytes())
        except OSError:
            h.update(b"<missing>")
        h.update(b"\0")
    return h.hexdigest()


def cached_files(root: Path = PACKAGE, sources=KERNEL_SOURCES) -> list[Path]:
    """numba's cache files for the modules under ``root``: ``**/__pycache__/*.nbi, *.nbc``,
    or with ``NUMBA_CACHE_DIR`` set the folder numba names after each source folder
    there (``<folder name>_<sha1 of its absolute path>``)."""
    base = os.environ.get("NUMBA_CACHE_DIR")
    if not base:
        return sorted(Path(root).rglob("__pycache__/*.nb[ic]"))
    folders = {os.path.dirname(os.path.abspath(Path(root) / rel)) for rel in sources}
    found = []
    for folder in sorted(folders):
        sub = f"{os.path.basename(folder)}_{hashlib.sha1(folder.encode()).hexdigest()}"
        found += sorted((Path(base) / sub).glob("*.nb[ic]"))
    return found


def _stamp_is(stamp: Path, digest: str) -> bool:
    try:
        return stamp.read_text().strip() == digest
    except OSError:
        return False


def check(root: Path = PACKAGE, sources=KERNEL_SOURCES) -> int:
    """Remove the cached kernels of ``root`` (:func:`cached_files`) if ``sources`` changed
    since the stamp in ``root/__pycache__`` was written, then write the stamp. Returns the
    number of cache files removed: 0 when the stamp matches, or when the folder cannot be
    written (a read-only install, where numba keeps its cache elsewhere)."""
    root = Path(root)
    cache = root / "__pycache__"
    stamp = cache / STAMP
    digest = sources_digest(root, sources)
    if _stamp_is(stamp, digest):
        return 0
    try:
        cache.mkdir(exist_ok=True)
        lock = open(cache / "kernel-sources.lock", "a")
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
        tmp = stamp.with_name(f"{STAMP}.{os.getpid()}.tmp")
        try:
            tmp.write_text(digest + "\n")
            os.replace(tmp, stamp)
        except OSError:
            pass
    return removed
