"""Writing files so that a crash or a second writer never leaves a half-written one.

A leaf module (it imports nothing of vislight), used by every layer that writes.

:func:`atomic_write` writes into an anonymous file in the target's folder
(Linux ``O_TMPFILE``: it has no name, so a process killed while writing, even by
SIGKILL, leaves nothing behind), gives it a unique temporary name once it is
complete and on disk, and renames that over the target. Where the file system
has no ``O_TMPFILE`` it writes a named temporary file (``.NAME.XXXX.tmp``)
instead, removed on any failure that lets Python run.

An output respects what it replaces (:func:`output_target`): a symlink is written
through, to its target (the rename happens in the target's folder, the link stays a
link); a device, a FIFO, a socket or a folder is refused (:class:`NotAFileError`,
:class:`IsADirectoryError`), never renamed over; a file replaced keeps its permission
bits.

:func:`check_writable` answers, before any work is done, whether a file can be
written there. :func:`stage_write` writes a file without showing it (its
:meth:`~StagedFile.commit` renames it into place), and inside :func:`all_or_none`
every :func:`atomic_write` is staged and the renames happen only when the block ends
without an error: several outputs of one command are written all or none (short of a
crash between two renames).

:func:`cache_dir` is where vislight keeps what it can compute again (reference renders, study
jobs, instruction counts), outside the repository.
"""

from __future__ import annotations

import contextlib
import contextvars
import errno
import os
import stat
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import BinaryIO

__all__ = [
    "NotAFileError",
    "StagedFile",
    "all_or_none",
    "atomic_write",
    "cache_dir",
    "check_writable",
    "output_target",
    "stage_write",
]

# The process's umask, read once at import (reading it means setting it): new files get the
# permissions a plain open() would give them, not mkstemp's 0600.
_UMASK = os.umask(0o022)
os.umask(_UMASK)

#: Chunk size for ``bytes`` written in pieces (a kill while writing then stops between chunks).
_CHUNK = 1 << 24
# Anonymous files need O_TMPFILE and /proc/self/fd (to give them a name once written).
_O_TMPFILE = getattr(os, "O_TMPFILE", 0) if os.path.isdir("/proc/self/fd") else 0

Writer = Callable[[BinaryIO], object]


class NotAFileError(OSError):
    """An output path that is a character or block device, a FIFO or a socket: vislight never
    writes one (writing would block, or go elsewhere) nor renames a file over it (as root,
    that would replace ``/dev/null``)."""


_SPECIAL = (
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISSOCK, "a socket"),
)


def output_target(path: str | os.PathLike) -> Path:
    """The file that writing ``path`` changes: ``path`` with its symlinks followed.

    Parameters
    ----------
    path : path
        An output file, existing or not.

    Returns
    -------
    Path
        The symlink's target (``os.path.realpath``) where ``path`` is one, else ``path``.

    Raises
    ------
    IsADirectoryError
        ``path`` is a folder (or a link to one).
    NotAFileError
        ``path`` is a device, a FIFO or a socket (or a link to one).
    OSError
        Its links cannot be followed (a loop: ``ELOOP``).
    """
    path = Path(path)
    target = Path(os.path.realpath(path)) if os.path.islink(path) else path
    try:
        st = os.stat(target)
    except (FileNotFoundError, NotADirectoryError):  # not there yet (or under a file)
        return target
    if stat.S_ISDIR(st.st_mode):
        raise IsADirectoryError(errno.EISDIR, "is a folder, not a file", str(path))
    for test, kind in _SPECIAL:
        if test(st.st_mode):
            raise NotAFileError(
                errno.EINVAL, f"is {kind}, not a regular file (never replaced)", str(path)
            )
    return target


def _check_replaceable(path: Path, target: Path) -> None:
    """Raise PermissionError where the existing file ``target`` is immutable or append-only
    (``chattr +i``, ``+a``: no rename replaces it, also for root). Opening it for writing,
    without truncating or writing, tells; a file that is merely read-only (``EACCES``) can
    still be replaced, as before."""
    try:
        fd = os.open(target, os.O_WRONLY | os.O_CLOEXEC | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        return
    except OSError as exc:
        if exc.errno == errno.EPERM:
            raise PermissionError(
                errno.EPERM, "the file is immutable or append-only (chattr)", str(path)
            ) from None
        return
    os.close(fd)


def _nearest_folder(path: Path) -> Path:
    """The closest existing ancestor of ``path`` (what :func:`atomic_write` creates below)."""
    folder = path.parent
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    return folder


def check_writable(path: str | os.PathLike) -> Path:
    """Raise the :class:`OSError` that writing ``path`` would raise, without writing it.

    ``path`` must not be a folder, a device, a FIFO or a socket (:func:`output_target`;
    a symlink is checked as its target), nor an immutable or append-only file; the nearest
    existing ancestor of that target must be a folder in which a file can be created
    (tried for real, so read-only mounts and immutable folders are found too, also for
    root). Nothing is left behind.

    Raises
    ------
    IsADirectoryError, NotAFileError, NotADirectoryError, PermissionError, OSError
        With ``filename`` set and ``strerror`` saying what is wrong.
    """
    path = Path(path)
    target = output_target(path)
    _check_replaceable(path, target)
    folder = _nearest_folder(target)
    if not folder.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, f"{folder} is not a folder", str(path))
    try:
        fd, tmp = _open_temp(folder, target.name)
    except OSError as exc:  # name the folder, not a temporary file in it
        reason = exc.strerror or type(exc).__name__
        if exc.errno == errno.ENOENT:  # /proc, /sys: the folder is there but takes no files
            reason = "it takes no new files"
        message = f"no file can be created in {folder} ({reason})"
        raise OSError(exc.errno, message, str(path)) from None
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


class StagedFile:
    """A file written and on disk but not yet in place (:func:`stage_write`).

    :meth:`commit` renames it over its target; :meth:`discard` forgets it, leaving the
    target as it was. Either may be called once; a process killed before :meth:`commit`
    leaves no file (``O_TMPFILE``) or the named temporary file only.
    """

    def __init__(
        self, path: Path, target: Path, fd: int, tmp: str | None, made: tuple[Path, ...] = ()
    ) -> None:
        #: The path written as given, and the file it changes (a symlink's target).
        self.path, self.target = path, target
        self._fd: int | None = fd
        self._tmp = tmp
        #: The folders created for it, deepest first (removed again when it is discarded).
        self._made = made

    def commit(self) -> Path:
        """Rename the staged file over its target (the folder synced); returns ``path``."""
        if self._fd is None:
            raise ValueError(f"{self.path}: already committed or discarded")
        try:
            if self._tmp is None:  # give the anonymous file a name, then the target's
                self._tmp = _name_anonymous(self._fd, self.target)
            os.replace(self._tmp, self.target)
            self._tmp = None
            self._made = ()
            _sync_folder(self.target.parent)
        finally:
            self.discard()
        return self.path

    def discard(self) -> None:
        """Forget the staged file (its temporary name removed); the target stays as it was."""
        if self._tmp is not None:
            try:
                os.unlink(self._tmp)
            except OSError:
                pass
            self._tmp = None
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
        self._remove_folders()

    def _remove_folders(self) -> None:
        for folder in self._made:  # only if still empty (another staged file may be there)
            try:
                folder.rmdir()
            except OSError:
                break
        self._made = ()


def _make_folders(folder: Path) -> tuple[Path, ...]:
    """Create ``folder`` and the missing ones above it; returns those created, deepest first."""
    missing = []
    f = folder
    while not f.exists() and f != f.parent:
        missing.append(f)
        f = f.parent
    folder.mkdir(parents=True, exist_ok=True)
    return tuple(missing)


def _keep_mode(fd: int, target: Path) -> None:
    """The permission bits of the file ``target`` on the new file (a replaced file keeps them)."""
    try:
        mode = stat.S_IMODE(os.stat(target).st_mode) & 0o777  # not set-uid, set-gid, sticky
    except OSError:
        return
    try:
        os.fchmod(fd, mode)
    except OSError:
        pass


def stage_write(
    path: str | os.PathLike, data: bytes | str | Writer, encoding: str = "utf-8"
) -> StagedFile:
    """Write ``data`` for ``path`` into a file of the target's folder, flushed to disk, not yet
    in place; see :func:`atomic_write` (which is this and :meth:`StagedFile.commit`).

    Raises
    ------
    IsADirectoryError, NotAFileError, OSError
        As :func:`atomic_write`; nothing is left behind.
    """
    path = Path(path)
    target = output_target(path)
    if isinstance(data, str):
        data = data.encode(encoding)
    made = _make_folders(target.parent)
    try:
        fd, tmp = _open_temp(target.parent, target.name)
    except BaseException:
        StagedFile(path, target, -1, None, made)._remove_folders()
        raise
    staged = StagedFile(path, target, fd, tmp, made)
    try:
        _keep_mode(fd, target)
        with os.fdopen(fd, "wb", closefd=False) as f:
            if callable(data):
                data(f)
            else:
                _write_all(f, data)
            f.flush()
            os.fsync(fd)
    except BaseException:
        staged.discard()
        raise
    return staged


#: The files staged by :func:`atomic_write` inside :func:`all_or_none` (None outside one).
_STAGED: contextvars.ContextVar[list[StagedFile] | None] = contextvars.ContextVar(
    "vislight_staged", default=None
)


@contextlib.contextmanager
def all_or_none() -> Iterator[list[StagedFile]]:
    """A block whose :func:`atomic_write` calls are written all or none.

    Inside it each :func:`atomic_write` is staged (:func:`stage_write`: written and on
    disk, nothing replaced); when the block ends without an error they are renamed into
    place, in order; on an error (``KeyboardInterrupt`` included) all are discarded and
    every target is left as it was. The promise covers failures of writing (a full disk,
    a plot that cannot be drawn); a crash *between* two of the final renames leaves the
    first ones renamed (each file still whole: the old one or the new).

    Yields
    ------
    list of StagedFile
        The files staged so far (the block may look, not change it).
    """
    staged: list[StagedFile] = []
    token = _STAGED.set(staged)
    try:
        yield staged
    except BaseException:
        _STAGED.reset(token)
        for f in reversed(staged):  # the last first: the folders the first ones made empty
            f.discard()
        raise
    _STAGED.reset(token)
    try:
        for f in staged:
            f.commit()
    finally:
        for f in reversed(staged):
            f.discard()


def atomic_write(
    path: str | os.PathLike, data: bytes | str | Writer, encoding: str = "utf-8"
) -> Path:
    """Write ``data`` to ``path`` atomically and durably.

    The data goes to a temporary file in the same folder, is flushed to disk
    (``fsync``) and renamed over ``path``: readers see the old file or the new
    one, never a part; two writers never share a temporary file. On any
    failure (including KeyboardInterrupt) ``path`` is left as it was and no
    temporary file is left; a process killed while writing leaves none either
    (``O_TMPFILE``; see the module docstring). A symlink is written through (its
    target replaced in the target's folder, the link kept); a file replaced keeps its
    permission bits. Inside :func:`all_or_none` the rename waits for the block's end.

    Parameters
    ----------
    path : path
        The file to write; missing folders above it are created.
    data : bytes, str or callable
        The content, or a function ``data(file)`` that writes it into a binary
        file object (large arrays: ``lambda f: np.save(f, a)``).
    encoding : str
        For ``str`` data.

    Returns
    -------
    Path
        ``path`` as given.

    Raises
    ------
    IsADirectoryError
        ``path`` is a folder.
    NotAFileError
        ``path`` is a device, a FIFO or a socket (:func:`output_target`).
    OSError
        The folder cannot be created or written.
    """
    staged = stage_write(path, data, encoding)
    pending = _STAGED.get()
    if pending is not None:
        pending.append(staged)
        return staged.path
    return staged.commit()


def cache_dir(kind: str = "reference") -> Path:
    """Where vislight caches ``kind`` (reference renders; ``"study"``: study jobs; ``"ops"``:
    instruction counts), outside the repository: ``$VISLIGHT_CACHE/<kind>``, else
    ``$XDG_CACHE_HOME/vislight/<kind>`` (``~/.cache/vislight/<kind>``)."""
    env = os.environ.get("VISLIGHT_CACHE")
    if env:
        return Path(env) / kind
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "vislight" / kind
