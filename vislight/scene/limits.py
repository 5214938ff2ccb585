"""The limits of what vislight renders, and the one check of every number bound for the GPU.

The shaders compute in float32 (largest value about 3.4e38, 24-bit mantissa);
the scene document holds float64. A value that is finite in float64 can
overflow on the GPU (``kd = 1e39``), or overflow only after a multiplication
(light colour x intensity), and a position far from the origin loses its
precision (float64 on the CPU cannot place a unit sphere at 1e30). So every
number of a document that reaches the GPU is checked here, once, against
float32-safe ranges: :func:`scene_value_problems` lists every problem with the
key path of the scene file (``lights.0.intensity``), and :func:`check_scene_values`
raises them. Reading a scene file (with its lines), the command line (with its
option names) and :class:`vislight.render.sceneview.SceneView` (every document
shown, the app's included) all use it.

The limits (also in ``docs/reliability.md``):

=====================  ==========================================================
:data:`MAX_RADIANCE`   every colour and intensity (``ka``, ``kd``, ``ks``, ambient,
                       background, light colour x intensity, the environment's
                       intensity and constant x intensity; an image's peak x
                       intensity where it is loaded), and each non-zero
                       attenuation term (and at least its inverse): products of
                       a few of them stay far below float32's maximum
:data:`MAX_COORDINATE` every position (object translation, light position,
                       camera), and the extent of every object in world units
:data:`SCALE_RANGE`    every object's scale factor
:data:`MAX_VIEW_ANGLE` the perspective camera's field of view, degrees (VTK's own
                       upper bound; it silently clamps what is larger)
:data:`MAX_LIGHTS`     lights in a scene (each is its own uniforms and GLSL code)
:data:`MAX_OBJECTS`    objects in a scene (each is its own actor and program)
:data:`MAX_IMAGE_SIDE` width and height of a rendered image, pixels
=====================  ==========================================================

Model parameters are bounded by their own schema; the check only refuses
values beyond :data:`FLOAT32_SAFE` (a plugin's schema might allow them).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = [
    "MAX_RADIANCE",
    "MAX_COORDINATE",
    "SCALE_RANGE",
    "MAX_VIEW_ANGLE",
    "FLOAT32_SAFE",
    "MAX_LIGHTS",
    "MAX_OBJECTS",
    "MAX_IMAGE_SIDE",
    "MAX_TOML_DEPTH",
    "MAX_SCENE_FILE_BYTES",
    "ValueProblem",
    "SceneValueError",
    "scene_value_problems",
    "check_scene_values",
    "extent_problem",
    "radiance_problem",
]

MAX_RADIANCE = 1e9
MAX_COORDINATE = 1e7
SCALE_RANGE = (1e-6, 1e6)
MAX_VIEW_ANGLE = 179.0
#: Any other number uploaded as a float uniform (model parameters, the spot exponent).
FLOAT32_SAFE = 1e30
MAX_LIGHTS = 100
MAX_OBJECTS = 64
MAX_IMAGE_SIDE = 8192
#: Nesting of arrays and tables in a scene file (vislight's own files use 4).
MAX_TOML_DEPTH = 32
#: Size of a scene or session file.
MAX_SCENE_FILE_BYTES = 16 * 1024 * 1024

_WHY_RADIANCE = f"the float32-safe maximum is {MAX_RADIANCE:g}"
_WHY_FAR = f"vislight renders within {MAX_COORDINATE:g} of the origin, where float32 is precise"


@dataclass(frozen=True)
class ValueProblem:
    """One refused number: where it is (a scene file's key path) and why.

    Parameters
    ----------
    path : str
        The scene file's key path (``lights.1.color``).
    message : str
        Why it is refused.
    """

    path: str
    message: str

    def __str__(self) -> str:
        return f"{self.path}: {self.message}"


class SceneValueError(ValueError):
    """A document holds numbers the GPU cannot render; ``problems`` lists every one.

    Parameters
    ----------
    problems : sequence of ValueProblem
        Every refused number.

    Attributes
    ----------
    problems : list of ValueProblem
        As given; the message joins them with ``; ``.
    """

    def __init__(self, problems: Sequence[ValueProblem]) -> None:
        self.problems = list(problems)
        super().__init__("; ".join(map(str, self.problems)))


def _num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _fmt(v: Any) -> str:
    if isinstance(v, (tuple, list)):
        return "[" + ", ".join(_fmt(c) for c in v) + "]"
    return f"{v:g}" if _num(v) else repr(v)


def _components(v: Any) -> list[float]:
    if _num(v):
        return [float(v)]
    if isinstance(v, (tuple, list)):
        return [float(c) for c in v if _num(c)]
    return []


class _Checker:
    def __init__(self) -> None:
        self.problems: list[ValueProblem] = []

    def add(self, path: str, message: str) -> None:
        self.problems.append(ValueProblem(path, message))

    def finite(self, path: str, value: Any) -> bool:
        comps = _components(value)
        if not all(math.isfinite(c) for c in comps):
            self.add(path, f"{_fmt(value)} is not finite")
            return False
        return True

    def radiance(self, path: str, value: Any, what: str = "") -> None:
        if not self.finite(path, value):
            return
        worst = max((abs(c) for c in _components(value)), default=0.0)
        if worst > MAX_RADIANCE:
            shown = f"{what} = {worst:g}" if what else _fmt(value)
            self.add(path, f"{shown} is too large ({_WHY_RADIANCE})")

    def position(self, path: str, value: Any) -> None:
        if value is None or not self.finite(path, value):
            return
        worst = max((abs(c) for c in _components(value)), default=0.0)
        if worst > MAX_COORDINATE:
            self.add(path, f"{_fmt(value)} is too far from the origin ({_WHY_FAR})")

    def float32(self, path: str, value: Any) -> None:
        if not self.finite(path, value):
            return
        if any(abs(c) > FLOAT32_SAFE for c in _components(value)):
            self.add(path, f"{_fmt(value)} is beyond the float32-safe range +-{FLOAT32_SAFE:g}")


def _param_paths(scene) -> Iterable[tuple[str, Any, dict]]:
    """(key path of the params table, model, params) of every model slot of the document."""
    subject = scene.subject_index() if scene.views is not None else None
    for i, obj in enumerate(scene.objects):
        base = "views.left.params" if i == subject else f"objects.{i}.params"
        yield base, obj.model, obj.params
    if scene.views is not None:
        yield "views.right.params", scene.views.right.model, scene.views.right.params


def scene_value_problems(scene) -> list[ValueProblem]:
    """Every number of ``scene`` that the GPU cannot render, with its scene-file key path.

    Key paths are those of a scene file (``scene.ambient``,
    ``objects.0.material.kd``, ``objects.0.transform.scale``, ``lights.1.color``,
    ``views.right.params.sigma``, ``camera.view_up``); the command line maps them
    to its options. Values are not coerced: what is not a number is left to the
    document's own validation.

    Returns
    -------
    list of ValueProblem
        Empty for a document the GPU can render.
    """
    c = _Checker()
    if len(scene.objects) > MAX_OBJECTS:
        c.add("objects", f"{len(scene.objects)} objects; vislight renders at most {MAX_OBJECTS}")
    if len(scene.lights) > MAX_LIGHTS:
        c.add("lights", f"{len(scene.lights)} lights; vislight renders at most {MAX_LIGHTS}")
    c.radiance("scene.ambient", scene.ambient)
    c.radiance("scene.background", scene.background)
    for i, obj in enumerate(scene.objects):
        for key, value in obj.material.items():
            c.radiance(f"objects.{i}.material.{key}", value)
        t = f"objects.{i}.transform"
        c.position(f"{t}.translate", obj.translate)
        c.finite(f"{t}.rotate", obj.rotate)
        if c.finite(f"{t}.scale", obj.scale):
            lo, hi = SCALE_RANGE
            bad = [s for s in _components(obj.scale) if not lo <= abs(s) <= hi]
            if bad:
                c.add(
                    f"{t}.scale",
                    f"{_fmt(bad[0])} is outside {lo:g}..{hi:g} (float32 on the GPU cannot "
                    "render an object scaled further)",
                )
    for base, _model, params in _param_paths(scene):
        for key, value in params.items():
            if _num(value) or isinstance(value, (tuple, list)):
                c.float32(f"{base}.{key}", value)
    for i, light in enumerate(scene.lights):
        p = f"lights.{i}"
        c.radiance(f"{p}.intensity", light.intensity)
        c.radiance(f"{p}.color", light.color)
        if light.specular_color is not None:
            c.radiance(f"{p}.specular_color", light.specular_color)
        for key in ("color", "specular_color"):  # each part is fine: their product?
            rgb = getattr(light, key)
            parts = [light.intensity, *(rgb or ())]
            if rgb is None or not all(math.isfinite(v) and abs(v) <= MAX_RADIANCE for v in parts):
                continue
            peak = max(abs(v) for v in rgb) * abs(light.intensity)
            if peak > MAX_RADIANCE:
                c.radiance(f"{p}.{key}", peak, f"{key.replace('_', ' ')} x intensity")
        c.position(f"{p}.position", light.position)
        c.finite(f"{p}.direction", light.direction or (0.0, 0.0, 0.0))
        c.float32(f"{p}.exponent", light.exponent)
        if light.kind != "directional" and c.finite(f"{p}.attenuation", light.attenuation):
            small = 1.0 / MAX_RADIANCE
            for term, v in zip(("constant", "linear", "quadratic"), light.attenuation):
                if v != 0 and not small <= abs(v) <= MAX_RADIANCE:
                    c.add(
                        f"{p}.attenuation",
                        f"the {term} term {v:g} is outside {small:g}..{MAX_RADIANCE:g} "
                        "(0 or a float32-safe factor: a smaller one makes the light overflow)",
                    )
                    break
    env = getattr(scene, "environment", None)
    if env is not None:
        c.radiance("environment.intensity", env.intensity)
        c.finite("environment.rotate", env.rotate)
        if env.source == "constant":
            c.radiance("environment.constant", env.color)
            if math.isfinite(env.intensity) and abs(env.intensity) <= MAX_RADIANCE:
                peak = max(abs(v) for v in env.color) * abs(env.intensity)
                if all(math.isfinite(v) for v in env.color) and peak > MAX_RADIANCE:
                    c.radiance("environment.constant", peak, "constant x intensity")
    _camera_problems(c, scene.camera)
    return c.problems


def _camera_problems(c: _Checker, cam: dict) -> None:
    if not cam or "view" in cam or "position" not in cam:
        return
    pos, focal, up = cam.get("position"), cam.get("focal_point"), cam.get("view_up")
    ok = True
    for key, v in (("position", pos), ("focal_point", focal)):
        if v is not None:
            before = len(c.problems)
            c.position(f"camera.{key}", v)
            ok &= len(c.problems) == before
    angle = cam.get("view_angle", 30.0)
    if _num(angle) and not (0.0 < angle <= MAX_VIEW_ANGLE):
        c.add(
            "camera.view_angle",
            f"{_fmt(angle)} degrees is outside 0..{MAX_VIEW_ANGLE:g} (a perspective camera "
            "cannot be built from it)",
        )
    scale = cam.get("parallel_scale", 1.0)
    if _num(scale) and not (0.0 < scale <= MAX_COORDINATE):
        c.add("camera.parallel_scale", f"{_fmt(scale)} is outside 0..{MAX_COORDINATE:g}")
    if up is None or not c.finite("camera.view_up", up) or not ok or pos is None or focal is None:
        return
    d = [float(a) - float(b) for a, b in zip(focal, pos)]
    u = [float(x) for x in up]
    nd, nu = _norm(d), _norm(u)
    if nu == 0:
        c.add("camera.view_up", "is (0, 0, 0): a camera needs an up direction")
        return
    if nd == 0:
        return  # reported by the reader ("equals the focal point")
    d = [x / nd for x in d]
    u = [x / nu for x in u]
    cross = _norm([d[1] * u[2] - d[2] * u[1], d[2] * u[0] - d[0] * u[2], d[0] * u[1] - d[1] * u[0]])
    if cross < 1e-6:
        c.add(
            "camera.view_up",
            f"{_fmt(list(up))} is parallel to the view direction (position to focal point): "
            "the camera cannot be built",
        )


def _norm(v: Sequence[float]) -> float:
    """Length of ``v`` without overflow (scaled by its largest component)."""
    m = max((abs(x) for x in v), default=0.0)
    if m == 0 or not math.isfinite(m):
        return m
    return m * math.sqrt(sum((x / m) ** 2 for x in v))


def check_scene_values(scene) -> None:
    """Refuse a document with numbers the GPU cannot render.

    Parameters
    ----------
    scene : Scene
        The document.

    Raises
    ------
    SceneValueError
        Listing :func:`scene_value_problems`, if there are any.
    """
    problems = scene_value_problems(scene)
    if problems:
        raise SceneValueError(problems)


def radiance_problem(path: str, value: Any, what: str = "") -> ValueProblem | None:
    """The problem of a radiance that is not finite or over :data:`MAX_RADIANCE`, or None.

    Parameters
    ----------
    path : str
        Its key path.
    value : float or (r, g, b)
        A colour, an intensity or a product of them.
    what : str
        What the value is, when it is a product (for the message).

    Returns
    -------
    ValueProblem or None
    """
    c = _Checker()
    c.radiance(path, value, what)
    return c.problems[0] if c.problems else None


def extent_problem(path: str, lo: Sequence[float], hi: Sequence[float]) -> ValueProblem | None:
    """The problem of an object whose world bounding box is out of reach, or None.

    Parameters
    ----------
    path : str
        The object's key path.
    lo, hi : (x, y, z)
        Its world bounding box.

    Returns
    -------
    ValueProblem or None
        Where a coordinate is not finite or over :data:`MAX_COORDINATE`.
    """
    comps = [float(x) for x in (*lo, *hi)]
    if not all(math.isfinite(x) for x in comps):
        return ValueProblem(path, "the object's world coordinates are not finite")
    worst = max(abs(x) for x in comps)
    if worst > MAX_COORDINATE:
        return ValueProblem(path, f"the object reaches {worst:g} from the origin ({_WHY_FAR})")
    return None
