"""Physically based reference renders with Mitsuba 3, in a child process, cached on disk.

The reference renders the same mesh (its vertex normals included), the same
camera (projection, vertical field of view, pixel grid) and the same lights
as vislight, with a physically based Mitsuba material (:data:`PRESETS`).

Unit conversion (vislight's shading equation against radiometry)
----------------------------------------------------------------
vislight's Lambert term is ``kd * Id * max(n.l, 0)``: no ``1/pi`` and no
distance fall-off. Mitsuba computes ``L = f * cos(theta_l) * E`` with
``f = kd / pi`` for its ``diffuse`` material. The reference therefore lights
every surface point with the *irradiance* ``E = pi * Id * a``, where ``Id``
is the light's colour times intensity and ``a`` vislight's own attenuation
(``1 / (c + l d + q d^2)``, 1 by default: no ``1/d^2``) times the spot
factor (``cos^exponent`` inside the hard cone). Then ``L = kd * Id * a * n.l``
exactly, and for any material ``L = Id * a * pi * f * cos(theta_l)``: in
vislight's units ``D`` and ``S`` are ``pi * BRDF * cos(theta_l)``. This is
done by a small integrator of our own (``vislight_direct``, registered with
``mi.register_integrator``) that computes the light direction and the
irradiance analytically and asks Mitsuba's BSDF for ``f * cos`` (the
material, geometry, camera and sampling are Mitsuba's). Output is linear
float RGB (no sRGB encoding). The ambient term is not part of the reference:
the study renders both sides with ambient 0.

Integrators
-----------
``direct``
    One bounce from the lights, no shadow rays by default (the like-for-like
    reference for local models, which have no shadows either; on coarse
    smooth-shaded meshes shadow rays would hit the flat facets).
``path``
    ``max_depth`` bounces with shadow rays and BSDF-sampled continuation:
    shadows and interreflection, what no local model captures.

Mitsuba variant
---------------
``scalar_rgb`` works as installed. ``llvm_ad_rgb`` needs LLVM 19 and
*aborts the process* with an older one, so :func:`probe_variant` tries it in
a child process. Mitsuba's own ``direct``/``path`` integrators (used when
every light is directional and shadows are on: a ``directional`` emitter
with ``irradiance = pi * Id`` has exactly vislight's units) run on the
probed variant; our integrator (any other light, or no shadows) is written
for ``scalar_rgb`` and always runs there. Every render runs in a child process anyway
(:func:`render_reference`), which is also what makes cancellation immediate.

Progressive convergence
-----------------------
The image is accumulated from independent renders of ``chunk_spp`` samples
per pixel (different seeds). At ``min_spp``, ``2 min_spp``, ... the relative
RMSE of the mean is estimated from the spread of the chunks
(``sqrt(mean(var_chunk / K)) / rms(mean)`` over fully covered pixels) and the
render stops once it is below ``target_error`` or ``max_spp`` is reached.

Cache
-----
Results are stored as ``.npz`` under :func:`cache_dir` (``$VISLIGHT_CACHE``,
else ``$XDG_CACHE_HOME/vislight/reference``, else
``~/.cache/vislight/reference``), keyed by a SHA-256 of everything that
affects the render: mesh arrays, camera, size, lights, material, preset,
integrator settings, sampling settings, the BRDF table's settings, the
Mitsuba version and :data:`CACHE_VERSION`.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import queue as queue_mod
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from .lights import Light

__all__ = [
    "CACHE_VERSION", "Preset", "PRESETS", "ReferenceSpec", "ReferenceResult", "ReferenceCancelled",
    "ReferenceError", "spec_from_scene", "camera_from_vtk", "render_reference", "cache_dir",
    "probe_variant", "brdf_directions", "list_presets",
]

#: Bump when the meaning of a cached result changes.
CACHE_VERSION = 1
#: Largest polar angle of the BRDF table's directions (Ngan et al. leave out grazing angles).
BRDF_MAX_THETA_DEG = 80.0


class ReferenceError(RuntimeError):
    """The reference render failed (Mitsuba missing, the child crashed...)."""


class ReferenceCancelled(Exception):
    """The reference render was cancelled."""


# ----------------------------------------------------------------------
# Material presets
@dataclass(frozen=True)
class Preset:
    """A named Mitsuba material.

    Attributes
    ----------
    name : str
        What ``--reference`` takes.
    plugin : str
        The Mitsuba BSDF plugin.
    description : str
        One line for ``vislight cost --list-references``.
    props : dict
        Plugin properties; the scene's diffuse colour ``kd`` is filled in as
        ``reflectance``/``diffuse_reflectance``/``base_color``.
    """

    name: str
    plugin: str
    description: str
    props: Mapping[str, Any] = field(default_factory=dict)

    def bsdf_dict(self, kd: Sequence[float]) -> dict[str, Any]:
        """The Mitsuba ``load_dict`` description with diffuse colour ``kd``."""
        rgb = {"type": "rgb", "value": [float(c) for c in kd]}
        d: dict[str, Any] = {"type": self.plugin}
        colour_key = {"diffuse": "reflectance", "roughplastic": "diffuse_reflectance",
                      "principled": "base_color"}.get(self.plugin)
        if colour_key:
            d[colour_key] = rgb
        d.update(dict(self.props))
        return d


def _presets() -> dict[str, Preset]:
    out = [Preset("diffuse", "diffuse", "Mitsuba 'diffuse': ideal Lambertian, reflectance = kd")]
    for dist, alphas in (("ggx", (0.05, 0.2, 0.5)), ("beckmann", (0.1, 0.3))):
        for a in alphas:
            out.append(Preset(f"roughplastic-{dist}-{a:g}", "roughplastic",
                              f"Mitsuba 'roughplastic': kd diffuse under a {dist.upper()} coat, alpha {a:g}, "
                              "ior 1.49", {"distribution": dist, "alpha": a}))
    out.append(Preset("roughconductor-ggx-0.2", "roughconductor",
                      "Mitsuba 'roughconductor': aluminium, GGX, alpha 0.2",
                      {"material": "Al", "distribution": "ggx", "alpha": 0.2}))
    out.append(Preset("roughconductor-beckmann-0.3", "roughconductor",
                      "Mitsuba 'roughconductor': gold, Beckmann, alpha 0.3",
                      {"material": "Au", "distribution": "beckmann", "alpha": 0.3}))
    out.append(Preset("principled", "principled",
                      "Mitsuba 'principled' (Disney): base colour kd, roughness 0.4, specular 0.5",
                      {"roughness": 0.4, "metallic": 0.0, "specular": 0.5}))
    out.append(Preset("principled-metal", "principled",
                      "Mitsuba 'principled': base colour kd, metallic 1, roughness 0.3",
                      {"roughness": 0.3, "metallic": 1.0}))
    return {p.name: p for p in out}


#: Every reference material, by name.
PRESETS: dict[str, Preset] = _presets()


def list_presets() -> list[Preset]:
    """The presets in listing order."""
    return list(PRESETS.values())


# ----------------------------------------------------------------------
# What is rendered
@dataclass
class ReferenceSpec:
    """Everything a reference render depends on.

    Attributes
    ----------
    points, normals : ndarray (N, 3) float32
        Vertex positions and the vertex normals vislight shades with.
    faces : ndarray (M, 3) int32
    size : (width, height)
    camera : dict
        ``position``, ``focal_point``, ``up``, ``view_angle`` (vertical,
        degrees), ``parallel`` (bool), ``parallel_scale`` (half the view
        height, orthographic).
    lights : list of dict
        Resolved :class:`~vislight.lights.Light` s as ``Light.to_dict()``.
    kd : (r, g, b)
        Diffuse colour given to the preset.
    preset : str
        A :data:`PRESETS` name.
    integrator : {"direct", "path"}
    max_depth : int
        Path length for ``path`` (``direct`` is 1).
    shadows : bool or None
        Shadow rays; None: off for ``direct``, on for ``path``.
    min_spp, max_spp, chunk_spp : int
        Progressive sampling: first error check, cap, samples per chunk.
    target_error : float
        Stop once the estimated relative RMSE is below this.
    seed : int
    brdf_samples : int
        Size of the BRDF table (pairs of directions) evaluated with Mitsuba's
        ``bsdf.eval`` for fitting (0: none).
    """

    points: np.ndarray
    normals: np.ndarray
    faces: np.ndarray
    size: tuple[int, int]
    camera: dict[str, Any]
    lights: list[dict[str, Any]]
    kd: tuple[float, float, float] = (0.8, 0.8, 0.8)
    preset: str = "diffuse"
    integrator: str = "direct"
    max_depth: int = 8
    shadows: bool | None = None
    min_spp: int = 8
    max_spp: int = 64
    chunk_spp: int = 4
    target_error: float = 0.002
    seed: int = 0
    brdf_samples: int = 4096

    def __post_init__(self) -> None:
        if self.preset not in PRESETS:
            raise ValueError(f"unknown reference preset {self.preset!r} (presets: {', '.join(PRESETS)})")
        if self.integrator not in ("direct", "path"):
            raise ValueError(f"unknown integrator {self.integrator!r} (expected direct or path)")
        self.points = np.ascontiguousarray(self.points, dtype=np.float32)
        self.normals = np.ascontiguousarray(self.normals, dtype=np.float32)
        self.faces = np.ascontiguousarray(self.faces, dtype=np.int32)
        self.size = (int(self.size[0]), int(self.size[1]))
        self.chunk_spp = max(1, int(self.chunk_spp))
        self.min_spp = max(2 * self.chunk_spp, int(self.min_spp))
        self.max_spp = max(self.min_spp, int(self.max_spp))

    @property
    def use_shadows(self) -> bool:
        return (self.integrator == "path") if self.shadows is None else bool(self.shadows)

    def settings(self) -> dict[str, Any]:
        """The JSON-able settings (no mesh arrays)."""
        d = {k: v for k, v in asdict(self).items() if k not in ("points", "normals", "faces")}
        d["size"] = list(self.size)
        d["kd"] = [float(c) for c in self.kd]
        d["shadows"] = self.use_shadows
        return d

    def key(self) -> str:
        """SHA-256 of everything that affects the result."""
        h = hashlib.sha256()
        h.update(f"vislight-reference-{CACHE_VERSION}-mitsuba-{_mitsuba_version()}".encode())
        for a in (self.points, self.normals, self.faces):
            h.update(str(a.shape).encode())
            h.update(a.tobytes())
        h.update(json.dumps(self.settings(), sort_keys=True, default=float).encode())
        return h.hexdigest()


def camera_from_vtk(camera) -> dict[str, Any]:
    """The reference's camera dict from a ``vtkCamera`` (what a view shows now)."""
    return {
        "position": [float(c) for c in camera.GetPosition()],
        "focal_point": [float(c) for c in camera.GetFocalPoint()],
        "up": [float(c) for c in camera.GetViewUp()],
        "view_angle": float(camera.GetViewAngle()),
        "parallel": bool(camera.GetParallelProjection()),
        "parallel_scale": float(camera.GetParallelScale()),
    }


def spec_from_scene(scene, size: tuple[int, int], preset: str = "diffuse", camera: Mapping[str, Any] | None = None,
                    **options: Any) -> ReferenceSpec:
    """The reference of a :class:`~vislight.scene.Scene` as vislight renders it.

    Parameters
    ----------
    scene : Scene
        Mesh, lights, material ``kd`` and camera preset are taken from it.
    size : (width, height)
    preset : str
    camera : dict, optional
        As :func:`camera_from_vtk`; default: the scene's view preset framed
        exactly as :meth:`vislight.view.SceneView.set_view` does.
    **options
        Other :class:`ReferenceSpec` fields (``integrator``, ``max_spp``...).
    """
    from .material import resolve_material
    from .meshes import get_mesh
    from .view import VIEW_ANGLE, camera_for

    mesh = get_mesh(scene.mesh)
    pts = np.asarray(mesh.poly.points, dtype=np.float64)
    faces = np.asarray(mesh.poly.regular_faces)
    normals = np.asarray(mesh.poly.point_data["Normals"], dtype=np.float64)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = (lo + hi) / 2
    radius = float(np.max(np.linalg.norm(pts - centre, axis=1))) or 1.0
    if camera is None:
        w, h = size
        cam = camera_for(scene.view, scene.projection, centre, radius, w / h)
        camera = {"position": list(cam["position"]), "focal_point": list(cam["focal_point"]),
                  "up": list(cam["view_up"]), "view_angle": VIEW_ANGLE, "parallel": cam["parallel"],
                  "parallel_scale": cam["parallel_scale"]}
    lights = [l.resolved(centre, radius).to_dict() for l in scene.lights]
    kd = tuple(float(c) for c in resolve_material(scene.material)["kd"])
    return ReferenceSpec(points=pts, normals=normals, faces=faces, size=tuple(size), camera=dict(camera),
                         lights=lights, kd=kd, preset=preset, **options)


@dataclass
class ReferenceResult:
    """A converged (or capped) reference render.

    Attributes
    ----------
    image : ndarray (H, W, 3) float32
        Linear radiance in vislight's units, row 0 at the top.
    coverage : ndarray (H, W) float32
        Fraction of each pixel covered by the object (Mitsuba's alpha).
    spp : int
        Samples per pixel accumulated.
    estimated_error : float
        Estimated relative RMSE of ``image`` (see the module docstring).
    history : list of dict
        ``{"spp", "estimated_error", "seconds"}`` at every doubling.
    seconds : float
        Render time in the child (excluding start-up), 0 when cached.
    variant : str
        The Mitsuba variant used; ``integrator`` the Mitsuba integrator.
    brdf : dict or None
        ``{"wi", "wo", "value"}``: view and light directions in the local
        shading frame (z = normal) and Mitsuba's ``bsdf.eval`` there
        (``f * cos(theta_l)``, RGB).
    cached : bool
        Whether it came from the cache.
    """

    image: np.ndarray
    coverage: np.ndarray
    spp: int
    estimated_error: float
    history: list[dict[str, float]]
    seconds: float
    variant: str
    integrator: str
    brdf: dict[str, np.ndarray] | None
    key: str
    cached: bool = False


# ----------------------------------------------------------------------
# Cache and variant
def cache_dir() -> Path:
    """Where reference renders are cached (outside the repository)."""
    env = os.environ.get("VISLIGHT_CACHE")
    if env:
        return Path(env) / "reference"
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "vislight" / "reference"


def _mitsuba_version() -> str:
    try:
        from importlib.metadata import version

        return version("mitsuba")
    except Exception:  # noqa: BLE001 - not installed
        return "none"


_PROBE_CODE = """
import mitsuba as mi
mi.set_variant('llvm_ad_rgb')
s = mi.load_dict({'type': 'scene', 'integrator': {'type': 'direct'},
    'sensor': {'type': 'perspective', 'film': {'type': 'hdrfilm', 'width': 8, 'height': 8}},
    'shape': {'type': 'sphere', 'center': [0, 0, -4]},
    'light': {'type': 'directional', 'direction': [0, 0, -1]}})
img = mi.render(s, spp=2)
import numpy as np
assert np.isfinite(np.array(img)).all()
print('ok')
"""
_VARIANT: str | None = None


def probe_variant(timeout: float = 120.0) -> str:
    """``llvm_ad_rgb`` if a tiny render with it succeeds in a child process, else ``scalar_rgb``.

    ``$VISLIGHT_MITSUBA_VARIANT`` overrides. The answer is remembered for the
    process and in the cache folder (per Mitsuba version and LLVM path).
    """
    global _VARIANT
    env = os.environ.get("VISLIGHT_MITSUBA_VARIANT")
    if env:
        return env
    if _VARIANT is not None:
        return _VARIANT
    tag = hashlib.sha256(f"{_mitsuba_version()} {os.environ.get('DRJIT_LIBLLVM_PATH', '')}".encode()).hexdigest()[:16]
    memo = cache_dir() / f"variant-{tag}.txt"
    try:
        _VARIANT = memo.read_text().strip() or None
    except OSError:
        _VARIANT = None
    if _VARIANT is None:
        try:
            r = subprocess.run([sys.executable, "-c", _PROBE_CODE], capture_output=True, text=True, timeout=timeout)
            ok = r.returncode == 0 and "ok" in r.stdout
        except (OSError, subprocess.TimeoutExpired):
            ok = False
        _VARIANT = "llvm_ad_rgb" if ok else "scalar_rgb"
        try:
            memo.parent.mkdir(parents=True, exist_ok=True)
            memo.write_text(_VARIANT)
        except OSError:
            pass
    return _VARIANT


# ----------------------------------------------------------------------
# BRDF table directions
def brdf_directions(count: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """``count`` pairs (view, light) uniform in solid angle over the hemisphere up to 80 degrees.

    Returns two ``(count, 3)`` float64 arrays of unit vectors in the local
    frame (z = normal). Uniform in solid angle, so a mean over the table is
    an estimate of the integral over both hemispheres (the BRDF-space error
    of :func:`vislight.fit.brdf_l2`).
    """
    rng = np.random.default_rng(seed)
    cmin = math.cos(math.radians(BRDF_MAX_THETA_DEG))

    def draw():
        z = rng.uniform(cmin, 1.0, count)
        phi = rng.uniform(0.0, 2 * math.pi, count)
        s = np.sqrt(1.0 - z * z)
        return np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=-1)

    return draw(), draw()


# ----------------------------------------------------------------------
# The child process
def _as_light(d: Mapping[str, Any]) -> Light:
    return Light(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items()})


def _light_irradiance(mi, lt: Light, p) -> tuple[Any, Any, float]:
    """(unit direction towards the light, pi * Id * attenuation * spot, distance) at point ``p``."""
    idiff = lt.diffuse_rgb * math.pi
    if lt.kind == "directional":
        d = lt.unit_direction()
        return mi.Vector3f(*d), mi.Color3f(*idiff), math.inf
    to_l = np.asarray(lt.position) - np.array([p[0], p[1], p[2]], dtype=float)
    dist = float(np.linalg.norm(to_l))
    if dist <= 1e-12:
        return None, None, 0.0
    d = to_l / dist
    att = 1.0
    if lt.attenuated:
        c, lin, q = lt.attenuation
        att = 1.0 / max(c + lin * dist + q * dist * dist, 1e-12)
    if lt.kind == "spot":
        cs = float(np.dot(d, lt.unit_direction()))
        att *= (max(cs, 0.0) ** lt.exponent if lt.exponent > 0 else 1.0) if cs >= lt.cos_cutoff else 0.0
    return mi.Vector3f(*d), mi.Color3f(*(idiff * att)), dist


def _make_integrator(mi, light_dicts: list[dict[str, Any]], max_depth: int, shadows: bool):
    lights = [_as_light(d) for d in light_dicts]

    class VislightIntegrator(mi.SamplingIntegrator):
        """Lights as vislight defines them (irradiance pi * Id * a), Mitsuba's BSDFs and geometry."""

        def __init__(self, props):
            super().__init__(props)

        def sample(self, scene, sampler, ray, medium=None, active=True):
            result = mi.Color3f(0.0)
            throughput = mi.Color3f(1.0)
            ctx = mi.BSDFContext()
            hit = False
            r = mi.Ray3f(ray)
            for depth in range(max_depth):
                si = scene.ray_intersect(r)
                if not si.is_valid():
                    break
                hit = hit or depth == 0
                bsdf = si.bsdf(r)
                for light in lights:
                    wl, e, dist = _light_irradiance(mi, light, si.p)
                    if wl is None or max(e[0], e[1], e[2]) <= 0.0:
                        continue
                    if shadows:
                        sray = si.spawn_ray(wl)
                        if math.isfinite(dist):
                            sray.maxt = dist * (1.0 - 1e-4)
                        if scene.ray_test(sray):
                            continue
                    f = bsdf.eval(ctx, si, si.to_local(wl))
                    result += throughput * f * e
                if depth + 1 >= max_depth:
                    break
                bs, weight = bsdf.sample(ctx, si, sampler.next_1d(), sampler.next_2d())
                throughput = throughput * weight
                if max(throughput[0], throughput[1], throughput[2]) <= 0.0:
                    break
                r = si.spawn_ray(si.to_world(bs.wo))
            return (result, hit, [])

    return VislightIntegrator


def _look_at(mi, cam: Mapping[str, Any], aspect: float):
    t = mi.ScalarTransform4f().look_at(origin=cam["position"], target=cam["focal_point"], up=cam["up"])
    if cam.get("parallel"):
        s = float(cam["parallel_scale"]) * aspect
        t = t @ mi.ScalarTransform4f().scale([s, s, 1.0])
    return t


def _write_ply(path: Path, pts: np.ndarray, nrm: np.ndarray, faces: np.ndarray) -> None:
    v = np.empty(len(pts), dtype=[(c, "<f4") for c in ("x", "y", "z", "nx", "ny", "nz")])
    for i, c in enumerate("xyz"):
        v[c] = pts[:, i]
        v["n" + c] = nrm[:, i]
    f = np.empty(len(faces), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    f["n"] = 3
    f["i"] = faces
    hdr = ("ply\nformat binary_little_endian 1.0\n"
           f"element vertex {len(pts)}\n" + "".join(f"property float {c}\n" for c in ("x", "y", "z", "nx", "ny", "nz"))
           + f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n")
    with open(path, "wb") as fh:
        fh.write(hdr.encode())
        fh.write(v.tobytes())
        fh.write(f.tobytes())


def _builtin_possible(spec_settings: Mapping[str, Any]) -> bool:
    return spec_settings["shadows"] and all(l["kind"] == "directional" for l in spec_settings["lights"])


class _LineQueue:
    """The child's side of the channel: one JSON message per line on stdout."""

    def __init__(self, stream) -> None:
        self.stream = stream

    def put(self, msg) -> None:
        self.stream.write(json.dumps(list(msg)) + "\n")
        self.stream.flush()


def _child(settings: dict[str, Any], mesh_path: str, out_path: str, variant: str, q) -> None:
    """Render in the child process; report ("progress", ...), ("done", path) or ("error", text) on ``q``."""
    try:
        import mitsuba as mi

        builtin = _builtin_possible(settings)
        variant_used = variant if builtin else "scalar_rgb"
        mi.set_variant(variant_used)
        mesh = np.load(mesh_path)
        w, h = settings["size"]
        tmp = Path(out_path).with_suffix(".ply")
        _write_ply(tmp, mesh["points"], mesh["normals"], mesh["faces"])
        preset = PRESETS[settings["preset"]]
        cam = settings["camera"]
        film = {"type": "hdrfilm", "width": w, "height": h, "rfilter": {"type": "box"}, "pixel_format": "rgba"}
        if cam.get("parallel"):
            sensor = {"type": "orthographic", "to_world": _look_at(mi, cam, w / h), "film": film}
        else:
            sensor = {"type": "perspective", "fov": float(cam["view_angle"]), "fov_axis": "y",
                      "to_world": _look_at(mi, cam, w / h), "film": film}
        sensor["sampler"] = {"type": "multijitter", "sample_count": settings["chunk_spp"]}
        depth = 1 if settings["integrator"] == "direct" else int(settings["max_depth"])
        scene_d: dict[str, Any] = {"type": "scene", "sensor": sensor,
                                   "object": {"type": "ply", "filename": str(tmp), "face_normals": False,
                                              "bsdf": preset.bsdf_dict(settings["kd"])}}
        if builtin:
            integrator = ({"type": "direct", "emitter_samples": 1, "bsdf_samples": 0}
                          if settings["integrator"] == "direct" else {"type": "path", "max_depth": depth + 1})
            for i, l in enumerate(settings["lights"]):
                lt = _as_light(l)
                scene_d[f"light{i}"] = {"type": "directional", "direction": list(-lt.unit_direction()),
                                        "irradiance": {"type": "rgb", "value": list(lt.diffuse_rgb * math.pi)}}
            integrator_name = integrator["type"]
        else:
            cls = _make_integrator(mi, settings["lights"], depth, settings["shadows"])
            mi.register_integrator("vislight_direct", lambda props: cls(props))
            integrator = {"type": "vislight_direct"}
            integrator_name = f"vislight_direct (depth {depth}, shadows {'on' if settings['shadows'] else 'off'})"
        scene_d["integrator"] = integrator
        scene = mi.load_dict(scene_d)
        tmp.unlink(missing_ok=True)

        t0 = time.perf_counter()
        s1 = np.zeros((h, w, 3))
        s2 = np.zeros((h, w, 3))
        alpha = np.zeros((h, w))
        k = 0
        chunk = settings["chunk_spp"]
        checkpoint = settings["min_spp"]
        history = []
        err = float("nan")
        while True:
            img = np.array(mi.render(scene, seed=settings["seed"] * 100003 + k, spp=chunk), dtype=np.float64)
            k += 1
            s1 += img[..., :3]
            s2 += img[..., :3] ** 2
            alpha += img[..., 3]
            spp = k * chunk
            if spp >= checkpoint or spp >= settings["max_spp"]:
                mean = s1 / k
                var_mean = np.maximum(s2 / k - mean**2, 0.0) * k / (k - 1) / k if k > 1 else np.zeros_like(mean)
                inside = (alpha / k) > 0.999
                if inside.any():
                    rms = math.sqrt(float(np.mean(mean[inside] ** 2)))
                    err = math.sqrt(float(np.mean(var_mean[inside]))) / rms if rms > 0 else 0.0
                else:
                    err = 0.0
                history.append({"spp": spp, "estimated_error": err, "seconds": time.perf_counter() - t0})
                checkpoint *= 2
                if err <= settings["target_error"] or spp >= settings["max_spp"]:
                    q.put(("progress", spp, spp, err))
                    break
            q.put(("progress", spp, settings["max_spp"], err))
        seconds = time.perf_counter() - t0

        n = int(settings["brdf_samples"])
        brdf = {}
        if n > 0:
            wi, wo = brdf_directions(n, settings["seed"])
            b = mi.load_dict(preset.bsdf_dict(settings["kd"]))
            ctx = mi.BSDFContext()
            si = mi.SurfaceInteraction3f()
            si.sh_frame = mi.Frame3f(mi.Vector3f(0.0, 0.0, 1.0))
            si.n = mi.Normal3f(0.0, 0.0, 1.0)
            vals = np.empty((n, 3))
            for i in range(n):
                si.wi = mi.Vector3f(*wi[i])
                v = b.eval(ctx, si, mi.Vector3f(*wo[i]))
                vals[i] = (v[0], v[1], v[2])
            brdf = {"brdf_wi": wi, "brdf_wo": wo, "brdf_value": vals}
        np.savez(out_path, image=(s1 / k).astype(np.float32), coverage=(alpha / k).astype(np.float32),
                 spp=k * chunk, estimated_error=err, seconds=seconds,
                 history=json.dumps(history), variant=variant_used, integrator=integrator_name, **brdf)
        q.put(("done", out_path))
    except BaseException:  # noqa: BLE001 - everything goes back to the parent
        q.put(("error", traceback.format_exc()))


def _load_result(path: Path, key: str, cached: bool) -> ReferenceResult:
    with np.load(path, allow_pickle=False) as z:
        brdf = ({"wi": z["brdf_wi"], "wo": z["brdf_wo"], "value": z["brdf_value"]}
                if "brdf_value" in z.files else None)
        return ReferenceResult(image=z["image"], coverage=z["coverage"], spp=int(z["spp"]),
                               estimated_error=float(z["estimated_error"]), history=json.loads(str(z["history"])),
                               seconds=0.0 if cached else float(z["seconds"]), variant=str(z["variant"]),
                               integrator=str(z["integrator"]), brdf=brdf, key=key, cached=cached)


def _is_cancelled(cancel) -> bool:
    if cancel is None:
        return False
    if hasattr(cancel, "is_set"):
        return bool(cancel.is_set())
    return bool(cancel())


def render_reference(spec: ReferenceSpec, progress: Callable[[float, str], None] | None = None,
                     cancel: Any = None, use_cache: bool = True, cache: Path | None = None,
                     timeout: float | None = None) -> ReferenceResult:
    """Render ``spec`` with Mitsuba in a child process (or take it from the cache).

    Parameters
    ----------
    spec : ReferenceSpec
    progress : callable(fraction, message), optional
        Called from the calling thread as chunks finish (``fraction`` of
        ``max_spp``; 1.0 when done). Safe to forward to a Qt signal.
    cancel : threading.Event or callable returning bool, optional
        Polled every 50 ms; when set the child is terminated and
        :class:`ReferenceCancelled` is raised. Nothing is cached then.
    use_cache : bool
        Read and write the cache.
    cache : Path, optional
        Cache folder (default :func:`cache_dir`).
    timeout : float, optional
        Seconds before the child is terminated and :class:`ReferenceError` raised.

    Returns
    -------
    ReferenceResult
    """
    key = spec.key()
    folder = Path(cache) if cache is not None else cache_dir()
    path = folder / f"{key}.npz"
    if use_cache and path.is_file():
        try:
            res = _load_result(path, key, cached=True)
            if progress:
                progress(1.0, f"reference from cache: {res.spp} spp, estimated error {res.estimated_error:.2%}")
            return res
        except Exception:  # noqa: BLE001 - a damaged entry is re-rendered
            path.unlink(missing_ok=True)
    try:
        import mitsuba  # noqa: F401 - fail here, clearly, not in the child
    except ImportError:
        raise ReferenceError("the reference needs Mitsuba 3: pip install 'vislight[reference]'") from None
    settings = spec.settings()
    variant = probe_variant() if _builtin_possible(settings) else "scalar_rgb"
    with tempfile.TemporaryDirectory(prefix="vislight-ref-") as td:
        mesh_path = Path(td) / "mesh.npz"
        np.savez(mesh_path, points=spec.points, normals=spec.normals, faces=spec.faces)
        settings_path = Path(td) / "settings.json"
        settings_path.write_text(json.dumps(settings, default=float))
        out = Path(td) / "result.npz"
        t0 = time.monotonic()
        proc = subprocess.Popen([sys.executable, "-m", "vislight.reference", str(settings_path), str(mesh_path),
                                 str(out), variant], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        q: queue_mod.Queue = queue_mod.Queue()

        def pump(stream, tag):
            for line in stream:
                q.put((tag, line))
            q.put((tag, None))

        threads = [threading.Thread(target=pump, args=(proc.stdout, "out"), daemon=True),
                   threading.Thread(target=pump, args=(proc.stderr, "err"), daemon=True)]
        for t in threads:
            t.start()
        if progress:
            progress(0.0, f"reference: {spec.preset}, {spec.integrator}, {spec.size[0]}x{spec.size[1]}")
        done = None
        stderr: list[str] = []
        closed = 0
        try:
            while done is None:
                if _is_cancelled(cancel):
                    raise ReferenceCancelled("reference render cancelled")
                if timeout is not None and time.monotonic() - t0 > timeout:
                    raise ReferenceError(f"reference render took longer than {timeout:g} s")
                try:
                    tag, line = q.get(timeout=0.05)
                except queue_mod.Empty:
                    continue
                if line is None:
                    closed += 1
                    if closed == 2:
                        proc.wait()
                        tail = "".join(stderr[-20:]).strip()
                        raise ReferenceError(f"the reference process died (exit status {proc.returncode})"
                                             + (f":\n{tail}" if tail else ""))
                    continue
                if tag == "err":
                    stderr.append(line)
                    continue
                try:
                    msg = json.loads(line)
                except ValueError:
                    continue
                if msg[0] == "progress":
                    _, spp, total, err = msg
                    if progress:
                        e = "" if not (err is not None and math.isfinite(err)) else f", estimated error {err:.2%}"
                        progress(min(spp / total, 1.0), f"reference: {spp} spp{e}")
                elif msg[0] == "done":
                    done = Path(msg[1])
                else:
                    raise ReferenceError("the reference render failed:\n" + msg[1])
        finally:
            if proc.poll() is None and done is None:
                proc.terminate()
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        res = _load_result(done, key, cached=False)
        if use_cache:
            try:
                folder.mkdir(parents=True, exist_ok=True)
                tmp = folder / f".{key}.{os.getpid()}.tmp.npz"
                tmp.write_bytes(done.read_bytes())
                tmp.replace(path)
            except OSError:
                pass
        if progress:
            progress(1.0, f"reference done: {res.spp} spp, estimated error {res.estimated_error:.2%}, "
                          f"{res.seconds:.1f} s")
        return res


def _child_main(argv: Sequence[str]) -> int:
    settings_path, mesh_path, out_path, variant = argv
    settings = json.loads(Path(settings_path).read_text())
    _child(settings, mesh_path, out_path, variant, _LineQueue(sys.stdout))
    return 0


if __name__ == "__main__":
    sys.exit(_child_main(sys.argv[1:]))
