#!/usr/bin/env python3
"""Make ``assets/rock_normal.png``: a tangent-space normal map of a bumpy rock surface.

A height field of fractal noise (tileable: sums of periodic waves) is
differentiated; the normal ``normalize(-dh/du, -dh/dv, 1)`` is written as
RGB = (n + 1) / 2, the usual encoding. Deterministic, no downloads; the output
is committed. Run ``python scripts/make_normal_map.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from vislight.render.imageio import write_png  # noqa: E402


def height(size: int, seed: int = 7, octaves: int = 5) -> np.ndarray:
    """A tileable height field in [0, 1], size x size."""
    rng = np.random.default_rng(seed)
    t = np.arange(size) / size * 2 * np.pi
    u, v = np.meshgrid(t, t)
    h = np.zeros((size, size))
    amp = 1.0
    for o in range(octaves):
        for _ in range(6):
            kx, ky = rng.integers(-(2 ** (o + 1)), 2 ** (o + 1) + 1, size=2)
            h += amp * np.sin(kx * u + ky * v + rng.uniform(0, 2 * np.pi))
        amp *= 0.5
    return (h - h.min()) / (h.max() - h.min())


def normal_map(h: np.ndarray, strength: float = 6.0) -> np.ndarray:
    """RGB uint8 tangent-space normals of a height field (periodic differences)."""
    size = h.shape[0]
    dhdu = (np.roll(h, -1, axis=1) - np.roll(h, 1, axis=1)) * size / 2 / size * strength
    dhdv = (np.roll(h, -1, axis=0) - np.roll(h, 1, axis=0)) * size / 2 / size * strength
    n = np.stack([-dhdu * size / 16, -dhdv * size / 16, np.ones_like(h)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return np.round((n + 1.0) / 2.0 * 255.0).astype(np.uint8)


def main() -> int:
    out = ROOT / "assets" / "rock_normal.png"
    write_png(out, normal_map(height(256)))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
