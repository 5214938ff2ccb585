"""Environment lighting in the fragment shader: Monte Carlo for any model, and the exact
irradiance-map variant of a purely Lambertian term. Pure Python (GLSL text), no VTK.

The environment adds ``(1/pi) * integral of L(w) (kd D + ks S) dw`` over the hemisphere above
the surface, ``D`` and ``S`` the model's own ``vl_diffuse``/``vl_specular`` in vislight's units
(``pi * BRDF * cos``): the block below adds it to ``vl_sum_d`` and ``vl_sum_s``, which the shading
equation multiplies by ``kd`` (and the diffuse texture) and ``ks`` (and the specular map) as it
does a light's colour, where the model uses them (``LightingModel.uses_material``: a measured
material is lit by the environment as measured).

Monte Carlo (``environment:monte-carlo``)
    Per sample two directions: one drawn from the environment (texel probability proportional
    to luminance x sin(theta): a marginal CDF over rows, a conditional CDF per row, both in the
    texture ``vl_env_cdf``; the pdf over the (u, v) square in the alpha channel of
    ``vl_env_map``), one cosine-weighted about the normal, combined by the balance heuristic
    (multiple importance sampling): each contributes ``f L / (p_env + p_cos)``. The sample points
    are a (0, 2)-sequence (van der Corput and Sobol's second dimension) of sample indices
    ``vl_env_first .. vl_env_first + vl_env_count - 1``, rotated per pixel (Cranley-Patterson,
    one hashed offset per strategy and pixel): deterministic, and a frame of the next indices
    continues the same per-pixel sequence (progressive accumulation averages frames).
``environment:irradiance``
    The compiled terms are Lambert's alone: the irradiance ``(1/pi) * integral of L max(n.w, 0)
    dw`` is looked up in a precomputed map of normals (``vl_env_irr``), exact up to its
    quadrature and interpolation
    (:meth:`vislight.render.environment_map.EnvironmentMap.irradiance`).

Directions: the code works in view coordinates; ``vl_env_x``, ``vl_env_y``, ``vl_env_z`` are the
rows of the view-to-map rotation (the camera's and the environment's ``rotate``), so a map
direction is ``(dot(x, l), dot(y, l), dot(z, l))`` and back ``x d.x + y d.y + z d.z``. The map
lookup is Mitsuba's (:mod:`vislight.scene.environment`): bilinear, column ``i`` at
``u = (i + 0.5) / W``, row ``j`` at ``v = j / (H - 1)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from vislight.models.base import LightingModel
from vislight.models.lambert import Lambert
from vislight.models.sampling import SAMPLING_GLSL
from vislight.scene.transform import rotation

__all__ = [
    "ENV_MODES",
    "ENV_SAMPLERS",
    "IRRADIANCE_SAMPLER",
    "ACCUM_SAMPLER",
    "ENV_DECLARATIONS",
    "lambertian_only",
    "environment_mode",
    "environment_block",
    "environment_uniforms",
    "accumulated_stage",
    "view_to_map_rows",
]

#: The effect variants: sampled for any model, or the irradiance map of a Lambert term.
ENV_MODES = ("monte-carlo", "irradiance")
#: Samplers of the Monte Carlo variant.
ENV_SAMPLERS = ("vl_env_map", "vl_env_cdf")
IRRADIANCE_SAMPLER = "vl_env_irr"
#: A display shader's accumulated image (the app shows a progressive render through it).
ACCUM_SAMPLER = "vl_env_accum"

#: The last line of the composed declarations (vislight.shaders.compose).
END_DECLARATIONS = "// end of vislight declarations\n"
#: Helpers (declared after the models' snippets; they read only the environment's textures).
ENV_DECLARATIONS = """\
// vislight environment: hashing, low-discrepancy points, lat-long mapping, sampling
uint vl_env_hash(uint x) {
  x ^= x >> 16u; x *= 0x7feb352du; x ^= x >> 15u; x *= 0x846ca68bu; x ^= x >> 16u;
  return x;
}
float vl_env_unit(uint x) { return float(x >> 8u) * (1.0 / 16777216.0); }
// radical inverse in base 2 (van der Corput) and Sobol's second dimension
float vl_env_vdc(uint k) {
  k = (k << 16u) | (k >> 16u);
  k = ((k & 0x00ff00ffu) << 8u) | ((k & 0xff00ff00u) >> 8u);
  k = ((k & 0x0f0f0f0fu) << 4u) | ((k & 0xf0f0f0f0u) >> 4u);
  k = ((k & 0x33333333u) << 2u) | ((k & 0xccccccccu) >> 2u);
  k = ((k & 0x55555555u) << 1u) | ((k & 0xaaaaaaaau) >> 1u);
  return vl_env_unit(k);
}
float vl_env_sobol2(uint k) {
  uint r = 0u;
  for (uint v = 0x80000000u; k != 0u; k >>= 1u, v ^= v >> 1u)
    if ((k & 1u) != 0u) r ^= v;
  return vl_env_unit(r);
}
// map frame: u = atan2(x, -z) / 2 pi, v = acos(y) / pi (Mitsuba's envmap)
vec3 vl_env_dir(vec2 uv) {
  float s = sin(uv.y * VL_PI);
  return vec3(s * sin(uv.x * 2.0 * VL_PI), cos(uv.y * VL_PI), -s * cos(uv.x * 2.0 * VL_PI));
}
vec2 vl_env_uv(vec3 d) {
  float u = atan(d.x, -d.z) * (0.5 / VL_PI);
  return vec2(u - floor(u), acos(clamp(d.y, -1.0, 1.0)) * (1.0 / VL_PI));
}
// bilinear as Mitsuba: columns at (i + 0.5) / W (wrapping), rows at j / (H - 1)
vec3 vl_env_lookup(sampler2D map, vec3 d) {
  vec2 uv = vl_env_uv(d);
  float h = float(textureSize(map, 0).y);
  return texture(map, vec2(uv.x, (uv.y * (h - 1.0) + 0.5) / h)).rgb;
}
"""

_MC_DECLARATIONS = """\
// (VTK declares the samplers after these functions: they take them as arguments)
// the pdf over the unit (u, v) square of the texel holding (u, v)
float vl_env_pdf_uv(sampler2D map, vec2 uv) {
  ivec2 sz = textureSize(map, 0);
  ivec2 t = min(ivec2(uv * vec2(sz)), sz - 1);
  return texelFetch(map, t, 0).a;
}
// largest k in [0, n - 1] with cdf[k] <= x, the cdf in row `row` of `cdf` (n + 1 entries)
int vl_env_search(sampler2D cdf, int row, int n, float x) {
  int lo = 0, hi = n;
  while (hi - lo > 1) {
    int mid = (lo + hi) / 2;
    if (texelFetch(cdf, ivec2(mid, row), 0).r <= x) lo = mid; else hi = mid;
  }
  return lo;
}
// (u, v) drawn with probability proportional to luminance x sin(theta); its pdf over (u, v)
vec2 vl_env_sample(sampler2D map, sampler2D cdf, vec2 xi, out float pdf_uv) {
  ivec2 sz = textureSize(map, 0);
  int j = vl_env_search(cdf, sz.y, sz.y, xi.y);
  float m0 = texelFetch(cdf, ivec2(j, sz.y), 0).r;
  float m1 = texelFetch(cdf, ivec2(j + 1, sz.y), 0).r;
  float v = (float(j) + clamp((xi.y - m0) / max(m1 - m0, 1e-30), 0.0, 1.0)) / float(sz.y);
  int i = vl_env_search(cdf, j, sz.x, xi.x);
  float c0 = texelFetch(cdf, ivec2(i, j), 0).r;
  float c1 = texelFetch(cdf, ivec2(i + 1, j), 0).r;
  float u = (float(i) + clamp((xi.x - c0) / max(c1 - c0, 1e-30), 0.0, 1.0)) / float(sz.x);
  pdf_uv = texelFetch(map, ivec2(i, j), 0).a;
  return vec2(u, v);
}
"""


def lambertian_only(model: type[LightingModel], specular: bool) -> bool:
    """Whether the compiled terms are Lambert's diffuse term alone (no specular term compiled):
    the irradiance map is then exact."""
    if specular and "specular" in model.supplied_terms():
        return False
    dm = model.diffuse_model or model
    return dm is Lambert or (issubclass(dm, Lambert) and dm.glsl == Lambert.glsl)


def environment_mode(model: type[LightingModel], specular: bool) -> str:
    """The environment effect's variant for these compiled terms (:data:`ENV_MODES`)."""
    return "irradiance" if lambertian_only(model, specular) else "monte-carlo"


def environment_uniforms(mode: str) -> list[tuple[str, str]]:
    """The uniforms of a variant (``"all"``: the uber-shader's, with its switch)."""
    out = [("vl_env_x", "vec3"), ("vl_env_y", "vec3"), ("vl_env_z", "vec3"),
           ("vl_env_intensity", "float")]  # fmt: skip
    if mode in ("monte-carlo", "all"):
        out += [("vl_env_first", "int"), ("vl_env_count", "int"), ("vl_env_origin", "vec2")]
    if mode == "all":
        out.append(("vl_env_on", "int"))
    return out


def environment_samplers(mode: str) -> list[str]:
    if mode == "irradiance":
        return [IRRADIANCE_SAMPLER]
    if mode == "monte-carlo":
        return list(ENV_SAMPLERS)
    return [*ENV_SAMPLERS, IRRADIANCE_SAMPLER]


#: The GLSL functions of the diffuse and specular terms (a colour term's: ``vl_<term>_rgb``).
TERMS = ("vl_diffuse", "vl_specular")


#: The Monte Carlo's sums and its per-pixel seeds: a hash of the pixel (its place in the
#: whole image, ``vl_env_origin`` where a band is rendered) gives each estimator a
#: Cranley-Patterson rotation.
_MC_SEEDS = [
    "    vec3 vl_ed = vec3(0.0), vl_es = vec3(0.0);",
    "    vec2 vl_fc = gl_FragCoord.xy + vl_env_origin;",
    "    uint vl_px = uint(vl_fc.x) * 0x9e3779b9u ^ uint(vl_fc.y) * 0x85ebca6bu;",
    "    uint vl_h1 = vl_env_hash(vl_px + 0x68e31da4u), vl_h2 = vl_env_hash(vl_h1);",
    "    uint vl_h3 = vl_env_hash(vl_h2), vl_h4 = vl_env_hash(vl_h3);",
    "    vec2 vl_rot_e = vec2(vl_env_unit(vl_h1), vl_env_unit(vl_h2));",
    "    vec2 vl_rot_c = vec2(vl_env_unit(vl_h3), vl_env_unit(vl_h4));",
]

#: The loop over the pass's samples and the environment's own sample of each: its direction
#: ``l``, cosine ``vl_cl`` and density ``vl_pe`` (per solid angle), the branch where it counts.
_MC_ENV_SAMPLE = [
    "    for (int vl_k = 0; vl_k < vl_env_count; ++vl_k) {",
    "      uint vl_idx = uint(vl_env_first + vl_k);",
    "      vec2 vl_q = vec2(vl_env_vdc(vl_idx), vl_env_sobol2(vl_idx));",
    "      // the environment's sample",
    "      float vl_pe_uv;",
    "      vec2 vl_uv = vl_env_sample(vl_env_map, vl_env_cdf, fract(vl_q + vl_rot_e), vl_pe_uv);",
    "      vec3 vl_dm = vl_env_dir(vl_uv);",
    "      vec3 l = vl_env_x * vl_dm.x + vl_env_y * vl_dm.y + vl_env_z * vl_dm.z;",
    "      float vl_cl = dot(vl_n, l), vl_st = sin(vl_uv.y * VL_PI);",
    "      if (vl_cl > 0.0 && vl_pe_uv > 0.0 && vl_st > 0.0) {",
    "        float vl_pe = vl_pe_uv / (2.0 * VL_PI * VL_PI * vl_st);",
]

#: The environment's density ``vl_pe2`` of the second (BRDF or cosine) direction ``l2``.
_MC_ENV_PDF2 = [
    "        vec3 vl_dm2 = vec3(dot(vl_env_x, l2), dot(vl_env_y, l2), dot(vl_env_z, l2));",
    "        float vl_st2 = sqrt(max(1.0 - vl_dm2.y * vl_dm2.y, 0.0));",
    "        float vl_pe2 = vl_st2 > 0.0 ? vl_env_pdf_uv(vl_env_map, vl_env_uv(vl_dm2)) / "
    "(2.0 * VL_PI * VL_PI * vl_st2) : 0.0;",
]


def _mc_sum(has_s: bool) -> list[str | None]:
    """The pass's weighted sums added to the fragment's diffuse and specular parts."""
    return [
        "    float vl_ew = vl_env_intensity / (VL_PI * float(max(vl_env_count, 1)));",
        "    vl_sum_d += vl_ew * vl_ed;",
        "    vl_sum_s += vl_ew * vl_es;" if has_s else None,
    ]


def _mc_block(has_s: bool, terms: tuple[str, str] = TERMS) -> list[str]:
    d, sp = terms
    spec = f"        vl_es += L * {sp}(vl_n, l, vl_v);" if has_s else None
    spec2 = f"        vl_es += L2 * {sp}(vl_n, l2, vl_v);" if has_s else None
    lines = [
        *_MC_SEEDS,
        "    vec3 vl_e1 = vl_tangent(vl_n, vec3(0.0, 1.0, 0.0));",
        "    vec3 vl_e2 = cross(vl_n, vl_e1);",
        *_MC_ENV_SAMPLE,
        "        vec3 L = vl_env_lookup(vl_env_map, vl_dm) / (vl_pe + vl_cl / VL_PI);",
        f"        vl_ed += L * {d}(vl_n, l, vl_v);",
        spec,
        "      }",
        "      // the cosine-weighted sample",
        "      vec2 vl_xc = fract(vl_q + vl_rot_c);",
        "      float vl_r = sqrt(vl_xc.x), vl_ph = 2.0 * VL_PI * vl_xc.y;",
        "      vec3 l2 = vl_safe_normalize(vl_e1 * (vl_r * cos(vl_ph))"
        " + vl_e2 * (vl_r * sin(vl_ph)) + vl_n * sqrt(max(1.0 - vl_xc.x, 0.0)), vl_n);",
        "      float vl_cl2 = dot(vl_n, l2);",
        "      if (vl_cl2 > 0.0) {",
        *_MC_ENV_PDF2,
        "        vec3 L2 = vl_env_lookup(vl_env_map, vl_dm2) / (vl_pe2 + vl_cl2 / VL_PI);",
        f"        vl_ed += L2 * {d}(vl_n, l2, vl_v);",
        spec2,
        "      }",
        "    }",
        *_mc_sum(has_s),
    ]
    return [x for x in lines if x is not None]


def sampling_of(model: type[LightingModel], has_s: bool):
    """The model's :class:`~vislight.models.sampling.Sampling` the environment uses (None: the
    model has none, or it follows the specular term and that is not compiled)."""
    s = getattr(model, "sampling", None)
    if s is None or (s.term == "specular" and not has_s):
        return None
    return s


def _mc_block_sampled(has_s: bool, terms: tuple[str, str], share: float) -> list[str]:
    """The Monte Carlo of a model with a sampling routine: per sample the environment's
    direction and one BRDF direction (the model's ``vl_sample`` with probability ``share``,
    else cosine-weighted), each weighed by the power heuristic of the two densities (the BRDF
    one the mixture ``share * vl_sample_pdf + (1 - share) cos / pi``)."""
    d, sp = terms
    s = float(share)
    cos_part = f" + {1.0 - s!r} * vl_smp_cosine_pdf(vl_n, {{l}})" if s < 1.0 else ""
    pb = f"{s!r} * vl_sample_pdf(vl_n, vl_v, {{l}}){cos_part}"
    spec = f"        vl_es += L * {sp}(vl_n, l, vl_v);" if has_s else None
    spec2 = f"        vl_es += L2 * {sp}(vl_n, l2, vl_v);" if has_s else None
    if s < 1.0:
        pick = [
            f"      bool vl_lobe = vl_xc.x < {s!r};",
            f"      vl_xc.x = vl_lobe ? vl_xc.x * {1.0 / s!r}"
            f" : (vl_xc.x - {s!r}) * {1.0 / (1.0 - s)!r};",
            "      vl_xc.x = min(vl_xc.x, 0.99999994);",
            "      vec3 l2 = vl_lobe ? vl_sample(vl_n, vl_v, vl_xc) : vl_smp_cosine(vl_n, vl_xc);",
        ]
    else:
        pick = ["      vec3 l2 = vl_sample(vl_n, vl_v, vl_xc);"]
    lines = [
        *_MC_SEEDS,
        *_MC_ENV_SAMPLE,
        f"        float vl_pb = {pb.format(l='l')};",
        "        vec3 L = vl_env_lookup(vl_env_map, vl_dm)"
        " * (vl_pe / (vl_pe * vl_pe + vl_pb * vl_pb));",
        f"        vl_ed += L * {d}(vl_n, l, vl_v);",
        spec,
        "      }",
        "      // the BRDF's sample",
        "      vec2 vl_xc = fract(vl_q + vl_rot_c);",
        *pick,
        "      float vl_cl2 = dot(vl_n, l2);",
        f"      float vl_pb2 = vl_cl2 > 0.0 ? {pb.format(l='l2')} : 0.0;",
        "      if (vl_pb2 > 0.0) {",
        *_MC_ENV_PDF2,
        "        vec3 L2 = vl_env_lookup(vl_env_map, vl_dm2)"
        " * (vl_pb2 / (vl_pe2 * vl_pe2 + vl_pb2 * vl_pb2));",
        f"        vl_ed += L2 * {d}(vl_n, l2, vl_v);",
        spec2,
        "      }",
        "    }",
        *_mc_sum(has_s),
    ]
    return [x for x in lines if x is not None]


def _irradiance_block() -> list[str]:
    return [
        "    vec3 vl_nm = vec3(dot(vl_env_x, vl_n), dot(vl_env_y, vl_n), dot(vl_env_z, vl_n));",
        "    vl_sum_d += vl_env_intensity * vl_env_lookup(vl_env_irr, vl_nm);",
    ]


def environment_block(
    mode: str, has_s: bool, terms: tuple[str, str] = TERMS, sampling=None
) -> tuple[str, str]:
    """``(declarations, implementation)`` of a variant: ``"monte-carlo"``, ``"irradiance"`` or
    ``"all"`` (the uber-shader: both, switched by ``vl_env_on`` = 0 off, 1 Monte Carlo,
    2 irradiance map). The implementation goes after the lights, before the colour is formed;
    its samples call the model's ``terms`` (the diffuse and specular functions). ``sampling``:
    the model's sampling routine (:func:`sampling_of`), whose GLSL and the helpers
    (:data:`vislight.models.sampling.SAMPLING_GLSL`) then come with the Monte Carlo's."""
    dec = ENV_DECLARATIONS + (_MC_DECLARATIONS if mode != "irradiance" else "")
    if sampling is not None and mode != "irradiance":
        dec += SAMPLING_GLSL + "// the model's sampling routine\n" + sampling.glsl
        if not dec.endswith("\n"):
            dec += "\n"

    def mc() -> list[str]:
        if sampling is None:
            return _mc_block(has_s, terms)
        return _mc_block_sampled(has_s, terms, sampling.share)

    if mode == "monte-carlo":
        body = ["  { // environment: Monte Carlo (environment and cosine samples, MIS)",
                *mc(), "  }"]  # fmt: skip
    elif mode == "irradiance":
        body = ["  { // environment: the irradiance map of a Lambert term", *_irradiance_block(),
                "  }"]  # fmt: skip
    else:
        body = [
            "  if (vl_env_on == 1) { // environment: Monte Carlo, switched",
            *mc(),
            "  } else if (vl_env_on == 2) { // environment: irradiance map, switched",
            *_irradiance_block(),
            "  }",
        ]
    return dec, "\n".join(body)


def accumulated_stage(implementation: str, output_code: str) -> str:
    """A display shader's code that, with ``vl_env_show`` 1, shows the accumulated image of a
    progressive render (sampler :data:`ACCUM_SAMPLER`, one texel per pixel) instead of its own
    frame: first thing, it takes the texel as ``vl_color``, runs ``output_code`` (the display
    stage, which writes the output) and returns, and the frame's own code is in a loop of no
    turn then, so that showing the image costs a texel fetch, not the model's lighting."""
    stage = (
        "  if (vl_env_show != 0) {\n"
        "    vec3 vl_color = texelFetch(vl_env_accum, ivec2(gl_FragCoord.xy), 0).rgb;\n"
        f"{output_code}\n"
        "    return;\n"
        "  }\n"
        # A software rasteriser (llvmpipe) runs both sides of a branch, masked, but leaves a
        # loop once no pixel is in it: the frame's own code in a loop of no turn when shown.
        "  for (int vl_live = vl_env_show; vl_live < 1; ++vl_live) {\n"
    )
    return stage + implementation + "\n  }\n"


def view_to_map_rows(view_rotation: np.ndarray, rotate_deg: float) -> dict[str, Any]:
    """``vl_env_x/y/z``: rows of the view-to-map rotation, from the camera's world-to-view
    rotation (3x3) and the environment's ``rotate`` (degrees about +y)."""
    map_to_world = rotation(1, rotate_deg)
    # view -> world is view_rotation^T (orthonormal); world -> map is map_to_world^T
    m = map_to_world.T @ np.asarray(view_rotation, dtype=float).T
    return {f"vl_env_{axis}": tuple(float(x) for x in row) for axis, row in zip("xyz", m)}


def environment_values(
    mode: str | None,
    intensity: float,
    first: int = 0,
    count: int = 1,
    origin: tuple[float, float] = (0.0, 0.0),
) -> dict[str, Any]:
    """Values of the uniforms that do not depend on the camera (``mode`` None: the uber-shader
    with the environment switched off). ``origin``: where the framebuffer's pixel (0, 0) is in
    the whole image (a band of it rendered alone, :mod:`vislight.render.accumulate`), so that
    each pixel keeps its own sample sequence."""
    out: dict[str, Any] = {"vl_env_intensity": float(intensity)}
    out["vl_env_first"] = int(first)
    out["vl_env_count"] = int(count)
    out["vl_env_origin"] = (float(origin[0]), float(origin[1]))
    out["vl_env_on"] = {None: 0, "monte-carlo": 1, "irradiance": 2}[mode]
    return out


def compose_parts(
    compiled: Sequence[str],
    all_effects: bool,
    has_s: bool,
    terms: tuple[str, str] = TERMS,
    sampling=None,
) -> tuple[str, list[str], list[tuple[str, str]], list[str]]:
    """What the composed shader holds of the environment: ``(declarations, implementation
    lines, uniforms, samplers)``, empty where the scene has no environment (the uber-shader's
    too: its code for such scenes is what it was). The declarations end with the composed
    code's last declaration line (:data:`END_DECLARATIONS`). The uber-shader of a scene with
    an environment holds both variants behind ``vl_env_on``. ``sampling``: the model's sampling
    routine (:func:`sampling_of`; None: cosine-weighted BRDF samples, the balance heuristic)."""
    mode = mode_of(compiled)
    mode = "all" if all_effects and mode is not None else mode
    if mode is None:  # (the uber-shader of a scene without one holds none either)
        return END_DECLARATIONS, [], [], []
    dec, impl = environment_block(mode, has_s, terms, sampling)
    return dec + END_DECLARATIONS, [impl], environment_uniforms(mode), environment_samplers(mode)


def mode_of(effect_names: Sequence[str]) -> str | None:
    """The environment variant among compiled effect names (None: no environment)."""
    for m in ENV_MODES:
        if f"environment:{m}" in effect_names:
            return m
    return None
