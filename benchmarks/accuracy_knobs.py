"""Knobs that trade accuracy for time inside one model, measured like the cost study.

Usage::

    .venv/bin/python benchmarks/accuracy_knobs.py [--model cook-torrance] [--reference roughplastic-ggx-0.2]
        [--size 256] [--frames 15] [--spp 64] [--json knobs.json]

For one model fitted to one Mitsuba reference material (``vislight.cost``),
on the sphere and the torus:

* **tessellation**: the object from coarse to fine (the reference is rendered
  on the finest, built-in mesh);
* **per-vertex versus per-fragment evaluation**: the same composed GLSL run in
  the vertex shader (Gouraud: the colour is interpolated) or per fragment;
* **multisampling**: 0, 2, 4, 8 samples (window framebuffer, 8-bit read-back:
  VTK's float framebuffer pass has no multisampling);
* **the reference's own samples per pixel**: its estimated error at every
  doubling, against its render time.

Error: relative RMSE over the object's interior pixels against the converged
reference (``vislight.fit.rel_rmse``). Time: median ms per frame, every
configuration an actor of its own in one window, rendered round-robin,
``Render()`` + ``WaitForCompletion()``, MSAA off except in the MSAA rows.
Prints a table and writes JSON; names the device.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from dataclasses import replace

import numpy as np

from vislight.files import atomic_write


class PerVertex:
    """Run a SceneView's composed shader in the vertex shader instead (no textures)."""

    def __init__(self, view) -> None:
        from vislight.render.shading import matrix_array, set_uniform
        from vislight.shaders.compose import camera_uniform_values, uniform_values

        self.view = view
        sh = view.shader
        comp = sh.shader
        if comp.samplers:
            raise ValueError("the per-vertex variant does not sample textures")
        impl = comp.implementation.replace("normalVCVSOutput", "vl_nvs").replace(
            "gl_FragData[0] = vec4(vl_color, 1.0);", "vl_vcolor = vl_color;"
        )
        assert "vl_vcolor = vl_color;" in impl, "the composed glue changed: update PerVertex"
        sp = view.objects[0].actor.GetShaderProperty()
        sp.ClearAllFragmentShaderReplacements()
        sp.AddVertexShaderReplacement(
            "//VTK::Light::Dec",
            True,
            "//VTK::Light::Dec\nout vec3 vl_vcolor;\n"
            + comp.declarations.replace("//VTK::Light::Dec", ""),
            False,
        )
        sp.AddVertexShaderReplacement(
            "//VTK::Light::Impl",
            True,
            "//VTK::Light::Impl\n  vec4 vertexVC = vertexVCVSOutput;\n  vec3 vl_nvs = normalize(normalVCVSOutput);\n"
            + impl,
            False,
        )
        sp.AddFragmentShaderReplacement(
            "//VTK::Light::Dec", True, "//VTK::Light::Dec\nin vec3 vl_vcolor;\n", False
        )
        sp.AddFragmentShaderReplacement(
            "//VTK::Light::Impl", True, "  gl_FragData[0] = vec4(vl_vcolor, 1.0);\n", False
        )
        uniforms = sp.GetVertexCustomUniforms()

        def push(*_):
            cam = view.renderer.GetActiveCamera()
            mat = matrix_array(cam.GetViewTransformMatrix())
            values = uniform_values(comp, sh.params, sh.material, sh.lights, sh.ambient)
            values.update(
                camera_uniform_values(comp, sh.lights, mat, bool(cam.GetParallelProjection()))
            )
            for name, value in values.items():
                set_uniform(uniforms, name, value)

        push()
        self._observer = view.renderer.AddObserver("StartEvent", push)

    def undo(self) -> None:
        """Back to per-fragment evaluation (the ModelShader re-applies its replacements)."""
        self.view.renderer.RemoveObserver(self._observer)
        sp = self.view.objects[0].actor.GetShaderProperty()
        sp.ClearAllVertexShaderReplacements()
        sp.GetVertexCustomUniforms().RemoveAllUniforms()
        sh = self.view.shader
        sh.restore_last_good()  # the same variant, its replacements put back


def _with(scene, mesh, fit):
    """``scene`` with its object's mesh, the fitted values and no textures (no ambient light)."""
    s = scene.copy()
    s.ambient = (0.0, 0.0, 0.0)
    s.objects[0] = replace(
        s.objects[0],
        mesh=mesh,
        params=dict(fit.params),
        material=dict(fit.material),
        textures={"diffuse": None, "specular": None, "normal": None},
    )
    return s


def _fitted_study(scene, size, preset, model, spp, frames):
    from vislight.analysis.cost import StudyConfig, run_study

    cfg = StudyConfig(
        scene=scene,
        size=size,
        preset=preset,
        models=["lambert", model],
        frames=frames,
        max_spp=spp,
        min_spp=min(8, spp),
        target_error=0.0,
        compile_times=False,
        reference_budget=0.0,  # the reference at exactly ``spp``
    )
    return run_study(cfg, progress=_bar)


def _bar(fraction: float, message: str) -> None:
    print(
        f"\r[{'#' * int(30 * fraction):<30}] {fraction:4.0%} {message[:60]:<60}",
        end="",
        file=sys.stderr,
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="cook-torrance")
    ap.add_argument("--reference", default="roughplastic-ggx-0.2")
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--frames", type=int, default=15)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--json", default="knobs.json")
    args = ap.parse_args(argv)

    import pyvista as pv

    from vislight.analysis.fit import object_mask, rel_rmse
    from vislight.models import default_registry
    from vislight.render.meshes import MeshData, torus, uv_sphere
    from vislight.render.offscreen import OffscreenRenderer, configure_vtk
    from vislight.render.sceneview import SceneView
    from vislight.scene.document import Scene

    configure_vtk()
    reg = default_registry()
    reg.get(args.model)  # an unknown model fails here, before any rendering
    size = (args.size, args.size)
    objects = {
        "sphere": [
            (f"{2 * k}x{k}", MeshData("sphere", uv_sphere(n_lon=2 * k, n_lat=k)))
            for k in (8, 16, 32, 64, 128)
        ],
        "torus": [
            (f"{2 * k}x{k}", MeshData("torus", torus(n_major=2 * k, n_minor=k)))
            for k in (6, 12, 24, 48, 96)
        ],
    }
    rows = []
    refs = {}
    configs = []  # dicts: object, knob, setting, mesh, per_vertex, msaa (None: float read-back), fit, scene
    for obj, meshes in objects.items():
        scene = Scene.single(mesh=obj, model=args.model, ambient=0.0)
        study = _fitted_study(scene, size, args.reference, args.model, args.spp, 3)
        print(file=sys.stderr)
        fit = study.model(args.model)
        refs[obj] = study.reference
        base = {"object": obj, "fit": fit, "scene": scene, "msaa": None}
        for label, mesh in meshes:
            for per_vertex in (False, True):
                configs.append(
                    dict(
                        base,
                        knob="per-vertex" if per_vertex else "per-fragment",
                        setting=label,
                        mesh=mesh,
                        per_vertex=per_vertex,
                    )
                )
        if obj == "sphere":
            for samples in (0, 2, 4, 8):
                configs.append(
                    dict(
                        base,
                        knob="msaa",
                        setting=f"{samples} samples",
                        mesh=meshes[-1][1],
                        per_vertex=False,
                        msaa=samples,
                    )
                )

    # Errors: float read-back (MSAA rows: 8-bit window read-back).
    device = ""
    with OffscreenRenderer(size, reg) as r:
        for c in configs:
            if c["msaa"] is not None:
                continue
            r.load(_with(c["scene"], c["mesh"], c["fit"]))
            per_vertex = PerVertex(r.view) if c["per_vertex"] else None
            res = r.render()
            if per_vertex is not None:
                per_vertex.undo()
            ref = refs[c["object"]]
            mask = object_mask(res.coverage, ref.coverage)
            rows.append(
                {
                    "object": c["object"],
                    "knob": c["knob"],
                    "setting": c["setting"],
                    "triangles": c["mesh"].n_triangles,
                    "rel_rmse": rel_rmse(res.linear, ref.image, mask),
                }
            )
        device = r.device
    for c in configs:
        if c["msaa"] is None:
            continue
        p = pv.Plotter(off_screen=True, window_size=list(size), lighting=None)
        p.render_window.SetMultiSamples(c["msaa"])
        p.set_background((0, 0, 0))
        v = SceneView(p)
        v.show(_with(c["scene"], c["mesh"], c["fit"]), markers=False)
        v.place_camera(c["scene"].camera)
        p.camera_set = True  # or pyvista resets the camera on the first render
        img = np.asarray(p.screenshot(return_img=True))[..., :3].astype(np.float64) / 255.0
        ref = refs[c["object"]]
        mask = object_mask((img.max(axis=2) > 0).astype(np.float32), ref.coverage)
        rows.append(
            {
                "object": c["object"],
                "knob": c["knob"],
                "setting": c["setting"],
                "triangles": c["mesh"].n_triangles,
                "rel_rmse": rel_rmse(img, np.clip(ref.image, 0, 1), mask),
                "ms_per_frame": _time_window(p, args.frames),
            }
        )
        v.close()
        p.close()

    # Times of the tessellation and per-vertex/per-fragment rows: one actor each, round-robin.
    plotter = pv.Plotter(off_screen=True, window_size=list(size), lighting=None)
    plotter.render_window.SetMultiSamples(0)
    window = plotter.render_window
    timed = [c for c in configs if c["msaa"] is None]
    views = []
    for c in timed:
        v = SceneView(_SharedRenderer(plotter))
        v.show(_with(c["scene"], c["mesh"], c["fit"]), markers=False)
        if c["per_vertex"]:
            PerVertex(v)
        v.objects[0].actor.VisibilityOff()
        views.append(v)
    views[0].set_view("front", "perspective")  # all views share the renderer's camera
    times = [[] for _ in timed]
    for a in range(2 + args.frames):
        for i, v in enumerate(views):
            v.objects[0].actor.VisibilityOn()
            t0 = time.perf_counter()
            window.Render()
            window.WaitForCompletion()
            dt = (time.perf_counter() - t0) * 1000.0
            v.objects[0].actor.VisibilityOff()
            if a >= 2:
                times[i].append(dt)
    by_key = {(r["object"], r["knob"], r["setting"]): r for r in rows}
    for c, t in zip(timed, times):
        by_key[(c["object"], c["knob"], c["setting"])]["ms_per_frame"] = statistics.median(t)
    for v in views:
        v.close()
    plotter.close()

    print(
        f"device: {device}; model {args.model} fitted to {args.reference}; {args.size}x{args.size}; "
        f"median of {args.frames} frames, round-robin"
    )
    print(
        f"{'object':<7} {'knob':<13} {'setting':<11} {'triangles':>9} {'ms/frame':>9} {'rel. RMSE':>9}"
    )
    for r in rows:
        print(
            f"{r['object']:<7} {r['knob']:<13} {r['setting']:<11} {r['triangles']:>9} "
            f"{r['ms_per_frame']:>9.2f} {100 * r['rel_rmse']:>8.2f}%"
        )
    spp = []
    for obj, ref in refs.items():
        for h in ref.history:
            spp.append({"object": obj, **h})
            print(
                f"{obj:<7} {'reference':<13} {str(h['spp']) + ' spp':<11} {'':>9} "
                f"{1000 * h['seconds']:>9.0f} {100 * h['estimated_error']:>8.3f}%  (ms of Mitsuba, estimated)"
            )
    atomic_write(
        args.json,
        json.dumps(
            {
                "device": device,
                "model": args.model,
                "reference": args.reference,
                "size": size,
                "frames": args.frames,
                "rows": rows,
                "reference_spp": spp,
            },
            indent=1,
        ),
    )
    print(f"wrote {args.json}", file=sys.stderr)
    return 0


class _SharedRenderer:
    """A plotter stand-in so several SceneViews share one renderer (one actor each).

    Each SceneView replaces the renderer's lights by one headlight: the last
    one stays, as with a single view."""

    def __init__(self, plotter) -> None:
        self._p = plotter
        self.renderer = plotter.renderer

    def add_light(self, light) -> None:
        self._p.add_light(light)

    def add_mesh(self, *a, **k):
        return self._p.add_mesh(*a, **k)


def _time_window(plotter, frames: int) -> float:
    w = plotter.render_window
    for _ in range(2):
        w.Render()
        w.WaitForCompletion()
    out = []
    for _ in range(frames):
        t0 = time.perf_counter()
        w.Render()
        w.WaitForCompletion()
        out.append((time.perf_counter() - t0) * 1000.0)
    return statistics.median(out)


if __name__ == "__main__":
    sys.exit(main())
