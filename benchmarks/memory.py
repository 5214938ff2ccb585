#!/usr/bin/env python3
"""The app's memory over a long scripted session: does it stay bounded?

Usage::

    .venv/bin/python benchmarks/memory.py [--minutes 3] [--json memory.json] [--trace]

Runs the real window (``make_window``, as ``vislight`` builds it; fresh ``$HOME``, under
Xvfb when there is no display) and repeats, until ``--minutes`` have passed, the cycle a
user's long session goes through (issue 23: "445 MB after start, 1.93 GB after a 27-minute
session"):

- both views switched through the registered models;
- the right view shown a measured material (the next one of the catalogue each cycle);
- the environment set to the sky, a constant colour (another one each cycle) and an image
  file (another one each cycle), then none;
- the mesh switched to the next built-in one;
- the BRDF dock opened, its polar, 3D lobe and slice tabs drawn, closed;
- the cost panel opened, every fourth cycle a small study run in it (lambert, phong;
  48 px, 4 spp), closed.

The process's resident memory (``/proc/self/statm``) is read after every cycle. The row:
the RSS after the first minute, at the end, their ratio (issue 23's bound: <= 1.3) and the
least-squares growth per cycle over the second half. ``--trace`` also prints the Python
allocations (``tracemalloc``) that grew most between the first minute and the end.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(1, str(ROOT / "benchmarks"))

from _display import rerun_under_xvfb  # noqa: E402

#: Issue 23's bound: the end's RSS at most this many times that after the first minute.
GOAL = 1.3
WINDOW = (1366, 740)


def rss_mb() -> float:
    """This process's resident set (MB)."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def write_hdr(path: Path, colour: tuple[float, float, float], rows: int = 32) -> Path:
    """A small lat-long Radiance RGBE image, flat scanlines: a gradient tinted ``colour``."""
    import numpy as np

    w = 2 * rows
    v = np.linspace(1.0, 0.05, rows)[:, None, None] * np.asarray(colour)[None, None, :]
    rgb = np.broadcast_to(v, (rows, w, 3)).astype(np.float64)
    m = np.max(rgb, axis=-1)
    e = np.ceil(np.log2(np.maximum(m, 1e-30)))
    scale = np.where(m > 1e-30, 256.0 / np.exp2(e), 0.0)
    px = np.zeros((rows, w, 4), np.uint8)
    px[..., :3] = np.clip(rgb * scale[..., None], 0, 255).astype(np.uint8)
    px[..., 3] = np.where(m > 1e-30, e + 128, 0).astype(np.uint8)
    head = f"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {rows} +X {w}\n".encode()
    path.write_bytes(head + px.tobytes())
    return path


def _settle(app, seconds: float) -> None:
    t_end = time.time() + seconds
    while time.time() < t_end:
        app.processEvents()
        time.sleep(0.005)


def _until(app, test, timeout: float = 120.0) -> bool:
    t_end = time.time() + timeout
    while time.time() < t_end:
        app.processEvents()
        if test():
            return True
        time.sleep(0.005)
    return False


class Session:
    """The scripted session on one window (each :meth:`cycle` one round of the issue's
    session)."""

    def __init__(self, app, win, tmp: Path) -> None:
        from vislight.app.materials import show_measured
        from vislight.models import measured_data
        from vislight.scene.assets import BUILTIN_MESHES

        self.app, self.win, self.tmp = app, win, tmp
        self.show_measured = show_measured
        self.materials = [m.name for m in measured_data.materials()]
        self.models = [n for n in win.registry.names() if n != "measured"]
        self.meshes = list(BUILTIN_MESHES)
        self.n = 0

    def cycle(self, study: bool) -> None:
        from vislight.scene.environment import Environment

        app, win, m, k = self.app, self.win, self.win.model, self.n
        self.n += 1
        for i, name in enumerate(self.models):
            win.guard(m.set_model, "left", name)
            win.guard(m.set_model, "right", self.models[(i + k + 1) % len(self.models)])
            _settle(app, 0.05)
        win.guard(self.show_measured, m, "right", self.materials[k % len(self.materials)])
        _settle(app, 0.3)
        win.guard(m.set_model, "right", "phong")
        c = ((k % 7 + 1) / 8.0, 0.5, 1.0 - (k % 5) / 6.0)
        hdr = write_hdr(self.tmp / f"env{k}.hdr", c)
        for env in (Environment("sky"), Environment("constant", color=c),
                    Environment("file", file=str(hdr))):  # fmt: skip
            win.guard(m.set_environment, env)
            _settle(app, 0.6)
        win.guard(m.set_environment, None)
        hdr.unlink()
        win.guard(m.set_mesh, self.meshes[k % len(self.meshes)])
        _settle(app, 0.2)
        win.action_brdf.trigger()
        panel = win.brdf_panel
        _until(app, lambda: panel is not None and panel.draws["polar"] > 0, 30)
        for tab in (panel.lobe, panel.slice):
            before = sum(panel.draws.values())
            panel.tabs.setCurrentWidget(tab)
            _until(app, lambda b=before: sum(panel.draws.values()) > b, 30)
        panel.tabs.setCurrentIndex(0)
        win.action_brdf.trigger()  # closed
        win.action_cost.trigger()
        if study:
            cp = win.cost_panel
            cp.models.setText("lambert,phong")
            cp.size.setValue(32)
            cp.spp.setValue(4)
            cp.frames.setValue(2)
            cp.start()
            _until(app, lambda: cp.job is None, 300)
        win.action_cost.trigger()
        _settle(app, 0.2)


def child(args) -> dict:
    import gc
    import tracemalloc

    from qtpy import QtWidgets

    from vislight.ui.launch import make_window

    if args.trace:
        tracemalloc.start(8)
    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication(["vislight"])
    win = make_window(user_plugins=False)
    win.resize(*WINDOW)
    win.show()
    _until(app, lambda: win.shown_once and all(v.render_count for v in win.views.values()))
    _settle(app, 0.5)
    t0 = time.time()
    start = rss_mb()
    rows, minute, snap = [], None, None
    with tempfile.TemporaryDirectory() as tmp:
        session = Session(app, win, Path(tmp))
        while time.time() - t0 < args.minutes * 60 or len(rows) < 2:
            session.cycle(study=session.n % 4 == 1)
            gc.collect()
            rows.append((time.time() - t0, rss_mb()))
            print(f"cycle {len(rows):3d}  {rows[-1][0]:7.1f} s  {rows[-1][1]:7.1f} MB",
                  file=sys.stderr, flush=True)  # fmt: skip
            if minute is None and rows[-1][0] >= 60.0:
                minute = rows[-1][1]
                if args.trace:
                    snap = tracemalloc.take_snapshot()
    top = []
    if args.trace and snap is not None:
        for stat in tracemalloc.take_snapshot().compare_to(snap, "traceback")[:12]:
            top.append(f"{stat.size_diff / 2**20:+.2f} MB {stat.count_diff:+d}: "
                       + " < ".join(str(f) for f in stat.traceback[:4]))  # fmt: skip
    if minute is None:
        minute = rows[0][1]
    half = rows[len(rows) // 2 :]
    slope = 0.0
    if len(half) >= 2:
        import numpy as np

        n = np.arange(len(half), dtype=float)
        slope = float(np.polyfit(n, [r for _, r in half], 1)[0])
    return {
        "minutes": (time.time() - t0) / 60.0,
        "cycles": len(rows),
        "rss_start_mb": start,
        "rss_minute_mb": minute,
        "rss_end_mb": rows[-1][1],
        "rss_max_mb": max(r for _, r in rows),
        "ratio": rows[-1][1] / minute,
        "growth_mb_per_cycle_second_half": slope,
        "rss_by_cycle": rows,
        "top_python_growth": top,
        "errors": list(win.errors),  # what the window reported (none expected)
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=3.0, help="session length (3)")
    ap.add_argument("--json", default=None, help="write the row here")
    ap.add_argument("--trace", action="store_true", help="tracemalloc's top growth too")
    args = ap.parse_args(argv)
    status = rerun_under_xvfb()
    if status is not None:
        return status
    home = tempfile.mkdtemp(prefix="vislight-bench-home-")
    os.environ.update(HOME=home, XDG_CONFIG_HOME=f"{home}/.config",
                      XDG_CACHE_HOME=f"{home}/.cache", XDG_DATA_HOME=f"{home}/.local/share")  # fmt: skip
    os.environ.pop("VISLIGHT_PLUGINS", None)
    row = child(args)
    ok = "meets" if row["ratio"] <= GOAL else "MISSES"
    print(f"{'session':>10} {'cycles':>6} {'start':>8} {'1 min':>8} {'end':>8} {'max':>8} "
          f"{'end/1min':>8}  goal <= {GOAL}")  # fmt: skip
    print(f"{row['minutes']:8.1f} m {row['cycles']:6d} {row['rss_start_mb']:6.0f}MB "
          f"{row['rss_minute_mb']:6.0f}MB {row['rss_end_mb']:6.0f}MB {row['rss_max_mb']:6.0f}MB "
          f"{row['ratio']:8.2f}  {ok}; {row['growth_mb_per_cycle_second_half']:+.1f} MB/cycle "
          "over the second half")  # fmt: skip
    if row["errors"]:
        print(f"the window reported {len(row['errors'])} errors, the first: {row['errors'][0]}")
    for line in row["top_python_growth"]:
        print("  " + line)
    if args.json:
        from vislight.files import atomic_write

        atomic_write(Path(args.json), json.dumps(row, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    os._exit(main())  # (no teardown of the VTK windows at exit)
