#!/usr/bin/env python3
"""Frame time of specialised shaders against the all-effects uber-shader and the thesis's approach.

For each example scene (``assets/scenes/*.toml``) three configurations, each
in its own off-screen window (so each keeps its compiled programs):

``specialised``
    every object's shader holds exactly its effect set;
``all-effects``
    every object's shader is the uber-shader: every effect compiled in,
    switched off by uniforms;
``thesis``
    the thesis's final shader: two models evaluated for every fragment (the
    object's own model and a second one, each as an all-effects shader) and
    one picked by a uniform, as its split view did with ``gl_FragCoord.x``.

``flat``
    the same objects, passes and shadow maps, each writing a constant colour:
    the frame's cost outside vislight's shading (geometry, VTK's fixed code,
    the passes). ``shading`` columns subtract it: what the lighting code costs.

Frames are timed as the app draws them, into the window's own framebuffer
(``--target float``: into the float target that the image check reads back,
which adds a framebuffer and a copy to every configuration), round-robin (one
frame of each configuration in turn, ``Render()`` + ``WaitForCompletion()``,
multisampling off); the median is reported. Compile time per variant is the
first frame after loading minus the median frame (Mesa's shader disk cache
off, float target). Prints a table and writes JSON::

    python benchmarks/effects.py [--size 512x512] [--rounds 15] [--target window|float] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")

import numpy as np  # noqa: E402

from vislight.files import atomic_write  # noqa: E402
from vislight.render import vtkerrors  # noqa: E402
from vislight.render.offscreen import OffscreenRenderer  # noqa: E402
from vislight.render.shading import install_replacements, set_uniform  # noqa: E402
from vislight.scene.reading import load_scene  # noqa: E402
from vislight.shaders.compose import compose, uniform_values  # noqa: E402

CONFIGS = ("specialised", "all-effects", "thesis", "flat")


def _second_model(name: str) -> str:
    return "wrap" if name == "oren-nayar" else "oren-nayar"


def make_thesis(r: OffscreenRenderer) -> None:
    """Turn every object's uber-shader into the thesis's two-model shader (benchmark only)."""
    for o in r.objects:
        ms = o.shader
        a = ms.shader
        b_model = r.registry.get(_second_model(ms.model.name))
        b = compose(
            b_model,
            ms.lights,
            "diffuse" in ms.textures,
            "specular" in ms.textures,
            ms.material,
            True,
            "normal" in ms.textures,
            ms.shadow_lights,
        )

        def rename(text: str) -> str:
            return re.sub(r"\bvl_(diffuse|specular)\(", r"vl_\1_b(", text)

        b_snippets = "".join(
            f"#line {blk.base}\n{rename(blk.text)}"
            for blk in b.blocks
            if blk.owner not in ("vislight prelude", "vislight")
        )
        dec = a.declarations + "\n" + b_snippets + "\n"

        def body(sh, out: str, ren) -> str:
            text = sh.implementation.split("\n", 1)[1]  # drop the #line
            text = text.replace("gl_FragData[0] = vec4(vl_color, 1.0);", f"{out} = vl_color;")
            return "  {\n" + ren(text) + "  }\n"

        impl = (
            "  vec3 vl_col_a; vec3 vl_col_b;\n"
            + body(a, "vl_col_a", lambda t: t)
            + body(b, "vl_col_b", rename)
            + "  gl_FragData[0] = vec4(vl_pick == 0 ? vl_col_a : vl_col_b, 1.0);\n"
        )
        sp = o.actor.GetShaderProperty()
        sp.ClearAllFragmentShaderReplacements()
        install_replacements(sp, dec, impl, a.vtk_shadows)  # as ModelShader does
        sp.AddFragmentShaderReplacement("//VTK::TCoord::Impl", True, "", False)
        u = sp.GetFragmentCustomUniforms()
        for name, value in uniform_values(
            b, b_model.resolve(), ms.material, ms.lights, ms.ambient
        ).items():
            set_uniform(u, name, value)
        ms.push_values()  # the model's own values win where names are shared
        u.SetUniformi("vl_pick", 0)


def make_flat(r: OffscreenRenderer) -> None:
    """Every object writes a constant colour (same geometry, passes and shadow maps; benchmark
    only)."""
    for o in r.objects:
        a = o.shader.shader
        sp = o.actor.GetShaderProperty()
        sp.ClearAllFragmentShaderReplacements()
        install_replacements(
            sp, a.declarations, "  gl_FragData[0] = vec4(0.5, 0.5, 0.5, 1.0);\n", a.vtk_shadows
        )
        sp.AddFragmentShaderReplacement("//VTK::TCoord::Impl", True, "", False)


def frame(r: OffscreenRenderer) -> float:
    t0 = time.perf_counter()
    r.window.Render()
    r.window.WaitForCompletion()
    return (time.perf_counter() - t0) * 1000.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", default="512x512")
    ap.add_argument("--rounds", type=int, default=15)
    ap.add_argument("--json", default=str(ROOT / "benchmarks" / "effects.json"))
    ap.add_argument(
        "--scenes", nargs="*", default=None, help="scene files (default: assets/scenes/*.toml)"
    )
    ap.add_argument(
        "--target",
        choices=("window", "float"),
        default="window",
        help="what frames are timed drawing into (default: %(default)s, as the app)",
    )
    args = ap.parse_args(argv)
    w, h = (int(x) for x in args.size.lower().split("x"))
    paths = (
        [Path(p) for p in args.scenes]
        if args.scenes
        else sorted((ROOT / "assets" / "scenes").glob("*.toml"))
    )
    results = []
    device = None
    for path in paths:
        scene = load_scene(path)
        rs = {c: OffscreenRenderer((w, h)) for c in CONFIGS}
        compile_ms = {}
        try:
            images = {}
            for c, r in rs.items():
                r.load(scene, all_effects=(c != "specialised"))
                if c == "thesis":
                    make_thesis(r)
                elif c == "flat":
                    make_flat(r)
                with vtkerrors.collect() as messages:
                    first = frame(r)
                if any(vtkerrors.is_shader_error(m) for m in messages):
                    raise RuntimeError(
                        f"{path.stem}: the {c} shader does not compile:\n"
                        + "\n".join(messages)[-2000:]
                    )
                images[c] = r.read_target()[..., :3]
                second = statistics.median(frame(r) for _ in range(3))
                compile_ms[c] = max(first - second, 0.0)
                device = device or r.device
            for c in (
                "all-effects",
                "thesis",
            ):  # the same picture, or the timing compares different work
                diff = float(np.abs(images[c] - images["specialised"]).max())
                if diff > 1e-5:
                    raise RuntimeError(f"{path.stem}: {c} differs from specialised by {diff}")
            for r in rs.values():
                r.draw_to_window(args.target == "window")
                frame(r)  # the window's passes warm
            times = {c: [] for c in CONFIGS}
            for _ in range(args.rounds):
                for c in CONFIGS:
                    times[c].append(frame(rs[c]))
            med = {c: statistics.median(t) for c, t in times.items()}
            info = {
                "scene": path.stem,
                "objects": len(scene.objects),
                "triangles": sum(o.mesh.n_triangles for o in rs["specialised"].objects),
                "ms_per_frame": med,
                "compile_ms": compile_ms,
                "glsl_lines": {
                    "specialised": [o.shader.shader.glsl_lines for o in rs["specialised"].objects],
                    "all-effects": [o.shader.shader.glsl_lines for o in rs["all-effects"].objects],
                },
                "speedup_vs_all_effects": med["all-effects"] / med["specialised"],
                "speedup_vs_thesis": med["thesis"] / med["specialised"],
                # The lighting code alone: each frame minus the flat frame.
                "shading_ms": {c: max(med[c] - med["flat"], 0.0) for c in CONFIGS[:3]},
            }
            sh = info["shading_ms"]
            info["shading_speedup_vs_all_effects"] = (
                sh["all-effects"] / sh["specialised"] if sh["specialised"] else None
            )
            info["shading_speedup_vs_thesis"] = (
                sh["thesis"] / sh["specialised"] if sh["specialised"] else None
            )
            results.append(info)
        finally:
            for r in rs.values():
                r.close()
    out = {
        "device": device,
        "size": [w, h],
        "rounds": args.rounds,
        "msaa": 0,
        "target": args.target,
        "scenes": results,
    }
    print(
        f"device: {device}; {w}x{h}, MSAA off, median of {args.rounds} interleaved frames "
        f"drawn into the {'window framebuffer' if args.target == 'window' else 'float target'}"
    )
    print(
        f"{'scene':<22}{'specialised':>12}{'all-effects':>12}{'thesis':>10}{'flat':>9}{'x uber':>8}{'x thesis':>9}"
        f"{'shading x uber':>15}{'x thesis':>9}{'compile ms (spec/all/thesis)':>32}"
    )

    def ratio(v):
        return f"{v:.2f}" if v is not None else "-"

    for s in results:
        m, c = s["ms_per_frame"], s["compile_ms"]
        print(
            f"{s['scene']:<22}{m['specialised']:>10.1f}ms{m['all-effects']:>10.1f}ms{m['thesis']:>8.1f}ms"
            f"{m['flat']:>7.1f}ms{s['speedup_vs_all_effects']:>8.2f}{s['speedup_vs_thesis']:>9.2f}"
            f"{ratio(s['shading_speedup_vs_all_effects']):>15}{ratio(s['shading_speedup_vs_thesis']):>9}"
            f"{c['specialised']:>14.0f} /{c['all-effects']:>6.0f} /{c['thesis']:>6.0f}"
        )
    atomic_write(args.json, json.dumps(out, indent=2) + "\n")
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
