"""The measured model: 159 measured materials, each a neural BRDF evaluated per fragment, and the
user's own raw MERL tables (looked up per fragment in a float texture)."""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from functools import lru_cache

import numpy as np

from . import measured_data, merl_table, user_materials
from .base import LightingModel
from .data_texture import DataTexture
from .glsl import dot
from .sampling import Sampling, smp_cosine, smp_cosine_pdf, smp_ggx, smp_ggx_pdf
from .schema import ChoiceParam, ColorParam, DataArray, FloatParam

#: The material the model starts with.
DEFAULT_MATERIAL = "gold-metallic-paint"
#: The clamp of the network's output pre-activation
#: (:data:`~vislight.models.measured_data.MAX_EXPONENT`).
MAX_EXPONENT = measured_data.MAX_EXPONENT


#: Marks a loop that runs every iteration (a constant trip count) for the instruction counts
#: (:mod:`vislight.shaders.spirv`): glslang compiles for SPIR-V with ``GL_SPIRV`` defined, and
#: there the loop is unrolled before counting (``[[unroll]]``), so that it counts the work the
#: GPU does; the GPU's own compiler sees a plain loop.
_UNROLL_FOR_COUNTS = """\
#ifdef GL_SPIRV
#extension GL_EXT_control_flow_attributes : require
#define VL_MEASURED_UNROLL [[unroll]]
#else
#define VL_MEASURED_UNROLL
#endif"""


def _network_glsl() -> list[str]:
    """``measured_net``: the network (the layout of
    :func:`vislight.models.measured_data.pack_weights` in ``u_nbrdf``), evaluated at ``d`` and
    ``d'`` at once.

    The first layer is unrolled (constant indices); the second and the output layer are a loop
    over the second layer's 21 neurons (computed indices): llvmpipe compiled the network fully
    unrolled in ~12 s of CPU for each variant (textures, lights, the environment), the loop in
    under 1 s, for the same arithmetic. The instruction counts see the loop unrolled
    (``VL_MEASURED_UNROLL``): every iteration runs.
    """

    def w(i: int) -> str:  # vec4 i of the packed weights
        return "vec4(" + ", ".join(f"u_nbrdf[{4 * i + c}]" for c in range(4)) + ")"

    out = 42 + 126  # vec4 index of the output layer
    lines = [
        "// The measured material's neural BRDF (vislight.models.nbrdf): 6 -> 21 -> 21 -> 3,",
        "// weights in u_nbrdf, evaluated at d and at d' = (-dx, -dy, dz) and averaged.",
        "// p = (sin theta_h, cos theta_h, dz, 1), q = (dx, dy).",
        _UNROLL_FOR_COUNTS,
        "vec3 measured_net(vec4 p, vec2 q) {",
    ]
    body = []
    for j in range(21):
        body.append(
            f"  float s{j} = dot({w(2 * j)}, p);\n"
            f"  float t{j} = dot(vec2(u_nbrdf[{8 * j + 4}], u_nbrdf[{8 * j + 5}]), q);"
        )
    for sign, tag in (("+", "p"), ("-", "m")):
        for k in range(5):
            js = range(4 * k, 4 * k + 4)
            comps = ", ".join(f"s{j} {sign} t{j}" for j in js)
            body.append(f"  vec4 a{tag}{k} = max(vec4({comps}), 0.0);")
        body.append(f"  vec4 a{tag}5 = vec4(max(s20 {sign} t20, 0.0), 1.0, 0.0, 0.0);")

    # the output biases (input 21 of the output layer holds 1)
    bias = ", ".join(f"u_nbrdf[{4 * (out + 6 * o) + 21}]" for o in range(3))
    body.append(f"  vec3 yp = vec3({bias});")
    body.append("  vec3 ym = yp;")
    body.append("  // neuron j of the second layer and its share of the output layer")
    body.append("  VL_MEASURED_UNROLL for (int j = 0; j < 21; ++j) {")
    body.append("    int i = 4 * (42 + 6 * j);")
    for k in range(6):
        comps = ", ".join(f"u_nbrdf[i + {4 * k + c}]" for c in range(4))
        body.append(f"    vec4 w{k} = vec4({comps});")
    for tag in ("p", "m"):
        terms = " + ".join(f"dot(a{tag}{k}, w{k})" for k in range(6))
        body.append(f"    float z{tag} = {terms};")
    wo = ", ".join(f"u_nbrdf[{4 * (out + 6 * o)} + j]" for o in range(3))
    body.append(f"    vec3 wo = vec3({wo});")
    body.append("    yp += max(zp, 0.0) * wo;")
    body.append("    ym += max(zm, 0.0) * wo;")
    body.append("  }")
    for tag in ("p", "m"):
        body.append(f"  vec3 f{tag} = max(exp(min(y{tag}, {MAX_EXPONENT:.1f})) - 1.0, vec3(0.0));")
    return lines + body + ["  return 0.5 * (fp + fm);", "}"]


def _glsl() -> str:
    """The snippet: :func:`_network_glsl`, the MERL lookup, the frame of ``(l, v)``, the terms."""
    frame = [
        "vec3 measured_f(vec3 n, vec3 l, vec3 v) {",
        "  vec3 h = vl_safe_normalize(l + v, n);",
        "  float nh = dot(n, h);",
        "  float c = clamp(nh, -1.0, 1.0);",
        "  vec3 alt = abs(h.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 0.0, 1.0);",
        "  // unclamped nh: across is perpendicular to h even where rounding makes |n| > 1",
        "  vec3 across = n - nh * h;",
        "  across -= dot(across, h) * h; // once more: what float32 rounding left along h",
        "  // sin(theta_h) = |n - c h|: sqrt(1 - c * c) loses it in float32 near h = n",
        "  float sh = min(length(across), 1.0);",
        "  // below the floor across is rounding noise (it may lie along h): the fallback frame",
        f"  vec3 u = sh > {measured_data.FRAME_FLOOR!r} ? across / sh : "
        "vl_safe_normalize(alt - dot(alt, h) * h, n);",
        "  vec3 b = cross(h, u);",
        "  vec4 p = vec4(sh, c, dot(l, h), 1.0);",
        "  vec2 q = vec2(-dot(l, u), -dot(l, b));",
        "  if (vl_texsize_merl().x > 3) {",
        "    // a MERL table (vislight.models.merl_table): the nearest bin, no network",
        "    // phi_d: rounding's choice near the mirror direction, bin 0 there (as NumPy)",
        f"    bool frame = sh >= {measured_data.MIRROR_BLEND!r} && (q.x != 0.0 || q.y != 0.0);",
        "    float pd = frame ? atan(q.y, q.x) : 0.0;",
        "    float td = atan(length(q), dot(l, h)); // not acos: float32 loses it near 0",
        "    return vl_texel_merl(vl_merl_texel(atan(sh, c), td, pd)).rgb;",
        "  }",
        "  vec3 f = measured_net(p, q);",
        f"  if (sh < {measured_data.MIRROR_BLEND!r}) {{",
        "    // near the mirror direction the frame across h is rounding's choice: blend into",
        "    // the frame that holds l (phi_d = pi), smoothly (vislight.models.nbrdf)",
        f"    float t = sh * {1.0 / measured_data.MIRROR_BLEND!r};",
        "    float sd = length(cross(l, h)); // sin(theta_d)",
        "    f = mix(measured_net(p, vec2(-sd, 0.0)), f, t * t * (3.0 - 2.0 * t));",
        "  }",
        "  return f;",
        "}",
    ]
    lines = _network_glsl() + [merl_table.GLSL_LOOKUP] + frame
    lines += [
        "vec3 vl_diffuse_rgb(vec3 n, vec3 l, vec3 v) {",
        "  float cl = dot(n, l);",
        "  float cv = dot(n, v);",
        "  if (cl <= 0.0 || cv <= 0.0) return vec3(0.0);",
        "  return (u_scale * VL_PI * cl * vl_horizon(cl) * vl_horizon(cv)) * u_tint"
        " * measured_f(n, l, v);",
        "}",
        "float vl_diffuse(vec3 n, vec3 l, vec3 v) {",
        "  vec3 c = vl_diffuse_rgb(n, l, v);",
        "  return (c.r + c.g + c.b) * (1.0 / 3.0);",
        "}",
    ]
    return "\n".join(lines) + "\n"


@lru_cache(maxsize=256)
def _packed(name: str) -> np.ndarray:
    if measured_data.material(name).path is not None:
        return _NO_NETWORK  # a MERL table: the network is not evaluated
    return measured_data.pack_weights(measured_data.load().weights_of(name))


_NO_NETWORK = np.zeros(measured_data.PACKED_FLOATS, dtype=np.float32)
#: The texture of a neural material: 3 x 3 (the GLSL reads the network where the texture is
#: narrower than a table's atlas). Not 1 x 1: like the atlas its sides are not powers of two,
#: so that llvmpipe, which compiles a fragment program per kind of bound texture, does not
#: compile the whole network again when a table replaces it.
_NO_TABLE = np.zeros((3, 3, 3), dtype=np.float32)


@lru_cache(maxsize=2)
def _atlas(path: str, digest: str) -> np.ndarray:
    a = merl_table.atlas(user_materials.table(path))
    a.setflags(write=False)
    return a


def _table_texture(name: str) -> np.ndarray:
    m = measured_data.material(name)
    if m.path is None:
        return _NO_TABLE
    return _atlas(str(m.path), measured_data.material_digest(m))


#: Samples (rows of ``n``, ``l``, ``v``) up to which :func:`measured_rgb` keeps a neural
#: material's ``f`` for the next call at the same directions, and how many it keeps.
MEMO_ROWS = 1 << 16
MEMO_ENTRIES = 8
_memo: OrderedDict[tuple[str, bytes], np.ndarray] = OrderedDict()
_memo_lock = threading.Lock()


def _material_f(name: str | measured_data.Material, n, l, v) -> np.ndarray:
    """``f`` of :func:`vislight.models.measured_data.material_brdf`, remembered for the last
    :data:`MEMO_ENTRIES` (material, directions) of a neural material: a fit evaluates the same
    directions at every value of ``scale`` (the network ran ~130 times per material where
    once gives the same numbers). Keyed by the material's weights digest and a hash of the
    arrays (bytes and shapes), so that equal inputs, not the same objects, hit."""
    m = name if isinstance(name, measured_data.Material) else measured_data.material(name)
    arrays = [np.asarray(a, dtype=np.float64) for a in (n, l, v)]
    shape = np.broadcast_shapes(*(a.shape for a in arrays))
    if m.path is not None or int(np.prod(shape[:-1])) > MEMO_ROWS:
        return measured_data.material_brdf(m, n, l, v)
    h = hashlib.blake2b(digest_size=16)
    for a in arrays:
        h.update(repr(a.shape).encode())
        h.update(np.ascontiguousarray(a).tobytes())
    key = (measured_data.material_digest(m), h.digest())
    with _memo_lock:
        f = _memo.get(key)
        if f is not None:
            _memo.move_to_end(key)
            return f
    f = measured_data.material_brdf(m, *arrays)
    f.setflags(write=False)
    with _memo_lock:
        _memo[key] = f
        while len(_memo) > MEMO_ENTRIES:
            _memo.popitem(last=False)
    return f


def measured_rgb(
    name: str | measured_data.Material, n, l, v, tint=(1.0, 1.0, 1.0), scale: float = 1.0
) -> np.ndarray:
    """``D`` per channel of a measured material, ``scale tint pi f(l, v) max(n.l, 0)``.

    Parameters
    ----------
    name : str or Material
        The material (its name, or a :class:`~vislight.models.measured_data.Material`).
    n, l, v : array_like (..., 3)
        Unit normal, direction towards the light, towards the viewer.
    tint : (3,) float, optional
        The model's ``tint`` (default white: as measured).
    scale : float, optional
        The model's ``scale`` (default 1).

    Returns
    -------
    ndarray (..., 3)
        float64; ``f`` the symmetrised network with the horizon fades,
        :func:`vislight.models.measured_data.brdf`, or a MERL table's lookup
        (:func:`vislight.models.measured_data.material_brdf`).
    """
    f = _material_f(name, n, l, v)
    cl = dot(np.asarray(n, dtype=np.float64), np.asarray(l, dtype=np.float64))
    factor = float(scale) * np.asarray(tint, dtype=np.float64)
    return f * (np.pi * np.maximum(cl, 0.0))[..., None] * factor


#: The proxy's candidate roughnesses and lobe weights (:func:`sampling_proxy`).
PROXY_ALPHAS = tuple(float(a) for a in np.geomspace(0.01, 1.0, 28))
PROXY_WEIGHTS = tuple(float(w) for w in np.linspace(0.05, 0.95, 19))
#: The views the proxy is fitted at (angles from the normal, radians).
PROXY_VIEWS = (0.2, 0.7, 1.1, 1.4)


@lru_cache(maxsize=256)
def sampling_proxy(name: str) -> tuple[float, float]:
    """``(alpha, w)`` of a material's sampling proxy: with probability ``w`` a GGX lobe of
    roughness ``alpha`` (half vectors ``D(h) cos(theta_h)``, reflected), else cosine-weighted.

    Fitted as Sztrajman et al. 2021 fit an analytic proxy for importance sampling, here by the
    variance the proxy gives: among :data:`PROXY_ALPHAS` x :data:`PROXY_WEIGHTS` the pair that
    minimises ``sum over views of (integral g^2 / q) / (integral g)^2``, ``g`` the luminance of
    ``f cos(theta_l)`` and ``q`` the proxy's density, at the views :data:`PROXY_VIEWS` (a
    half-vector grid, fine near the normal). Deterministic; cached per material.
    """
    t = (np.arange(48) + 0.5) / 48
    th = 0.5 * np.pi * t * t
    dth = np.pi * t / 48
    ph = (np.arange(32) + 0.5) / 32 * 2 * np.pi
    th2, ph2 = np.meshgrid(th, ph, indexing="ij")
    h = np.stack([np.sin(th2) * np.cos(ph2), np.sin(th2) * np.sin(ph2), np.cos(th2)], -1)
    dwh = (np.sin(th) * dth)[:, None] * (2 * np.pi / 32)
    n = np.array([0.0, 0.0, 1.0])
    cost = np.zeros((len(PROXY_ALPHAS), len(PROXY_WEIGHTS)))
    for tv in PROXY_VIEWS:
        v = np.array([np.sin(tv), 0.0, np.cos(tv)])
        vh = h @ v
        l = 2 * vh[..., None] * h - v
        ok = (vh > 0) & (l[..., 2] > 1e-3)
        dw = np.where(ok, 4 * np.maximum(vh, 0) * dwh, 0.0)
        # the network or the MERL table, whichever the material is made of
        f = measured_data.material_brdf(name, n, np.where(ok[..., None], l, n), v)
        g = np.where(ok, np.maximum(f @ np.array([0.2126, 0.7152, 0.0722]), 0.0) * l[..., 2], 0)
        total = float((g * dw).sum())
        if not total > 0:
            continue
        pc = smp_cosine_pdf(n, l)
        g2 = g * g * dw / (total * total)
        wts = np.asarray(PROXY_WEIGHTS)[:, None]
        g2, pc = g2[ok], pc[ok]
        for i, a in enumerate(PROXY_ALPHAS):
            q = wts * smp_ggx_pdf(n, v, a, l[ok])[None] + (1 - wts) * pc[None]
            cost[i] += (g2[None] / np.maximum(q, 1e-30)).sum(axis=1)
    i, j = np.unravel_index(int(np.argmin(cost)), cost.shape)
    return PROXY_ALPHAS[i], PROXY_WEIGHTS[j]


def _names() -> tuple[str, ...]:
    """The shipped materials, then the user's (their names only: the tables are read when used;
    a file of the wrong size is left out, as :func:`vislight.models.user_materials.problems`
    says)."""
    shipped = tuple(m.name for m in measured_data.load().materials)
    users = [n for n in user_materials.names() if n not in shipped]
    ok = [n for n in users if user_materials.path_of(n).stat().st_size == merl_table.FILE_BYTES]
    return shipped + tuple(ok)


def _material_param(names: tuple[str, ...]):
    return ChoiceParam(
        "material",
        DEFAULT_MATERIAL,
        names,
        description=(
            "the measured material (vislight materials lists them; your own MERL tables: "
            "vislight materials --add); it renders as measured: the object's kd, ks, ka and "
            "textures do not scale it"
        ),
    )


def refresh_materials() -> tuple[str, ...]:
    """Read the user's materials folder again: the measured model's ``material`` choices become
    the shipped materials and the user's tables there now (a table added or removed while the
    process runs, :mod:`vislight.models.user_materials`).

    Returns
    -------
    tuple of str
        The choices.
    """
    names = _names()
    if names != Measured.params[0].choices:
        Measured.params = (_material_param(names), *Measured.params[1:])
        _packed.cache_clear()
    return names


class Measured(LightingModel):
    """A measured material (MERL, RGL, Nielsen): its neural BRDF, evaluated per fragment.

    ``D = scale tint pi f(l, v) cos(theta_l) H(n.l) H(n.v)`` per colour channel, ``f`` the
    material's BRDF (1/sr, linear RGB) as encoded by Sztrajman et al. 2021
    (:mod:`vislight.models.measured_data`), ``tint`` (colour, default white) and ``scale``
    (default 1) the user's own factors: a directional light of ``Id = 1`` makes the pixel
    ``pi f(l, v) cos(theta_l)``, the units of every model (Lambert's ``kd max(n.l, 0)``).
    The material renders as measured: the object's ``ka``, ``kd``, ``ks`` and textures do
    not apply (:attr:`~vislight.models.base.LightingModel.uses_material` is ``()``; no
    ambient term ``ka Ia`` either: the lights and the environment light it, as they light
    the references), so the view, the thumbnail, the references and the study agree. The
    whole BRDF is the diffuse term (a colour term,
    :attr:`~vislight.models.base.LightingModel.rgb_terms`); there is no specular term.

    The network ``6 -> 21 (ReLU) -> 21 (ReLU) -> 3``, ``max(exp(x) - 1, 0)``, is
    evaluated in the fragment shader (the first layer unrolled, then a loop over the second
    layer's neurons: it compiles in a twelfth of the time); its 675 weights are the data array
    ``u_nbrdf`` (744 floats, read as 186 vec4s; re-uploaded when ``material`` changes:
    no recompile). A user material (a raw MERL table added with ``vislight materials
    --add``, :mod:`vislight.models.user_materials`) is its table instead, by the MERL
    lookup (:mod:`vislight.models.merl_table`; the nearest bin, missing samples 0) in
    NumPy and, on the GPU, from the texture ``u_merl`` (the table's atlas; a neural
    material binds a 3 x 3 texture and the network is evaluated): a texture, not a
    variant. It is evaluated at the Rusinkiewicz coordinates of ``(l, v)``
    and of ``(v, l)`` and averaged: reciprocal, and continuous where the half
    vector crosses the normal (the raw network is not, by a few per cent). The
    output layer's pre-activation is clamped at 80 (``exp`` stays finite in float32).
    ``H`` is the horizon fade (:func:`vislight.models.glsl.horizon`): ``D`` goes to 0
    continuously where the light or the viewer reaches the horizon.

    References
    ----------
    A. Sztrajman, G. Rainer, T. Ritschel, T. Weyrich, "Neural BRDF Representation and
    Importance Sampling", Computer Graphics Forum 40(6), 2021. W. Matusik, H. Pfister,
    M. Brand, L. McMillan, "A Data-Driven Reflectance Model", SIGGRAPH 2003. J. Dupuy,
    W. Jakob, "An Adaptive Parameterization for Efficient Material Acquisition and
    Rendering", SIGGRAPH Asia 2018. J. B. Nielsen, H. W. Jensen, R. Ramamoorthi, "On
    Optimal, Minimal BRDF Sampling for Reflectance Acquisition", SIGGRAPH Asia 2015.
    """

    name = "measured"
    label = "Measured (neural BRDF)"
    order = 90
    claims = {"reciprocal": {}}
    terms = ("diffuse",)
    rgb_terms = ("diffuse",)
    needs = ("view-vector", "half-vector")
    uses_material = ()  # as measured: kd, ks, ka and the textures do not scale it
    formula = (
        "D = scale tint pi f(l, v) cos(theta_l) H(n.l) H(n.v) per channel, f the material's "
        "neural BRDF (Sztrajman et al. 2021), symmetrised in l and v; not scaled by kd, ks "
        "or the textures, no ambient term"
    )
    params = (
        _material_param(_names()),
        ColorParam(
            "tint",
            (1.0, 1.0, 1.0),
            "a colour the measured reflectance is multiplied by (white: as measured)",
        ),
        FloatParam(
            "scale",
            1.0,
            0.0,
            4.0,
            0.01,
            description="a factor of the measured reflectance (1: as measured)",
        ),
    )
    data = (
        DataArray(
            "nbrdf",
            "float",
            measured_data.PACKED_FLOATS,
            description=(
                "the material's network weights (vislight.models.measured_data.pack_weights)"
            ),
        ),
        DataArray(
            "nbrdf_proxy",
            "float",
            2,
            description="the material's sampling proxy: GGX alpha and lobe weight "
            "(vislight.models.measured.sampling_proxy)",
        ),
    )
    textures = (
        DataTexture(
            "merl",
            "a MERL table's bins (vislight.models.merl_table.atlas); 3 x 3 for a neural material",
        ),
    )
    glsl = _glsl()
    sampling = Sampling(
        "diffuse",
        """\
// the material's proxy (sampling_proxy): a GGX lobe with probability w, else cosine-weighted
vec3 vl_sample(vec3 n, vec3 v, vec2 xi) {
  float w = u_nbrdf_proxy[1];
  if (xi.x < w) return vl_smp_ggx(n, v, u_nbrdf_proxy[0], vec2(min(xi.x / w, 0.99999994), xi.y));
  return vl_smp_cosine(n, vec2(min((xi.x - w) / (1.0 - w), 0.99999994), xi.y));
}
float vl_sample_pdf(vec3 n, vec3 v, vec3 l) {
  float w = u_nbrdf_proxy[1];
  return w * vl_smp_ggx_pdf(n, v, u_nbrdf_proxy[0], l) + (1.0 - w) * vl_smp_cosine_pdf(n, l);
}
""",
        share=1.0,
    )

    def data_values(self, p):
        """The material's packed network weights and its sampling proxy, ``{"nbrdf": 744
        float32, "nbrdf_proxy": (alpha, w)}`` (:func:`sampling_proxy`)."""
        proxy = np.asarray(sampling_proxy(p["material"]), dtype=np.float32)
        return {"nbrdf": _packed(p["material"]), "nbrdf_proxy": proxy}

    def sample(self, n, v, xi, p):
        """Directions of the material's proxy (:func:`sampling_proxy`): GGX ``D(h) cos`` half
        vectors reflected with probability ``w``, else cosine-weighted."""
        a, w = sampling_proxy(p["material"])
        xi = np.asarray(xi, dtype=np.float64)
        lobe = xi[..., 0] < w
        x0 = np.minimum(np.where(lobe, xi[..., 0] / w, (xi[..., 0] - w) / (1.0 - w)), 1 - 1e-12)
        xs = np.stack([x0, np.broadcast_to(xi[..., 1], x0.shape)], axis=-1)
        return np.where(lobe[..., None], smp_ggx(n, v, a, xs), smp_cosine(n, xs))

    def sample_pdf(self, n, v, l, p):
        """The density of :meth:`sample` (1/sr): ``w`` GGX's plus ``1 - w`` the cosine's."""
        a, w = sampling_proxy(p["material"])
        return w * smp_ggx_pdf(n, v, a, l) + (1.0 - w) * smp_cosine_pdf(n, l)

    def texture_values(self, p):
        """A MERL table material's atlas (``{"merl": 810 x 1800 x 3}``), else ``3 x 3``."""
        return {"merl": _table_texture(p["material"])}

    def diffuse_rgb(self, n, l, v, p):
        """``D`` per channel, ``scale tint pi f(l, v) max(n.l, 0)`` (:func:`measured_rgb`)."""
        return measured_rgb(p["material"], n, l, v, p["tint"], p["scale"])

    def diffuse(self, n, l, v, p):
        """``D``: the mean of :meth:`diffuse_rgb` over the three channels."""
        return np.mean(self.diffuse_rgb(n, l, v, p), axis=-1)
