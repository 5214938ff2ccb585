"""Shared fixtures: one off-screen renderer per test session (EGL, llvmpipe here)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared"


@pytest.fixture(scope="session")
def renderer():
    """A 160x160 off-screen renderer reused by the GPU tests."""
    from vislight.render.offscreen import OffscreenRenderer

    r = OffscreenRenderer((160, 160))
    yield r
    r.close()


def sphere_pixels(size: int, scale: float, inner: float = 0.97):
    """Pixel centres of an orthographic front view of the unit sphere.

    Returns the (row, col) index arrays and the analytic normals of the
    pixels whose centre lies within ``inner`` of the silhouette radius.
    ``scale`` is the camera's parallel scale (half the view height).
    """
    c = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    x = c[None, :] * scale
    y = -c[:, None] * scale  # row 0 is the top
    xx, yy = np.broadcast_arrays(x, y)
    r2 = xx**2 + yy**2
    inside = r2 < inner**2
    rows, cols = np.nonzero(inside)
    n = np.stack([xx[inside], yy[inside], np.sqrt(1.0 - r2[inside])], axis=-1)
    return rows, cols, n


@pytest.fixture
def plugin_path(tmp_path, monkeypatch):
    """Make a folder importable and visible to importlib.metadata; returns a writer of plugins."""
    monkeypatch.syspath_prepend(str(tmp_path))

    def write(dist: str, module: str, source: str, entry_points: dict[str, str]):
        (tmp_path / f"{module}.py").write_text(source)
        info = tmp_path / f"{dist}-0.1.dist-info"
        info.mkdir()
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1\n")
        lines = ["[vislight.models]"] + [f"{k} = {v}" for k, v in entry_points.items()]
        (info / "entry_points.txt").write_text("\n".join(lines) + "\n")
        return tmp_path

    return write
