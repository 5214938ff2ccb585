#!/usr/bin/env python3
"""Make ``assets/rock_normal.png``: a tangent-space normal map of a bumpy rock surface.

A height field of band-limited fractal noise (tileable: built in the frequency
domain) is differentiated exactly; the normal ``normalize(-dh/du, -dh/dv, 1)`` is written as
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


def height(size: int, seed: int = 7, slope: float = 3.2, cutoff: float = 24.0) -> np.ndarray:
    """A tileable height field in [0, 1], size x size: random phases with a power-law spectrum
    (amplitude ~ f^-slope/2), smoothly cut off above ``cutoff`` cycles per tile so that no
    feature is finer than a few texels (no staircases when the map is magnified)."""
    rng = np.random.default_rng(seed)
    f = np.fft.fftfreq(size) * size
    fx, fy = np.meshgrid(f, f)
    r = np.hypot(fx, fy)
    amp = np.where(r > 0, np.maximum(r, 1.0) ** (-slope / 2), 0.0) * np.exp(-((r / cutoff) ** 2))
    spec = amp * np.exp(2j * np.pi * rng.random((size, size)))
    h = np.fft.ifft2(spec).real
    return (h - h.min()) / (h.max() - h.min())


def normal_map(h: np.ndarray, strength: float = 5.0) -> np.ndarray:
    """RGB uint8 tangent-space normals of a height field: its exact periodic derivatives
    (spectral), ``normalize(-dh/du, -dh/dv, 1)``."""
    size = h.shape[0]
    f = np.fft.fftfreq(size) * 2 * np.pi  # radians per texel
    H = np.fft.fft2(h)
    dhdu = np.fft.ifft2(H * 1j * f[None, :]).real * size / 64
    # +v is up the image (row 0 is its top, v = 1): minus the derivative along the rows
    dhdv = -np.fft.ifft2(H * 1j * f[:, None]).real * size / 64
    n = np.stack([-strength * dhdu, -strength * dhdv, np.ones_like(h)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return np.round((n + 1.0) / 2.0 * 255.0).astype(np.uint8)


def main() -> int:
    out = ROOT / "assets" / "rock_normal.png"
    write_png(out, normal_map(height(512)))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
