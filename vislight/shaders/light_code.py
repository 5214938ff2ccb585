"""The lights' part of the shading equation: one block per light, or one loop per class of lights.

A light's code is specialised to its kind (directional, point, spot) and to whether it attenuates
(:class:`~vislight.shaders.effects.LightSlot`). Few lights get one unrolled block each, their
values in uniforms of their own (``vl_light<i>_pos``, ``vl_light<i>_diffuse``, ...). Lights of one
class that number :data:`LOOP_FROM` or more, none of them casting a shadow, are shaded instead by
one loop over a uniform array of one ``mat4`` per light (:class:`LightLoop`): unrolled, the model's
terms are compiled once per light, and the first frame of 100 point lights took llvmpipe 9.4 s;
the loop compiles the terms once (0.93 s; ``benchmarks/lights.json``).

A loop's ``mat4`` holds, column by column (``[j][c]`` in GLSL, ``[j, c, :]`` in NumPy):

====  ==========================================================  ==========================
col   xyz                                                         w
====  ==========================================================  ==========================
0     position in view coordinates (towards-the-light direction   cosine of the spot cut-off
      of a directional light)
1     spot direction in view coordinates                          spot exponent
2     diffuse colour ``Id``                                       constant attenuation
3     specular colour ``Is``                                      linear attenuation
====  ==========================================================  ==========================

and the quadratic attenuation coefficients of an attenuated class are a ``float`` array of their
own (``<uniform>_quadratic``). A light's sum is the same as in its unrolled block; the lights of a
loop are summed after the unrolled ones, in their order.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vislight.scene.lights import Light
from vislight.shaders.effects import EffectSet

__all__ = [
    "LOOP_FROM",
    "LightLoop",
    "light_loops",
    "light_code",
    "light_values",
    "light_camera_values",
    "as_rgb",
    "view_position",
    "view_direction",
]

#: Lights of one class (kind, attenuation; no shadow) from this many on are shaded in one loop.
#: Measured by ``benchmarks/lights.py`` (llvmpipe, Blinn-Phong, 512 x 512): the loop's first frame
#: is 0.38x the unrolled one's at 16 lights, 0.35x at 24, 0.11x at 100; its next frames are 1.10x
#: at 16 lights, 1.04-1.07x at 24-32 and under 1 from 64 on.
LOOP_FROM = 24

_KIND_CODE = {"directional": 0, "point": 1, "spot": 2}


@dataclass(frozen=True)
class LightLoop:
    """Lights of one class shaded by one loop: their indices in the scene, in order."""

    kind: str
    attenuated: bool
    lights: tuple[int, ...]

    @property
    def uniform(self) -> str:
        """The ``mat4`` array of the loop's lights."""
        return f"vl_lights_{self.kind}" + ("_attenuated" if self.attenuated else "")

    @property
    def quadratic(self) -> str:
        """The ``float`` array of the quadratic attenuation coefficients (attenuated loops)."""
        return self.uniform + "_quadratic"


def light_loops(effects: EffectSet) -> tuple[LightLoop, ...]:
    """The loops of a specialised shader of ``effects``: the classes of :data:`LOOP_FROM` or more
    lights without a compiled shadow, in the order of their first light."""
    classes: dict[tuple[str, bool], list[int]] = {}
    for i in range(effects.n_lights):
        if effects.shadow_factor(i) is None:
            key = (effects.light_kind(i), effects.light_attenuated(i))
            classes.setdefault(key, []).append(i)
    return tuple(
        LightLoop(kind, attenuated, tuple(ix))
        for (kind, attenuated), ix in classes.items()
        if len(ix) >= LOOP_FROM
    )


def _uber_block(pre: str, i: int) -> tuple[list[str], list[tuple[str, str]]]:
    uniforms = [
        (pre + "on", "int"),
        (pre + "kind", "int"),
        (pre + "fx_atten", "int"),
        (pre + "dir", "vec3"),
        (pre + "pos", "vec3"),
        (pre + "atten", "vec3"),
        (pre + "cos_cutoff", "float"),
        (pre + "exponent", "float"),
    ]
    lines = [
        f"  if ({pre}on != 0) {{ // light slot {i}: every kind, switched",
        "    vec3 l;",
        "    float att = 1.0;",
        f"    if ({pre}kind == 0) {{",
        f"      l = {pre}dir;",
        "    } else {",
        f"      vec3 to_l = {pre}pos - vl_pos;",
        "      l = vl_safe_normalize(to_l, vl_n);",
        f"      if ({pre}fx_atten != 0) {{",
        "        float dist = length(to_l);",
        f"        att = 1.0 / max(dot({pre}atten, vec3(1.0, dist, dist * dist)), 1e-12);",
        "      }",
        f"      if ({pre}kind == 2) {{",
        f"        float cs = dot(l, {pre}dir);",
        f"        att *= cs >= {pre}cos_cutoff ? vl_pow(max(cs, 0.0), {pre}exponent) : 0.0;",
        "      }",
        "    }",
    ]
    return lines, uniforms


def _kind_lines(
    kind: str, attenuated: bool, pos: str, dir_: str, atten: str, cutoff: str, exponent: str
) -> list[str]:
    """The light vector ``l`` and factor ``att`` of one light of a class, from GLSL expressions of
    its values (one block's uniforms or a loop's array entries)."""
    if kind == "directional":
        return [f"    vec3 l = {dir_};", "    float att = 1.0;"]
    lines = [f"    vec3 to_l = {pos} - vl_pos;", "    vec3 l = vl_safe_normalize(to_l, vl_n);"]
    lines.append("    float att = 1.0;")
    if attenuated:
        lines.append("    float dist = length(to_l);")
        lines.append(f"    att = 1.0 / max(dot({atten}, vec3(1.0, dist, dist * dist)), 1e-12);")
    if kind == "spot":
        lines.append(f"    float cs = dot(l, {dir_});")
        lines.append(f"    att *= cs >= {cutoff} ? vl_pow(max(cs, 0.0), {exponent}) : 0.0;")
    return lines


def _unrolled_block(effects: EffectSet, pre: str, i: int) -> tuple[list[str], list]:
    kind, attenuated = effects.light_kind(i), effects.light_attenuated(i)
    uniforms = [(pre + "dir", "vec3")] if kind == "directional" else [(pre + "pos", "vec3")]
    if attenuated and kind != "directional":
        uniforms.append((pre + "atten", "vec3"))
    if kind == "spot":
        uniforms += [(pre + n, t) for n, t in (("dir", "vec3"), ("cos_cutoff", "float"))]
        uniforms.append((pre + "exponent", "float"))
    lines = [f"  {{ // light {i}: {kind}{' (attenuated)' if attenuated else ''}"]
    lines += _kind_lines(
        kind, attenuated, pre + "pos", pre + "dir", pre + "atten", pre + "cos_cutoff",
        pre + "exponent",
    )  # fmt: skip
    return lines, uniforms


def _shadow_lines(k: int) -> list[str]:
    """The factor of VTK's shadow map ``k - 1`` (the light's k-th VTK light; VTK's light 0, the
    headlight, casts none). VTK's own factor<k> is wrong in a viewport that is not square: the map
    is baked with the viewport's aspect ratio and looked up with 1. The lookup here scales x back
    (the projections differ only in x / aspect); outside the map nothing is shadowed (VTK's
    calcShadow gives 8 there). Not declared in the baking pass (VL_SHADOWS). The view widens the
    baked frustum so that the map still covers the scene (vislight.render.shadows)."""
    j = k - 1
    return [
        "#ifdef VL_SHADOWS",
        "    {",
        f"      mat4 vl_st = shadowTransform{j};",
        "      for (int c = 0; c < 4; ++c)",
        "        vl_st[c][0] = (vl_st[c][0] - 0.5 * vl_st[c][3]) / vl_shadow_aspect + 0.5 "
        "* vl_st[c][3];",
        f"      att *= min(calcShadow(vertexVC, shadowMap{j}, vl_st, shadowAttenuation{j},",
        f"                            shadowParallel{j}, shadowNearZ{j}, shadowFarZ{j}).r, 1.0);",
        "    }",
        "#endif",
    ]


def _sums(diffuse: str, specular: str, calls: tuple[str, str | None], all_effects: bool):
    d_call, s_call = calls
    lines = [f"    vl_sum_d += att * {diffuse} * {d_call};"]
    if s_call is not None:
        spec = f"vl_sum_s += att * {specular} * {s_call};"
        lines.append(f"    if (vl_fx_specular != 0) {spec}" if all_effects else f"    {spec}")
    return lines


def _loop_block(loop: LightLoop, calls: tuple[str, str | None]) -> tuple[list[str], list]:
    n, u = len(loop.lights), loop.uniform
    uniforms = [(u, f"mat4[{n}]")]
    first, last = loop.lights[0], loop.lights[-1]
    label = f"{loop.kind}{' (attenuated)' if loop.attenuated else ''}"
    lines = [
        f"  for (int vl_j = 0; vl_j < {n}; ++vl_j) {{ // lights {first}-{last}: {n} {label}",
        f"    mat4 vl_lt = {u}[vl_j];",
    ]
    atten = f"vec3(vl_lt[2].w, vl_lt[3].w, {loop.quadratic}[vl_j])"
    if loop.attenuated:
        uniforms.append((loop.quadratic, f"float[{n}]"))
    lines += _kind_lines(
        loop.kind, loop.attenuated, "vl_lt[0].xyz",
        "vl_lt[0].xyz" if loop.kind == "directional" else "vl_lt[1].xyz",
        atten, "vl_lt[0].w", "vl_lt[1].w",
    )  # fmt: skip
    lines += _sums("vl_lt[2].xyz", "vl_lt[3].xyz", calls, False)
    lines.append("  }")
    return lines, uniforms


def light_code(
    effects: EffectSet, all_effects: bool, slots: int, calls: tuple[str, str | None]
) -> tuple[list[str], list[tuple[str, str]], tuple[LightLoop, ...]]:
    """The shading equation's lines of every light, the uniforms they read and the loops.

    ``calls`` are the GLSL calls of the diffuse and specular terms (``None``: no specular term);
    ``slots`` the light slots (the uber-shader's may outnumber the lights).
    """
    has_s = calls[1] is not None
    loops = () if all_effects else light_loops(effects)
    looped = {i for loop in loops for i in loop.lights}
    lines: list[str] = []
    uniforms: list[tuple[str, str]] = []
    for i in range(slots):
        if i in looped:
            continue
        pre = f"vl_light{i}_"
        uniforms.append((pre + "diffuse", "vec3"))
        if has_s:
            uniforms.append((pre + "specular", "vec3"))
        block, used = _uber_block(pre, i) if all_effects else _unrolled_block(effects, pre, i)
        lines += block
        uniforms += used
        k = effects.shadow_factor(i) if i < effects.n_lights else None
        if k is not None:
            if ("vl_shadow_aspect", "float") not in uniforms:
                uniforms.append(("vl_shadow_aspect", "float"))
            lines += _shadow_lines(k)
        lines += _sums(pre + "diffuse", pre + "specular", calls, all_effects)
        lines.append("  }")
    for loop in loops:
        block, used = _loop_block(loop, calls)
        lines += block
        uniforms += used
    return lines, uniforms, loops


def as_rgb(value: Any) -> tuple[float, float, float]:
    """A float or an (r, g, b) sequence as an (r, g, b) tuple of floats (a ``vec3`` uniform)."""
    a = np.broadcast_to(np.asarray(value, dtype=float), (3,))
    return (float(a[0]), float(a[1]), float(a[2]))


def view_position(light: Light | None, view: np.ndarray) -> tuple[float, float, float]:
    """A resolved light's position in view coordinates (the origin for none)."""
    pos = light.position if light is not None and light.position is not None else (0.0, 0.0, 0.0)
    return as_rgb((view @ np.append(np.asarray(pos, dtype=float), 1.0))[:3])


def view_direction(light: Light | None, view: np.ndarray) -> tuple[float, float, float]:
    """A light's unit towards-the-light (spot: axis) direction in view coordinates."""
    d = view[:3, :3] @ (light.unit_direction() if light is not None else np.array([0.0, 0.0, 1.0]))
    return as_rgb(d / max(np.linalg.norm(d), 1e-30))


def light_values(
    names: set[str], slots: int, lights: Sequence[Light], all_effects: bool, compiled: set[str]
) -> dict[str, Any]:
    """Values of the lights' uniforms that do not depend on the camera (unrolled blocks and
    uber-shader slots; a loop's array is all in :func:`light_camera_values`)."""
    out: dict[str, Any] = {}
    for i in range(max(slots, len(lights))):
        pre = f"vl_light{i}_"
        if pre + "diffuse" not in names:
            continue
        light = lights[i] if i < len(lights) else None
        if all_effects:
            out[pre + "on"] = int(light is not None)
            out[pre + "kind"] = _KIND_CODE[light.kind] if light is not None else 0
            out[pre + "fx_atten"] = int(light is not None and f"light{i}:attenuation" in compiled)
        out[pre + "diffuse"] = as_rgb(light.diffuse_rgb if light is not None else 0.0)
        if pre + "specular" in names:
            out[pre + "specular"] = as_rgb(light.specular_rgb if light is not None else 0.0)
        if pre + "cos_cutoff" in names:
            out[pre + "cos_cutoff"] = light.cos_cutoff if light is not None else 2.0
            out[pre + "exponent"] = float(light.exponent) if light is not None else 1.0
        if pre + "atten" in names:
            out[pre + "atten"] = as_rgb(light.attenuation if light is not None else (1.0, 0.0, 0.0))
    return out


def _loop_values(loop: LightLoop, lights: Sequence[Light], view: np.ndarray) -> dict[str, Any]:
    chosen = [lights[i] for i in loop.lights]
    n = len(chosen)
    m = np.zeros((n, 4, 4), dtype=np.float64)
    rot, shift = view[:3, :3], view[:3, 3]
    if loop.kind != "directional":
        m[:, 0, :3] = np.array([light.position for light in chosen], dtype=float) @ rot.T + shift
    if loop.kind != "point":  # the unit directions, turned into view coordinates
        d = np.array([light.unit_direction() for light in chosen]) @ rot.T
        m[:, 0 if loop.kind == "directional" else 1, :3] = d / np.maximum(
            np.linalg.norm(d, axis=1, keepdims=True), 1e-30
        )
    if loop.kind == "spot":
        m[:, 0, 3] = [light.cos_cutoff for light in chosen]
        m[:, 1, 3] = [float(light.exponent) for light in chosen]
    m[:, 2, :3] = [light.diffuse_rgb for light in chosen]
    m[:, 3, :3] = [light.specular_rgb for light in chosen]
    atten = np.array([light.attenuation for light in chosen], dtype=float)
    m[:, 2, 3], m[:, 3, 3] = atten[:, 0], atten[:, 1]
    out: dict[str, Any] = {loop.uniform: m.astype(np.float32)}
    if loop.attenuated:
        out[loop.quadratic] = atten[:, 2].astype(np.float32)
    return out


def light_camera_values(
    names: set[str], loops: Sequence[LightLoop], slots: int, lights: Sequence[Light], view
) -> dict[str, Any]:
    """Light positions and directions in view coordinates (``view``: the camera's 4x4
    world-to-view matrix), and the whole array of each loop."""
    m = np.asarray(view, dtype=float)
    out: dict[str, Any] = {}
    for i in range(max(slots, len(lights))):
        pre = f"vl_light{i}_"
        light = lights[i] if i < len(lights) else None
        if pre + "pos" in names:
            out[pre + "pos"] = view_position(light, m)
        if pre + "dir" in names:
            out[pre + "dir"] = view_direction(light, m)
    for loop in loops:
        out.update(_loop_values(loop, lights, m))
    return out
