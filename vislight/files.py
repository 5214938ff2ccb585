"""Writing files so that a crash or a second writer never leaves a half-written one.

A leaf module (it imports nothing of vislight), used by every layer that writes.

:func:`atomic_write` writes into an anonymous file in the target's folder
(Linux ``O_TMPFILE``: it has no name, so a process killed while writing, even by
SIGKILL, leaves nothing behind), gives it a unique temporary name once it is
complete and on disk, and renames that over the target. Where the file system
has no ``O_TMPFILE`` it writes a named temporary file (``.NAME.XXXX.tmp``)
instead, removed on any failure that lets Python run.
:func:`check_writable` answers, before any work is done, whether a file can be
written there.
"""

from __future__ import annotations

import errno
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

__all__ = ["atomic_write", "check_writable"]

# The process's umask, read once at import (reading it means setting it): new files get the
# permissions a plain open() would give them, not mkstemp's 0600.
_UMASK = os.umask(0o022)
os.umask(_UMASK)

#: Chunk size for ``bytes`` written in pieces (a kill while writing then stops between chunks).
_CHUNK = 1 << 24
# Anonymous files need O_TMPFILE and /proc/self/fd (to give them a name once written).
_O_TMPFILE = getattr(os, "O_TMPFILE", 0) if os.path.isdir("/proc/self/fd") else 0

Writer = Callable[[BinaryIO], object]


def _nearest_folder(path: Path) -> Path:
    """The closest existing ancestor of ``path`` (what :func:`atomic_write` creates below)."""
    folder = path.parent
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    return folder


def check_writable(path: str | os.PathLike) -> Path:
    """Raise the :class:`OSError` that writing ``path`` would raise, without writing it.

    ``path`` must not be a folder; its nearest existing ancestor must be a folder in
    which a file can be created (tried for real, so read-only mounts and immutable
    folders are found too, also for root). Nothing is left behind.

    Raises
    ------
    IsADirectoryError, NotADirectoryError, PermissionError, OSError
        With ``filename`` set and ``strerror`` saying what is wrong.
    """
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(errno.EISDIR, "is a folder, not a file", str(path))
    folder = _nearest_folder(path)
    if not folder.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, f"{folder} is not a folder", str(path))
    fd, tmp = _open_temp(folder, path.name)
    os.close(fd)
    if tmp is not None:
        os.unlink(tmp)
    return path


def _open_temp(folder: Path, name: str) -> tuple[int, str | None]:
    """An anonymous file in ``folder`` (``None`` for its name), else a named temporary one."""
    if _O_TMPFILE:
        try:
            return os.open(folder, _O_TMPFILE | os.O_WRONLY | os.O_CLOEXEC, 0o666), None
        except OSError as exc:
            if exc.errno not in (errno.EOPNOTSUPP, errno.EISDIR, errno.EINVAL, errno.ENOENT):
                raise
    fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".tmp", dir=folder)
    os.fchmod(fd, 0o666 & ~_UMASK)
    return fd, tmp


def _name_anonymous(fd: int, path: Path) -> str:
    """Link the anonymous file ``fd`` into ``path``'s folder under a unique temporary name.

    ``linkat`` must follow ``/proc/self/fd/N`` (``os.link`` only does so with a
    ``src_dir_fd``; a plain ``link()`` would try to link the magic symlink itself).
    """
    proc = os.open("/proc/self/fd", os.O_RDONLY | os.O_DIRECTORY)
    try:
        while True:
            tmp = os.path.join(path.parent, f".{path.name}.{os.urandom(6).hex()}.tmp")
            try:
                os.link(str(fd), tmp, src_dir_fd=proc, follow_symlinks=True)
                return tmp
            except FileExistsError:
                continue
    finally:
        os.close(proc)


def _sync_folder(folder: Path) -> None:
    """Make a rename in ``folder`` durable (best effort: not every file system can)."""
    try:
        dfd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    except OSError:
        return
    try:
        os.fsync(dfd)
    except OSError:
        pass
    finally:
        os.close(dfd)


def _write_all(f: BinaryIO, data: bytes | memoryview) -> None:
    view = memoryview(data)
    for start in range(0, len(view), _CHUNK):
        f.write(view[start : start + _CHUNK])


def atomic_write(
    path: str | os.PathLike, data: bytes | str | Writer, encoding: str = "utf-8"
) -> Path:
    """Write ``data`` to ``path`` atomically and durably.

    The data goes to a temporary file in the same folder, is flushed to disk
    (``fsync``) and renamed over ``path``: readers see the old file or the new
    one, never a part; two writers never share a temporary file. On any
    failure (including KeyboardInterrupt) ``path`` is left as it was and no
    temporary file is left; a process killed while writing leaves none either
    (``O_TMPFILE``; see the module docstring).

    Parameters
    ----------
    path : path
        The file to write; missing folders above it are created.
    data : bytes, str or callable
        The content, or a function ``data(file)`` that writes it into a binary
        file object (large arrays: ``lambda f: np.save(f, a)``).
    encoding : str
        For ``str`` data.

    Raises
    ------
    IsADirectoryError
        ``path`` is a folder.
    OSError
        The folder cannot be created or written.
    """
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(errno.EISDIR, "is a folder, not a file", str(path))
    if isinstance(data, str):
        data = data.encode(encoding)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = _open_temp(path.parent, path.name)
    try:
        with os.fdopen(fd, "wb", closefd=False) as f:
            if callable(data):
                data(f)
            else:
                _write_all(f, data)
            f.flush()
            os.fsync(fd)
        if tmp is None:  # give the anonymous file a name, then the name of the target
            tmp = _name_anonymous(fd, path)
        os.replace(tmp, path)
        tmp = None
        _sync_folder(path.parent)
    except BaseException:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
        raise
    finally:
        os.close(fd)
    return path
