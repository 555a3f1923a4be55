"""Keeping Numba's on-disk kernel cache in step with the source.

Numba keys a cached function on its own file's time stamp only: a kernel in
``raster/scanline.py`` that inlines ``shading.light_terms`` keeps its old compiled body
after ``shading.py`` changes (an upgrade, an edit), and renders with stale code. So the
package records a digest of all its sources beside the cache, and when the digest no
longer matches, it drops the package's cached kernels once; they compile again on first
use. The check costs a couple of milliseconds per process.
"""
import hashlib
import os
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
MARKER = "scanline-source.digest"


def source_digest():
    digest = hashlib.sha256()
    for path in sorted(PACKAGE.rglob("*.py")):
        digest.update(str(path.relative_to(PACKAGE)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def _cache_dirs():
    """The folders where Numba keeps this package's cached kernels, and the marker's."""
    user = os.environ.get("NUMBA_CACHE_DIR")
    if user:
        root = Path(user)
        tail = PACKAGE.name
        dirs = [p for p in root.rglob("*") if p.is_dir() and tail in p.parts] if root.exists() \
            else []
        return dirs, root / MARKER
    return list(PACKAGE.rglob("__pycache__")), PACKAGE / "__pycache__" / MARKER


def check():
    """Drop cached kernels compiled from other sources than the present ones."""
    try:
        digest = source_digest()
        dirs, marker = _cache_dirs()
        if marker.exists() and marker.read_text() == digest:
            return
        for folder in dirs:
            for pattern in ("*.nbi", "*.nbc"):
                for stale in folder.glob(pattern):
                    stale.unlink(missing_ok=True)
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.write_text(digest)
    except OSError:
        pass  # a read-only install: Numba then compiles in memory, nothing is stale
