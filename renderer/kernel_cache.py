"""Keeping Numba's on-disk kernel cache in step with the source.

Numba keys a cached function on its own file's time stamp only: a kernel in
``raster/scanline.py`` that inlines ``shading.light_terms`` keeps its old compiled body
after ``shading.py`` changes (an upgrade, an edit), and renders with stale code. So the
package records a digest of the sources its kernels are compiled from beside the cache,
and when the digest no longer matches, it drops the package's cached kernels once; they
compile again on first use. The check costs under a millisecond per process.

The digest covers exactly those sources (:func:`kernel_sources`): every module of the
package that imports Numba, and every module of the package those import, followed
transitively (a constant of ``tolerances.py`` folded into a kernel is part of it). The
scene loader, the diagnostics, the command line and the benchmarks are not, so editing a
stability case or a message throws no compiled kernel away. A diagnostic that compiles
kernels of its own (the ray-cast shadow reference, diagnostics/accuracy/shadowing.py) is
no root of the digest either: its kernels depend on its own file, which Numba's time
stamp covers, and on core modules, which the digest covers (a change there drops every
cached kernel of the package, the diagnostics' included).

Reading a cached kernel is made lighter too (:func:`load_lightly`): Numba readies its
whole compiler before it reads one, which a kernel loaded from the cache never uses.
"""
import hashlib
import os
import re
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
MARKER = "scanline-source.digest"
STAMP = "scanline-source.stamp"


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
    diagnostics = PACKAGE / "diagnostics"
    todo = [path for path, (numba, _) in info.items()
            if numba and diagnostics not in path.parents]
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


def _numba_subpath(folder):
    """The folder Numba keeps a source folder's kernels in below a cache root: the
    folder's name and the SHA-1 of its absolute path (as numba.core.caching's
    get_suitable_cache_subpath names it, without importing Numba)."""
    folder = os.path.abspath(folder)
    return f"{os.path.basename(folder)}_{hashlib.sha1(folder.encode()).hexdigest()}"


def source_folders():
    """The package's folders of Python sources (each keeps its own kernels' cache)."""
    return sorted({path.parent for path in PACKAGE.rglob("*.py")
                   if "__pycache__" not in path.parts})


def _cache_dirs():
    """The folders where Numba keeps this package's cached kernels, and the marker's.

    With NUMBA_CACHE_DIR, under it, one folder per source folder; otherwise each source
    folder's __pycache__ and, for a tree Numba cannot write, its user-wide cache."""
    sources = source_folders()
    user = os.environ.get("NUMBA_CACHE_DIR")
    if user:
        root = Path(user)
        return [root / _numba_subpath(folder) for folder in sources], _marker()
    home = Path(os.path.expanduser("~"))
    wide = Path(os.environ.get("XDG_CACHE_HOME") or home / ".cache") / "numba"
    dirs = [folder / "__pycache__" for folder in sources]
    dirs += [wide / _numba_subpath(folder) for folder in sources]
    return dirs, _marker()


def _marker():
    """The marker file's path (see :func:`_cache_dirs`), found without listing the
    sources."""
    user = os.environ.get("NUMBA_CACHE_DIR")
    return Path(user) / MARKER if user else PACKAGE / "__pycache__" / MARKER


def _drop(dirs):
    for folder in dirs:
        if not folder.is_dir():
            continue
        for pattern in ("*.nbi", "*.nbc"):
            for stale in folder.glob(pattern):
                stale.unlink(missing_ok=True)


def _writable(folder):
    """Whether files can be made in ``folder`` (made if missing), as Numba needs."""
    import tempfile

    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            return True
    except OSError:
        return False


def _say(text):
    import sys

    print(f"scanline: {text}", file=sys.stderr)


def _no_writable_cache():
    """Neither the package's own __pycache__ nor Numba's user-wide cache folder can be
    written (a read-only install and home): kernels go to a temporary folder of this
    process instead, removed at exit, and that is said once on stderr. Without this,
    every ``cache=True`` kernel would fail at import, ``scanline validate`` included."""
    import atexit
    import shutil
    import sys
    import tempfile

    if os.environ.get("NUMBA_CACHE_DIR") or _writable(PACKAGE / "__pycache__"):
        return
    # Numba's user-wide folder (numba.misc.appdirs on Linux and macOS), found without
    # importing Numba, which `scanline validate` does not need.
    home = Path(os.path.expanduser("~"))
    user = (home / "Library" / "Caches" / "numba" if sys.platform == "darwin"
            else Path(os.environ.get("XDG_CACHE_HOME") or home / ".cache") / "numba")
    if _writable(user):
        return
    try:
        folder = tempfile.mkdtemp(prefix="scanline-kernels-")
    except OSError:
        return
    atexit.register(shutil.rmtree, folder, ignore_errors=True)
    os.environ["NUMBA_CACHE_DIR"] = folder      # read when Numba is imported; children too
    if "numba" in sys.modules:
        sys.modules["numba"].config.CACHE_DIR = folder
    _say("no writable kernel cache (the install and home are read-only); kernels "
         "compile in memory for this run")


def source_stamp():
    """A digest of every package source's path, size and modification time: what
    :func:`check` compares first, since reading and hashing the sources (25 ms) is most
    of a warm start's check and they rarely change."""
    digest = hashlib.sha256()
    for path in sorted(PACKAGE.rglob("*.py")):
        st = path.stat()
        digest.update(f"{path}\0{st.st_size}\0{st.st_mtime_ns}\0".encode())
    return digest.hexdigest()


def check():
    """Drop cached kernels compiled from other sources than the present ones, and find
    a writable place for the cache if the usual ones are not.

    Beside the marker (the digest of the kernel sources) a stamp file keeps the
    :func:`source_stamp` the digest was computed at: while the stamp and the marker
    agree with it, the sources are not read again."""
    _no_writable_cache()
    try:
        marker = _marker()
        stamp_file = marker.with_name(STAMP)
        stamp = source_stamp()
        try:
            known_stamp, known_digest = stamp_file.read_text().split()
            if known_stamp == stamp and marker.read_text() == known_digest:
                return
        except (OSError, ValueError):
            pass
        digest = source_digest()
        if not (marker.exists() and marker.read_text() == digest):
            _drop(_cache_dirs()[0])
            marker.parent.mkdir(parents=True, exist_ok=True)
            marker.write_text(digest)
        stamp_file.write_text(f"{stamp} {digest}\n")
    except OSError:
        pass  # a read-only cache: Numba does not use it, nothing is stale


def _from_cache_loading(exc):
    """Whether ``exc`` was raised while Numba read a cached kernel."""
    tb = exc.__traceback__
    while tb is not None:
        name = tb.tb_frame.f_code.co_filename
        if name.endswith(os.path.join("numba", "core", "caching.py")):
            return True
        tb = tb.tb_next
    return False


def _ours(function):
    """Whether ``function`` (a kernel's Python function) belongs to this package."""
    module = getattr(function, "__module__", None) or ""
    return module == __package__ or module.startswith(__package__ + ".")


def load_lightly():
    """Have Numba load this package's cached kernels without readying its compiler.

    Before it reads a cached function, Numba's ``Cache.load_overload`` refreshes the
    target context: it imports every typing and lowering module it has (strings, typed
    containers, random generators, polynomials, ...) and installs their registries,
    about 85 ms of a warm ``scanline render`` (half a second in all), of which a kernel
    read from the cache uses nothing: its machine code is compiled and linked already.
    What reading one needs is the code generator (made with the context) and Numba's
    runtime (NRT: the kernels allocate arrays), which is what this loader readies. A
    cache miss compiles exactly as before, since Numba's compiler refreshes both
    contexts itself when it starts (``CompilerBase``). Functions of other packages keep
    Numba's own loader; a Numba without the methods used here keeps it too.

    Installed once per process, by :func:`recovering` (every render goes through it).
    """
    from numba.core import caching

    cache = caching.Cache
    if getattr(cache.load_overload, "scanline_light", False):
        return
    if not all(hasattr(cache, name) for name in
               ("_guard_against_spurious_io_errors", "_load_overload")):
        return
    from numba.core.runtime import rtsys

    numba_load = cache.load_overload

    def load_overload(self, sig, target_context):
        if not _ours(getattr(self, "_py_func", None)):
            return numba_load(self, sig, target_context)
        rtsys.initialize(target_context)
        with self._guard_against_spurious_io_errors():
            return self._load_overload(sig, target_context)

    load_overload.scanline_light = True
    cache.load_overload = load_overload


def recovering(call):
    """``call()``, but if reading a cached kernel fails (a corrupt or truncated file:
    an UnpicklingError, an EOFError, ...), drop this package's cached kernels, say so in
    one line on stderr, and call again: the kernels compile anew. Cached kernels are
    read with :func:`load_lightly`'s loader."""
    load_lightly()
    try:
        return call()
    except Exception as exc:       # noqa: BLE001 - only Numba's cache reading is handled
        if not _from_cache_loading(exc):
            raise
        dirs, _ = _cache_dirs()
        _drop(dirs)
        _say(f"a cached kernel could not be read ({type(exc).__name__}); the cache was "
             "dropped and the kernels compile again")
        return call()
