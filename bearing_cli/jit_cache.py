"""numba's on-disk cache keyed on every source file the compiled code depends on.

numba checks a cached function against its own file only: the integrator, which inlines
the kernel's functions, kept the old kernel after ``kernel.py`` changed. Here the cache of
a compiled function of this package is keyed on the SHA-256 of its module *and of every
module of the package it imports, transitively* (``integrator.py`` -> ``kernel/rhs.py`` ->
``layout.py``): any change to one of them makes numba recompile, so a stale build cannot
be loaded. ``install()`` puts the keyed locators in front of numba's (call it before the
``@njit(cache=True)`` decorators of a module run); where the cache goes is numba's usual
choice: ``NUMBA_CACHE_DIR`` if set, else ``__pycache__`` beside the sources, else the
user's cache directory.

numba unpickles a cache index before it compares stamps, and that fails outright
(AttributeError, ModuleNotFoundError) when a type an old build names has moved, as the
kernel's parameters did when ``kernel.py`` became a package; ``install()`` also makes
such an index read as empty, so numba compiles afresh and overwrites it.

``announce_compile(dispatcher)`` prints, once per process, that the kernel is being
compiled and where it is cached, when the cache holds nothing current for it.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import pickle
import sys
from pathlib import Path

from numba.core import caching

PACKAGE_DIR = Path(__file__).resolve().parent
_STAMP_TAG = "bearing-source-closure-v1"
_ROOTS: set[Path] = set()  # packages whose compiled functions get the keyed stamp


def _root_of(path: Path) -> Path | None:
    return next((root for root in _ROOTS if root in path.parents), None)


def _relative_imports(path: Path, root: Path) -> list[Path]:
    """Files of the package ``root`` that ``path`` imports with relative imports."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    found = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.ImportFrom) or node.level == 0:
            continue
        base = path.parent
        for _ in range(node.level - 1):
            base = base.parent
        names = [node.module] if node.module else [a.name for a in node.names]
        for name in names:
            target = base.joinpath(*name.split("."))
            for candidate in (target.with_suffix(".py"), target / "__init__.py"):
                if candidate.is_file() and root in candidate.resolve().parents:
                    found.append(candidate.resolve())
    return found


def source_closure(path: str | Path, root: Path = PACKAGE_DIR) -> list[Path]:
    """``path`` and every module of the package ``root`` it imports, transitively."""
    todo, seen = [Path(path).resolve()], set()
    while todo:
        current = todo.pop()
        if current in seen:
            continue
        seen.add(current)
        todo.extend(_relative_imports(current, root))
    return sorted(seen)


@functools.cache
def source_key(path: str, root: Path = PACKAGE_DIR) -> str:
    """SHA-256 over the names and bytes of ``source_closure(path, root)``."""
    digest = hashlib.sha256(_STAMP_TAG.encode())
    for file in source_closure(path, root):
        digest.update(str(file.relative_to(root)).encode() + b"\0")
        digest.update(file.read_bytes() + b"\0")
    return digest.hexdigest()


def _ours(py_file: str) -> bool:
    try:
        return _root_of(Path(py_file).resolve()) is not None
    except OSError:
        return False


def _keyed(base: type) -> type:
    """``base`` (a numba cache locator) with the source-closure stamp, for our files."""

    class Keyed(base):
        def get_source_stamp(self):
            path = Path(self._py_file).resolve()
            return (_STAMP_TAG, source_key(str(path), _root_of(path)))

        @classmethod
        def from_function(cls, py_func, py_file):
            return super().from_function(py_func, py_file) if _ours(py_file) else None

    Keyed.__name__ = Keyed.__qualname__ = "SourceKeyed" + base.__name__.lstrip("_")
    return Keyed


def _numba(name: str) -> type:
    """A class of ``numba.core.caching`` (older releases prefix the names with ``_``)."""
    return getattr(caching, name, None) or getattr(caching, "_" + name)


def install(root: str | Path = PACKAGE_DIR) -> None:
    """Key the caches of the compiled functions of the package ``root`` (this one by
    default) on their source closure: numba's file-backed locators, in its order, with
    that stamp, put first in its list, and an index that cannot be unpickled read as a
    stale one (idempotent)."""
    _ROOTS.add(Path(root).resolve())
    impl = _numba("CacheImpl")
    if any(getattr(c, "_bearing_keyed", False) for c in impl._locator_classes):
        return
    names = ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator")
    keyed = [_keyed(_numba(name)) for name in names]
    for cls in keyed:
        cls._bearing_keyed = True
    impl._locator_classes = [*keyed, *impl._locator_classes]
    index_file = _numba("IndexDataCacheFile")
    index_file._load_index = _tolerant(index_file._load_index)


# what unpickling an index written by other sources raises (a type it names is gone)
_STALE_INDEX_ERRORS = (AttributeError, ImportError, EOFError, TypeError, pickle.UnpicklingError)


def _tolerant(load_index):
    """numba's index loader, with an index it cannot unpickle read as empty: stale."""

    @functools.wraps(load_index)
    def load(self):
        try:
            return load_index(self)
        except _STALE_INDEX_ERRORS:
            return {}

    return load


_ANNOUNCED = False


def cache_is_current(dispatcher) -> bool | None:
    """Whether numba's cache holds a build of ``dispatcher`` for the current sources
    (None when it cannot tell)."""
    if dispatcher.signatures:  # compiled or loaded in this process already
        return True
    try:
        return bool(dispatcher._cache._cache_file._load_index())
    except Exception:  # noqa: BLE001 - numba internals: say nothing rather than fail
        return None


def cache_dir(dispatcher) -> str:
    try:
        return str(dispatcher._cache._cache_path)
    except AttributeError:
        return "numba's cache directory"


def announce_compile(dispatcher, stream=None) -> bool:
    """Print once per process that ``dispatcher`` is being compiled, when its cache holds
    nothing current (the first run after an install or an update of the sources)."""
    global _ANNOUNCED
    if _ANNOUNCED or cache_is_current(dispatcher) is not False:
        return False
    _ANNOUNCED = True
    print(
        "bearing: compiling the simulation kernel (once: about a minute of CPU; later runs load"
        f" it from the cache in {cache_dir(dispatcher)})",
        file=stream or sys.stderr,
        flush=True,
    )
    return True
