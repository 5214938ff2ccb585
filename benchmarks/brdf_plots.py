"""How long the BRDF dock takes to follow a slider: one update of each plot, in the real window.

Usage::

    .venv/bin/python benchmarks/brdf_plots.py [--rounds 20] [--json benchmarks/brdf_plots.json]

Without a display the script runs itself under ``xvfb-run``. It opens the app's main window
(1400 x 1000) with the BRDF dock shown, Phong in the left view and normalised Ward in the
right, and times configurations round-robin (each round in a rotated order, so that every
configuration meets the machine's ups and downs alike):

``<tab>``
    What a slider step costs the dock: ``AppModel.set_params`` of the left view's value (the
    document, both views' uniforms; their frames are rendered later by the event loop and
    are not counted), then the dock's redraw of that tab -- both models evaluated through
    their NumPy twins, the plot items' data replaced -- and a synchronous repaint of the
    plot widget (``grab()``: the plot drawn into a pixmap, as the screen's backing store
    gets it).
``albedo (at rest)``
    The refined albedo drawn once the slider rests (:data:`~vislight.ui.brdf_dock.FULL_SAMPLES`
    directions per angle; ``albedo`` itself is the live estimate, ``LIVE_SAMPLES``).

The issue asks for a polar or albedo update within 50 ms on this 2-core machine. The table
gives the median and the 10th-90th percentile spread in milliseconds, wall clock and (``dock
CPU``) the process's CPU time of the same span: the machine's cores are shared with other
work, and the CPU time is what the update costs whatever else runs. The JSON has every
sample and the load average.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

from _display import rerun_under_xvfb

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def _percentile(xs, q):
    xs = sorted(xs)
    k = (len(xs) - 1) * q
    lo, hi = int(k), min(int(k) + 1, len(xs) - 1)
    return xs[lo] + (xs[hi] - xs[lo]) * (k - lo)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=20)
    ap.add_argument("--json", default=str(ROOT / "benchmarks" / "brdf_plots.json"))
    args = ap.parse_args()
    rc = rerun_under_xvfb()
    if rc is not None:
        return rc

    from qtpy import QtCore, QtWidgets

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication([])
    from vislight.ui import brdf_dock
    from vislight.ui.main_window import QtMainWindow

    tmp = Path(tempfile.mkdtemp(prefix="brdf-bench-"))
    settings = QtCore.QSettings(str(tmp / "settings.ini"), QtCore.QSettings.IniFormat)
    win = QtMainWindow(settings=settings, autosave_dir=tmp / "autosave", user_plugins=False)
    win.resize(1400, 1000)
    win.show()
    win.brdf_dock.show()
    for _ in range(20):
        app.processEvents()
    m = win.model
    m.set_model("left", "phong")
    m.set_model("right", "ward")
    m.set_params("right", form="normalized")
    panel = win.brdf_panel
    panel._live = False

    def settle():
        for _ in range(5):
            app.processEvents()
        panel._timer.stop()
        panel._refine.stop()

    step = [0]

    def update(tab: str, samples: int | None = None):
        panel.tabs.setCurrentIndex(brdf_dock.TABS.index(tab))
        settle()
        step[0] += 1
        value = 20.0 + (step[0] % 40)
        t0 = time.perf_counter()
        m.set_params("left", shininess=value)
        t1 = time.perf_counter()
        c1 = time.process_time()
        panel.redraw(tab, samples)
        t2 = time.perf_counter()
        plot = panel.plots[tab]
        if tab != "lobe":  # the lobe's PyVista view renders in redraw
            plot.grab()  # paints the plot synchronously, into a pixmap
        t3 = time.perf_counter()
        c3 = time.process_time()
        settle()
        return {"total": (t3 - t0) * 1e3, "document": (t1 - t0) * 1e3,
                "compute+data": (t2 - t1) * 1e3, "paint": (t3 - t2) * 1e3,
                "dock": (t3 - t1) * 1e3, "dock CPU": (c3 - c1) * 1e3}  # fmt: skip

    configs = {
        "polar": lambda: update("polar"),
        "albedo": lambda: update("albedo", brdf_dock.LIVE_SAMPLES),
        "albedo (at rest)": lambda: update("albedo", brdf_dock.FULL_SAMPLES),
        "theta-h": lambda: update("theta-h"),
        "slice": lambda: update("slice"),
        "lobe": lambda: update("lobe"),
    }
    names = list(configs)
    for name in names:  # warm up: the lobe's render window, caches
        configs[name]()
    samples = {n: [] for n in names}
    for r in range(args.rounds):
        order = names[r % len(names) :] + names[: r % len(names)]
        for name in order:
            samples[name].append(configs[name]())
    win.close()
    app.processEvents()

    rows = []
    parts = ("dock", "dock CPU", "compute+data", "paint", "document", "total")
    print("median (p10-p90) ms of one update; dock = compute+data + paint (wall clock); dock CPU: "
          "the same span in this process's CPU time; document = AppModel.set_params")  # fmt: skip
    print(f"{'update':<17}" + "".join(f"{p:>20}" for p in parts) + "  samples/angle")
    n = {"albedo": brdf_dock.LIVE_SAMPLES, "albedo (at rest)": brdf_dock.FULL_SAMPLES}
    for name in names:
        row = {"config": name, "samples_per_angle": n.get(name)}
        cells = []
        for part in parts:
            xs = [x[part] for x in samples[name]]
            row[part] = {"median_ms": statistics.median(xs), "p10_ms": _percentile(xs, 0.1),
                         "p90_ms": _percentile(xs, 0.9), "samples_ms": xs}  # fmt: skip
            cells.append(f"{row[part]['median_ms']:.1f} ({row[part]['p10_ms']:.0f}-"
                         f"{row[part]['p90_ms']:.0f})")  # fmt: skip
        rows.append(row)
        print(f"{name:<17}" + "".join(f"{c:>20}" for c in cells) + f"  {n.get(name, '')}")
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    doc = {
        "benchmark": "brdf_plots",
        "rounds": args.rounds,
        "models": {"left": "phong", "right": "ward (normalized)"},
        "machine": {
            "cpus": os.cpu_count(),
            "python": platform.python_version(),
            "platform": platform.platform(),
        },  # fmt: skip
        "load_average": load,
        "results": rows,
    }
    out = Path(args.json)
    from vislight.files import atomic_write

    atomic_write(out, json.dumps(doc, indent=1) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
