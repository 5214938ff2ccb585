#!/usr/bin/env python3
"""vislight's shading against VTK's built-in shading of the same mesh, light and window.

Usage::

    .venv/bin/python benchmarks/stock.py [--size 1024] [--rounds 21] [--json stock.json]
    .venv/bin/python benchmarks/stock.py --instructions [--rounds 2]

Two icospheres (81,920 and 1,310,720 triangles, exact normals) fill a
``--size`` square window (its own framebuffer, EGL, MSAA off) under one
directional light. Per sphere, one actor per configuration, each its own
program, one visible at a time:

``vtk-diffuse``
    VTK's built-in shading, Phong interpolation, diffuse only;
``vislight-lambert``
    vislight's composed Lambert (:class:`vislight.render.shading.ModelShader`,
    as ``vislight render`` draws it) with the same ``ka``, ``kd``, ambient and light;
``vtk-phong``
    VTK's built-in Phong with a specular term (specular power 32);
``vislight-blinn-phong``
    vislight's composed Blinn-Phong (shininess 32);
``...-display``
    the same two vislight models with the app views' display stage (exposure and the
    NaN/negative/clipped warnings) as the app's views draw them.

Frames are ``Render()`` + ``WaitForCompletion()`` timed with ``perf_counter``;
every round renders every configuration once, in a shuffled order, so each
ratio is the median over rounds of the ratio of frames of the same round, with
its bootstrap 95 % interval. The table prints the goals of issue 16
(<= 1.05 x for Lambert, <= 1.10 x for Blinn-Phong at 82k triangles, <= 1.05 x both at
1.3M).

``--instructions`` runs the same configurations under valgrind's callgrind with
llvmpipe single-threaded (``LP_NUM_THREADS=0``), counting the instructions
executed inside ``Render()`` and ``WaitForCompletion()``: deterministic, whatever
else the machine is doing.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

import numpy as np  # noqa: E402
from _stats import fmt_ci, icosphere, median_ci, mesa_version, paired_ratio, verdict  # noqa: E402

from vislight.files import atomic_write  # noqa: E402

#: (sphere subdivisions, label)
SPHERES = ((6, "82k"), (8, "1.3M"))
LIGHT_DIRECTION = (-0.5, 0.6, 0.65)  # towards the light, world coordinates
AMBIENT = 0.1
KA, KD, KS = 0.8, 0.8, 0.5
SHININESS = 32.0
#: (vislight configuration, its VTK counterpart, goal at 82k, goal at 1.3M)
PAIRS = (
    ("vislight-lambert", "vtk-diffuse", 1.05, 1.05),
    ("vislight-blinn-phong", "vtk-phong", 1.10, 1.05),
    ("vislight-lambert-display", "vtk-diffuse", 1.05, 1.05),
    ("vislight-blinn-phong-display", "vtk-phong", 1.10, 1.05),
)
CONFIGS = (
    "vtk-diffuse",
    "vislight-lambert",
    "vislight-lambert-display",
    "vtk-phong",
    "vislight-blinn-phong",
    "vislight-blinn-phong-display",
)


def _actor(renderer, mesh):
    from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper

    mapper = vtkPolyDataMapper()
    mapper.SetInputData(mesh)
    mapper.ScalarVisibilityOff()
    actor = vtkActor()
    actor.SetMapper(mapper)
    prop = actor.GetProperty()
    prop.SetInterpolationToPhong()
    prop.SetColor(1.0, 1.0, 1.0)
    prop.SetAmbient(KA * AMBIENT)
    prop.SetDiffuse(KD)
    prop.SetSpecular(0.0)
    actor.VisibilityOff()
    renderer.AddActor(actor)
    return actor


def build(size: int, spheres=SPHERES):
    """The window, its renderer, and ``{(sphere, config): actor}`` (plus the shaders)."""
    from vislight.models import default_registry
    from vislight.render.offscreen import configure_vtk
    from vislight.render.shading import ModelShader
    from vislight.scene.lights import Light

    configure_vtk()
    import pyvista as pv
    from vtkmodules.vtkRenderingCore import vtkLight

    plotter = pv.Plotter(off_screen=True, window_size=[size, size], lighting=None)
    plotter.render_window.SetMultiSamples(0)
    plotter.set_background((0.0, 0.0, 0.0))
    renderer = plotter.renderer
    renderer.RemoveAllLights()
    vl = vtkLight()
    vl.SetLightTypeToSceneLight()
    vl.PositionalOff()
    vl.SetPosition(*LIGHT_DIRECTION)
    vl.SetFocalPoint(0.0, 0.0, 0.0)
    vl.SetColor(1.0, 1.0, 1.0)
    vl.SetIntensity(1.0)
    renderer.AddLight(vl)
    reg = default_registry()
    lights = [Light("directional", direction=LIGHT_DIRECTION)]
    material = {"ka": (KA,) * 3, "kd": (KD,) * 3, "ks": (KS,) * 3}
    actors, shaders = {}, []
    for nsub, label in spheres:
        mesh = icosphere(nsub)
        for c in CONFIGS:
            a = _actor(renderer, mesh)
            if c == "vtk-phong":
                p = a.GetProperty()
                p.SetSpecular(KS)
                p.SetSpecularPower(SHININESS)
                p.SetSpecularColor(1.0, 1.0, 1.0)
            elif c.startswith("vislight"):
                name = "blinn-phong" if "blinn" in c else "lambert"
                params = {"shininess": SHININESS} if name == "blinn-phong" else {}
                shaders.append(
                    ModelShader(a, renderer, reg.get(name), params, material, lights,
                                AMBIENT, display=c.endswith("-display"))
                )  # fmt: skip
            actors[(label, c)] = a
    cam = renderer.GetActiveCamera()
    cam.SetPosition(0.0, 0.0, 3.6)
    cam.SetFocalPoint(0.0, 0.0, 0.0)
    cam.SetViewUp(0.0, 1.0, 0.0)
    cam.SetViewAngle(35.0)
    cam.SetClippingRange(1.0, 10.0)
    return plotter, actors, shaders


def run(size: int, rounds: int, spheres=SPHERES, seed: int = 1) -> dict:
    plotter, actors, shaders = build(size, spheres)
    window = plotter.render_window
    labels: list[str] = []
    cpu: dict[str, list[float]] = {"/".join(k): [] for k in actors}

    def frame(key) -> float:
        labels.append("/".join(key))
        a = actors[key]
        a.VisibilityOn()
        t0, c0 = time.perf_counter(), time.process_time()
        window.Render()
        window.WaitForCompletion()
        dt, dc = time.perf_counter() - t0, time.process_time() - c0
        a.VisibilityOff()
        cpu["/".join(key)].append(dc * 1000.0)
        return dt * 1000.0

    images = {}
    for key in actors:  # compile every program; keep one picture of each for the check below
        frame(key)
        actors[key].VisibilityOn()
        window.Render()
        images[key] = grab(window)
        actors[key].VisibilityOff()
    labels[:] = ["warm-up"] * len(labels)
    cpu = {k: [] for k in cpu}
    times = {"/".join(k): [] for k in actors}
    rng = random.Random(seed)
    keys = list(actors)
    for _ in range(rounds):
        rng.shuffle(keys)
        for key in keys:
            times["/".join(key)].append(frame(key))
    device = mesa_version(window)
    # The same pictures, or the comparison is of different work (8-bit, +-2 for rounding).
    agree = {}
    for label in (lab for _, lab in spheres):
        for vis, stock, _g1, _g2 in PAIRS:
            d = np.abs(images[(label, vis)] - images[(label, stock)])
            agree[f"{label}/{vis}"] = float(np.percentile(d, 99.9))
    for sh in shaders:
        sh.detach()
    plotter.close()
    return {"device": device, "times": times, "cpu": cpu, "labels": labels,
            "agree_8bit_p999": agree}  # fmt: skip


def grab(window) -> np.ndarray:
    """The window's last frame, H x W x 3 float (0..255)."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter

    f = vtkWindowToImageFilter()
    f.SetInput(window)
    f.ShouldRerenderOff()
    f.ReadFrontBufferOff()
    f.Update()
    img = f.GetOutput()
    w, h, _ = img.GetDimensions()
    return vtk_to_numpy(img.GetPointData().GetScalars()).reshape(h, w, -1)[..., :3].astype(float)


def report(out: dict, metric: str, unit: str, scale: float, args) -> dict:
    spheres = chosen(args)
    times = out["times"]
    rows = []
    head = f"{'sphere':<7}{'configuration':<41}{'vislight ' + unit:>25}{'VTK ' + unit:>25}"
    head += f"{'ratio [95 %]':>24}{'goal':>7}  verdict"
    print(head)
    for nsub, label in spheres:
        for vis, stock, g82, g13 in PAIRS:
            goal = g82 if nsub == 6 else g13
            a, b = times[f"{label}/{vis}"], times[f"{label}/{stock}"]
            r = paired_ratio(a, b)
            ma, mb = median_ci(np.asarray(a) / scale), median_ci(np.asarray(b) / scale)
            v = verdict(r, goal)
            rows.append({"sphere": label, "triangles": 20 * 4**nsub, "vislight": vis,
                         "vtk": stock, metric: {"vislight": ma, "vtk": mb}, "ratio": r,
                         "goal": goal, "verdict": v,
                         "agree_8bit_p999": out.get("agree_8bit_p999", {}).get(f"{label}/{vis}")})  # fmt: skip
            print(f"{label:<7}{vis + ' / ' + stock:<41}{fmt_ci(ma):>25}{fmt_ci(mb):>25}"
                  f"{fmt_ci(r, 3):>24}{goal:>7.2f}  {v}")  # fmt: skip
    return {"device": out["device"], "metric": metric, "size": args.size,
            "rounds": args.rounds, "msaa": 0, "target": "window framebuffer", "rows": rows,
            "samples": times}  # fmt: skip


def _instructions(args) -> int:
    if not shutil.which("valgrind"):
        print("stock.py: error: --instructions needs valgrind, which is not installed",
              file=sys.stderr)  # fmt: skip
        return 1
    tmp = Path(tempfile.mkdtemp(prefix="vislight-stock-cg-"))
    labels_file = tmp / "labels.json"
    out = tmp / "cg.out"
    cmd = ["valgrind", "--tool=callgrind", "--collect-atstart=no",
           "--toggle-collect=vtkOpenGLRenderWindow::Render()",
           "--toggle-collect=vtkOpenGLRenderWindow::WaitForCompletion()",
           "--dump-after=vtkOpenGLRenderWindow::WaitForCompletion()",
           f"--callgrind-out-file={out}", sys.executable, __file__, "--size", str(args.size),
           "--rounds", str(args.rounds), "--spheres", args.spheres,
           "--labels-file", str(labels_file)]  # fmt: skip
    env = dict(os.environ, LP_NUM_THREADS="0")
    print("running under callgrind (slow: minutes) ...", file=sys.stderr)
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if proc.returncode != 0 or not labels_file.is_file():
        print(proc.stderr[-3000:], file=sys.stderr)
        return 1
    meta = json.loads(labels_file.read_text())
    counts = callgrind_counts(tmp)
    labels = meta["labels"]
    if len(counts) < len(labels):
        print(f"expected {len(labels)} dumps, found {len(counts)}", file=sys.stderr)
        return 1
    per: dict[str, list[float]] = {}
    for label, c in zip(labels, counts[: len(labels)]):
        if label != "warm-up":
            per.setdefault(label, []).append(float(c))
    print(f"device: {meta['device']} (LP_NUM_THREADS=0); {args.size}x{args.size}, MSAA off, "
          f"window framebuffer; instructions per frame under callgrind (M), {args.rounds} "
          "rounds")  # fmt: skip
    doc = report({"device": meta["device"], "times": per}, "instructions", "M", 1e6, args)
    doc["metric"] = "instructions per frame (callgrind, LP_NUM_THREADS=0)"
    atomic_write(args.json, json.dumps(doc, indent=1) + "\n")
    print(f"wrote {args.json}", file=sys.stderr)
    shutil.rmtree(tmp, ignore_errors=True)
    return 0


def callgrind_counts(folder: Path) -> list[int]:
    """Instructions of each callgrind dump (``cg.out.N``) in ``folder``, in dump order."""
    import re

    dumps = sorted(
        (p for p in folder.glob("cg.out.*") if re.fullmatch(r"cg\.out\.\d+", p.name)),
        key=lambda p: int(p.name.rsplit(".", 1)[1]),
    )
    out = []
    for p in dumps:
        m = re.search(r"^(?:summary|totals):\s*(\d+)", p.read_text(), re.MULTILINE)
        out.append(int(m.group(1)) if m else 0)
    return out


def chosen(args) -> tuple:
    by_label = {label: (n, label) for n, label in SPHERES}
    return tuple(by_label[s.strip()] for s in args.spheres.split(",") if s.strip())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=1024, help="window width and height (1024)")
    ap.add_argument("--rounds", type=int, default=21, help="interleaved rounds (default 21)")
    ap.add_argument("--json", default="stock.json", help="where to write the results")
    ap.add_argument("--instructions", action="store_true",
                    help="count instructions per frame under callgrind instead of timing")  # fmt: skip
    ap.add_argument("--spheres", default="82k,1.3M", help="which spheres (default 82k,1.3M)")
    ap.add_argument("--labels-file", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    try:
        chosen(args)
    except KeyError as exc:
        ap.error(f"--spheres: unknown sphere {exc.args[0]!r} (82k, 1.3M)")
    if args.instructions:
        return _instructions(args)
    out = run(args.size, args.rounds, chosen(args))
    if args.labels_file:  # the child of --instructions: the counts are in callgrind's dumps
        atomic_write(
            args.labels_file, json.dumps({"labels": out["labels"], "device": out["device"]})
        )
        return 0
    med = {k: statistics.median(v) for k, v in out["times"].items()}
    print(f"device: {out['device']}; {args.size}x{args.size}, MSAA off, window framebuffer; "
          f"{args.rounds} interleaved rounds (shuffled); ms per frame, median [95 %]")  # fmt: skip
    doc = report(out, "ms_per_frame", "ms", 1.0, args)
    doc["medians_ms"] = med
    print("\nthe same frames, CPU time of the process (all llvmpipe threads), ms per frame")
    cpu = report(dict(out, times=out["cpu"]), "cpu_ms_per_frame", "CPU ms", 1.0, args)
    doc["cpu"] = {"rows": cpu["rows"], "samples": cpu["samples"]}
    atomic_write(args.json, json.dumps(doc, indent=1) + "\n")
    print(f"wrote {args.json}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
