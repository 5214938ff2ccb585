"""What a reference render is: mesh, camera, lights, material and sampling (its cache key), and its
result."""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from importlib.metadata import version
from typing import Any

import numpy as np

from vislight.models.measured_data import material_digest
from vislight.reference.presets import PRESETS, is_measured, measured_reference
from vislight.render.camera import VIEW_ANGLE, camera_for
from vislight.render.environment_map import environment_map
from vislight.render.meshes import get_mesh
from vislight.scene.material import resolve_material

CACHE_VERSION = 2  # 2: results keep their per-pixel variance and chunks
#: How the child estimates an environment's light (in the key of every spec with one).
ENV_ESTIMATOR = "envmap emitter + bsdf samples, balance heuristic"
#: Largest polar angle of the BRDF table's directions (Ngan et al. leave out grazing angles).
BRDF_MAX_THETA_DEG = 80.0


class ReferenceError(RuntimeError):
    """The reference render failed (Mitsuba missing, the child crashed...)."""


class ReferenceCancelled(Exception):
    """The reference render was cancelled."""


# ----------------------------------------------------------------------
# What is rendered
def mitsuba_version() -> str:
    try:
        return version("mitsuba")
    except Exception:  # noqa: BLE001 - not installed
        return "none"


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
        Resolved :class:`~vislight.scene.lights.Light` s as ``Light.to_dict()``.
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
    first_chunk : int
        The first chunk's index (its seed): a refinement batch continuing a render of this many
        chunks (:func:`vislight.reference.refine.refine_reference`); 0, a render of its own, is
        not part of the settings (the keys of renders before refinement).
    brdf_samples : int
        Size of the BRDF table (pairs of directions) evaluated with Mitsuba's
        ``bsdf.eval`` for fitting (0: none).
    environment : dict or None
        The scene's environment as Mitsuba's ``envmap`` emitter gets it: ``intensity``
        (its ``scale``), ``rotate`` (degrees about +y, its ``to_world``), ``label`` and
        ``digest`` (SHA-256 of ``env_radiance``); None: no environment (and the settings, so
        the cache key, are those of a spec without the field).
    env_radiance : ndarray (H, W, 3) float32 or None
        The lat-long radiance before ``intensity`` (row 0 straight up).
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
    first_chunk: int = 0
    brdf_samples: int = 4096
    environment: dict[str, Any] | None = None
    env_radiance: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.preset not in PRESETS:
            if not is_measured(self.preset):
                raise ValueError(
                    f"unknown reference preset {self.preset!r} (presets: {', '.join(PRESETS)})"
                )
            measured_reference(self.preset)  # a measured material: merl:NAME ...
        if self.integrator not in ("direct", "path"):
            raise ValueError(f"unknown integrator {self.integrator!r} (expected direct or path)")
        self.points = np.ascontiguousarray(self.points, dtype=np.float32)
        self.normals = np.ascontiguousarray(self.normals, dtype=np.float32)
        self.faces = np.ascontiguousarray(self.faces, dtype=np.int32)
        self.size = (int(self.size[0]), int(self.size[1]))
        # at least two chunks, in max_spp (a small max_spp is rendered as asked)
        self.chunk_spp = max(1, min(int(self.chunk_spp), int(self.max_spp) // 2))
        self.min_spp = max(2 * self.chunk_spp, int(self.min_spp))
        self.max_spp = max(self.min_spp, int(self.max_spp))

    @property
    def use_shadows(self) -> bool:
        return (self.integrator == "path") if self.shadows is None else bool(self.shadows)

    def settings(self) -> dict[str, Any]:
        """The JSON-able settings (no mesh arrays)."""
        skip = ("points", "normals", "faces", "env_radiance")
        d = {k: v for k, v in asdict(self).items() if k not in skip}
        if d["environment"] is None:  # the settings (and keys) of specs before environments
            del d["environment"]
        if not d["first_chunk"]:  # the settings (and keys) of renders before refinement
            del d["first_chunk"]
        d["size"] = list(self.size)
        d["kd"] = [float(c) for c in self.kd]
        d["shadows"] = self.use_shadows
        if is_measured(self.preset):  # the network's weights (presets keep their keys)
            d["measured"] = material_digest(measured_reference(self.preset))
        return d

    def key(self) -> str:
        """SHA-256 of everything that affects the result."""
        h = hashlib.sha256()
        h.update(f"vislight-reference-{CACHE_VERSION}-mitsuba-{mitsuba_version()}".encode())
        arrays = [self.points, self.normals, self.faces]
        if self.env_radiance is not None:
            arrays.append(np.ascontiguousarray(self.env_radiance, dtype=np.float32))
        for a in arrays:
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


def spec_from_scene(
    scene,
    size: tuple[int, int],
    preset: str = "diffuse",
    camera: Mapping[str, Any] | None = None,
    **options: Any,
) -> ReferenceSpec:
    """The reference of a :class:`~vislight.scene.document.Scene` as vislight renders it.

    Parameters
    ----------
    scene : Scene
        The compared object (its mesh, untransformed, and its material ``kd``),
        the lights, the environment and the camera preset (front where the camera is
        explicit) are taken from it.
    size : (width, height)
    preset : str
    camera : dict, optional
        As :func:`camera_from_vtk`; default: the scene's view preset framed
        exactly as :meth:`vislight.render.sceneview.SceneView.set_view` does.
    **options
        Other :class:`ReferenceSpec` fields (``integrator``, ``max_spp``...).
    """
    obj = scene.subject
    mesh = get_mesh(obj.mesh, crease_angle=obj.crease_angle)  # the normals the views have
    pts = np.asarray(mesh.poly.points, dtype=np.float64)
    faces = np.asarray(mesh.poly.regular_faces)
    normals = np.asarray(mesh.poly.point_data["Normals"], dtype=np.float64)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = (lo + hi) / 2
    radius = float(np.max(np.linalg.norm(pts - centre, axis=1))) or 1.0
    if camera is None:
        w, h = size
        view = scene.camera if "view" in scene.camera else {"view": "front"}
        projection = view.get("projection", "perspective")
        cam = camera_for(view["view"], projection, centre, radius, w / h)
        camera = {
            "position": list(cam["position"]),
            "focal_point": list(cam["focal_point"]),
            "up": list(cam["view_up"]),
            "view_angle": VIEW_ANGLE,
            "parallel": cam["parallel"],
            "parallel_scale": cam["parallel_scale"],
        }
    lights = [l.resolved(centre, radius, i).to_dict() for i, l in enumerate(scene.lights)]
    env = getattr(scene, "environment", None)
    if env is not None and "environment" not in options:
        m = environment_map(env)
        options["environment"] = {
            "intensity": env.intensity,
            "rotate": env.rotate,
            "label": env.label(),
            "digest": m.digest(),
            "estimator": ENV_ESTIMATOR,
        }
        options["env_radiance"] = m.radiance
    kd = tuple(float(c) for c in resolve_material(obj.material)["kd"])
    return ReferenceSpec(
        points=pts,
        normals=normals,
        faces=faces,
        size=tuple(size),
        camera=dict(camera),
        lights=lights,
        kd=kd,
        preset=preset,
        **options,
    )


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
    variance : ndarray (H, W, 3) float32 or None
        Each pixel's estimated variance of ``image`` (its chunks' sample variance over their
        number); None: exact (no noise).
    chunks : int
        How many chunks of samples ``image`` is the mean of (0: exact).
    ended_by : str
        What ended its sampling: ``"target"`` (``target_error`` reached), ``"spp"``
        (``max_spp``), ``"noise"`` (below a quarter of the smallest model error), ``"budget"``
        (the time budget) or ``"exact"`` (no sampling).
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
    variance: np.ndarray | None = None
    chunks: int = 0
    ended_by: str = "spp"


# ----------------------------------------------------------------------
# BRDF table directions
def brdf_directions(count: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """``count`` pairs (view, light) uniform in solid angle over the hemisphere up to 80 degrees.

    Returns two ``(count, 3)`` float64 arrays of unit vectors in the local
    frame (z = normal). Uniform in solid angle, so a mean over the table is
    an estimate of the integral over both hemispheres (the BRDF-space error
    of :func:`vislight.analysis.fit.brdf_l2`).
    """
    rng = np.random.default_rng(seed)
    cmin = math.cos(math.radians(BRDF_MAX_THETA_DEG))

    def draw():
        z = rng.uniform(cmin, 1.0, count)
        phi = rng.uniform(0.0, 2 * math.pi, count)
        s = np.sqrt(1.0 - z * z)
        return np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=-1)

    return draw(), draw()
