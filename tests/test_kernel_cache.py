"""The numba kernel cache follows the sources its kernels were compiled from."""
import ast
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from vppdic import kernel_cache

PKG = Path(kernel_cache.__file__).resolve().parent


def _module_file(name: str) -> Path | None:
    path = PKG.joinpath(*name.split(".")[1:])
    for candidate in (path.with_suffix(".py"), path / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _direct_imports(path: Path) -> set[Path]:
    """Package modules a module imports at its top level (what its kernels can freeze)."""
    found = set()
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module \
                and node.module.split(".")[0] == "vppdic":
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names if a.name.split(".")[0] == "vppdic"]
        else:
            continue
        found |= {f for f in map(_module_file, names) if f is not None}
    return found


def test_kernel_sources_are_every_cached_module_and_its_imports():
    kernels = {p for p in PKG.rglob("*.py") if "cache=True" in p.read_text()}
    assert kernels, "no module with cached kernels found"
    deps = set().union(*(_direct_imports(p) for p in kernels))
    expected = {str(p.relative_to(PKG)) for p in kernels | deps}
    assert set(kernel_cache.KERNEL_SOURCES) == expected
    assert len(kernel_cache.KERNEL_SOURCES) == len(expected)


def test_check_removes_cached_kernels_only_when_a_source_changed(tmp_path):
    (tmp_path / "a.py").write_text("x = 1\n")
    (tmp_path / "b.py").write_text("y = 2\n")
    cached = [tmp_path / "__pycache__" / "a.f-1.py311.nbi",
              tmp_path / "sub" / "__pycache__" / "c.g-3.py311.1.nbc"]

    def populate():
        for p in cached:
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(b"machine code")

    sources = ("a.py", "b.py")
    populate()
    assert kernel_cache.check(tmp_path, sources) == 2  # no stamp yet: nothing is trusted
    assert not any(p.exists() for p in cached)
    populate()
    assert kernel_cache.check(tmp_path, sources) == 0  # stamp matches: cache kept
    assert all(p.exists() for p in cached)
    (tmp_path / "b.py").write_text("y = 3\n")
    assert kernel_cache.check(tmp_path, sources) == 2  # a dependency changed
    assert not any(p.exists() for p in cached)
    populate()
    assert kernel_cache.check(tmp_path, sources) == 0
    (tmp_path / "b.py").unlink()
    assert kernel_cache.check(tmp_path, sources) == 2  # a source went missing


def test_a_run_with_numba_cache_dir_leaves_the_in_tree_cache_alone(tmp_path, monkeypatch):
    # one stamp per cache: a process with NUMBA_CACHE_DIR set (a test, a benchmark) must not
    # make the next ordinary import distrust, and empty, the cache beside the sources
    root = tmp_path / "pkg"
    root.mkdir()
    (root / "a.py").write_text("x = 1\n")
    in_tree = root / "__pycache__" / "a.f-1.py311.nbi"
    own = tmp_path / "nbcache"
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    assert kernel_cache.check(root, ("a.py",)) == 0  # first stamp, nothing cached yet
    in_tree.write_bytes(b"machine code")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(own))
    assert kernel_cache.stamp_path(root).parent.parent == own  # in numba's folder for root
    assert kernel_cache.check(root, ("a.py",)) == 0  # its own cache: empty, stamp written
    assert kernel_cache.check(root, ("a.py",)) == 0
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    assert kernel_cache.check(root, ("a.py",)) == 0 and in_tree.exists()
    (root / "a.py").write_text("x = 2\n")  # an edit still empties it
    assert kernel_cache.check(root, ("a.py",)) == 1 and not in_tree.exists()


@pytest.mark.parametrize("own_cache_dir", [False, True], ids=["in-tree", "NUMBA_CACHE_DIR"])
def test_edit_of_a_called_module_reaches_a_cached_kernel(tmp_path, monkeypatch, own_cache_dir):
    """A cached kernel in a.py calls a jitted function and reads a constant of b.py. numba
    validates a.py's cache against a.py only; with the check at import the edit of b.py
    gives the new result, with the cache beside the sources or under NUMBA_CACHE_DIR."""
    pkg = tmp_path / "kcdemo"
    pkg.mkdir()
    (pkg / "__init__.py").write_text(textwrap.dedent("""
        from pathlib import Path
        from vppdic import kernel_cache
        kernel_cache.check(Path(__file__).parent, ("a.py", "b.py"))
    """))
    (pkg / "a.py").write_text(textwrap.dedent("""
        import numba
        from kcdemo.b import K, f

        @numba.njit(cache=True)
        def g(x):
            return f(x) + K
    """))
    (pkg / "b.py").write_text(textwrap.dedent("""
        import numba
        K = 1.0

        @numba.njit(cache=True)
        def f(x):
            return 2.0 * x
    """))
    if own_cache_dir:
        monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "nbcache"))
    else:
        monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), *sys.path])}

    def run() -> float:
        out = subprocess.run([sys.executable, "-c", "import kcdemo.a as a; print(a.g(1.0))"],
                             cwd=tmp_path, env=env, capture_output=True, text=True, check=True)
        return float(out.stdout.strip())

    assert run() == 3.0
    cached = kernel_cache.cached_files(pkg, ("a.py", "b.py"))
    assert any(p.name.startswith("a.g-") and p.suffix == ".nbi" for p in cached), cached
    assert (tmp_path / "nbcache").is_dir() == own_cache_dir
    assert run() == 3.0  # from the cache
    (pkg / "b.py").write_text((pkg / "b.py").read_text().replace("K = 1.0", "K = 10.0")
                              .replace("2.0 * x", "3.0 * x"))
    assert run() == 13.0


def test_module_names_are_the_import_names_of_the_sources():
    names = kernel_cache.module_names(("dic/icgn.py", "dic/__init__.py", "status.py"))
    assert names == ["vppdic.dic.icgn", "vppdic.dic", "vppdic.status"]
    for name in kernel_cache.module_names():
        assert _module_file(name) is not None, name


def test_compile_counts_see_each_kernel_this_process_loads_or_compiles():
    import numpy as np

    from vppdic.models import fe_return

    def total():
        c = kernel_cache.compile_counts()
        assert set(c) == {"kernels_loaded", "kernels_compiled"}
        return c["kernels_loaded"] + c["kernels_compiled"]

    before = total()
    x = np.ones(3, np.float32)  # a signature the solver never uses: new to this process
    assert np.allclose(fe_return.q_values(x, x, x, 1.0, 2.0), np.sqrt(1.5 * (0.25 + 1 / 9)))
    after = total()
    assert after >= before + 1
    fe_return.q_values(x, x, x, 1.0, 2.0)  # the same signature again: nothing new
    assert total() == after


def test_fullscale_line_says_when_a_timing_includes_compiling():
    from vppdic.bench import fullscale

    extra = {"load_avg_1min_before": 1.0, "load_avg_1min_after": 1.2}
    warm = fullscale.Result("dic", 10, "ok", 5.0, 600.0, "",
                            extra={**extra, "kernels_loaded": 40, "kernels_compiled": 0})
    cold = fullscale.Result("dic", 10, "ok", 65.0, 800.0, "",
                            extra={**extra, "kernels_loaded": 0, "kernels_compiled": 40})
    assert "compile" not in fullscale._fmt(warm)
    assert "compile included (40 kernels)" in fullscale._fmt(cold)


def test_fullscale_fit_leaves_out_a_run_that_compiled():
    from vppdic.bench import fullscale

    def run(frames, seconds, compiled):
        return fullscale.Result("dic", frames, "ok", seconds, 600.0, "",
                                extra={"kernels_compiled": compiled})

    fits = fullscale.summarise([run(3, 133.3, 47), run(540, 441.3, 0)], [3, 540])["fits"]
    assert fits["dic"]["a_s"] == 0.0 and fits["dic"]["t_540_s"] == 441.3
    assert abs(fits["dic"]["b_s_per_frame"] - 441.3 / 540) < 1e-12
    both_cold = fullscale.summarise([run(3, 133.3, 47), run(540, 541.3, 47)], [3, 540])["fits"]
    # nothing cached to prefer: both runs used, the compile shows as the fixed cost
    assert abs(both_cold["dic"]["b_s_per_frame"] - (541.3 - 133.3) / 537) < 1e-9
    assert both_cold["dic"]["a_s"] > 130.0
