"""Crash safety of a dataset in one place: the writer's lock, fsync, atomic publish and
the temporaries a killed writer leaves.

Rule: a dataset file is only ever replaced whole. A writer writes a temporary beside the
final name (``staged``: ``<name>.tmp-<pid>``), ``fsync``-s it, ``os.replace``-s it over the
final name (atomic on POSIX) and ``fsync``-s the directory (``atomic_publish``), so that
SIGKILL at any instant leaves the previous complete file or the new complete one.
``clean_temporaries`` deletes what a killed writer left (with the lock held). Parts
(``<out>.parts/<id>.h5``), shards and ``bearing features``' rewrite all go through here.

The lock: ``<out>.lock`` beside the output, held with a non-blocking ``flock`` by every
writer of a dataset (``bearing sweep`` for the whole invocation, ``bearing simulate`` from
before it simulates, ``bearing features`` while it stores, and ``publish`` for any
replacement of the file), so that a second writer fails at once with ``LockedError``
instead of racing. The kernel frees the lock when the holder dies, SIGKILL included; the
file stays (removing it would race).

The lock file is opened without following symbolic links (``O_NOFOLLOW``) and without
truncating; it must be a regular file with a single link that is empty or holds a
previous holder's ``pid N since ...`` line. Anything else at that path (a planted
symbolic link, a hard link to someone's file, a FIFO, a file with other content) is
refused with ``StoreError`` and left as it is. ``holds(output)`` tells whether this
process holds the lock (``publish`` takes it only if not).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import errno
import fcntl
import os
import stat
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path


class StoreError(Exception):
    """A dataset path that cannot be used; the message is meant for the user's screen."""


class LockedError(StoreError):
    """Another invocation holds the output's lock."""


HOLDER_PREFIX = b"pid "
_HELD: set[tuple[int, str]] = set()  # (pid, lock path) of the locks this process holds


def lock_path(output: Path) -> Path:
    return output.with_name(output.name + ".lock")


def _key(path: Path) -> tuple[int, str]:
    return os.getpid(), os.path.abspath(path)


def holds(output: Path) -> bool:
    """Whether this process holds the lock of ``output``."""
    return _key(lock_path(Path(output))) in _HELD


def _problem(info: os.stat_result, head: bytes) -> str | None:
    """Why an existing lock path is not a lock file of ours (None if it is one)."""
    if stat.S_ISLNK(info.st_mode):
        return "is a symbolic link"
    if not stat.S_ISREG(info.st_mode):
        return "is not a regular file"
    if info.st_nlink != 1:
        return f"has {info.st_nlink} hard links (it is also another file's name)"
    if info.st_size > 200 or (info.st_size and head != HOLDER_PREFIX):
        return "holds something other than a bearing lock"
    return None


def check_lock_path(output: Path) -> None:
    """``StoreError`` if something that is not a lock of ours sits at ``<out>.lock``
    (creates nothing)."""
    path = lock_path(Path(output))
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        return
    head = b""
    if stat.S_ISREG(info.st_mode) and info.st_size:
        with contextlib.suppress(OSError), open(path, "rb") as f:
            head = f.read(len(HOLDER_PREFIX))
    problem = _problem(info, head)
    if problem:
        raise StoreError(f"{path}: the lock file {problem}; refusing to use it (remove it)")


def _open_lock_file(path: Path) -> int:
    flags = os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags | os.O_NONBLOCK, 0o644)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise StoreError(
                f"{path}: the lock file is a symbolic link; refusing to use it (remove it)"
            ) from None
        raise StoreError(f"{path}: cannot create the lock file: {exc.strerror}") from None
    info = os.fstat(fd)
    problem = _problem(info, os.pread(fd, len(HOLDER_PREFIX), 0) if info.st_size else b"")
    if problem:
        os.close(fd)
        raise StoreError(f"{path}: the lock file {problem}; refusing to use it (remove it)")
    return fd


class OutputLock:
    """Exclusive, non-blocking ``flock`` on ``<out>.lock`` (``LockedError`` if taken)."""

    def __init__(self, output: Path):
        self.output = Path(output)
        self.path = lock_path(self.output)
        self._fd: int | None = None

    def __enter__(self) -> OutputLock:
        check_lock_path(self.output)  # the clear message, before opening
        fd = _open_lock_file(self.path)  # checks the file it opened again (no race)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            holder = ""
            with contextlib.suppress(OSError):
                holder = os.pread(fd, 200, 0).decode(errors="replace").strip()
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise LockedError(
                    f"{self.output}: another bearing process is writing this"
                    f" dataset ({holder or 'holder unknown'}); nothing was changed. Try again"
                    " when it has finished."
                ) from None
            raise StoreError(f"{self.path}: cannot lock: {exc.strerror}") from None
        now = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
        os.ftruncate(fd, 0)  # ours: checked by _open_lock_file, and now locked
        os.pwrite(fd, f"pid {os.getpid()} since {now}\n".encode(), 0)
        self._fd = fd
        _HELD.add(_key(self.path))
        return self

    def __exit__(self, *exc) -> None:
        _HELD.discard(_key(self.path))
        if self._fd is not None:
            fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = None


# --- output paths ------------------------------------------------------------------------
def parts_dir(output: Path) -> Path:
    """``<out>.parts/``: one file per finished run until the dataset is assembled."""
    return output.with_name(output.name + ".parts")


def check_writable(output: Path, overwrite: bool = False, update: bool = False) -> None:
    """Raise ``StoreError`` unless ``output`` can be written; creates nothing.

    An existing file must be a dataset of ours: ``update`` (sweeps) updates it in place,
    ``overwrite`` (``simulate --force``) replaces it; otherwise it is an error.
    """
    from .integrity import check_file

    output = Path(output)
    parent = output.parent if str(output.parent) else Path(".")
    if output.is_dir():
        raise StoreError(f"{output}: is a directory; give a file name such as data.h5")
    if not parent.exists():
        raise StoreError(f"{output}: cannot write: the directory {parent} does not exist")
    if not parent.is_dir():
        raise StoreError(f"{output}: cannot write: {parent} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise StoreError(f"{output}: cannot write: no permission to create files in {parent}")
    parts = parts_dir(output)
    if parts.is_symlink() or (parts.exists() and not parts.is_dir()):
        raise StoreError(f"{output}: cannot write: {parts} is in the way; remove it")
    check_lock_path(output)
    _probe_directory(output, parent)
    if output.exists():
        if not output.is_file():
            raise StoreError(f"{output}: exists and is not a regular file")
        try:
            check_file(output)
        except StoreError as exc:
            raise StoreError(
                f"{exc}; refusing to touch it (remove it or choose another output)"
            ) from None
        if not (overwrite or update):
            raise StoreError(f"{output}: exists; use --force to replace it")


def _probe_directory(output: Path, parent: Path) -> None:
    """Create and remove a file beside ``output``: the only test that a directory takes
    new files (``os.access`` says yes for root on /proc or a read-only mount)."""
    try:
        fd, name = tempfile.mkstemp(dir=parent, prefix=f".{output.name}.probe-")
    except OSError as exc:
        raise StoreError(f"{output}: cannot write in {parent}: {exc.strerror}") from None
    os.close(fd)
    os.unlink(name)


# --- durable, atomic replacement ---------------------------------------------------------
def fsync_path(path: Path) -> None:
    """Flush a file's or a directory's data (a rename is durable once its directory is)."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def atomic_publish(tmp: Path, final: Path) -> None:
    """Rename the finished file ``tmp`` over ``final`` durably (the caller holds the lock)."""
    fsync_path(tmp)
    os.replace(tmp, final)
    fsync_path(final.parent if str(final.parent) else Path("."))


def publish(tmp: Path, output: Path) -> None:
    """Replace the dataset ``output`` by the finished file ``tmp`` (fsync, atomic rename),
    holding the output's lock (taken here unless the caller holds it), so that no writer
    ever replaces a dataset another one is writing (``LockedError``)."""
    if holds(output):
        atomic_publish(tmp, output)
        return
    with OutputLock(output):
        atomic_publish(tmp, output)


def tmp_name(final: Path) -> Path:
    """The temporary a writer of ``final`` fills before the rename."""
    return final.with_name(f"{final.name}.tmp-{os.getpid()}")


@contextlib.contextmanager
def staged(final: Path, replace: Callable[[Path, Path], None] = atomic_publish) -> Iterator[Path]:
    """A temporary to write ``final`` into: renamed over it by ``replace`` when the block
    ends normally, deleted when it raises (a kill leaves it to ``clean_temporaries``)."""
    tmp = tmp_name(final)
    try:
        yield tmp
        replace(tmp, final)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def clean_temporaries(output: Path) -> None:
    """Remove temporaries of killed invocations (call with the lock held)."""
    for p in output.parent.glob(f"{output.name}.tmp-*"):
        with contextlib.suppress(OSError):
            p.unlink()
    parts = parts_dir(output)
    if parts.is_dir():
        for p in parts.glob("*.tmp-*"):
            with contextlib.suppress(OSError):
                p.unlink()
