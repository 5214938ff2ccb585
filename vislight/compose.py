"""Shader composition: (model, lights, textures) -> GLSL for VTK's fragment shader.

Pure Python, no VTK: the output is text plus the list of uniforms it uses, so
the composition can be inspected and tested without a GL context.

The composed code replaces two tags of VTK's polygonal fragment shader:

``//VTK::Light::Dec``
    the prelude, the model snippets (reused diffuse model first) and nothing
    else; every block starts with a ``#line`` directive at its own base line
    (:data:`BLOCK_BASE`) so that compile errors map back to the snippet's own
    line numbers (:meth:`ComposedShader.map_line`).
``//VTK::Light::Impl``
    the shading equation, one unrolled block per light, specialised for the
    light's kind. Only the terms, textures and light code the scene uses are
    emitted; values (parameters, colours, positions) are uniforms, so changing
    one never recompiles.
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from .lights import Light
from .models.base import LightingModel
from .models.glsl import PRELUDE
from .models.schema import glsl_choice_constants, glsl_uniform_declarations

__all__ = [
    "BLOCK_BASE",
    "LightSlot",
    "ShaderKey",
    "ComposedShader",
    "compose",
    "shader_key",
    "uniform_values",
    "camera_uniform_values",
]

#: ``#line`` base of block k is ``k * BLOCK_BASE`` (Mesa numbers the next line base + 1).
BLOCK_BASE = 10000
_GLUE_DEC_BLOCK = 8
_IMPL_BLOCK = 9


@dataclass(frozen=True)
class LightSlot:
    """What of a light changes the program: its kind and whether it attenuates."""

    kind: str
    attenuated: bool = False

    @classmethod
    def of(cls, light: Light) -> "LightSlot":
        return cls(light.kind, light.attenuated)


@dataclass(frozen=True)
class ShaderKey:
    """Everything that selects a program variant (values excluded)."""

    model: str
    lights: tuple[LightSlot, ...]
    diffuse_texture: bool = False
    specular_texture: bool = False
    #: Digest of the model's GLSL (an edited and reloaded plugin is a new variant).
    source: str = ""


def shader_key(model: type[LightingModel], lights: Sequence[Light], diffuse_texture: bool = False,
               specular_texture: bool = False) -> ShaderKey:
    terms = model.supplied_terms()
    return ShaderKey(
        model.name,
        tuple(LightSlot.of(l) for l in lights),
        diffuse_texture and "diffuse" in terms,
        specular_texture and "specular" in terms,
        hashlib.sha1("\0".join(text for _, text in model.glsl_parts()).encode()).hexdigest()[:12],
    )


@dataclass(frozen=True)
class Block:
    owner: str  # "vislight prelude", a model name, "vislight"
    base: int
    text: str


@dataclass
class ComposedShader:
    """The composed fragment code of one variant."""

    key: ShaderKey
    model: type[LightingModel]
    declarations: str
    implementation: str
    uniforms: tuple[tuple[str, str], ...]
    samplers: tuple[str, ...]
    blocks: tuple[Block, ...] = field(default=())

    @property
    def terms(self) -> tuple[str, ...]:
        return self.model.supplied_terms()

    def uniform_declarations(self) -> str:
        """Declarations of every uniform (VTK emits these from the custom uniforms)."""
        lines = [f"uniform {t} {n};" for n, t in self.uniforms]
        lines += [f"uniform sampler2D {s};" for s in self.samplers]
        return "\n".join(lines)

    def source(self) -> str:
        """A readable listing of the whole variant (uniforms, functions, shading)."""
        return (
            f"// vislight variant {self.key}\n{self.uniform_declarations()}\n"
            f"{self.declarations}\nvoid main() {{\n{self.implementation}}}\n"
        )

    @property
    def glsl_lines(self) -> int:
        return self.source().count("\n")

    def map_line(self, line: int) -> tuple[str, int]:
        """``(owner, line within that block)`` for a line number of the compile log."""
        k, rel = divmod(line, BLOCK_BASE)
        for b in self.blocks:
            if b.base == k * BLOCK_BASE:
                return b.owner, rel
        return "VTK shader", line


def _snippet_block(owner: str, k: int, text: str) -> tuple[Block, str]:
    base = k * BLOCK_BASE
    body = text if text.endswith("\n") else text + "\n"
    return Block(owner, base, body), f"#line {base}\n{body}"


def compose(model: type[LightingModel], lights: Sequence[Light], diffuse_texture: bool = False,
            specular_texture: bool = False) -> ComposedShader:
    """Compose the fragment code of ``model`` for these lights and textures."""
    key = shader_key(model, lights, diffuse_texture, specular_texture)
    terms = model.supplied_terms()
    has_d, has_s = "diffuse" in terms, "specular" in terms
    params = model.all_params()

    blocks: list[Block] = []
    dec: list[str] = ["//VTK::Light::Dec"]
    consts = glsl_choice_constants(params)
    blk, text = _snippet_block("vislight prelude", 1, PRELUDE + (consts + "\n" if consts else ""))
    blocks.append(blk)
    dec.append(text)
    for k, (owner, snippet) in enumerate(model.glsl_parts(), start=2):
        blk, text = _snippet_block(owner, k, snippet)
        blocks.append(blk)
        dec.append(text)
    blk, text = _snippet_block("vislight", _GLUE_DEC_BLOCK, "// end of vislight declarations\n")
    blocks.append(blk)
    dec.append(text)

    uniforms: list[tuple[str, str]] = [(p.uniform, p.glsl_type) for p in params]
    uniforms += [("vl_ortho", "int"), ("vl_ka", "vec3"), ("vl_ambient", "vec3")]
    if has_d:
        uniforms.append(("vl_kd", "vec3"))
    if has_s:
        uniforms.append(("vl_ks", "vec3"))
    samplers = []
    if key.diffuse_texture:
        samplers.append("vl_tex_diffuse")
    if key.specular_texture:
        samplers.append("vl_tex_specular")

    impl = [
        "  vec3 vl_pos = vertexVC.xyz;",
        "  vec3 vl_v = vl_ortho != 0 ? vec3(0.0, 0.0, 1.0) : vl_safe_normalize(-vl_pos, vec3(0.0, 0.0, 1.0));",
        # VTK's normalize() of a zero or NaN normal (degenerate triangles, bad
        # files) is NaN, and NaN > 0.5 is false: such a fragment faces the camera
        # (view-space +z; that is v in orthographic views). Not vl_v: models that
        # ignore v (Lambert) would then pay for computing it, +6 % instructions per
        # frame on llvmpipe. (A facet normal from dFdx/dFdy cost 10-15 %.)
        "  vec3 vl_n = dot(normalVCVSOutput, normalVCVSOutput) > 0.5 ? normalVCVSOutput : vec3(0.0, 0.0, 1.0);",
        "  vec3 vl_texd = " + ("texture(vl_tex_diffuse, tcoordVCVSOutput).rgb;" if key.diffuse_texture else "vec3(1.0);"),
    ]
    if has_s:
        impl.append("  vec3 vl_texs = " + ("texture(vl_tex_specular, tcoordVCVSOutput).rgb;" if key.specular_texture else "vec3(1.0);"))
    impl.append("  vec3 vl_sum_d = vec3(0.0);")
    if has_s:
        impl.append("  vec3 vl_sum_s = vec3(0.0);")
    for i, slot in enumerate(key.lights):
        pre = f"vl_light{i}_"
        impl.append(f"  {{ // light {i}: {slot.kind}{' (attenuated)' if slot.attenuated else ''}")
        uniforms.append((pre + "diffuse", "vec3"))
        if has_s:
            uniforms.append((pre + "specular", "vec3"))
        if slot.kind == "directional":
            uniforms.append((pre + "dir", "vec3"))
            impl.append(f"    vec3 l = {pre}dir;")
            impl.append("    float att = 1.0;")
        else:
            uniforms.append((pre + "pos", "vec3"))
            impl.append(f"    vec3 to_l = {pre}pos - vl_pos;")
            impl.append("    vec3 l = vl_safe_normalize(to_l, vl_n);")
            impl.append("    float att = 1.0;")
            if slot.attenuated:
                uniforms.append((pre + "atten", "vec3"))
                impl.append("    float dist = length(to_l);")
                impl.append(f"    att = 1.0 / max(dot({pre}atten, vec3(1.0, dist, dist * dist)), 1e-12);")
            if slot.kind == "spot":
                uniforms += [(pre + "dir", "vec3"), (pre + "cos_cutoff", "float"), (pre + "exponent", "float")]
                impl.append(f"    float cs = dot(l, {pre}dir);")
                impl.append(f"    att *= cs >= {pre}cos_cutoff ? vl_pow(max(cs, 0.0), {pre}exponent) : 0.0;")
        if has_d:
            impl.append(f"    vl_sum_d += att * {pre}diffuse * vl_diffuse(vl_n, l, vl_v);")
        if has_s:
            impl.append(f"    vl_sum_s += att * {pre}specular * vl_specular(vl_n, l, vl_v);")
        impl.append("  }")
    colour = "vl_texd * (vl_ka * vl_ambient" + (" + vl_kd * vl_sum_d" if has_d else "") + ")"
    if has_s:
        colour += " + vl_texs * vl_ks * vl_sum_s"
    impl.append(f"  vec3 vl_color = {colour};")
    impl.append("  gl_FragData[0] = vec4(vl_color, 1.0);")
    impl_text = "\n".join(impl) + "\n"
    blocks.append(Block("vislight", _IMPL_BLOCK * BLOCK_BASE, impl_text))
    return ComposedShader(
        key=key,
        model=model,
        declarations="\n".join(dec),
        implementation=f"#line {_IMPL_BLOCK * BLOCK_BASE}\n{impl_text}",
        uniforms=tuple(uniforms),
        samplers=tuple(samplers),
        blocks=tuple(blocks),
    )


# ----------------------------------------------------------------------
# Uniform values
def _rgb(value: Any) -> tuple[float, float, float]:
    a = np.broadcast_to(np.asarray(value, dtype=float), (3,))
    return (float(a[0]), float(a[1]), float(a[2]))


def uniform_values(shader: ComposedShader, params: Mapping[str, Any], material: Mapping[str, Any],
                   lights: Sequence[Light], ambient: Any) -> dict[str, Any]:
    """Values of the uniforms that do not depend on the camera."""
    model = shader.model
    out: dict[str, Any] = {}
    for p in model.all_params():
        out[p.uniform] = p.glsl_value(params[p.name])
    out["vl_ka"] = _rgb(material["ka"])
    out["vl_ambient"] = _rgb(ambient)
    names = {n for n, _ in shader.uniforms}
    if "vl_kd" in names:
        out["vl_kd"] = _rgb(material["kd"])
    if "vl_ks" in names:
        out["vl_ks"] = _rgb(material["ks"])
    for i, light in enumerate(lights):
        pre = f"vl_light{i}_"
        out[pre + "diffuse"] = _rgb(light.diffuse_rgb)
        if pre + "specular" in names:
            out[pre + "specular"] = _rgb(light.specular_rgb)
        if pre + "cos_cutoff" in names:
            out[pre + "cos_cutoff"] = light.cos_cutoff
            out[pre + "exponent"] = float(light.exponent)
        if pre + "atten" in names:
            out[pre + "atten"] = _rgb(light.attenuation)
    return out


def camera_uniform_values(shader: ComposedShader, lights: Sequence[Light], view_matrix: np.ndarray,
                          parallel: bool) -> dict[str, Any]:
    """Light positions and directions in view coordinates, and the projection kind.

    ``view_matrix`` is the camera's 4x4 world-to-view transform; ``lights``
    must be resolved (positions and directions set).
    """
    m = np.asarray(view_matrix, dtype=float)
    rot = m[:3, :3]
    names = {n for n, _ in shader.uniforms}
    out: dict[str, Any] = {"vl_ortho": int(bool(parallel))}
    for i, light in enumerate(lights):
        pre = f"vl_light{i}_"
        if pre + "pos" in names:
            out[pre + "pos"] = _rgb((m @ np.append(np.asarray(light.position, dtype=float), 1.0))[:3])
        if pre + "dir" in names:
            d = rot @ light.unit_direction()
            out[pre + "dir"] = _rgb(d / max(np.linalg.norm(d), 1e-30))
    return out


_LOG_LINE = re.compile(
    r"(?P<src>\d+)[:(](?P<line>\d+)\)?(?:\((?P<col>\d+)\))?\s*:\s*(?P<kind>error|warning)\b[: ]*(?P<msg>.*)"
)


def parse_compile_log(log: str, shader: ComposedShader | None) -> list[str]:
    """Compile-log entries, each mapped to ``owner line N[, column C]: message``."""
    out = []
    for raw in log.splitlines():
        m = _LOG_LINE.search(raw)
        if not m or m.group("kind") != "error":
            continue
        line = int(m.group("line"))
        owner, rel = shader.map_line(line) if shader is not None else ("shader", line)
        col = f", column {m.group('col')}" if m.group("col") else ""
        out.append(f"{owner} line {rel}{col}: {m.group('msg').strip()}")
    return out
