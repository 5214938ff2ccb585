#!/usr/bin/env python3
"""The app as a user meets it: camera drag, start-up, many lights, a big mesh, difference mode.

Usage::

    .venv/bin/python benchmarks/app.py [--rows drag,startup,lights,ply,difference]
                                       [--rounds 5] [--json app.json]

Runs the real app (``QtMainWindow`` as ``vislight`` builds it) under the
display it finds, or under an Xvfb server of its own (1920 x 1080) when there is
none. Every measurement runs in a fresh child process (``--child ROW``) with a
fresh ``$HOME`` (no settings, autosaves or user plugins) and Mesa's shader disk
cache off, so every run compiles its shaders as a first start does. Rounds of
paired rows alternate (1 light, 100 lights, 1 light, ...). Each row prints its
median with a bootstrap 95 % interval and the goal of issue 16:

``drag``
    one mouse-move of a left-button drag in the left view, both views re-rendered
    (327,680-face icosphere, 1500 x 860 window): ms per move event, handled to the
    end (the event, the left frame, the linked right frame, queued work);
``startup``
    ``vislight`` with no arguments, from the process start to the first frame of
    both views (phases: Python and the CLI imported, window built and shown; the process's CPU
    time to the first frame, its threads included: steadier than wall time on a shared machine);
``lights``
    opening a session of 100 point lights (``--lights``; at most
    ``vislight.scene.limits.MAX_LIGHTS``, 100) against one of
    1 light (the same torus): from ``make_window(session=...)`` to both views' first
    checked frame;
``ply``
    reading a 3,000,000-triangle binary PLY (``load_mesh``, as the app does): seconds
    and the process's peak RSS; and the app opening it (``vislight --mesh FILE``, to
    both first frames);
``difference``
    difference mode on the icosphere: the first refresh and each refresh after a
    camera move, against one view's frame in the same process;
``loop``
    the longest turn of the event loop (a 10 ms ``QTimer`` heartbeat) while each heavy mode
    runs: an environment accumulation of a measured model under *sky*, a shader compile, the
    cost study's reference render (issue 23; ``benchmarks/_event_loop.py``). The
    accumulation and the study run with the user's Mesa shader cache (their compiles are not
    what they measure), the compile with none.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: The vislight a child process measures (``--against``: another source tree).
sys.path.insert(0, os.environ.get("VISLIGHT_BENCH_SOURCE", str(ROOT)))
sys.path.insert(1, str(ROOT / "benchmarks"))

import numpy as np  # noqa: E402
from _stats import fmt_ci, median_ci, mesa_version, paired_ratio  # noqa: E402

from vislight.files import atomic_write  # noqa: E402

try:  # the most lights a scene may have (vislight.scene.limits, since the reliability work)
    from vislight.scene.limits import MAX_LIGHTS  # noqa: E402
except ImportError:
    MAX_LIGHTS = None

ROWS = ("drag", "startup", "lights", "ply", "difference", "loop")
WINDOW = (1500, 860)
GOALS = {
    "drag_ms": 100.0,
    "startup_s": 2.0,
    "lights_ratio": 3.0,
    "ply_s": 5.0,
    "ply_rss_mb": 600.0,
    "difference_ratio": 2.0,
    "loop_ms": 100.0,
}


# ----------------------------------------------------------------------
# Inputs
def icosphere_ply(path: Path, nsub: int = 7) -> Path:
    """A binary PLY icosphere of ``20 * 4**nsub`` faces (327,680 for 7), vertices only."""
    import pyvista as pv

    s = pv.Icosphere(radius=1.0, nsub=nsub)
    return write_ply(path, np.asarray(s.points, np.float32), s.regular_faces)


def big_ply(path: Path, triangles: int = 3_000_000) -> Path:
    """A binary PLY of ``triangles`` triangles: a bumpy sphere grid, as a scan would be."""
    n_lat = int(np.sqrt(triangles / 4)) + 1
    n_lon = triangles // (2 * n_lat)
    th = np.linspace(0.0, np.pi, n_lat + 1)
    ph = np.linspace(0.0, 2 * np.pi, n_lon, endpoint=False)
    t, p = np.meshgrid(th, ph, indexing="ij")
    r = 1.0 + 0.02 * np.sin(9 * t) * np.cos(7 * p)
    pts = np.stack([r * np.sin(t) * np.sin(p), r * np.cos(t), r * np.sin(t) * np.cos(p)], -1)
    pts = pts.reshape(-1, 3).astype(np.float32)
    a = np.arange(n_lat)[:, None] * n_lon
    b = np.arange(n_lon)[None, :]
    b1 = (b + 1) % n_lon
    q0, q1, q2, q3 = a + b, a + b1, a + n_lon + b, a + n_lon + b1
    faces = np.concatenate([np.stack([q0, q2, q1], -1).reshape(-1, 3),
                            np.stack([q1, q2, q3], -1).reshape(-1, 3)])[:triangles]  # fmt: skip
    return write_ply(path, pts, faces)


def write_ply(path: Path, pts: np.ndarray, faces: np.ndarray) -> Path:
    head = (
        "ply\nformat binary_little_endian 1.0\n"
        f"element vertex {len(pts)}\nproperty float x\nproperty float y\nproperty float z\n"
        f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    rec = np.zeros(len(faces), dtype=[("n", "u1"), ("v", "<i4", (3,))])
    rec["n"] = 3
    rec["v"] = faces
    with open(path, "wb") as f:
        f.write(head.encode("ascii"))
        f.write(np.ascontiguousarray(pts, "<f4").tobytes())
        f.write(rec.tobytes())
    return path


def lights_session(path: Path, n: int) -> Path:
    """A session: the default torus under ``n`` point lights around it."""
    from vislight.scene.document import Scene
    from vislight.scene.lights import Light
    from vislight.scene.writing import save_scene

    k = np.arange(n)
    phi = k * np.pi * (3 - np.sqrt(5))  # spread on a sphere (golden angle)
    z = 1 - (k + 0.5) / n * 2
    rho = np.sqrt(1 - z * z)
    pos = 4.0 * np.stack([rho * np.cos(phi), rho * np.sin(phi), np.abs(z) + 0.2], -1)
    lights = [Light("point", position=tuple(float(c) for c in p), intensity=1.0 / n**0.5)
              for p in pos]  # fmt: skip
    scene = Scene(lights=lights).with_views()
    return save_scene(scene, path)


# ----------------------------------------------------------------------
# Children (each in a fresh process)
def _app():
    from qtpy import QtWidgets

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication(["vislight"])
    return app


def _wait_first_frames(app, win, timeout: float = 600.0) -> None:
    t_end = time.time() + timeout
    while time.time() < t_end:
        app.processEvents()
        if win.shown_once and all(v.render_count > 0 for v in win.views.values()):
            app.processEvents()  # the first frames' check (a zero timer after the show)
            return
        time.sleep(0.001)
    raise RuntimeError("no first frame")


def _window(mesh=None, session=None):
    from vislight.ui.launch import make_window

    app = _app()
    win = make_window(mesh=mesh, session=session)
    win.resize(*WINDOW)
    win.show()
    _wait_first_frames(app, win)
    return app, win


def _settle(app, seconds: float = 0.3) -> None:
    t_end = time.time() + seconds
    while time.time() < t_end:
        app.processEvents()
        time.sleep(0.01)


def child_drag(args) -> dict:
    from qtpy import QtCore, QtGui, QtWidgets

    app, win = _window(mesh=args.mesh)
    _settle(app, 1.0)
    left, right = win.left, win.right
    widget = left.interactor
    w, h = widget.width(), widget.height()

    def send(kind, x, y):
        types = {"press": QtCore.QEvent.MouseButtonPress, "move": QtCore.QEvent.MouseMove,
                 "release": QtCore.QEvent.MouseButtonRelease}  # fmt: skip
        p = QtCore.QPointF(x, y)
        button = QtCore.Qt.LeftButton
        ev = QtGui.QMouseEvent(types[kind], p, widget.mapToGlobal(p),
                               button if kind != "move" else QtCore.Qt.NoButton,
                               QtCore.Qt.NoButton if kind == "release" else button,
                               QtCore.Qt.NoModifier)  # fmt: skip
        QtWidgets.QApplication.sendEvent(widget, ev)

    cx, cy = w * 0.3, h * 0.5  # off the torus's light markers
    send("press", cx, cy)
    times, cpu, both = [], [], 0
    for i in range(1, args.moves + 1):
        nl, nr = left.render_count, right.render_count
        t0, c0 = time.perf_counter(), time.process_time()
        send("move", cx + 4 * i, cy + 2 * (i % 5))
        app.processEvents()
        times.append((time.perf_counter() - t0) * 1000.0)
        cpu.append((time.process_time() - c0) * 1000.0)
        both += left.render_count > nl and right.render_count > nr
    send("release", cx + 4 * args.moves, cy)
    sizes = [tuple(v.window.GetSize()) for v in win.views.values()]
    device = mesa_version(left.window)
    win.close()
    return {"device": device, "ms": times, "cpu_ms": cpu, "both_rendered": both, "moves": args.moves, "view_sizes": sizes,
            "triangles": win_triangles(args.mesh)}  # fmt: skip


def win_triangles(path) -> int | None:
    from vislight.render.meshes import get_mesh

    return get_mesh(path).n_triangles if path else None


def child_device(args) -> dict:
    """The OpenGL renderer string of a window (glxinfo may not be installed)."""
    from vislight.render.offscreen import OffscreenRenderer
    from vislight.scene.document import Scene

    with OffscreenRenderer((32, 32)) as r:
        r.load(Scene())
        r.render()
        return {"device": mesa_version(r.window)}


def child_lights(args) -> dict:
    import vislight.ui.launch  # noqa: F401 - imports are not part of opening a session

    app = _app()
    t0 = time.perf_counter()
    _app_, win = _window(session=args.session)
    t1 = time.perf_counter()
    n = len(win.model.scene.lights)
    win.close()
    del app
    return {"s": t1 - t0, "lights": n}


def child_ply(args) -> dict:
    from vislight.render.meshes import load_mesh

    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    t0, c0 = time.perf_counter(), time.process_time()
    m = load_mesh(args.mesh)
    t1, c1 = time.perf_counter(), time.process_time()
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return {"s": t1 - t0, "cpu_s": c1 - c0, "peak_rss_mb": peak, "rss_after_imports_mb": base,
            "triangles": m.n_triangles}  # fmt: skip


def child_ply_app(args) -> dict:
    import vislight.ui.launch  # noqa: F401

    t0 = time.perf_counter()
    app, win = _window(mesh=args.mesh)
    t1 = time.perf_counter()
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    win.close()
    return {"s": t1 - t0, "peak_rss_mb": peak}


def child_difference(args) -> dict:
    app, win = _window(mesh=args.mesh)
    _settle(app, 0.5)
    cam = win.left.renderer.GetActiveCamera()
    frames = []
    for _ in range(args.moves):  # one view's frame, as the app draws it
        cam.Azimuth(2.0)
        t0 = time.perf_counter()
        win.left.render_now()
        frames.append((time.perf_counter() - t0) * 1000.0)
    t0 = time.perf_counter()
    win.action_difference.setChecked(True)
    first = (time.perf_counter() - t0) * 1000.0
    refresh = []
    for _ in range(args.moves):
        cam.Azimuth(2.0)
        t0 = time.perf_counter()
        win.refresh_difference()
        refresh.append((time.perf_counter() - t0) * 1000.0)
    win._difference_timer.stop()
    assert win.difference.diff is not None
    win.close()
    return {"frame_ms": frames, "first_ms": first, "refresh_ms": refresh}


STARTUP_CODE = r"""
import sys, time, json
T = {"python": time.time()}
from qtpy import QtWidgets
def _exec(self):
    win = next(w for w in QtWidgets.QApplication.topLevelWidgets() if hasattr(w, "views"))
    T["shown"] = time.time()
    while not (win.shown_once and all(v.render_count > 0 for v in win.views.values())):
        self.processEvents()
        time.sleep(0.001)
    self.processEvents()
    T["frame"] = time.time()
    T["cpu"] = time.process_time()  # the process's CPU time to the first frame, threads too
    print("VISLIGHT-BENCH " + json.dumps(T), flush=True)
    win.close()
    return 0
QtWidgets.QApplication.exec = _exec
from vislight.cli import main
T["cli"] = time.time()
sys.exit(main([]))
"""


def run_startup(env) -> dict:
    t0 = time.time()
    p = subprocess.run([sys.executable, "-c", STARTUP_CODE], env=env, capture_output=True,
                       text=True, timeout=600)  # fmt: skip
    line = next((ln for ln in p.stdout.splitlines() if ln.startswith("VISLIGHT-BENCH ")), None)
    if line is None:
        raise RuntimeError(f"start-up child failed:\n{p.stderr[-2000:]}")
    t = json.loads(line.split(" ", 1)[1])
    return {"s": t["frame"] - t0, "python_s": t["python"] - t0, "cli_s": t["cli"] - t0,
            "shown_s": t["shown"] - t0, "cpu_s": t.get("cpu", float("nan"))}  # fmt: skip


def run_child(row: str, env, **opts) -> dict:
    cmd = [sys.executable, __file__, "--child", row]
    for k, v in opts.items():
        cmd += [f"--{k}", str(v)]
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=1200)
    line = next((ln for ln in p.stdout.splitlines() if ln.startswith("VISLIGHT-BENCH ")), None)
    if p.returncode != 0 or line is None:
        raise RuntimeError(f"child {row} failed ({p.returncode}):\n{p.stderr[-3000:]}")
    return json.loads(line.split(" ", 1)[1])


# ----------------------------------------------------------------------
def _display_env(tmp: Path):
    """An environment with a display (ours if there is none) and a fresh home."""
    env = dict(os.environ, HOME=str(tmp / "home"), MESA_SHADER_CACHE_DISABLE="true",
               XDG_CONFIG_HOME=str(tmp / "home" / ".config"),
               XDG_DATA_HOME=str(tmp / "home" / ".local" / "share"),
               XDG_CACHE_HOME=str(tmp / "home" / ".cache"))  # fmt: skip
    env.pop("VISLIGHT_PLUGINS", None)
    (tmp / "home").mkdir(exist_ok=True)
    server = None
    if not env.get("DISPLAY") and not env.get("WAYLAND_DISPLAY"):
        if not shutil.which("Xvfb"):
            raise SystemExit("app.py: error: no display and no Xvfb (apt-get install xvfb)")
        r, w = os.pipe()
        server = subprocess.Popen(
            ["Xvfb", "-displayfd", str(w), "-screen", "0", "1920x1080x24", "-nolisten", "tcp"],
            pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        os.close(w)
        number = b""
        while not number.endswith(b"\n"):
            chunk = os.read(r, 16)
            if not chunk:
                raise SystemExit("app.py: error: Xvfb did not start")
            number += chunk
        os.close(r)
        env["DISPLAY"] = f":{number.decode().strip()}"
    return env, server


def measure(row: str, env, tmp: Path, args, inputs: dict) -> dict:
    """One round of ``row``: its child process(es), run with ``env``."""
    if row == "drag":
        return run_child("drag", env, mesh=inputs["ico"], moves=args.moves)
    if row == "startup":
        return run_startup(env)
    if row == "lights":
        return {"one": run_child("lights", env, session=inputs["one"])["s"],
                "many": run_child("lights", env, session=inputs["many"])["s"]}  # fmt: skip
    if row == "ply":
        return {"load": run_child("ply", env, mesh=inputs["big"]),
                "app": run_child("ply-app", env, mesh=inputs["big"])}  # fmt: skip
    if row == "loop":
        return measure_loop(env, tmp, args)
    return run_child("difference", env, mesh=inputs["ico"], moves=max(5, args.moves // 3))


def measure_loop(env, tmp: Path, args) -> dict:
    """One round of the ``loop`` row: each mode in its child."""
    from _event_loop import MODES

    # Mesa's shader cache where the user's is (a measured material's cold compile under sky
    # takes minutes on a loaded llvmpipe; the compile mode measures one), references not cached
    home_cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    cached = dict(env, MESA_SHADER_CACHE_DIR=str(home_cache), VISLIGHT_CACHE=str(tmp / "refs"))
    cached.pop("MESA_SHADER_CACHE_DISABLE", None)
    return {mode: run_child("loop", env if mode == "compile" else cached, mode=mode,
                            seconds=args.seconds) for mode in MODES}  # fmt: skip


def child_loop(args) -> dict:
    from _event_loop import child_loop as run

    return run(args.mode, args.seconds)


def summarise(row: str, runs: list[dict], args) -> dict:
    """A row's figures over its rounds."""
    if row == "loop":
        from _event_loop import MODES

        return {mode: {"longest_ms": median_ci([r[mode]["longest_ms"] for r in runs]),
                       "samples": [r[mode] for r in runs]} for mode in MODES} | {
            "goal_ms": GOALS["loop_ms"]}  # fmt: skip
    if row == "drag":
        ms = [t for r in runs for t in r["ms"][2:]]  # the first moves start the drag
        cpu = [t for r in runs for t in r["cpu_ms"][2:]]
        return {"ms": median_ci(ms), "cpu_ms": median_ci(cpu), "goal_ms": GOALS["drag_ms"],
                "both_rendered": [r["both_rendered"] for r in runs], "moves": args.moves,
                "view_sizes": runs[0]["view_sizes"], "device": runs[0]["device"],
                "samples": ms}  # fmt: skip
    if row == "startup":
        keys = ("s", "python_s", "cli_s", "shown_s", "cpu_s")
        out = {k: median_ci([r[k] for r in runs]) for k in keys}
        return dict(out, goal_s=GOALS["startup_s"], samples=runs)
    if row == "lights":
        a, b = [r["one"] for r in runs], [r["many"] for r in runs]
        return {"one_s": median_ci(a), "many_s": median_ci(b), "lights": args.lights,
                "ratio": paired_ratio(b, a), "goal_ratio": GOALS["lights_ratio"],
                "samples": {"one": a, "many": b}}  # fmt: skip
    if row == "ply":
        load, app = [r["load"] for r in runs], [r["app"] for r in runs]
        return {"s": median_ci([r["s"] for r in load]),
                "cpu_s": median_ci([r["cpu_s"] for r in load]),
                "peak_rss_mb": median_ci([r["peak_rss_mb"] for r in load]),
                "rss_after_imports_mb": load[0]["rss_after_imports_mb"],
                "triangles": load[0]["triangles"],
                "app_s": median_ci([r["s"] for r in app]),
                "app_peak_rss_mb": median_ci([r["peak_rss_mb"] for r in app]),
                "goal_s": GOALS["ply_s"], "goal_rss_mb": GOALS["ply_rss_mb"],
                "samples": runs}  # fmt: skip
    frame = [t for r in runs for t in r["frame_ms"]]
    refresh = [t for r in runs for t in r["refresh_ms"]]
    ratio = [np.median(r["refresh_ms"]) / np.median(r["frame_ms"]) for r in runs]
    return {"frame_ms": median_ci(frame), "refresh_ms": median_ci(refresh),
            "first_ms": median_ci([r["first_ms"] for r in runs]), "ratio": median_ci(ratio),
            "goal_ratio": GOALS["difference_ratio"], "samples": runs}  # fmt: skip


def print_table(results: dict) -> None:
    """The rows as a table: what, the median [95 %], the goal, and whether it is met."""
    print(f"device: {results['device']}; window {WINDOW[0]} x {WINDOW[1]}")
    print(f"{'what':<44}{'median [95 %]':>34}{'goal':>12}  verdict")

    def line(what, d, goal, unit, digits=2):
        v = "meets" if d["ci"][1] <= goal else ("likely" if d["median"] <= goal else "over")
        print(f"{what:<44}{fmt_ci(d, digits, unit):>34}{f'<= {goal:g}{unit}':>12}  {v}")

    rows = results["rows"]
    if "drag" in rows:
        r = rows["drag"]
        line("camera drag, both views (ms per move)", r["ms"], r["goal_ms"], " ms", 1)
        print(f"{'  CPU time per move':<44}{fmt_ci(r['cpu_ms'], 1, ' ms'):>34}")
    if "startup" in rows:
        r = rows["startup"]
        line("start to first frame (s)", r["s"], r["goal_s"], " s")
        for k, what in (("python_s", "Python up"), ("cli_s", "CLI imported"),
                        ("shown_s", "window built"), ("cpu_s", "CPU time to it")):  # fmt: skip
            print(f"{'  ' + what:<44}{fmt_ci(r[k], 2, ' s'):>34}")
    if "lights" in rows:
        r = rows["lights"]
        print(f"{'session, 1 light (s)':<44}{fmt_ci(r['one_s'], 2, ' s'):>34}")
        print(f"{'session, ' + str(r['lights']) + ' lights (s)':<44}"
              f"{fmt_ci(r['many_s'], 2, ' s'):>34}")  # fmt: skip
        line("  many / one", r["ratio"], r["goal_ratio"], "x")
    if "ply" in rows:
        r = rows["ply"]
        line(f"load_mesh, {r['triangles']:,}-triangle PLY (s)", r["s"], r["goal_s"], " s")
        print(f"{'  CPU time (s)':<44}{fmt_ci(r['cpu_s'], 2, ' s'):>34}")
        line("  peak RSS (MB)", r["peak_rss_mb"], r["goal_rss_mb"], " MB", 0)
        print(f"{'  RSS after imports (MB)':<44}{r['rss_after_imports_mb']:>34.0f}")
        print(f"{'  the app opening it (s)':<44}{fmt_ci(r['app_s'], 2, ' s'):>34}")
        print(f"{'  the app, peak RSS (MB)':<44}{fmt_ci(r['app_peak_rss_mb'], 0, ' MB'):>34}")
    if "difference" in rows:
        r = rows["difference"]
        print(f"{'one view frame (ms)':<44}{fmt_ci(r['frame_ms'], 1, ' ms'):>34}")
        print(f"{'difference, first (ms)':<44}{fmt_ci(r['first_ms'], 1, ' ms'):>34}")
        print(f"{'difference, refresh (ms)':<44}{fmt_ci(r['refresh_ms'], 1, ' ms'):>34}")
        line("  refresh / one view frame", r["ratio"], r["goal_ratio"], "x")
    if "loop" in rows:
        r = rows["loop"]
        for mode, what in (("accumulate", "measured under sky, accumulating"),
                           ("compile", "a shader compile (ward, both views)"),
                           ("cost", "cost study, reference and timing")):  # fmt: skip
            line(f"longest event-loop turn: {what} (ms)", r[mode]["longest_ms"], r["goal_ms"],
                 " ms", 0)  # fmt: skip


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", default=",".join(ROWS), help="which rows (default: all)")
    ap.add_argument("--rounds", type=int, default=5, help="child processes per row (5)")
    ap.add_argument("--moves", type=int, default=30, help="mouse moves / refreshes (30)")
    ap.add_argument("--lights", type=int, default=100, help="lights of the many-light session")
    ap.add_argument("--json", default="app.json", help="where to write the results")
    ap.add_argument("--against", metavar="SOURCE",
                    help="also run every row with the vislight package of another source tree "
                         "(e.g. an export of main), rounds interleaved: before and after")  # fmt: skip
    ap.add_argument("--seconds", type=float, default=10.0,
                    help="loop row: seconds of accumulation heartbeat (10)")  # fmt: skip
    ap.add_argument("--child", choices=ROWS + ("ply-app", "device"), help=argparse.SUPPRESS)
    ap.add_argument("--mode", help=argparse.SUPPRESS)
    ap.add_argument("--mesh", help=argparse.SUPPRESS)
    ap.add_argument("--session", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        fn = {"drag": child_drag, "lights": child_lights, "ply": child_ply, "device": child_device,
              "ply-app": child_ply_app, "difference": child_difference,
              "loop": child_loop}[args.child]  # fmt: skip
        print("VISLIGHT-BENCH " + json.dumps(fn(args)), flush=True)
        os._exit(0)  # skip VTK's and Qt's teardown (not what is measured)
    rows = [r.strip() for r in args.rows.split(",") if r.strip()]
    for r in rows:
        if r not in ROWS:
            ap.error(f"--rows: unknown row {r!r} ({', '.join(ROWS)})")
    if MAX_LIGHTS is not None and args.lights > MAX_LIGHTS and not args.child:
        print(f"app.py: --lights {args.lights}: vislight opens at most {MAX_LIGHTS} lights "
              f"(vislight.scene.limits.MAX_LIGHTS); measuring {MAX_LIGHTS}", file=sys.stderr)  # fmt: skip
        args.lights = MAX_LIGHTS
    if args.against and not (Path(args.against) / "vislight" / "__init__.py").is_file():
        ap.error(f"--against: no vislight package in {args.against}")
    tmp = Path(tempfile.mkdtemp(prefix="vislight-app-bench-"))
    env, server = _display_env(tmp)
    sources = {"after": str(ROOT)}
    if args.against:
        sources["before"] = str(Path(args.against).resolve())
    envs = {k: dict(env, PYTHONPATH=v, VISLIGHT_BENCH_SOURCE=v) for k, v in sources.items()}
    results: dict = {"rows": {}, "window": list(WINDOW), "sources": sources}
    try:
        results["device"] = mesa_version()
        if results["device"] == "unknown":  # no glxinfo: a window's own renderer string
            results["device"] = run_child("device", envs["after"])["device"]
        inputs = {"ico": icosphere_ply(tmp / "icosphere-327680.ply")}
        if "lights" in rows:
            inputs["one"] = lights_session(tmp / "lights-1.toml", 1)
            inputs["many"] = lights_session(tmp / f"lights-{args.lights}.toml", args.lights)
        if "ply" in rows:
            inputs["big"] = big_ply(tmp / "big-3M.ply")
        for row in rows:
            runs: dict[str, list] = {k: [] for k in sources}
            for i in range(args.rounds):
                order = list(sources) if i % 2 == 0 else list(sources)[::-1]
                for k in order:
                    print(f"... {row} {k} round {i + 1}", file=sys.stderr, flush=True)
                    runs[k].append(measure(row, envs[k], tmp, args, inputs))
            results["rows"][row] = {k: summarise(row, v, args) for k, v in runs.items()}
            if row == "drag":
                results["device"] = results["rows"]["drag"]["after"]["device"]
    finally:
        if server is not None:
            server.terminate()
            server.wait(10)
        shutil.rmtree(tmp, ignore_errors=True)
    for k in sources:
        print(f"\n== {k}: {sources[k]}")
        print_table({"device": results["device"],
                     "rows": {r: v[k] for r, v in results["rows"].items()}})  # fmt: skip
    atomic_write(args.json, json.dumps(results, indent=1) + "\n")
    print(f"wrote {args.json}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
