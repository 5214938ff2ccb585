"""Why the BRDF dock draws with pyqtgraph: one polar update in matplotlib and in pyqtgraph.

Usage::

    .venv/bin/python benchmarks/brdf_plot_libraries.py [--rounds 20] [--json FILE]

Without a display it runs itself under ``xvfb-run``. The same two polar curves (Phong and
normalised Ward, 361 points each, a new incident angle every round) on a 1400 x 450 pixel
plot, configurations interleaved in each round:

``matplotlib full redraw``
    what any change of scale needs: the polar axes cleared and drawn again (Agg).
``matplotlib blit``
    the background restored and only the two curves drawn (Agg buffer only: no copy to a Qt
    widget yet), valid only while the scale stays.
``pyqtgraph``
    the dock's :class:`vislight.ui.brdf_plots.PolarPlot`: ``setData`` and the whole widget
    painted (``grab()``); ``pyqtgraph, new scale`` with its rings and range redone too.

Prints median and 10th-90th percentile in ms and writes JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from _display import rerun_under_xvfb

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=20)
    ap.add_argument("--json", default=str(ROOT / "benchmarks" / "brdf_plot_libraries.json"))
    args = ap.parse_args()
    rc = rerun_under_xvfb()
    if rc is not None:
        return rc

    from qtpy import QtWidgets

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication([])
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from vislight.analysis.brdf_figures import draw_polar
    from vislight.analysis.brdf_plots import LUMINANCE, Brdf, polar
    from vislight.files import atomic_write
    from vislight.models import default_registry
    from vislight.ui.brdf_plots import PolarPlot

    reg = default_registry()
    brdfs = [Brdf.of(reg.get("phong")), Brdf.of(reg.get("ward"), {"form": "normalized"})]
    fig = Figure(figsize=(14, 4.5), dpi=100)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_subplot(projection="polar")
    draw_polar(ax, [polar(b, 30) for b in brdfs], 30)
    canvas.draw()
    background = canvas.copy_from_bbox(ax.bbox)
    widget = PolarPlot()
    widget.resize(1400, 450)
    widget.show()
    for _ in range(10):
        app.processEvents()

    def full(res, t):
        ax.clear()
        draw_polar(ax, res, t)
        canvas.draw()

    def blit(res, t):
        canvas.restore_region(background)
        for line, c in zip(ax.lines[:2], res):
            line.set_data(np.radians(c.x_deg), c.values @ LUMINANCE)
            ax.draw_artist(line)
        canvas.blit(ax.bbox)

    def pg(res, t):
        widget.show_results(res, t)
        widget.grab()

    def pg_new(res, t):
        widget.reset_scale()
        pg(res, t)

    configs = {"matplotlib full redraw": full, "matplotlib blit": blit, "pyqtgraph": pg,
               "pyqtgraph, new scale": pg_new}  # fmt: skip
    names = list(configs)
    times = {n: [] for n in names}
    for r in range(args.rounds):
        t = 20.0 + r % 40
        res = [polar(b, t) for b in brdfs]
        for name in names[r % len(names) :] + names[: r % len(names)]:
            t0 = time.perf_counter()
            configs[name](res, t)
            times[name].append((time.perf_counter() - t0) * 1000.0)
    widget.close()
    rows = []
    print(f"{'polar update':<24} {'median ms':>10} {'p10':>8} {'p90':>8}")
    for name in names:
        xs = sorted(times[name])
        row = {"config": name, "median_ms": statistics.median(xs),
               "p10_ms": xs[len(xs) // 10], "p90_ms": xs[(9 * len(xs)) // 10], "samples_ms": xs}  # fmt: skip
        rows.append(row)
        print(f"{name:<24} {row['median_ms']:>10.1f} {row['p10_ms']:>8.1f} {row['p90_ms']:>8.1f}")
    load = os.getloadavg()
    print(f"load average {load[0]:.1f} on {os.cpu_count()} cores")
    doc = {"benchmark": "brdf_plot_libraries", "rounds": args.rounds, "load_average": load,
           "cpus": os.cpu_count(), "results": rows}  # fmt: skip
    atomic_write(args.json, json.dumps(doc, indent=1) + "\n")
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
