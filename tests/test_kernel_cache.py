"""The kernel cache follows the source: a changed source drops the cached kernels."""
from renderer import kernel_cache


def test_a_changed_digest_drops_cached_kernels(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    folder = tmp_path / "x" / kernel_cache.PACKAGE.name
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
