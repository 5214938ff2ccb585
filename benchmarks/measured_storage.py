"""Where the measured model's weights live: uniform arrays (what it uses) or a float texture.

Usage::

    .venv/bin/python benchmarks/measured_storage.py [--size 256] [--frames 15] [--json out.json]

The same sphere (orthographic front view, one directional light, MSAA off), shaded by the
measured model two ways: its weights as the uniform array ``u_nbrdf`` (744 floats read
with constant indices: :mod:`vislight.models.measured`), and as a 186 x 1 RGBA32F texture
read with ``texelFetch`` (the same GLSL with every ``vec4(u_nbrdf[4i..4i+3])`` replaced by
``texelFetch(vl_nbrdf_tex, ivec2(i, 0), 0)``). VTK 9.7's ``vtkTexture`` crashes here when
given RGBA32F data, so the texture variant reads an RGBA8 texture of the same size with
the same 186 fetches per network: its image is wrong, its cost is the fetches' (a float
texture's fetch costs no less). The two are rendered round-robin (each timed frame after an untimed one),
``Render()`` + ``WaitForCompletion()``; the median of ``--frames`` frames is reported,
with a flat-colour frame (the same glue, ``D = 1``) to subtract.
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from vislight.analysis.cost import FlatBaseline  # noqa: E402
from vislight.files import atomic_write  # noqa: E402
from vislight.models import Registry, measured_data  # noqa: E402
from vislight.models.measured import Measured  # noqa: E402
from vislight.render.offscreen import OffscreenRenderer  # noqa: E402
from vislight.scene.document import Scene  # noqa: E402
from vislight.scene.lights import Light  # noqa: E402

_VEC4 = re.compile(r"vec4\(u_nbrdf\[(\d+)\], u_nbrdf\[\d+\], u_nbrdf\[\d+\], u_nbrdf\[\d+\]\)")
MESH = "planet"  # a sphere with texture coordinates
_VEC2 = re.compile(r"vec2\(u_nbrdf\[(\d+)\], u_nbrdf\[\d+\]\)")


def _texture_glsl() -> str:
    g = _VEC4.sub(
        lambda m: f"texelFetch(vl_nbrdf_tex, ivec2({int(m.group(1)) // 4}, 0), 0)", Measured.glsl
    )
    g = _VEC2.sub(lambda m: f"texelFetch(vl_nbrdf_tex, ivec2({int(m.group(1)) // 4}, 0), 0).xy", g)
    assert "u_nbrdf[" not in g
    return g


class MeasuredTexture(Measured):
    """The measured model reading its weights from a float texture (benchmark only)."""

    name = "measured-texture"
    data = ()
    textures = Measured.textures  # its MERL-table texture (a 3 x 3 placeholder: the network)
    glsl = _texture_glsl()

    def data_values(self, p):
        return {}


# vislight refuses a snippet that declares a uniform, and VTK declares a property texture's
# sampler after vislight's code: the benchmark declares its own sampler (after the class is
# checked), which reads the texture unit VTK binds; the fetches are what is timed.
MeasuredTexture.glsl = "uniform sampler2D vl_nbrdf_tex;\n" + MeasuredTexture.glsl


def _texture(packed: np.ndarray):
    """The weights' texture: 186 x 1 RGBA8 (see the module docstring: VTK's vtkTexture
    crashed here with RGBA32F data, so the timing reads an 8-bit texture of the same size
    with the same 186 ``texelFetch`` per network; the images then differ)."""
    import pyvista as pv

    q = np.clip(np.abs(packed.reshape(1, -1, 4)) * 64.0, 0, 255).astype(np.uint8)
    tex = pv.numpy_to_texture(q)
    tex.SetInterpolate(False)
    tex.SetMipmap(False)
    return tex


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--frames", type=int, default=15)
    ap.add_argument("--material", default="gold-metallic-paint")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    reg = Registry().load_entry_points()
    reg.register(MeasuredTexture)
    light = Light("directional", direction=(0.3, 0.4, 0.87))
    packed = measured_data.pack_weights(measured_data.load().weights_of(args.material))
    tex = _texture(packed)
    variants = {"flat": FlatBaseline, "uniforms": Measured, "texture": MeasuredTexture}
    times = {k: [] for k in variants}
    images = {}
    with OffscreenRenderer((args.size, args.size), reg) as r:

        def show(model):
            scene = Scene.single(
                mesh="sphere",
                model=model,
                params={"material": args.material} if model is not FlatBaseline else {},
                material={"ka": 0.0, "kd": 1.0},
                diffuse_texture=None,
                specular_texture=None,
                lights=[light],
                ambient=0.0,
                view="front",
                projection="ortho",
            )
            r.load(scene)
            prop = r.objects[0].actor.GetProperty()
            if model is MeasuredTexture:
                prop.SetTexture("vl_nbrdf_vtk", tex)
            else:
                prop.RemoveTexture("vl_nbrdf_vtk")

        for k, model in variants.items():
            show(model)
            images[k] = r.render().linear
        for _ in range(args.frames):
            for k, model in variants.items():
                show(model)
                r.render()
                t0 = time.perf_counter()
                r.window.Render()
                r.window.WaitForCompletion()
                times[k].append((time.perf_counter() - t0) * 1000.0)
        device = r.device
    same = float(np.max(np.abs(images["uniforms"] - images["texture"])))  # 8-bit: not 0
    ms = {k: statistics.median(v) for k, v in times.items()}
    print(
        f"device: {device}; {args.size}x{args.size} sphere, {args.material}; "
        f"max |uniforms - texture| = {same:.3g}"
    )
    print("| storage | ms/frame | minus flat |")
    print("|---|---|---|")
    for k in ("flat", "uniforms", "texture"):
        print(f"| {k} | {ms[k]:.2f} | {ms[k] - ms['flat']:.2f} |")
    if args.json:
        atomic_write(
            Path(args.json),
            json.dumps(
                {
                    "device": device,
                    "size": args.size,
                    "frames": args.frames,
                    "ms_per_frame": ms,
                    "max_difference": same,
                },
                indent=2,
            )
            + "\n",
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
