"""Writing files so that a crash or a second writer never leaves a half-written one.

A leaf module (it imports nothing of vislight), used by every layer that writes.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["atomic_write"]

# The process's umask, read once at import (reading it means setting it): new files get the
# permissions a plain open() would give them, not mkstemp's 0600.
_UMASK = os.umask(0o022)
os.umask(_UMASK)


def atomic_write(path: str | os.PathLike, data: bytes | str, encoding: str = "utf-8") -> Path:
    """Write ``data`` to ``path`` atomically and durably.

    The data goes to a temporary file with a unique name in the same folder,
    is flushed to disk (``fsync``) and renamed over ``path``: readers see the
    old file or the new one, never a part; two writers never share a
    temporary file. On any failure (including KeyboardInterrupt) the temporary
    file is removed and ``path`` is left as it was.

    Raises
    ------
    IsADirectoryError
        ``path`` is a folder.
    OSError
        The folder cannot be created or written.
    """
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(21, "is a folder, not a file", str(path))
    if isinstance(data, str):
        data = data.encode(encoding)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return path
