"""Giving the memory a long session freed back to the system (glibc's allocator).

Freed memory is not returned by glibc's ``malloc`` until the top of its heap is free: a
session's many large, short-lived arrays (renders read back, environment maps, a study's
images) leave its heaps fragmented, and each worker thread that allocates gets an arena
of its own, kept after the thread ends -- the resident memory grew with the session
although Python's own objects did not (issue 23; ``benchmarks/memory.py``). So the app
limits the arenas to :data:`ARENAS` (:func:`limit_arenas`, once at start) and gives the
free pages back (:func:`trim`, ``malloc_trim``) whenever a job ends. Elsewhere than glibc
both do nothing.
"""

from __future__ import annotations

import ctypes
import functools
import sys

__all__ = ["ARENAS", "limit_arenas", "trim"]

#: The most malloc arenas the process's threads share (glibc's default: 8 per core).
ARENAS = 2
_M_ARENA_MAX = -8  # mallopt's parameter (malloc.h)


@functools.cache
def _libc():
    if not sys.platform.startswith("linux"):
        return None
    try:
        libc = ctypes.CDLL("libc.so.6")
    except OSError:
        return None
    return libc if hasattr(libc, "malloc_trim") and hasattr(libc, "mallopt") else None


def limit_arenas(arenas: int = ARENAS) -> bool:
    """At most ``arenas`` malloc arenas for the threads made from now on; True if set."""
    libc = _libc()
    return bool(libc is not None and libc.mallopt(_M_ARENA_MAX, int(arenas)))


def trim() -> bool:
    """Give the allocator's free pages back to the system; True if some were."""
    libc = _libc()
    return bool(libc is not None and libc.malloc_trim(0))
