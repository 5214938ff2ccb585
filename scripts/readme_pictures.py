#!/usr/bin/env python3
"""Render the README pictures into docs/, sRGB-encoded (run: .venv/bin/python
scripts/readme_pictures.py)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from vislight.render.imageio import write_png  # noqa: E402
from vislight.render.offscreen import OffscreenRenderer  # noqa: E402
from vislight.scene.document import Scene  # noqa: E402
from vislight.scene.lights import Light  # noqa: E402

PANELS = [
    ("torus", "lambert", {}, "iso"),
    ("torus", "oren-nayar", {}, "iso"),
    ("planet", "phong", {"shininess": 40.0}, "front"),
    ("rock", "minnaert", {"k": 1.4}, "front"),
    ("cube", "ward", {"alpha": 0.15}, "iso"),
    ("sphere", "wrap", {"wrap": 0.8}, "front"),
]


def main() -> None:
    tiles = []
    with OffscreenRenderer((320, 320)) as r:
        for mesh, model, params, view in PANELS:
            r.load(
                Scene.single(
                    mesh=mesh,
                    model=model,
                    params=params,
                    view=view,
                    lights=[Light("point", color=(1.0, 0.97, 0.92))],
                )
            )
            tiles.append(r.render().rgb8("srgb"))  # as a PNG is viewed
    gap = np.full((320, 4, 3), 30, np.uint8)
    row1 = np.concatenate([tiles[0], gap, tiles[1], gap, tiles[2]], axis=1)
    row2 = np.concatenate([tiles[3], gap, tiles[4], gap, tiles[5]], axis=1)
    img = np.concatenate([row1, np.full((4, row1.shape[1], 3), 30, np.uint8), row2], axis=0)
    out = write_png(ROOT / "docs" / "models.png", img)
    print(f"wrote {out.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
