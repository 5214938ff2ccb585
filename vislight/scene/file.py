"""Scene files: several objects, lights, ambient light, camera and background, as TOML.

A scene file is human-readable and versioned::

    [vislight]
    format = "scene"
    version = 1

    [scene]
    ambient = [0.1, 0.1, 0.1]
    background = [0.0, 0.0, 0.0]

    [camera]                      # a preset ...
    view = "front"                # front, side, top, iso
    projection = "perspective"    # or "ortho"
    # ... or explicit: position, focal_point, view_up, view_angle, parallel, parallel_scale

    [[objects]]
    name = "planet"
    mesh = "planet"               # a built-in name or a mesh file (relative to the scene file)
    model = "minnaert"
    [objects.params]
    k = 0.8
    [objects.material]
    ka = [0.8, 0.8, 0.8]
    kd = [0.8, 0.8, 0.8]
    ks = 0.0
    [objects.transform]
    translate = [0.0, 0.0, 0.0]
    rotate = [0.0, 30.0, 0.0]     # degrees about x, then y, then z
    scale = 1.0                   # or [sx, sy, sz]
    [objects.textures]
    diffuse = "auto"              # "auto" (the mesh's own), "none" or an image file
    specular = "auto"
    normal = "none"

    [[lights]]
    kind = "point"                # point, directional, spot
    position = [3.0, 3.0, 4.0]
    color = [1.0, 1.0, 1.0]
    intensity = 1.0
    attenuation = false           # false (none), true (1, 0.09, 0.032) or [c, l, q]
    casts_shadows = false

    [views]                       # optional (version 2): the app's two views
    object = "planet"             # the object whose model the two views compare
    linked = true                 # one camera
    [views.left]
    model = "minnaert"
    [views.left.params]
    k = 0.8
    [views.right]
    model = "lambert"

The app's session file is a scene file with a ``[views]`` table; the
object named there carries the left view's model, so ``vislight scene render``
draws what the left view shows (``--side right``: the right one).

Reading validates everything and reports every problem at once, each with its
key path and line (:class:`~vislight.session.SessionError`); nothing
half-read is returned. The reader and writer are those of
:mod:`vislight.session`.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vislight.scene.document import PROJECTIONS, VIEWS
from vislight.scene.lights import Light
from vislight.scene.material import MATERIAL_PARAMS
from vislight.scene.session import SIDES, SessionError, TomlDocument, ViewState, _Reader, write_toml
from vislight.shaders.effects import EffectSet, derive

__all__ = ["SCENE_VERSION", "DEFAULT_ATTENUATION", "SceneObject", "SceneViews", "SceneFile"]

#: Version 2 added the optional ``[views]`` table; version 1 files read unchanged.
SCENE_VERSION = 2
#: Attenuation of ``attenuation = true``: (constant, linear, quadratic).
DEFAULT_ATTENUATION = (1.0, 0.09, 0.032)
_TEXTURE_ROLES = ("diffuse", "specular", "normal")


@dataclass
class SceneObject:
    """One object: a mesh, its transform, its lighting model with values, material and textures.

    The transform maps object to world coordinates: scale, then rotate about
    x, y and z (degrees, in that order), then translate.
    """

    name: str
    mesh: str = "sphere"
    model: str = "lambert"
    params: dict[str, Any] = field(default_factory=dict)
    material: dict[str, Any] = field(default_factory=dict)
    translate: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotate: tuple[float, float, float] = (0.0, 0.0, 0.0)
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    #: Texture files by role (``diffuse``, ``specular``, ``normal``): a path,
    #: ``"auto"`` (the mesh's own) or None.
    textures: dict[str, str | None] = field(
        default_factory=lambda: {"diffuse": "auto", "specular": "auto", "normal": None}
    )

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "mesh": self.mesh,
            "model": self.model,
            "params": {k: list(v) if isinstance(v, tuple) else v for k, v in self.params.items()},
            "material": {
                k: list(v) if isinstance(v, (tuple, list)) else v for k, v in self.material.items()
            },
            "transform": {
                "translate": list(self.translate),
                "rotate": list(self.rotate),
                "scale": list(self.scale),
            },
            "textures": {
                r: "none" if self.textures.get(r) is None else str(self.textures[r])
                for r in _TEXTURE_ROLES
            },
        }


@dataclass
class SceneViews:
    """The app's two views of a scene: which object they compare, each view's model, linked cameras."""

    object: str
    left: ViewState
    right: ViewState
    linked: bool = True

    def view(self, side: str) -> ViewState:
        return self.left if side == "left" else self.right

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"object": self.object, "linked": self.linked}
        for side in SIDES:
            v = self.view(side)
            out[side] = {
                "model": v.model,
                "params": {k: list(x) if isinstance(x, tuple) else x for k, x in v.params.items()},
            }
        return out


@dataclass
class SceneFile(TomlDocument):
    """A whole scene; see the module docstring for the file format.

    ``shadows[i]`` says whether light ``i`` casts shadows.
    """

    objects: list[SceneObject] = field(default_factory=list)
    lights: list[Light] = field(default_factory=list)
    shadows: list[bool] = field(default_factory=list)
    ambient: tuple[float, float, float] = (0.1, 0.1, 0.1)
    background: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: ``{"view": ..., "projection": ...}`` or an explicit camera
    #: (position, focal_point, view_up, view_angle, parallel, parallel_scale).
    camera: dict[str, Any] = field(
        default_factory=lambda: {"view": "front", "projection": "perspective"}
    )
    #: The app's views (``[views]``), or None.
    views: SceneViews | None = None

    # ------------------------------------------------------------------
    def subject_index(self) -> int:
        """Index of the object the views compare (``views.object``; the first object without views)."""
        if self.views is not None:
            for i, o in enumerate(self.objects):
                if o.name == self.views.object:
                    return i
        return 0

    def for_side(self, side: str) -> SceneFile:
        """This scene as the app's ``side`` view shows it: the compared object gets that view's model."""
        if self.views is None:
            return self
        i = self.subject_index()
        v = self.views.view(side)
        objects = list(self.objects)
        objects[i] = SceneObject(
            **{**objects[i].__dict__, "model": v.model, "params": dict(v.params)}
        )
        return SceneFile(**{**self.__dict__, "objects": objects})

    # ------------------------------------------------------------------
    def effects(
        self, obj: SceneObject | int, registry=None, textures: dict[str, bool] | None = None
    ) -> EffectSet:
        """The effect set of one object (by index or object).

        ``textures`` says which texture roles resolve to a file (default: a
        file path counts, ``"auto"`` counts where the built-in mesh has its
        own texture of that role).
        """
        from vislight.models import default_registry

        if isinstance(obj, int):
            obj = self.objects[obj]
        reg = registry if registry is not None else default_registry()
        if textures is None:
            textures = {r: _has_texture(obj, r) for r in _TEXTURE_ROLES}
        casting = [i for i, s in enumerate(self.shadows) if s]
        return derive(
            reg.get(obj.model),
            self.lights,
            obj.material,
            textures.get("diffuse", False),
            textures.get("specular", False),
            shadow_lights=casting,
            receivers=len(self.objects) > 1,
            normal_map=textures.get("normal", False),
        )

    @property
    def casts_shadows(self) -> bool:
        """Whether the scene calls for shadows: a light casts them and an object can shade another."""
        return any(self.shadows) and len(self.objects) > 1

    # ------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        lights = []
        for light, sh in zip(self.lights, self.shadows):
            d = {k: v for k, v in light.to_dict().items() if v is not None}
            d["attenuation"] = list(light.attenuation) if light.attenuated else False
            if light.kind == "directional":
                d.pop("attenuation")
            d["casts_shadows"] = bool(sh)
            lights.append(d)
        cam = {k: list(v) if isinstance(v, (tuple, list)) else v for k, v in self.camera.items()}
        out = {
            # Version 1 where it says all (older vislight reads it); 2 only for the [views] table.
            "vislight": {"format": "scene", "version": 2 if self.views is not None else 1},
            "scene": {"ambient": list(self.ambient), "background": list(self.background)},
            "camera": cam,
            "objects": [o.to_dict() for o in self.objects],
            "lights": lights,
        }
        if self.views is not None:
            out["views"] = self.views.to_dict()
        return out

    @classmethod
    def from_scene(cls, scene, name: str = "object") -> SceneFile:
        """The scene file of a one-object :class:`~vislight.scene.Scene` (what ``vislight render`` draws)."""
        obj = SceneObject(
            name=name,
            mesh=str(scene.mesh),
            model=scene.model,
            params=dict(scene.params),
            material=dict(scene.material),
            textures={
                "diffuse": scene.diffuse_texture,
                "specular": scene.specular_texture,
                "normal": None,
            },
        )
        amb = scene.ambient if isinstance(scene.ambient, (tuple, list)) else (scene.ambient,) * 3
        return cls(
            objects=[obj],
            lights=list(scene.lights),
            shadows=[False] * len(scene.lights),
            ambient=tuple(float(c) for c in amb),
            camera={"view": scene.view, "projection": scene.projection},
        )

    def to_session(self, source: str = "<scene>", right_model: str = "oren-nayar"):
        """The app's :class:`~vislight.session.Session` of this scene.

        The views compare ``views.object`` (without ``[views]``: the first
        object, its model in the left view and ``right_model`` in the right).
        """
        from vislight.scene.session import Session

        i = self.subject_index()
        o = self.objects[i]
        if self.views is not None:
            left, right, linked = self.views.left, self.views.right, self.views.linked
        else:
            left, right, linked = ViewState(o.model, dict(o.params)), ViewState(right_model), True
        return Session(
            mesh=o.mesh,
            material=dict(o.material),
            lights=list(self.lights),
            ambient=self.ambient,
            diffuse_texture=o.textures.get("diffuse"),
            specular_texture=o.textures.get("specular"),
            normal_texture=o.textures.get("normal"),
            left=ViewState(left.model, dict(left.params)),
            right=ViewState(right.model, dict(right.params)),
            linked=linked,
            camera=dict(self.camera),
            name=o.name,
            transform=(o.translate, o.rotate, o.scale),
            others=[x for k, x in enumerate(self.objects) if k != i],
            subject=i,
            shadows=list(self.shadows),
            background=self.background,
        )

    def to_toml(self) -> str:
        return "# vislight scene\n" + re.sub(r"\n{3,}", "\n\n", write_toml(self.to_dict()))

    @classmethod
    def _read(cls, text: str, data: dict, registry, base: Path | None, source: str) -> SceneFile:
        return _SceneReader(text, registry, base).read_scene(data, source)


def _has_texture(obj: SceneObject, role: str) -> bool:
    spec = obj.textures.get(role)
    if spec is None:
        return False
    if spec == "auto":
        from vislight.render.meshes import BUILTIN_MESHES, get_mesh

        return obj.mesh in BUILTIN_MESHES and role in get_mesh(obj.mesh).textures
    return True


# ----------------------------------------------------------------------
class _SceneReader(_Reader):
    def number(self, value: Any, path: str, positive: bool = False) -> float | None:
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not math.isfinite(value)
            or (positive and value <= 0)
        ):
            self.error(
                path, f"expected a {'positive ' if positive else ''}finite number, got {value!r}"
            )
            return None
        return float(value)

    def read_scene(self, data: dict, source: str) -> SceneFile:
        self.table(data, "", ["vislight", "scene", "camera", "objects", "lights", "views"])
        head = self.sub(data, "vislight", "")
        self.table(head, "vislight", ["format", "version"])
        if head.get("format") != "scene":
            self.error("vislight.format", f"expected 'scene', got {head.get('format')!r}")
        version = head.get("version")
        if (
            not isinstance(version, int)
            or isinstance(version, bool)
            or not 1 <= version <= SCENE_VERSION
        ):
            self.error(
                "vislight.version",
                f"unsupported version {version!r} (this vislight reads 1..{SCENE_VERSION})",
            )
        s = SceneFile()
        scene = self.table(self.sub(data, "scene", ""), "scene", ["ambient", "background"])
        for key in ("ambient", "background"):
            if key in scene:
                v = self.vec(scene[key], f"scene.{key}")
                if v is not None:
                    if min(v) < 0:
                        self.error(f"scene.{key}", "must not be negative")
                    setattr(s, key, v)
        if "camera" in data:
            s.camera = self.read_scene_camera(self.sub(data, "camera", ""))
        objects = data.get("objects", [])
        if not isinstance(objects, list) or not all(isinstance(o, dict) for o in objects):
            self.error("objects", "must be an array of tables ([[objects]])")
            objects = []
        if not objects:
            self.error("objects", "a scene needs at least one object ([[objects]])")
        names: set[str] = set()
        for i, d in enumerate(objects):
            name = d.get("name", f"object{i}")
            if isinstance(name, str) and name in names:
                self.error(f"objects.{i}.name", f"duplicate object name {name!r}")
            names.add(name if isinstance(name, str) else "")
            obj = self.read_object(d, f"objects.{i}", i)
            if obj is not None:
                s.objects.append(obj)
        raw = data.get("lights", [])
        if isinstance(raw, list) and all(isinstance(x, dict) for x in raw):
            shadows, cleaned = [], []
            for i, d in enumerate(raw):
                d = dict(d)
                sh = d.pop("casts_shadows", False)
                if not isinstance(sh, bool):
                    self.error(f"lights.{i}.casts_shadows", "expected true or false")
                    sh = False
                if isinstance(d.get("attenuation"), bool):
                    if d["attenuation"] and d.get("kind") == "directional":
                        self.error(
                            f"lights.{i}.attenuation", "a directional light does not attenuate"
                        )
                    d["attenuation"] = (
                        list(DEFAULT_ATTENUATION) if d["attenuation"] else [1.0, 0.0, 0.0]
                    )
                shadows.append(sh)
                cleaned.append(d)
            n_before = len(self.errors)
            s.lights = self.read_lights(cleaned, "lights")
            s.shadows = (
                shadows if len(s.lights) == len(cleaned) and len(self.errors) == n_before else []
            )
        else:
            self.read_lights(raw, "lights")
        if "views" in data:
            if isinstance(version, int) and version < 2:
                self.error("views", "needs version = 2 in [vislight]")
            s.views = self.read_views(self.sub(data, "views", ""), s.objects)
        if self.errors:
            raise SessionError(source, self.errors)
        return s

    def read_views(self, d: dict, objects: list[SceneObject]) -> SceneViews | None:
        self.table(d, "views", ["object", "linked", "left", "right"])
        names = [o.name for o in objects]
        name = d.get("object", names[0] if names else "")
        bad_name = not isinstance(name, str) or (objects and name not in names)
        if bad_name:
            self.error(
                "views.object",
                f"expected the name of an object ({', '.join(map(repr, names))}), got {name!r}",
            )
        linked = d.get("linked", True)
        if not isinstance(linked, bool):
            self.error("views.linked", "expected true or false")
            linked = True
        subject = next((o for o in objects if o.name == name), None)
        sides = {}
        for side, default in (
            ("left", subject.model if subject else "lambert"),
            ("right", "oren-nayar"),
        ):
            sides[side] = self.read_view(self.sub(d, side, "views"), f"views.{side}", default)
        if bad_name or sides["left"] is None or sides["right"] is None:
            return None
        return SceneViews(name, sides["left"], sides["right"], linked)

    def read_scene_camera(self, d: dict) -> dict[str, Any]:
        if "view" in d or "projection" in d or not d:
            self.table(d, "camera", ["view", "projection"])
            view, proj = d.get("view", "front"), d.get("projection", "perspective")
            if view not in VIEWS:
                self.error("camera.view", f"expected one of {', '.join(VIEWS)}, got {view!r}")
            if proj not in PROJECTIONS:
                self.error(
                    "camera.projection", f"expected one of {', '.join(PROJECTIONS)}, got {proj!r}"
                )
            return {"view": view, "projection": proj}
        return self.read_camera(d) or {}

    def read_object(self, d: dict, path: str, index: int) -> SceneObject | None:
        from vislight.render.meshes import BUILTIN_MESHES

        self.table(
            d, path, ["name", "mesh", "model", "params", "material", "transform", "textures"]
        )
        n_before = len(self.errors)
        name = d.get("name", f"object{index}")
        if not isinstance(name, str) or not name.strip():
            self.error(f"{path}.name", f"expected a non-empty string, got {name!r}")
            name = f"object{index}"
        obj = SceneObject(name)
        if "mesh" in d:
            mesh = self.path_value(d["mesh"], f"{path}.mesh", BUILTIN_MESHES)
            if mesh is not None:
                if mesh not in BUILTIN_MESHES and not Path(mesh).is_file():
                    self.error(
                        f"{path}.mesh",
                        f"not a built-in mesh ({', '.join(BUILTIN_MESHES)}) "
                        f"nor a readable file: {d['mesh']!r}",
                    )
                obj.mesh = mesh
        model_name = d.get("model", obj.model)
        try:
            model = self.registry.get(model_name)
            obj.model = model_name
        except (KeyError, TypeError) as exc:
            self.error(f"{path}.model", str(exc))
            model = None
        if model is not None:
            obj.params.update(
                self.read_values(
                    model.all_params(),
                    self.sub(d, "params", path),
                    f"{path}.params",
                    owner=model_name,
                )
            )
        obj.material.update(
            self.read_values(MATERIAL_PARAMS, self.sub(d, "material", path), f"{path}.material")
        )
        tr = self.table(
            self.sub(d, "transform", path), f"{path}.transform", ["translate", "rotate", "scale"]
        )
        for key in ("translate", "rotate", "scale"):
            if key in tr:
                v = self.vec(tr[key], f"{path}.transform.{key}")
                if v is not None:
                    if key == "scale" and min(v) <= 0:
                        self.error(f"{path}.transform.scale", f"must be positive, got {list(v)}")
                    setattr(obj, key, v)
        tex = self.table(self.sub(d, "textures", path), f"{path}.textures", _TEXTURE_ROLES)
        for role in _TEXTURE_ROLES:
            if role in tex:
                v = self.path_value(tex[role], f"{path}.textures.{role}", ("auto", "none"))
                if v is None:
                    continue
                if v not in ("auto", "none") and not Path(v).is_file():
                    self.error(f"{path}.textures.{role}", f"no such image file: {tex[role]!r}")
                if role == "normal" and v == "auto":
                    self.error(f"{path}.textures.normal", "expected 'none' or an image file")
                obj.textures[role] = None if v == "none" else v
        return obj if len(self.errors) == n_before else None
