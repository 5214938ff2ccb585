"""vislight.app.memory: the pages a fragmented heap holds free go back to the system."""

from __future__ import annotations

import ctypes
import os
import sys

import pytest

from vislight.app import memory

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's malloc")


def rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def test_a_fragmented_heap_is_given_back():
    """100 MB in 4 kB blocks freed but one in 64: the heap cannot shrink from its top (glibc's
    own trimming), malloc_trim gives the free pages between the kept blocks back."""
    libc = ctypes.CDLL("libc.so.6")
    libc.malloc.restype = ctypes.c_void_p
    libc.free.argtypes = [ctypes.c_void_p]
    blocks = []
    for _ in range(25600):
        p = libc.malloc(4096)
        ctypes.memset(p, 1, 4096)  # touched: resident
        blocks.append(p)
    kept = blocks[63::64]
    for i, p in enumerate(blocks):
        if i % 64 != 63:
            libc.free(p)
    before = rss_mb()
    assert memory.trim()
    after = rss_mb()
    for p in kept:
        libc.free(p)
    assert before - after > 50, f"{before:.0f} MB -> {after:.0f} MB"


def test_the_arenas_are_limited():
    assert memory.limit_arenas(memory.ARENAS)
