#!/usr/bin/env python3
"""Make the built-in asset files in ``assets/`` (deterministic, no downloads).

* ``rock.obj``: an icosphere displaced by fractal noise, with normals and UVs.
* ``planet.png``: an equirectangular Earth-like albedo (oceans, land, ice).
* ``planet_specular.png``: its specular map (oceans shine, land does not).

Run ``python scripts/make_assets.py``; the outputs are committed.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from vislight.files import atomic_write  # noqa: E402
from vislight.render.imageio import write_png  # noqa: E402


def noise3(p: np.ndarray, octaves: int, seed: int) -> np.ndarray:
    """Smooth fractal noise on points ``p`` (N x 3): sums of random plane waves."""
    rng = np.random.default_rng(seed)
    out = np.zeros(len(p))
    amp, freq = 1.0, 1.5
    for _ in range(octaves):
        for _ in range(6):
            d = rng.normal(size=3)
            d /= np.linalg.norm(d)
            out += amp * np.sin(freq * p @ d + rng.uniform(0, 2 * math.pi))
        amp *= 0.5
        freq *= 2.0
    return out / 6.0


def icosphere(subdivisions: int):
    t = (1 + 5**0.5) / 2
    v = [
        (-1, t, 0),
        (1, t, 0),
        (-1, -t, 0),
        (1, -t, 0),
        (0, -1, t),
        (0, 1, t),
        (0, -1, -t),
        (0, 1, -t),
        (t, 0, -1),
        (t, 0, 1),
        (-t, 0, -1),
        (-t, 0, 1),
    ]
    f = [
        (0, 11, 5),
        (0, 5, 1),
        (0, 1, 7),
        (0, 7, 10),
        (0, 10, 11),
        (1, 5, 9),
        (5, 11, 4),
        (11, 10, 2),
        (10, 7, 6),
        (7, 1, 8),
        (3, 9, 4),
        (3, 4, 2),
        (3, 2, 6),
        (3, 6, 8),
        (3, 8, 9),
        (4, 9, 5),
        (2, 4, 11),
        (6, 2, 10),
        (8, 6, 7),
        (9, 8, 1),
    ]
    verts = [np.array(x, float) / np.linalg.norm(x) for x in v]
    for _ in range(subdivisions):
        cache: dict[tuple[int, int], int] = {}

        def mid(a: int, b: int, cache: dict = cache) -> int:
            key = (min(a, b), max(a, b))
            if key not in cache:
                m = verts[a] + verts[b]
                verts.append(m / np.linalg.norm(m))
                cache[key] = len(verts) - 1
            return cache[key]

        nf = []
        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            nf += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = nf
    return np.array(verts), np.array(f)


def make_rock(path: Path) -> None:
    from vislight.render.meshes import spherical_uv, vertex_normals

    dirs, faces = icosphere(5)
    r = 1.0 + 0.28 * noise3(dirs * 1.1, 5, seed=7)
    pts = dirs * r[:, None] * np.array([1.15, 0.8, 0.95])
    # Flatten the bottom a little, as a rock resting on the ground.
    pts[:, 1] = np.maximum(pts[:, 1], -0.6 + 0.05 * pts[:, 1])
    normals = vertex_normals(pts, faces)
    uv = spherical_uv(pts)
    lines = ["# vislight built-in rock: made by scripts/make_assets.py"]
    lines += [f"v {x:.5f} {y:.5f} {z:.5f}" for x, y, z in pts]
    lines += [f"vt {u:.5f} {v:.5f}" for u, v in uv]
    lines += [f"vn {x:.5f} {y:.5f} {z:.5f}" for x, y, z in normals]
    lines += [f"f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}" for a, b, c in faces + 1]
    atomic_write(path, "\n".join(lines) + "\n")


def make_planet(albedo_path: Path, spec_path: Path, w: int = 1024, h: int = 512) -> None:
    # Texel centres -> directions on the unit sphere, matching vislight.meshes.uv_sphere.
    u = (np.arange(w) + 0.5) / w
    v = (np.arange(h) + 0.5) / h
    uu, vv = np.meshgrid(u, v)
    phi = 2 * math.pi * uu - math.pi
    theta = math.pi * (1.0 - vv)
    d = np.stack(
        [np.sin(theta) * np.sin(phi), np.cos(theta), np.sin(theta) * np.cos(phi)], -1
    ).reshape(-1, 3)
    height = noise3(d * 1.3, 6, seed=3).reshape(h, w)
    land = height > 0.05
    lat = np.abs(np.cos(theta))
    ocean = np.stack(
        [0.02 + 0.05 * (height + 1), 0.10 + 0.12 * (height + 1), 0.35 + 0.15 * (height + 1)], -1
    )
    t = np.clip((height - 0.05) * 2.5, 0, 1)[..., None]
    green = np.array([0.16, 0.36, 0.10])
    brown = np.array([0.45, 0.36, 0.20])
    landc = green * (1 - t) + brown * t
    img = np.where(land[..., None], landc, ocean)
    ice = lat > 0.86 + 0.05 * noise3(d * 3.0, 3, seed=11).reshape(h, w)
    img = np.where(ice[..., None], np.array([0.92, 0.94, 0.96]), img)
    # Row 0 of a PNG is the top of the image, i.e. texture coordinate v = 1.
    albedo = np.round(np.clip(img[::-1], 0, 1) * 255).astype(np.uint8)
    spec = np.where(land | ice, 0.08, 1.0)[::-1]
    write_png(albedo_path, albedo)
    write_png(spec_path, np.round(np.repeat(spec[..., None], 3, -1) * 255).astype(np.uint8))


def main() -> None:
    out = ROOT / "assets"
    out.mkdir(exist_ok=True)
    make_rock(out / "rock.obj")
    make_planet(out / "planet.png", out / "planet_specular.png")
    for f in sorted(out.iterdir()):
        print(f"{f.relative_to(ROOT)}  {f.stat().st_size // 1024} KiB")


if __name__ == "__main__":
    main()
