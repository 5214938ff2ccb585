"""Shader composition: an effect set -> GLSL for VTK's fragment shader.

The effect set of an object (:func:`vislight.shaders.effects.derive`: model, lights, textures,
material) decides what is compiled; :func:`compose_effects` emits exactly that code, or
(``all_effects``) the uber-shader with every effect compiled in and switched by uniforms, which
renders the same image. Pure Python, no VTK: the output is text plus the uniforms it uses, so
the composition can be inspected and tested without a GL context.

The composed code replaces two tags of VTK's polygonal fragment shader:

``//VTK::Light::Dec``
    the prelude, the model snippets (reused diffuse model first) and nothing
    else; every block starts with a ``#line`` directive at its own base line
    (:data:`BLOCK_BASE`) so that compile errors map back to the snippet's own
    line numbers (:meth:`ComposedShader.map_line`).
``//VTK::Light::Impl``
    the shading equation, one unrolled block per light, specialised for the light's kind.
    Only the terms, textures and light code the scene uses are emitted; values (parameters,
    colours, positions) are uniforms, so changing one never recompiles, except ``ks`` moving
    between 0 and a positive value, which switches the specular term (a different variant).

The model's part: its snippets and parameters (a reused diffuse model's alone when the specular
term is off), its own uniform arrays ``u_<name>`` (:attr:`LightingModel.data`, declared for the
compiled snippets and set from ``data_arrays(params)``: :func:`data_uniforms`,
:func:`data_values`) and its colour terms (:attr:`LightingModel.rgb_terms`, called as
``vl_<term>_rgb``, a ``vec3``: :func:`term_names`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vislight.models.base import LightingModel
from vislight.models.glsl import PRELUDE
from vislight.models.material_use import MATERIAL_INPUTS
from vislight.models.schema import glsl_choice_constants
from vislight.scene.lights import Light
from vislight.shaders.display import TRANSFORM_GLSL
from vislight.shaders.effects import EffectSet, LightSlot, ShaderKey, derive, shader_key  # noqa: F401
from vislight.shaders.environment import compose_parts as environment_parts
from vislight.shaders.environment import sampling_of
from vislight.shaders.light_code import (
    LightLoop,
    as_rgb,
    light_camera_values,
    light_code,
    light_values,
)

__all__ = [
    "BLOCK_BASE",
    "LightSlot",
    "ShaderKey",
    "ComposedShader",
    "compose",
    "compose_effects",
    "shader_key",
    "uniform_values",
    "camera_uniform_values",
    "SHADOW_GUARD",
    "SHADOW_TAIL",
    "OUTPUT_LINE",
    "DISPLAY_STAGE",
    "DISPLAY_UNIFORMS",
    "BAD_PIXEL_RGB",
    "CLIPPED_PIXEL_RGB",
    "display_stage",
    "NORMAL_SAMPLER",
    "NORMAL_MAP_CODE",
    "TANGENT_ATTRIBUTE",
    "TANGENT_VS_DEC",
    "TANGENT_VS_IMPL",
    "data_uniforms",
    "data_values",
    "texture_prototypes",
    "texture_code",
    "term_names",
    "term_calls",
]

#: Replacement that defines ``VL_SHADOWS`` where VTK's shadow-map pass declares its
#: first map (present in that pass, absent in its baking pass, which needs VTK's
#: light code for the depth it writes).
SHADOW_GUARD = (
    "uniform mat4 shadowTransform0;",
    "uniform mat4 shadowTransform0;\n#define VL_SHADOWS 1",
)
#: What follows vislight's code in a shadowed variant: VTK's own light code (and the
#: baker's depth output after it), compiled only where VL_SHADOWS is not defined.
SHADOW_TAIL = "#ifndef VL_SHADOWS\n//VTK::Light::Impl\n#endif\n"

#: The vertex attribute of a mesh's per-vertex tangents (``vislight.render.meshes.TANGENT_ARRAY``,
#: ``(t, w)`` in model coordinates), for the models that need ``"tangent-frame"``.
TANGENT_ATTRIBUTE = "vl_tangent_mc"
#: Vertex-shader replacements of ``//VTK::Normal::Dec`` and ``//VTK::Normal::Impl`` that pass
#: it to the fragment shader as it is (model coordinates): ``vl_vertex_tangent``. The fragment
#: turns it into view coordinates with ``vl_tangent_matrix`` (the camera's rotation times the
#: object's matrix, a uniform: VTK's vertex shader has no ``normalMatrix`` without normals or
#: lights). An unbound attribute (a mesh without tangents) reads ``(0, 0, 0, 1)``, and the
#: fragment falls back to the object's y axis.
TANGENT_VS_DEC = f"//VTK::Normal::Dec\nin vec4 {TANGENT_ATTRIBUTE};\nout vec4 vl_vertex_tangent;\n"
TANGENT_VS_IMPL = f"//VTK::Normal::Impl\n  vl_vertex_tangent = {TANGENT_ATTRIBUTE};\n"
#: The fragment's tangent frame: the interpolated vertex tangent made orthogonal to the normal
#: (:func:`vislight.models.glsl.vl_tangent`), or where the mesh has none the object's y axis
#: (``vl_tangent_axis``); ``vl_b`` takes the vertex tangent's handedness.
TANGENT_FRAME_CODE = """\
  vec3 vl_ta = vl_tangent_matrix * vl_vertex_tangent.xyz;
  vl_t = vl_tangent(vl_n, dot(vl_ta, vl_ta) > 1e-12 ? vl_ta : vl_tangent_axis);
  vl_b = (vl_vertex_tangent.w < 0.0 ? -1.0 : 1.0) * cross(vl_n, vl_t);"""

#: The sampler of an object's normal map.
NORMAL_SAMPLER = "vl_tex_normal"
#: Normal mapping (tangent space, OpenGL convention: red +u, green +v, blue the normal). The
#: tangent frame is the cotangent frame of the surface's texture coordinates, from screen-space
#: derivatives (C. Schueler, "Normal mapping without precomputed tangents", 2013): no tangent
#: attribute, the same on every mesh. Where the derivatives vanish the normal stays as it is.
NORMAL_MAP_CODE = """  {
    vec3 vl_dp1 = dFdx(vl_pos), vl_dp2 = dFdy(vl_pos);
    vec2 vl_duv1 = dFdx(tcoordVCVSOutput), vl_duv2 = dFdy(tcoordVCVSOutput);
    vec3 vl_dp2perp = cross(vl_dp2, vl_n), vl_dp1perp = cross(vl_n, vl_dp1);
    vec3 vl_tu = vl_dp2perp * vl_duv1.x + vl_dp1perp * vl_duv2.x;
    vec3 vl_tv = vl_dp2perp * vl_duv1.y + vl_dp1perp * vl_duv2.y;
    float vl_len2 = max(dot(vl_tu, vl_tu), dot(vl_tv, vl_tv));
    if (vl_len2 > 1e-30) {
      vec3 vl_m = texture(vl_tex_normal, tcoordVCVSOutput).xyz * 2.0 - 1.0;
      vec3 vl_pn = mat3(vl_tu, vl_tv, vl_n * sqrt(vl_len2)) * vl_m;
      if (dot(vl_pn, vl_pn) > 0.0) vl_n = normalize(vl_pn);
    }
  }"""

#: The composed code's last line: the linear colour out.
OUTPUT_LINE = "  gl_FragData[0] = vec4(vl_color, 1.0);"
#: What the app's views show instead (:func:`display_stage`): the colour times the display
#: exposure through the display transform (``vl_display_transform``:
#: :data:`vislight.shaders.display.TRANSFORM_GLSL`, sRGB, linear or filmic); a pixel a model
#: made NaN, infinite or negative in the warning colour (green); with ``vl_display_flags`` 1,
#: pixels over 1 after exposure and before the transform (clipped) in magenta.
DISPLAY_STAGE = f"""  vec3 vl_shown = vl_color * vl_exposure;
  bool vl_bad = any(isnan(vl_color)) || any(isinf(vl_color)) || any(lessThan(vl_color, vec3(0.0)));
  bool vl_clipped = vl_display_flags == 1 && any(greaterThan(vl_shown, vec3(1.0)));
{TRANSFORM_GLSL}
  if (vl_bad)
    vl_shown = vec3(0.0, 1.0, 0.0);
  else if (vl_clipped)
    vl_shown = vec3(1.0, 0.0, 1.0);
  gl_FragData[0] = vec4(vl_shown, 1.0);"""
#: The warning colours of :data:`DISPLAY_STAGE`, 8-bit.
BAD_PIXEL_RGB = (0, 255, 0)
CLIPPED_PIXEL_RGB = (255, 0, 255)
#: Uniforms of the display stage (declared by VTK from the values set).
DISPLAY_UNIFORMS = (
    ("vl_exposure", "float"),
    ("vl_display_flags", "int"),
    ("vl_display_transform", "int"),
)


def display_stage(implementation: str) -> str:
    """``implementation`` ending in :data:`DISPLAY_STAGE` instead of the plain output: what a
    person sees on screen (exposure, the display transform, warnings), never what is
    measured or saved."""
    if OUTPUT_LINE not in implementation:
        raise ValueError("the composed code has no output line to put the display stage on")
    return implementation.replace(OUTPUT_LINE, DISPLAY_STAGE)


#: ``#line`` base of block k is ``k * BLOCK_BASE`` (Mesa numbers the next line base + 1).
BLOCK_BASE = 10000
_VISLIGHT_DEC_BLOCK = 8
_IMPL_BLOCK = 9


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
    #: The effect set the shader was built from (for the uber-shader: the
    #: scene's own set, which gives the values of the switch uniforms).
    effects: EffectSet | None = None
    #: The loops over lights of one class (:mod:`vislight.shaders.light_code`).
    loops: tuple[LightLoop, ...] = ()
    #: The bodies of the model's texture readers (``vl_texel_<name>``, :func:`texture_code`):
    #: compiled after VTK declares the samplers (their prototypes are in the prelude).
    texture_code: str = ""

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

    def reads(self, uniform: str) -> bool:
        """Whether the code declares the uniform ``uniform``."""
        return any(n == uniform for n, _ in self.uniforms)

    @property
    def vtk_shadows(self) -> bool:
        """Whether the code reads VTK's shadow maps: the program then runs in VTK's shadow-map
        passes, and VTK's light code must stay in the baking pass (:data:`SHADOW_GUARD`,
        :data:`SHADOW_TAIL`)."""
        return "shadows" in self.key.effects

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


def compose(
    model: type[LightingModel],
    lights: Sequence[Light],
    diffuse_texture: bool = False,
    specular_texture: bool = False,
    material: Mapping[str, Any] | None = None,
    all_effects: bool = False,
    normal_map: bool = False,
    shadow_lights: Sequence[int] = (),
) -> ComposedShader:
    """Compose the fragment code of ``model`` for these lights, textures and material.

    The effect set is derived by :func:`vislight.shaders.effects.derive` (no material
    means the default one, whose ``ks`` is positive); see :func:`compose_effects`.
    ``shadow_lights`` are the indices of the lights whose shadows the scene
    renders (given only when an object can shade another).
    """
    return compose_effects(
        derive(
            model,
            lights,
            material,
            diffuse_texture,
            specular_texture,
            shadow_lights=shadow_lights,
            receivers=bool(shadow_lights),
            normal_map=normal_map,
        ),
        all_effects,
    )


# ----------------------------------------------------------------------
# The model's code: its snippets and parameters, its data arrays, its colour terms
def _compiled_model(model: type[LightingModel], specular: bool) -> type[LightingModel]:
    """The model whose snippets are compiled: a reused diffuse model alone when the specular
    term is off, else ``model`` (whose snippets include its diffuse model's)."""
    if model.diffuse_model is not None and not specular:
        return model.diffuse_model
    return model


def _code_parts(model: type[LightingModel], specular: bool) -> tuple[list[tuple[str, str]], tuple]:
    """Snippets and parameters compiled in (:func:`_compiled_model`). A specialised model's
    choices (:attr:`LightingModel.variant_params`) have no uniform, nor have the parameters
    its variant's code does not read (an unchosen term's)."""
    compiled = _compiled_model(model, specular)
    parts, params = compiled.glsl_parts(), compiled.all_params()
    if compiled.variant_params:
        code = "\n".join(text for _, text in parts)
        params = tuple(
            p
            for p in params
            if p.name not in compiled.variant_params and re.search(rf"\b{p.uniform}\b", code)
        )
    return parts, params


def data_uniforms(model: type[LightingModel], specular: bool) -> list[tuple[str, str]]:
    """``(uniform, GLSL type)`` of the compiled models' data arrays: a model's own uniform
    arrays ``u_<name>`` (:attr:`LightingModel.data`), declared for its compiled snippets."""
    compiled = _compiled_model(model, specular)
    owners = (compiled,) if compiled is not model else (model.diffuse_model or model, model)
    return [(a.uniform, f"{a.type}[{a.length}]") for o, a in model.all_data() if o in owners]


def data_values(
    model: type[LightingModel], params: Mapping[str, Any], names: set[str]
) -> dict[str, Any]:
    """The data arrays' values for ``params`` (``model.data_arrays(params)``), of the uniforms
    in ``names`` only."""
    if not model.all_data():
        return {}
    return {n: v for n, v in model.data_arrays(params).items() if n in names}


def term_names(model: type[LightingModel]) -> tuple[str, str]:
    """The GLSL functions of the diffuse and specular terms: ``vl_<term>``, or ``vl_<term>_rgb``
    (a ``vec3``) for a colour term (:attr:`LightingModel.rgb_terms`)."""
    d_owner = model.diffuse_model or model
    d = "_rgb" if "diffuse" in d_owner.rgb_terms else ""
    s = "_rgb" if "specular" in model.rgb_terms else ""
    return f"vl_diffuse{d}", f"vl_specular{s}"


def term_calls(model: type[LightingModel]) -> tuple[str, str]:
    """The GLSL calls of the diffuse and specular terms (:func:`term_names`)."""
    d, s = term_names(model)
    return f"{d}(vl_n, l, vl_v)", f"{s}(vl_n, l, vl_v)"


def compose_effects(effects: EffectSet, all_effects: bool = False) -> ComposedShader:
    """Compose the fragment code of an effect set.

    Specialised (the default), the code holds exactly the compiled effects of
    ``effects``. With ``all_effects`` it is the uber-shader: every effect the
    model can have compiled in, for :data:`~vislight.shaders.effects.UBER_LIGHTS` light
    slots (or more), each effect switched by an ``int`` uniform
    (``vl_fx_specular``, ``vl_fx_texd``, ``vl_fx_texs``, ``vl_fx_view``,
    ``vl_light<i>_on``, ``vl_light<i>_kind`` 0/1/2 for directional/point/spot,
    ``vl_light<i>_fx_atten``) whose values :func:`uniform_values` takes from
    ``effects``; it renders the same image as the specialised shader.

    The steps: what is compiled (:func:`_features`), the declarations (prelude, the model's
    snippets, the environment's helpers), the surface (position, view vector, normal, textures),
    the lights (:func:`vislight.shaders.light_code.light_code`), the environment
    (:func:`vislight.shaders.environment.compose_parts`) and the colour.
    """
    model = effects.model
    key = effects.key(all_effects)
    f = _features(effects, all_effects)
    parts, params = _code_parts(model, f.specular)
    env_dec, env_impl, env_uniforms, env_samplers = environment_parts(
        effects.compiled, all_effects, f.specular, term_names(model), sampling_of(model, f.specular)
    )
    blocks, dec = _declaration_blocks(params, parts, env_dec, texture_prototypes(model))
    if f.tangent:  # from the vertex shader (TANGENT_VS_DEC)
        dec.insert(1, "in vec4 vl_vertex_tangent;")
    d_call, s_call = term_calls(model)  # vl_<term>_rgb for colour terms
    light_lines, light_uniforms, loops = light_code(
        effects, all_effects, key.slots, (d_call, s_call if f.specular else None)
    )
    impl = _surface_lines(f, all_effects) + light_lines + env_impl
    impl += _colour_lines(f, all_effects)
    impl_text = "\n".join(impl) + "\n"
    blocks.append(Block("vislight", _IMPL_BLOCK * BLOCK_BASE, impl_text))
    return ComposedShader(
        key=key,
        model=model,
        declarations="\n".join(dec),
        implementation=f"#line {_IMPL_BLOCK * BLOCK_BASE}\n{impl_text}",
        uniforms=tuple(_uniforms(model, params, f, all_effects) + light_uniforms + env_uniforms),
        samplers=tuple(_samplers(f) + env_samplers + [t.uniform for t in model.all_textures()]),
        blocks=tuple(blocks),
        effects=effects,
        loops=loops,
        texture_code=texture_code(model),
    )


def texture_prototypes(model: type[LightingModel]) -> str:
    """The prototypes of the model's texture readers (:attr:`LightingModel.textures`):
    ``vec4 vl_texel_<name>(ivec2 p)`` and ``ivec2 vl_texsize_<name>()``, in the prelude."""
    return "".join(
        f"vec4 {t.texel_function}(ivec2 p);\nivec2 vl_texsize_{t.name}();\n"
        for t in model.all_textures()
    )


def texture_code(model: type[LightingModel]) -> str:
    """The bodies of the model's texture readers: ``texelFetch`` of its sampler ``u_<name>``
    (VTK declares the sampler at ``//VTK::TCoord::Dec``, after vislight's declarations)."""
    return "".join(
        f"vec4 {t.texel_function}(ivec2 p) {{ return texelFetch({t.uniform}, p, 0); }}\n"
        f"ivec2 vl_texsize_{t.name}() {{ return textureSize({t.uniform}, 0); }}\n"
        for t in model.all_textures()
    )


@dataclass(frozen=True)
class _Features:
    """What of the surface a composed shader computes (:func:`_features`)."""

    specular: bool  # the specular term
    diffuse_texture: bool
    specular_map: bool
    view: bool  # the view vector
    tangent: bool  # the tangent frame
    normal_map: bool
    #: What of the material the model uses (:attr:`LightingModel.uses_material`).
    material: tuple[str, ...] = MATERIAL_INPUTS


def _features(effects: EffectSet, all_effects: bool) -> _Features:
    """What is compiled: the effect set's own features, or the uber-shader's (every one the
    model can have, switched by uniforms; the normal map only where the object has one)."""
    model = effects.model
    fx = set(effects.compiled)
    # The normal map is the object's, not a switch: in the uber-shader only with a map too.
    normal_map = "normal-map" in fx
    if all_effects:
        model_has_s = "specular" in model.supplied_terms()
        # The model's own input, not the scene's: computed whenever a term of the model reads it.
        tangent = any(
            "tangent-frame" in (m.needs or ())
            for m in (model, model.diffuse_model)
            if m is not None
        )
        uses = model.uses_material
        return _Features(
            model_has_s,
            "diffuse-texture" in uses,
            model_has_s and "specular-map" in uses,
            True,
            tangent,
            normal_map,
            uses,
        )
    return _Features(
        "specular" in fx,
        "diffuse-texture" in fx,
        "specular-map" in fx,
        "view-vector" in fx,
        "tangent-frame" in fx,
        normal_map,
        model.uses_material,
    )


def _declaration_blocks(
    params: tuple, parts: Sequence[tuple[str, str]], env_dec: str, prototypes: str = ""
):
    """``(blocks, declaration lines)``: the prelude with the choice constants of ``params``, each
    of the model's snippets, then vislight's own (the environment's helpers), each a block with
    its own ``#line`` base."""
    blocks: list[Block] = []
    dec: list[str] = ["//VTK::Light::Dec"]
    consts = glsl_choice_constants(params)
    texts = [("vislight prelude", 1, PRELUDE + (consts + "\n" if consts else "") + prototypes)]
    texts += [(owner, k, snippet) for k, (owner, snippet) in enumerate(parts, start=2)]
    texts.append(("vislight", _VISLIGHT_DEC_BLOCK, env_dec))
    for owner, k, text in texts:
        blk, line = _snippet_block(owner, k, text)
        blocks.append(blk)
        dec.append(line)
    return blocks, dec


def _uniforms(
    model: type[LightingModel], params: tuple, f: _Features, all_effects: bool
) -> list[tuple[str, str]]:
    """``(name, GLSL type)`` of the uniforms before the lights': the model's parameters and data
    arrays, the projection, the material and ambient light, the uber-shader's switches, the
    tangent frame's axis."""
    uniforms: list[tuple[str, str]] = [(p.uniform, p.glsl_type) for p in params]
    uniforms += data_uniforms(model, f.specular)  # LightingModel.data: u_<name> arrays
    if f.view:
        uniforms.append(("vl_ortho", "int"))
    # the material's factors the model uses (LightingModel.uses_material)
    if "ka" in f.material:
        uniforms += [("vl_ka", "vec3"), ("vl_ambient", "vec3")]
    if "kd" in f.material:
        uniforms.append(("vl_kd", "vec3"))
    if f.specular and "ks" in f.material:
        uniforms.append(("vl_ks", "vec3"))
    if all_effects:
        if f.diffuse_texture:
            uniforms.append(("vl_fx_texd", "int"))
        uniforms.append(("vl_fx_view", "int"))
        if f.specular:
            uniforms.append(("vl_fx_specular", "int"))
        if f.specular_map:
            uniforms.append(("vl_fx_texs", "int"))
    if f.tangent:  # the object's y axis in view coordinates, per frame (camera_uniform_values)
        uniforms.append(("vl_tangent_axis", "vec3"))
        uniforms.append(("vl_tangent_matrix", "mat3"))  # model to view, for the mesh's tangents
    return uniforms


def _samplers(f: _Features) -> list[str]:
    """The object's texture samplers the code reads (the environment's come after)."""
    samplers = []
    if f.diffuse_texture:
        samplers.append("vl_tex_diffuse")
    if f.specular_map:
        samplers.append("vl_tex_specular")
    if f.normal_map:
        samplers.append(NORMAL_SAMPLER)
    return samplers


def _surface_lines(f: _Features, all_effects: bool) -> list[str]:
    """The shading equation's first lines: position, view vector, normal (and its normal map),
    tangent frame, texture colours, and the light sums set to zero."""

    def switched(flag: str, on: str, off: str) -> str:
        return f"{flag} != 0 ? {on} : {off}" if all_effects else on

    v_code = "vl_ortho != 0 ? vec3(0.0, 0.0, 1.0) : vl_safe_normalize(-vl_pos, vec3(0.0, 0.0, 1.0))"
    impl = ["  vec3 vl_pos = vertexVC.xyz;"]
    if all_effects:
        impl.append(f"  vec3 vl_v = vl_fx_view != 0 ? ({v_code}) : vec3(0.0, 0.0, 1.0);")
    elif f.view:
        impl.append(f"  vec3 vl_v = {v_code};")
    else:
        # No compiled term uses v (their models declare so): a constant, nothing computed.
        impl.append("  const vec3 vl_v = vec3(0.0, 0.0, 1.0);")
    # VTK's normalize() of a zero or NaN normal (degenerate triangles, bad
    # files) is NaN, and NaN > 0.5 is false: such a fragment faces the camera
    # (view-space +z; that is v in orthographic views). Not vl_v: models that
    # ignore v (Lambert) would then pay for computing it, +6 % instructions per
    # frame on llvmpipe. (A facet normal from dFdx/dFdy cost 10-15 %.)
    impl.append(
        "  vec3 vl_n = dot(normalVCVSOutput, normalVCVSOutput) > 0.5 ? normalVCVSOutput : "
        "vec3(0.0, 0.0, 1.0);"
    )
    if f.normal_map:
        impl.append(NORMAL_MAP_CODE)
    if f.tangent:
        impl.append(TANGENT_FRAME_CODE)
    tex_d = "texture(vl_tex_diffuse, tcoordVCVSOutput).rgb"
    if "diffuse-texture" in f.material:  # else no tex_d at all (LightingModel.uses_material)
        impl.append(
            "  vec3 vl_texd = "
            + (switched("vl_fx_texd", tex_d, "vec3(1.0)") if f.diffuse_texture else "vec3(1.0)")
            + ";"
        )
    if f.specular and "specular-map" in f.material:
        tex_s = "texture(vl_tex_specular, tcoordVCVSOutput).rgb"
        impl.append(
            "  vec3 vl_texs = "
            + (switched("vl_fx_texs", tex_s, "vec3(1.0)") if f.specular_map else "vec3(1.0)")
            + ";"
        )
    impl.append("  vec3 vl_sum_d = vec3(0.0);")
    if f.specular:
        impl.append("  vec3 vl_sum_s = vec3(0.0);")
    return impl


def _colour_lines(f: _Features, all_effects: bool) -> list[str]:
    """The shading equation's last lines: the colour from the sums, and the output. Only the
    material's factors the model uses are there (:attr:`LightingModel.uses_material`): with
    all of them ``vl_texd * (vl_ka * vl_ambient + vl_kd * vl_sum_d) + vl_texs * vl_ks *
    vl_sum_s``, with none ``vl_sum_d + vl_sum_s``."""
    uses = f.material
    colour = "vl_kd * vl_sum_d" if "kd" in uses else "vl_sum_d"
    if "ka" in uses:
        colour = f"vl_ka * vl_ambient + {colour}"
    if "diffuse-texture" in uses:
        colour = f"vl_texd * ({colour})"
    if f.specular:
        s = "vl_ks * vl_sum_s" if "ks" in uses else "vl_sum_s"
        if "specular-map" in uses:
            s = f"vl_texs * {s}"
        colour += " + " + (f"(vl_fx_specular != 0 ? {s} : vec3(0.0))" if all_effects else s)
    return [f"  vec3 vl_color = {colour};", OUTPUT_LINE]


# ----------------------------------------------------------------------
# Uniform values
def uniform_values(
    shader: ComposedShader,
    params: Mapping[str, Any],
    material: Mapping[str, Any],
    lights: Sequence[Light],
    ambient: Any,
) -> dict[str, Any]:
    """Values of the uniforms that do not depend on the camera.

    Only uniforms of ``shader`` are returned (VTK declares every custom
    uniform that is set). For the uber-shader this includes the effect
    switches, from the effect set it was built with.
    """
    model = shader.model
    names = {n for n, _ in shader.uniforms}
    out: dict[str, Any] = {}
    for p in model.all_params():
        if p.uniform in names:
            out[p.uniform] = p.glsl_value(params[p.name])
    out.update(data_values(model, params, names))
    # only the material's factors the model uses (LightingModel.uses_material)
    if "vl_ka" in names:
        out["vl_ka"] = as_rgb(material["ka"])
        out["vl_ambient"] = as_rgb(ambient)
    if "vl_kd" in names:
        out["vl_kd"] = as_rgb(material["kd"])
    if "vl_ks" in names:
        out["vl_ks"] = as_rgb(material["ks"])
    fx = set(shader.effects.compiled) if shader.effects is not None else set()
    if shader.key.all_effects:
        for name, effect in (
            ("vl_fx_texd", "diffuse-texture"),
            ("vl_fx_view", "view-vector"),
            ("vl_fx_specular", "specular"),
            ("vl_fx_texs", "specular-map"),
        ):
            if name in names:
                out[name] = int(effect in fx)
    out.update(light_values(names, shader.key.slots, lights, shader.key.all_effects, fx))
    return out


def camera_uniform_values(
    shader: ComposedShader,
    lights: Sequence[Light],
    view_matrix: np.ndarray,
    parallel: bool,
    aspect: float = 1.0,
    model_matrix: np.ndarray | None = None,
) -> dict[str, Any]:
    """Light positions and directions in view coordinates, the projection kind, the
    viewport's aspect ratio (width / height; the shadow-map lookup needs it) and the
    object's y axis in view coordinates (the tangent frame's axis) and its model-to-view
    rotation ``vl_tangent_matrix`` (a ``(3, 3)`` array, for the mesh's tangents).

    ``view_matrix`` is the camera's 4x4 world-to-view transform and
    ``model_matrix`` the object's object-to-world one (default identity);
    ``lights`` must be resolved (positions and directions set).
    """
    m = np.asarray(view_matrix, dtype=float)
    rot = m[:3, :3]
    names = {n for n, _ in shader.uniforms}
    out: dict[str, Any] = {}
    if "vl_ortho" in names:
        out["vl_ortho"] = int(bool(parallel))
    if "vl_tangent_axis" in names:
        mm = np.eye(4) if model_matrix is None else np.asarray(model_matrix, dtype=float)
        axis = rot @ (mm[:3, :3] @ np.array([0.0, 1.0, 0.0]))
        out["vl_tangent_axis"] = as_rgb(axis / max(np.linalg.norm(axis), 1e-30))
    if "vl_tangent_matrix" in names:  # a mesh's tangents, model to view coordinates
        mm = np.eye(4) if model_matrix is None else np.asarray(model_matrix, dtype=float)
        out["vl_tangent_matrix"] = rot @ mm[:3, :3]
    if "vl_shadow_aspect" in names:
        out["vl_shadow_aspect"] = float(aspect) if aspect > 0 and math.isfinite(aspect) else 1.0
    out.update(light_camera_values(names, shader.loops, shader.key.slots, lights, m))
    return out


_LOG_LINE = re.compile(
    r"(?P<src>\d+)[:(](?P<line>\d+)\)?(?:\((?P<col>\d+)\))?\s*:\s*(?P<kind>error|warning)\b[: "
    r"]*(?P<msg>.*)"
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
