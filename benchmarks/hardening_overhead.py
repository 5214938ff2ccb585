"""Render cost of each built-in model before and after the hardening, in one run.

Usage::

    .venv/bin/python benchmarks/hardening_overhead.py [--size 512] [--frames 15] [--json out.json]

Every configuration is an actor of its own in one off-screen render window
(MSAA off): for each model the pre-hardening GLSL (the snippets and the
normal line of the shading glue as they were before, kept below) and the
hardened one, plus a flat-colour actor (no lighting code) on the same
geometry. Only one actor is visible at a time; the configurations are
rendered round-robin, ``Render()`` + ``WaitForCompletion()`` timed with
``perf_counter``, and the median of ``--frames`` frames is reported.

Each baseline/hardened pair is rendered back to back (alternating which goes
first), so both frames of a pair share the machine's state. Two ratios per
model: ``frame``, the median over rounds of the paired ratio hardened /
baseline of whole frames, and ``shading``, the ratio of the medians after
subtracting the flat-colour frame (the lighting code alone; ``nan`` when the
shading costs under 5 % of the frame and the difference is noise). The issue
asks for an overhead under 5 %.

On a shared machine without a GPU, wall-clock ratios of a few per cent are
noise. ``--instructions`` measures the same configurations as *instructions
executed per frame* instead: the script runs itself under valgrind's
callgrind with llvmpipe single-threaded (``LP_NUM_THREADS=0``), counting only
inside ``Render()`` and ``WaitForCompletion()`` (one dump per frame). The
count is deterministic, whatever else the machine is doing, so the ratio of a
hardened shader to its baseline is exact on this device.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from vislight.files import atomic_write

# The GLSL of the models changed by the hardening, verbatim as it was before it
# (git 55576ec). Lambert and Wrap-around did not change: their baseline is
# their current snippet, which measures the noise of the set-up.
BASELINE_GLSL = {
    "phong": """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  if (dot(n, l) <= 0.0) return 0.0;
  vec3 r = reflect(-l, n);
  return vl_pow(max(dot(v, r), 0.0), u_shininess);
}
""",
    "blinn-phong": """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  vec3 hv = l + v;
  if (dot(n, l) <= 0.0 || dot(hv, hv) < 1e-12) return 0.0;
  vec3 h = normalize(hv);
  return vl_pow(max(dot(n, h), 0.0), u_shininess);
}
""",
    "ward": """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  float cl = dot(n, l);
  vec3 hv = l + v;
  if (cl <= 0.0 || dot(hv, hv) < 1e-12) return 0.0;
  float c = dot(n, normalize(hv));
  if (c <= 0.0) return 0.0;
  float c2 = c * c;
  float a2 = u_alpha * u_alpha;
  float s = exp(-max(1.0 - c2, 0.0) / (max(c2, 1e-12) * a2));
  if (u_form == FORM_NORMALIZED) {
    s *= sqrt(min(cl, 1.0) / max(dot(n, v), 1e-4)) / (4.0 * a2);
  }
  return s;
}
""",
    "minnaert": """\
float minnaert_base(float x, float e) {
  return e < 0.0 ? max(x, 1e-4) : max(x, 0.0);
}
float vl_diffuse(vec3 n, vec3 l, vec3 v) {
  float cl = max(dot(n, l), 0.0);
  if (cl <= 0.0) return 0.0;
  float cv = clamp(dot(n, v), 0.0, 1.0);
  if (u_form == FORM_THESIS) {
    return vl_pow(cl, 1.0 + u_k) * vl_pow(minnaert_base(1.0 - cv, 1.0 - u_k), 1.0 - u_k);
  }
  return vl_pow(cl, u_k) * vl_pow(minnaert_base(cv, u_k - 1.0), u_k - 1.0);
}
""",
    "oren-nayar": """\
float vl_diffuse(vec3 n, vec3 l, vec3 v) {
  float s2 = u_sigma * u_sigma;
  float A = 1.0 - 0.5 * s2 / (s2 + 0.33);
  float B = 0.45 * s2 / (s2 + 0.09);
  float cl = clamp(dot(n, l), 0.0, 1.0);
  float cv = clamp(dot(n, v), 0.0, 1.0);
  float g = max(0.0, dot(v, l) - cl * cv) / max(max(cl, cv), 1e-6);
  return cl * (A + B * g);
}
""",
}

#: The composed glue's normal line before the hardening, and what replaced it.
BASELINE_NORMAL = "  vec3 vl_n = normalVCVSOutput;\n"
HARDENED_NORMAL = (
    "  vec3 vl_n = dot(normalVCVSOutput, normalVCVSOutput) > 0.5 ? normalVCVSOutput"
    " : vec3(0.0, 0.0, 1.0);\n"
)


def baseline_model(model):
    """A model class with the pre-hardening snippet (same parameters), not registered."""
    from vislight.models import LightingModel

    snippet = BASELINE_GLSL.get(model.name, model.glsl)
    attrs = {
        "name": f"{model.name}-baseline",
        "terms": model.terms,
        "diffuse_model": model.diffuse_model,
        "params": model.params,
        "glsl": snippet,
        "diffuse": model.diffuse,
        "specular": model.specular,
        "__module__": __name__,
    }
    return type(f"{model.__name__}Baseline", (LightingModel,), attrs)


def _actor(plotter, mesh):
    from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper

    mapper = vtkPolyDataMapper()
    mapper.SetInputData(mesh)
    mapper.ScalarVisibilityOff()
    actor = vtkActor()
    actor.SetMapper(mapper)
    actor.GetProperty().SetInterpolationToPhong()
    actor.VisibilityOff()
    plotter.renderer.AddActor(actor)
    return actor


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--size", type=int, default=512, help="framebuffer width and height (default 512)"
    )
    ap.add_argument(
        "--frames", type=int, default=15, help="frames per configuration (median; default 15)"
    )
    ap.add_argument("--json", default="hardening_overhead.json", help="where to write the results")
    ap.add_argument(
        "--aa",
        action="store_true",
        help="A/A run: the 'baseline' is the hardened code too (measures the set-up's bias and noise)",
    )
    ap.add_argument(
        "--instructions",
        action="store_true",
        help="count instructions per frame under callgrind instead of timing (deterministic)",
    )
    ap.add_argument("--labels-file", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.instructions and not args.labels_file:
        return _instructions(args)

    from vislight.models import default_registry
    from vislight.render.meshes import uv_sphere
    from vislight.render.offscreen import configure_vtk
    from vislight.render.shading import ModelShader
    from vislight.scene.lights import Light

    configure_vtk()
    import pyvista as pv

    plotter = pv.Plotter(off_screen=True, window_size=[args.size, args.size], lighting=None)
    plotter.render_window.SetMultiSamples(0)
    plotter.add_light(pv.Light(light_type="headlight"))
    window = plotter.render_window
    mesh = uv_sphere()
    lights = [Light("directional", direction=(0.3, 0.4, 0.87))]
    configs: dict[str, object] = {}
    shaders = []
    flat = _actor(plotter, mesh)
    flat.GetProperty().LightingOff()
    configs["flat"] = flat
    builtins = [m for m in default_registry() if m.__module__.startswith("vislight.")]
    for m in builtins:
        for variant, model in (("baseline", m if args.aa else baseline_model(m)), ("hardened", m)):
            a = _actor(plotter, mesh)
            sh = ModelShader(a, plotter.renderer, model, lights=lights)
            if variant == "baseline":
                impl = sh.shader.implementation
                assert HARDENED_NORMAL in impl, "the composed glue changed: update the benchmark"
                sp = a.GetShaderProperty()
                sp.ClearFragmentShaderReplacement("//VTK::Light::Impl", True)
                old = impl if args.aa else impl.replace(HARDENED_NORMAL, BASELINE_NORMAL)
                sp.AddFragmentShaderReplacement("//VTK::Light::Impl", True, old, False)
            shaders.append(sh)
            configs[f"{m.name}/{variant}"] = a
    cam = plotter.renderer.GetActiveCamera()
    cam.SetPosition(0, 0, 5)
    cam.SetFocalPoint(0, 0, 0)
    cam.SetViewUp(0, 1, 0)
    cam.ParallelProjectionOn()
    cam.SetParallelScale(1.05)
    cam.SetClippingRange(1, 10)

    labels: list[str] = []
    label_of = {id(a): k for k, a in configs.items()}

    def frame(actor) -> float:
        labels.append(label_of[id(actor)])
        actor.VisibilityOn()
        t0 = time.perf_counter()
        window.Render()
        window.WaitForCompletion()
        dt = time.perf_counter() - t0
        actor.VisibilityOff()
        return dt * 1000.0

    for a in configs.values():  # compile every program, warm the caches
        frame(a)
        frame(a)
    labels[:] = ["warm-up"] * len(labels)
    times: dict[str, list[float]] = {k: [] for k in configs}
    names = [m.name for m in builtins]
    for i in range(args.frames):
        times["flat"].append(frame(configs["flat"]))
        for name in names:
            # each pair back to back, in alternating order, so that both share the machine's state
            order = ("baseline", "hardened") if i % 2 == 0 else ("hardened", "baseline")
            for variant in order:
                key = f"{name}/{variant}"
                times[key].append(frame(configs[key]))
    caps = window.ReportCapabilities() or ""
    device = next(
        (ln.split(":", 1)[1].strip() for ln in caps.splitlines() if "renderer string" in ln),
        "unknown",
    )
    if args.labels_file:  # the child of --instructions: the counts are in callgrind's dumps
        atomic_write(
            args.labels_file,
            json.dumps({"labels": labels, "device": device, "triangles": int(mesh.n_cells)}),
        )
        for sh in shaders:
            sh.detach()
        plotter.close()
        return 0
    med = {k: statistics.median(v) for k, v in times.items()}
    rows = []
    print(
        f"device: {device}; {args.size}x{args.size}, {mesh.n_cells} triangles, MSAA off, "
        f"median of {args.frames} interleaved frames; flat colour {med['flat']:.2f} ms"
    )
    print(
        f"{'model':<12} {'baseline ms':>11} {'hardened ms':>11} {'frame ratio':>11} {'shading ratio':>13}"
    )
    for m in builtins:
        tb, th = np.array(times[f"{m.name}/baseline"]), np.array(times[f"{m.name}/hardened"])
        b, h = med[f"{m.name}/baseline"], med[f"{m.name}/hardened"]
        paired = float(np.median(th / tb))  # median of the back-to-back ratios
        shading = (
            (h - med["flat"]) / (b - med["flat"]) if b - med["flat"] > 0.05 * b else float("nan")
        )
        rows.append(
            {
                "model": m.name,
                "baseline_ms": b,
                "hardened_ms": h,
                "frame_ratio": paired,
                "median_ratio": h / b,
                "shading_ratio": shading,
            }
        )
        print(f"{m.name:<12} {b:>11.2f} {h:>11.2f} {paired:>11.3f} {shading:>13.3f}")
    worst = max(r["frame_ratio"] for r in rows)
    print(f"worst frame ratio {worst:.3f} ({'under' if worst < 1.05 else 'OVER'} the 5 % budget)")
    atomic_write(
        args.json,
        json.dumps(
            {
                "device": device,
                "size": args.size,
                "frames": args.frames,
                "triangles": int(mesh.n_cells),
                "flat_ms": med["flat"],
                "rows": rows,
                "samples_ms": times,
            },
            indent=1,
        ),
    )
    print(f"wrote {args.json}", file=sys.stderr)
    for sh in shaders:
        sh.detach()
    plotter.close()
    return 0


def _instructions(args) -> int:
    """Run this script under callgrind and report instructions per frame."""
    import os
    import re
    import shutil
    import subprocess
    import tempfile

    if not shutil.which("valgrind"):
        print("--instructions needs valgrind (apt-get install valgrind)", file=sys.stderr)
        return 2
    tmp = Path(tempfile.mkdtemp(prefix="vislight-callgrind-"))
    labels_file = tmp / "labels.json"
    out = tmp / "cg.out"
    cmd = [
        "valgrind",
        "--tool=callgrind",
        "--collect-atstart=no",
        "--toggle-collect=vtkOpenGLRenderWindow::Render()",
        "--toggle-collect=vtkOpenGLRenderWindow::WaitForCompletion()",
        "--dump-after=vtkOpenGLRenderWindow::WaitForCompletion()",
        f"--callgrind-out-file={out}",
        sys.executable,
        __file__,
        "--size",
        str(args.size),
        "--frames",
        str(args.frames),
        "--labels-file",
        str(labels_file),
    ] + (["--aa"] if args.aa else [])
    env = dict(os.environ, LP_NUM_THREADS="0")
    print(
        f"running under callgrind (slow: a few minutes): {' '.join(cmd[:6])} ...", file=sys.stderr
    )
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if proc.returncode != 0 or not labels_file.is_file():
        print(proc.stderr[-3000:], file=sys.stderr)
        return 1
    meta = json.loads(labels_file.read_text())
    dumps = sorted(
        (p for p in tmp.glob("cg.out.*") if re.fullmatch(r"cg\.out\.\d+", p.name)),
        key=lambda p: int(p.name.rsplit(".", 1)[1]),
    )
    counts = []
    for p in dumps:
        m = re.search(r"^(?:summary|totals):\s*(\d+)", p.read_text(), re.MULTILINE)
        counts.append(int(m.group(1)) if m else 0)
    labels = meta["labels"]
    if len(counts) < len(labels):
        print(f"expected {len(labels)} dumps, found {len(counts)}", file=sys.stderr)
        return 1
    counts = counts[: len(labels)]
    per: dict[str, list[int]] = {}
    for label, c in zip(labels, counts):
        if label != "warm-up":
            per.setdefault(label, []).append(c)
    med = {k: statistics.median(v) for k, v in per.items()}
    flat = med["flat"]
    print(
        f"device: {meta['device']} (LP_NUM_THREADS=0); {args.size}x{args.size}, {meta['triangles']} triangles, "
        f"MSAA off; instructions per frame under callgrind, median of {args.frames}; flat colour {flat / 1e6:.2f} M"
    )
    print(
        f"{'model':<12} {'baseline M':>11} {'hardened M':>11} {'frame ratio':>11} {'shading ratio':>13}"
    )
    rows = []
    for key in sorted(
        {k.split("/")[0] for k in med if "/" in k}, key=lambda n: labels.index(f"{n}/baseline")
    ):
        b, h = med[f"{key}/baseline"], med[f"{key}/hardened"]
        shading = (h - flat) / (b - flat) if b > flat else float("nan")
        rows.append(
            {
                "model": key,
                "baseline_instructions": b,
                "hardened_instructions": h,
                "frame_ratio": h / b,
                "shading_ratio": shading,
                "spread": max(
                    max(per[f"{key}/baseline"]) / min(per[f"{key}/baseline"]),
                    max(per[f"{key}/hardened"]) / min(per[f"{key}/hardened"]),
                )
                - 1,
            }
        )
        print(f"{key:<12} {b / 1e6:>11.2f} {h / 1e6:>11.2f} {h / b:>11.4f} {shading:>13.4f}")
    worst = max(r["frame_ratio"] for r in rows)
    print(
        f"worst frame ratio {worst:.4f} ({'under' if worst < 1.05 else 'OVER'} the 5 % budget); "
        f"largest frame-to-frame spread {max(r['spread'] for r in rows):.2e}"
    )
    atomic_write(
        args.json,
        json.dumps(
            {
                "device": meta["device"],
                "metric": "instructions per frame (callgrind)",
                "size": args.size,
                "frames": args.frames,
                "flat_instructions": flat,
                "rows": rows,
                "samples": per,
            },
            indent=1,
        ),
    )
    print(f"wrote {args.json}", file=sys.stderr)
    shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
