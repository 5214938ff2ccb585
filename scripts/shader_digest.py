#!/usr/bin/env python3
"""One sha256 over the composed shaders and the uniform values of a broad set of variants.

A refactoring of ``vislight.shaders`` or ``vislight.render`` that changes no behaviour leaves
this digest as it was: run it before and after (``python scripts/shader_digest.py``; with
``--json FILE`` it also writes each variant's own digest, to diff two runs).

Each variant goes through the real path: a :class:`vislight.render.shading.ModelShader` is
built on a recording stand-in of a VTK actor and renderer (no GL context: composition is pure
Python, and the stand-ins record exactly the calls VTK would get). A variant's digest covers

- the composed shader (:class:`vislight.shaders.compose.ComposedShader`): key and variant name,
  declarations, implementation, uniforms, samplers, blocks (the compile log's line map), light
  loops, and the effect set with every effect's reason;
- every fragment-shader replacement installed on the actor (the display stage, the accumulated
  image's stage, the shadow guard and tail, the texture-coordinate replacement);
- the value of every custom uniform after construction, and again after a frame's samples, the
  display's exposure and marks and an accumulated image are set (values only);
- which texture each sampler is bound to.

The variants: every registered model x light sets of 1 to 13 lights of every kind (attenuated or
not, some casting shadows) and looped classes (:data:`vislight.shaders.light_code.LOOP_FROM`
lights or more) x ``ks`` on and off x textures (none; diffuse; diffuse, specular and normal map;
a normal map alone) x specialised or all-effects x no environment, a constant one, the sky
(Monte Carlo or irradiance, decided by the model), each a plain or a display shader. On top, the
environment's textures as the shaders get them (radiance and pdf, CDFs, irradiance; the
skybox's) for the sky and a constant map.
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import json
import sys
import zlib
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from vislight.models import default_registry  # noqa: E402
from vislight.render.environment import background_radiance, environment_textures  # noqa: E402
from vislight.render.environment_map import environment_map  # noqa: E402
from vislight.render.shading import ModelShader  # noqa: E402
from vislight.scene.environment import Environment  # noqa: E402
from vislight.scene.lights import Light  # noqa: E402
from vislight.shaders.light_code import LOOP_FROM  # noqa: E402


# ----------------------------------------------------------------------
# Recording stand-ins of the VTK objects ModelShader talks to
class _Texture:
    """A texture handed to the shader (recorded by its label)."""

    def __init__(self, label: str) -> None:
        self.label = label


def _label(texture: Any) -> str:
    return getattr(texture, "label", type(texture).__name__)


class _Uniforms:
    """``vtkUniforms``: the last value of each uniform, with the setter that set it."""

    def __init__(self) -> None:
        self.values: dict[str, tuple] = {}

    def RemoveAllUniforms(self) -> None:  # noqa: N802 - VTK's names
        self.values.clear()

    def SetUniformi(self, name, value) -> None:  # noqa: N802
        self.values[name] = ("i", int(value))

    def SetUniformf(self, name, value) -> None:  # noqa: N802
        self.values[name] = ("f", float(value))

    def SetUniform3f(self, name, value) -> None:  # noqa: N802
        self.values[name] = ("3f", tuple(float(c) for c in value))

    def SetUniform1fv(self, name, count, values) -> None:  # noqa: N802
        self.values[name] = ("1fv", int(count), tuple(float(c) for c in values))

    def SetUniformMatrix4x4v(self, name, count, values) -> None:  # noqa: N802
        self.values[name] = ("m4v", int(count), tuple(float(c) for c in values))


class _ShaderProperty:
    def __init__(self) -> None:
        self.replacements: list[tuple] = []
        self.uniforms = _Uniforms()

    def AddFragmentShaderReplacement(self, tag, first, value, every) -> None:  # noqa: N802
        self.replacements.append((tag, bool(first), value, bool(every)))

    def ClearAllFragmentShaderReplacements(self) -> None:  # noqa: N802
        self.replacements.clear()

    def GetFragmentCustomUniforms(self) -> _Uniforms:  # noqa: N802
        return self.uniforms


class _Property:
    def __init__(self) -> None:
        self.textures: dict[str, Any] = {}

    def GetTexture(self, name):  # noqa: N802
        return self.textures.get(name)

    def SetTexture(self, name, texture) -> None:  # noqa: N802
        self.textures[name] = texture

    def RemoveTexture(self, name) -> None:  # noqa: N802
        self.textures.pop(name, None)


class _Matrix:
    def __init__(self, m: np.ndarray) -> None:
        self.m = m

    def GetElement(self, r, c) -> float:  # noqa: N802
        return float(self.m[r, c])


def _rotation(axis: np.ndarray, degrees: float) -> np.ndarray:
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    t = np.radians(degrees)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(t) * k + (1 - np.cos(t)) * (k @ k)


#: A camera turned off every axis and moved back; an object rotated and scaled.
_VIEW = np.eye(4)
_VIEW[:3, :3] = _rotation([0.3, 1.0, 0.2], 37.0)
_VIEW[:3, 3] = (0.2, -0.1, -6.0)
_OBJECT = np.eye(4)
_OBJECT[:3, :3] = _rotation([1.0, 0.2, -0.4], -23.0) @ np.diag([1.5, 0.8, 1.1])
_OBJECT[:3, 3] = (0.5, 0.25, -0.75)


class _Actor:
    def __init__(self) -> None:
        self.shader_property = _ShaderProperty()
        self.property = _Property()

    def GetShaderProperty(self) -> _ShaderProperty:  # noqa: N802
        return self.shader_property

    def GetProperty(self) -> _Property:  # noqa: N802
        return self.property

    def GetMatrix(self) -> _Matrix:  # noqa: N802
        return _Matrix(_OBJECT)

    def GetVisibility(self) -> int:  # noqa: N802
        return 1


class _Camera:
    def __init__(self, parallel: bool) -> None:
        self.parallel = parallel

    def GetViewTransformMatrix(self) -> _Matrix:  # noqa: N802
        return _Matrix(_VIEW)

    def GetParallelProjection(self) -> int:  # noqa: N802
        return int(self.parallel)


class _Renderer:
    def __init__(self, parallel: bool) -> None:
        self.camera = _Camera(parallel)

    def AddObserver(self, event, callback) -> int:  # noqa: N802
        return 1

    def RemoveObserver(self, tag) -> None:  # noqa: N802
        pass

    def GetActiveCamera(self) -> _Camera:  # noqa: N802
        return self.camera

    def GetTiledAspectRatio(self) -> float:  # noqa: N802
        return 1.5


# ----------------------------------------------------------------------
# The variants
def _lights() -> dict[str, tuple[list[Light], tuple[int, ...]]]:
    """Named light sets, each with the indices of the lights whose shadows are rendered."""
    d = Light("directional", direction=(0.3, 0.8, 0.5), color=(1.0, 0.9, 0.8), intensity=1.3)
    p = Light("point", position=(2.0, 1.5, 3.0), color=(0.7, 0.8, 1.0), specular_color=(1, 1, 0.5))
    pa = Light("point", position=(-1.5, 2.0, 2.5), attenuation=(1.0, 0.15, 0.02), intensity=2.0)
    s = Light("spot", position=(0.0, 3.0, 3.0), direction=(0.0, -1.0, -1.0), cutoff=25,
              exponent=3.0)  # fmt: skip
    sa = Light("spot", position=(1.0, 2.0, -3.0), direction=(-0.2, -0.5, 1.0), cutoff=40,
               exponent=0.5, attenuation=(0.5, 0.1, 0.05), color=(0.2, 1.0, 0.4))  # fmt: skip
    kinds = [d, p, pa, s, sa]
    thirteen = [
        k.with_(intensity=0.2 + 0.1 * i, color=(1.0, 0.1 * (i % 10), 0.5))
        for i, k in enumerate(itertools.islice(itertools.cycle(kinds), 13))
    ]

    def many(light: Light, n: int) -> list[Light]:
        return [
            light.with_(position=(np.cos(i) * 3, 1.0 + 0.1 * i, np.sin(i) * 3), intensity=0.05 * i)
            for i in range(n)
        ]

    loop_p = many(p, LOOP_FROM)
    loop_sa = many(sa, LOOP_FROM + 3)
    loop_d = [d.with_(direction=(np.cos(i), 0.5, np.sin(i))) for i in range(LOOP_FROM)]
    return {
        "none": ([], ()),
        "directional": ([d], ()),
        "point": ([p], ()),
        "point-attenuated": ([pa], ()),
        "spot": ([s], ()),
        "spot-attenuated": ([sa], ()),
        "five-kinds": (kinds, ()),
        "five-kinds-shadows": (kinds, (0, 3, 4)),
        "thirteen": (thirteen, ()),
        "thirteen-shadows": (thirteen, (1, 12)),
        "loop-point+2": (loop_p + [d, s], ()),
        "loop-point-shadow": ([p.with_(casts_shadows=True)] + loop_p, (0,)),
        "loops-spot-attenuated+directional": (loop_sa + loop_d, ()),
        "loop-under-the-threshold": (many(p, LOOP_FROM - 1), ()),
    }


TEXTURES = {
    "none": (),
    "diffuse": ("diffuse",),
    "diffuse+specular+normal": ("diffuse", "specular", "normal"),
    "normal": ("normal",),
}
ENVIRONMENTS = {
    "none": None,
    "constant": Environment("constant", color=(0.6, 0.7, 0.9), intensity=0.7, rotate=30.0),
    "sky": Environment("sky", intensity=1.25, rotate=-45.0, background=True),
}
ENV_TEXTURES = {n: _Texture(f"env:{n}") for n in ("vl_env_map", "vl_env_cdf", "vl_env_irr")}


def _canonical(value: Any) -> Any:
    """``value`` as JSON-able text-stable data (floats by repr, arrays by dtype, shape, bytes)."""
    if isinstance(value, np.ndarray):
        return ["ndarray", str(value.dtype), list(value.shape), hashlib.sha256(value).hexdigest()]
    if isinstance(value, (list, tuple)):
        return [_canonical(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))}
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (np.floating, np.integer)):
        return repr(value.item())
    if isinstance(value, (str, int, bool)) or value is None:
        return value
    return repr(value)


def _state(actor: _Actor) -> dict[str, Any]:
    sp = actor.shader_property
    return {
        "replacements": sp.replacements,
        "uniforms": sp.uniforms.values,
        "textures": {k: _label(v) for k, v in actor.property.textures.items()},
    }


def variant(model, lights, shadows, ks, textures, all_effects, env, display, parallel) -> dict:
    """Everything one variant gives VTK (see the module docstring)."""
    actor = _Actor()
    material = {"ka": (0.1, 0.12, 0.14), "kd": (0.6, 0.5, 0.4), "ks": ks}
    shader = ModelShader(
        actor, _Renderer(parallel), model, None, material, lights, (0.05, 0.1, 0.15),
        {role: _Texture(role) for role in textures}, all_effects, shadows, display, env,
        ENV_TEXTURES if env is not None else None,
    )  # fmt: skip
    cs = shader.shader
    out: dict[str, Any] = {
        "key": repr(cs.key),
        "variant": cs.key.variant,
        "declarations": cs.declarations,
        "implementation": cs.implementation,
        "uniforms": cs.uniforms,
        "samplers": cs.samplers,
        "blocks": [(b.owner, b.base, b.text) for b in cs.blocks],
        "loops": repr(cs.loops),
        "source": cs.source(),
        "effects": [(e.name, e.reason, e.compiled) for e in cs.effects.effects],
        "env_mode": shader.env_mode,
        "env_sampled": shader.env_sampled,
        "installed": _state(actor),
    }
    shader.set_env_samples(32, 8)
    shader.set_display(exposure=2.5, mark_clipped=True)
    shader.set_accumulated(_Texture("accumulated"))
    out["after"] = _state(actor)
    return _canonical(out)


def variants():
    """``(name, arguments)`` of every variant: the product of the dimensions in the module
    docstring, each variant a plain or a display shader and seen in perspective or orthographic
    projection as a hash of its name says (half of each, spread over every other dimension)."""
    registry = default_registry()
    lights = _lights()
    for model_name, (ln, (ls, shadows)), ks, (tn, tex), ae, (en, env) in itertools.product(
        sorted(registry.names()),
        lights.items(),
        ((0.3, 0.4, 0.5), (0.0, 0.0, 0.0)),
        TEXTURES.items(),
        (False, True),
        ENVIRONMENTS.items(),
    ):
        name = (
            f"{model_name}|lights={ln}|ks={'on' if any(ks) else 'off'}|tex={tn}|"
            f"{'all-effects' if ae else 'specialised'}|env={en}"
        )
        bits = zlib.crc32(name.encode())
        display, parallel = bool(bits & 1), bool(bits & 2)
        name += f"|{'display' if display else 'plain'}|{'ortho' if parallel else 'perspective'}"
        yield name, (registry.get(model_name), ls, shadows, ks, tex, ae, env, display, parallel)


def _texture_array(texture) -> np.ndarray:
    from vtkmodules.util.numpy_support import vtk_to_numpy

    image = texture.GetInput()
    a = vtk_to_numpy(image.GetPointData().GetScalars())
    w, h, _ = image.GetDimensions()
    return a.reshape(h, w, -1)


def maps() -> dict[str, Any]:
    """The environments' textures as the shaders and the skybox get them."""
    out = {}
    for name, env in ENVIRONMENTS.items():
        if env is None:
            continue
        m = environment_map(env)
        textures = environment_textures(m)
        entry = {k: _texture_array(t) for k, t in sorted(textures.items())}
        entry["background"] = background_radiance(m, env.rotate)
        out[f"map|{name}"] = _canonical(entry)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", help="write each variant's sha256 to this JSON file")
    args = ap.parse_args(argv)
    total = hashlib.sha256()
    each: dict[str, str] = {}
    items = [(name, variant(*a)) for name, a in variants()]
    items += list(maps().items())
    for name, data in items:
        text = json.dumps([name, data], sort_keys=True, separators=(",", ":")).encode()
        total.update(hashlib.sha256(text).digest())
        each[name] = hashlib.sha256(text).hexdigest()
    print(f"{total.hexdigest()}  {len(items)} variants")
    if args.json:
        Path(args.json).write_text(json.dumps(each, indent=1, sort_keys=True) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
