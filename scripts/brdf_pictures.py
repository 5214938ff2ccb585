#!/usr/bin/env python3
"""The README picture of the BRDF plots: docs/brdf-plots.png (run: .venv/bin/python
scripts/brdf_pictures.py).

Phong (left view's colour) against normalised Ward (right view's colour), light at 45
degrees: polar, 3D lobe, albedo, theta_h and the theta_h/theta_d slices with their
difference, drawn by vislight.analysis.brdf_figures (what ``vislight plot`` writes).
"""

from __future__ import annotations

import io
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

from vislight.analysis.brdf_albedo import albedo  # noqa: E402
from vislight.analysis.brdf_figures import (  # noqa: E402
    draw_albedo,
    draw_lobe,
    draw_polar,
    draw_slice,
    draw_theta_h,
)
from vislight.analysis.brdf_plots import Brdf, lobe, polar, shown, slice_grid, theta_h_curve  # noqa: E402
from vislight.files import atomic_write  # noqa: E402
from vislight.models import default_registry  # noqa: E402

THETA_IN = 45.0


def main() -> None:
    reg = default_registry()
    material = {"kd": (0.3, 0.3, 0.3), "ks": (0.6, 0.6, 0.6)}
    brdfs = [
        Brdf.of(reg.get("phong"), {"shininess": 40.0}, material),
        Brdf.of(reg.get("ward"), {"form": "normalized", "alpha": 0.15}, material),
    ]
    fig = Figure(figsize=(13.0, 7.2), dpi=100, layout="constrained")
    grid = fig.add_gridspec(2, 4)
    draw_polar(fig.add_subplot(grid[0, 0], projection="polar"),
               [polar(b, THETA_IN) for b in brdfs], THETA_IN, log=True)  # fmt: skip
    draw_lobe(fig.add_subplot(grid[0, 1], projection="3d"),
              [lobe(b, THETA_IN, frequency=24) for b in brdfs], log=True)  # fmt: skip
    draw_albedo(fig.add_subplot(grid[0, 2]), [albedo(b) for b in brdfs])
    draw_theta_h(fig.add_subplot(grid[0, 3]), [theta_h_curve(b, THETA_IN) for b in brdfs],
                 THETA_IN, log=True)  # fmt: skip
    slices = [slice_grid(b) for b in brdfs]
    values = [shown(s.values, log=True) for s in slices]
    top = max(float(v.max()) for v in values)
    for k, (s, v) in enumerate(zip(slices, values)):
        im = draw_slice(fig.add_subplot(grid[1, k]), s, values=v, vmin=0, vmax=top,
                        title=f"{s.label}: log\u2081\u2080(f + 1)")  # fmt: skip
    fig.colorbar(im, ax=fig.axes[-2:], shrink=0.8)
    diff = values[1] - values[0]
    lim = float(abs(diff).max())
    im = draw_slice(fig.add_subplot(grid[1, 2]), slices[0], values=diff, cmap="RdBu_r",
                    vmin=-lim, vmax=lim, title="Ward \u2212 Phong (log scale)")  # fmt: skip
    fig.colorbar(im, ax=fig.axes[-1], shrink=0.8)
    fig.suptitle("vislight plot: Phong (shininess 40) and normalised Ward (alpha 0.15), "
                 "kd 0.3, ks 0.6, light at 45\u00b0; slices at \u03c6d = 90\u00b0")  # fmt: skip
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    out = atomic_write(ROOT / "docs" / "brdf-plots.png", buf.getvalue())
    print(f"wrote {out.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
