"""The writer's lock of a dataset: ``<out>.lock`` beside the output, held with ``flock``.

Every writer of a dataset holds it while it writes (``bearing sweep`` for the whole
invocation, ``bearing simulate`` from before it simulates, ``bearing features`` while it
stores, and ``store.publish`` for any replacement of the file), so that a second writer
fails at once with ``LockedError`` instead of racing. The kernel frees the lock when the
holder dies, SIGKILL included; the file stays (removing it would race).

The lock file is opened without following symbolic links (``O_NOFOLLOW``) and without
truncating; it must be a regular file with a single link that is empty or holds a
previous holder's ``pid N since ...`` line. Anything else at that path (a planted
symbolic link, a hard link to someone's file, a FIFO, a file with other content) is
refused with ``StoreError`` and left as it is. ``holds(output)`` tells whether this
process holds the lock (``store.publish`` takes it only if not).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import errno
import fcntl
import os
import stat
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
