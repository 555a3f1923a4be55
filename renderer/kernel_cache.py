"""Keeping Numba's on-disk kernel cache in step with the source.

Numba keys a cached function on its own file's time stamp only: a kernel in
``raster/scanline.py`` that inlines ``shading.light_terms`` keeps its old compiled body
after ``shading.py`` changes (an upgrade, an edit), and renders with stale code. So the
package records a digest of the sources its kernels are compiled from beside the cache,
and when the digest no longer matches, it drops the package's cached kernels once; they
compile again on first use. The check costs a couple of milliseconds per process.

The digest covers exactly those sources (:func:`kernel_sources`): every module of the
package that imports Numba, and every module of the package those import, followed
transitively (a constant of ``tolerances.py`` folded into a kernel is part of it). The
scene loader, the diagnostics, the command line and the benchmarks are not, so editing a
stability case or a message throws no compiled kernel away.
"""
import hashlib
import os
import re
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
MARKER = "scanline-source.digest"


def _module_path(name):
    """The file of package module ``name`` ("raster.scanline"), or None."""
    base = PACKAGE.joinpath(*name.split("."))
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return path
    return None


_IMPORT = re.compile(rb"^[ \t]*(?:from[ \t]+(\.*)([\w.]*)[ \t]+import[ \t]+(\([^)]*\)|[^\n#]*)"
                     rb"|import[ \t]+([\w.]+))", re.M)


def _imports(path):
    """(imports Numba, the package modules it imports) of one source file.

    Read with a regular expression over the import statements rather than parsed (a
    parse of every source would cost a quarter of a second at each start)."""
    parts = list(path.relative_to(PACKAGE).parts[:-1])   # the module's package
    uses_numba = False
    found = set()
    for dots, module, names, plain in _IMPORT.findall(path.read_bytes()):
        if plain or not dots:
            top = (plain or module).split(b".")[0]
            uses_numba |= top in (b"numba", b"llvmlite")
            continue
        base = parts[:len(parts) - (len(dots) - 1)]
        prefix = ".".join(base + ([module.decode()] if module else []))
        for alias in names.strip(b"()").replace(b"\n", b" ").split(b","):
            alias = alias.split()[0].decode() if alias.split() else ""
            # "from . import shading" names a module, "from .shading import X" a name
            for name in (f"{prefix}.{alias}".strip("."), prefix):
                if name and _module_path(name):
                    found.add(name)
                    break
    return uses_numba, found


def kernel_sources():
    """The package's source files that compiled kernels depend on, sorted."""
    info = {}
    for path in PACKAGE.rglob("*.py"):
        info[path] = _imports(path)
    todo = [path for path, (numba, _) in info.items() if numba]
    chosen = set()
    while todo:
        path = todo.pop()
        if path in chosen:
            continue
        chosen.add(path)
        todo.extend(_module_path(name) for name in info[path][1])
    return sorted(chosen)


def source_digest():
    digest = hashlib.sha256()
    for path in kernel_sources():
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
