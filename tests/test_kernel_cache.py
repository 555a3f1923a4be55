"""The kernel cache follows the source: a changed source drops the cached kernels."""
from renderer import kernel_cache


def test_a_changed_digest_drops_cached_kernels(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    # Where Numba keeps renderer/raster's kernels under NUMBA_CACHE_DIR.
    folder = tmp_path / kernel_cache._numba_subpath(kernel_cache.PACKAGE / "raster")
    folder.mkdir(parents=True)
    stale = folder / "scanline.kernel-10.py311.nbi"
    stale.write_text("old")
    (tmp_path / kernel_cache.MARKER).write_text("another source")
    kernel_cache.check()
    assert not stale.exists()
    assert (tmp_path / kernel_cache.MARKER).read_text() == kernel_cache.source_digest()
    # With the digest current, a cached kernel stays.
    kept = folder / "scanline.kernel-10.py311.nbc"
    kept.write_text("current")
    kernel_cache.check()
    assert kept.exists()


def _names(paths):
    return {str(p.relative_to(kernel_cache.PACKAGE)) for p in paths}


def test_the_digest_covers_exactly_the_kernel_sources():
    names = _names(kernel_cache.kernel_sources())
    # Every module that compiles kernels, and what they fold in (tolerances' constants).
    compiled = {str(p.relative_to(kernel_cache.PACKAGE))
                for p in kernel_cache.PACKAGE.rglob("*.py")
                if b"from numba" in p.read_bytes() or b"import numba" in p.read_bytes()}
    # A diagnostic's own kernels (the ray-cast shadow) are covered by Numba's time stamp
    # of their file and by the digest of the core they call, and are no root of it.
    core = {n for n in compiled if not n.startswith("diagnostics/")}
    assert core and core <= names
    assert "diagnostics/accuracy/shadowing.py" in compiled
    assert {"tolerances.py", "shading.py", "raster/scanline.py", "textures.py"} <= names
    # Neither the diagnostics nor the scene loader: editing them keeps every kernel.
    assert not any(n.startswith(("diagnostics/", "scene")) for n in names), names


def test_relative_imports_are_followed(tmp_path, monkeypatch):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "kern.py").write_text("from numba import njit\nfrom .sub import (helper,\n  other)\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "helper.py").write_text("from .. import consts\n")
    (pkg / "consts.py").write_text("X = 1\n")
    (pkg / "loader.py").write_text("import yaml\nfrom . import consts\n")
    monkeypatch.setattr(kernel_cache, "PACKAGE", pkg)
    assert _names(kernel_cache.kernel_sources()) == {
        "kern.py", "sub/__init__.py", "sub/helper.py", "consts.py"}


def test_the_cache_folders_are_numbas_own():
    """kernel_cache names Numba's cache folders without importing Numba: the same names."""
    from numba.core.caching import _CacheLocator

    for folder in (kernel_cache.PACKAGE, kernel_cache.PACKAGE / "raster"):
        assert kernel_cache._numba_subpath(folder) == \
            _CacheLocator.get_suitable_cache_subpath(str(folder / "any.py"))


def test_unchanged_sources_are_not_read_again(tmp_path, monkeypatch):
    """The stamp (sizes and times of the sources) stands for the digest while it holds;
    a source touched since makes check() read and hash the sources again."""
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    kernel_cache.check()
    assert (tmp_path / kernel_cache.STAMP).exists()
    calls = []
    real = kernel_cache.source_digest
    monkeypatch.setattr(kernel_cache, "source_digest", lambda: calls.append(1) or real())
    kernel_cache.check()
    assert calls == []
    monkeypatch.setattr(kernel_cache, "source_stamp", lambda: "touched since")
    kernel_cache.check()
    assert calls == [1]
    assert (tmp_path / kernel_cache.MARKER).read_text() == real()
