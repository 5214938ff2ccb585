"""Sessions: the app's whole state (objects, lights, both views' models and values, camera).

A session is saved as a scene file (:mod:`vislight.scenefile`) with a
``[views]`` table: which object the two views compare, each view's model
and values, and whether their cameras are linked::

    [vislight]
    format = "scene"
    version = 2
    ...
    [[objects]]
    name = "object"
    mesh = "torus"
    model = "lambert"             # the left view's model
    ...
    [views]
    object = "object"
    linked = true
    [views.left]
    model = "lambert"
    [views.right]
    model = "oren-nayar"
    [views.right.params]
    sigma = 0.4

Files of the first session format (``format = "session"``, one object, with
``[scene]`` and ``[views.left]``/``[views.right]``) still read.

Reading validates everything and reports every problem at once, each with its
key path and line (:class:`SessionError`); nothing half-read is returned.
"""

from __future__ import annotations

import json
import math
import re
import tomllib
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vislight.models.schema import ParamValueError
from vislight.scene.document import Scene
from vislight.scene.lights import LIGHT_KINDS, Light, LightError, shadow_flags
from vislight.scene.material import MATERIAL_PARAMS

__all__ = ["SESSION_VERSION", "SessionError", "ViewState", "Session", "TomlDocument", "write_toml"]

SESSION_VERSION = 1
SIDES = ("left", "right")


class SessionError(ValueError):
    """A session file is malformed; ``errors`` lists every problem found."""

    def __init__(self, source: str, errors: list[str]) -> None:
        self.source = source
        self.errors = errors
        super().__init__(f"invalid session {source}: " + "; ".join(errors))


@dataclass
class ViewState:
    """One view: its model and that model's parameter values."""

    model: str
    params: dict[str, Any] = field(default_factory=dict)


def _default_lights() -> list[Light]:
    return [Light(kind="point")]


class TomlDocument:
    """Saving, loading and validating a TOML document (sessions, scene files).

    A subclass provides ``to_toml()`` and ``_read(text, data, registry, base,
    source)``, which validates the parsed ``data`` and raises
    :class:`SessionError` listing every problem.
    """

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(self.to_toml())
        tmp.replace(path)  # atomic: a crash never leaves half a file
        return path

    @classmethod
    def load(cls, path: str | Path, registry=None):
        path = Path(path)
        try:
            text = path.read_text()
        except OSError as exc:
            raise SessionError(
                str(path), [f"cannot read the file: {exc.strerror or exc}"]
            ) from None
        return cls.from_toml(text, registry, source=str(path), base=path.parent)

    @classmethod
    def from_toml(
        cls, text: str, registry=None, source: str = "<string>", base: Path | None = None
    ):
        """Parse and validate; raises :class:`SessionError` listing every problem."""
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise SessionError(source, [f"not valid TOML: {exc}"]) from None
        return cls._read(text, data, registry, base, source)


@dataclass
class Session(TomlDocument):
    """Everything the app shows; see the module docstring for the file format."""

    mesh: str = "torus"
    material: dict[str, Any] = field(default_factory=dict)
    lights: list[Light] = field(default_factory=_default_lights)
    ambient: tuple[float, float, float] = (0.1, 0.1, 0.1)
    diffuse_texture: str | None = "auto"
    specular_texture: str | None = "auto"
    normal_texture: str | None = None
    left: ViewState = field(default_factory=lambda: ViewState("lambert"))
    right: ViewState = field(default_factory=lambda: ViewState("oren-nayar"))
    linked: bool = True
    #: An explicit camera (position, focal_point, ...) or a preset ({"view", "projection"}); None: front.
    camera: dict[str, Any] | None = None
    #: The compared object's name and transform ((translate, rotate degrees, scale)).
    name: str = "object"
    transform: tuple = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    #: The scene's other objects (:class:`~vislight.scenefile.SceneObject`), each with its own model.
    others: list = field(default_factory=list)
    #: Position of the compared object among all objects (kept when saving).
    subject: int = 0
    #: Per light: whether it casts shadows (rendered when some object can shade another).
    shadows: list[bool] = field(default_factory=list)
    background: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def view(self, side: str) -> ViewState:
        return self.left if side == "left" else self.right

    def scene_for(self, side: str, **overrides: Any) -> Scene:
        """The one-object :class:`Scene` of one view: the compared object, untransformed, under
        the session's lights (camera presets aside; the cost study's scene). The whole scene
        of a view is :meth:`to_scene_file`."""
        v = self.view(side)
        kw = dict(
            mesh=self.mesh,
            model=v.model,
            params=dict(v.params),
            material=dict(self.material),
            lights=list(self.lights),
            ambient=self.ambient,
            diffuse_texture=self.diffuse_texture,
            specular_texture=self.specular_texture,
            normal_texture=self.normal_texture,
        )
        kw.update(overrides)
        return Scene(**kw)

    # ------------------------------------------------------------------
    def light_shadows(self) -> list[bool]:
        """:attr:`shadows`, one flag per light."""
        return shadow_flags(self.shadows, len(self.lights))

    def subject_object(self, side: str = "left"):
        """The compared object as a :class:`~vislight.scenefile.SceneObject`, with ``side``'s model."""
        from vislight.scene.file import SceneObject

        v = self.view(side)
        translate, rotate, scale = self.transform
        return SceneObject(
            name=self.name,
            mesh=str(self.mesh),
            model=v.model,
            params=dict(v.params),
            material=dict(self.material),
            translate=tuple(translate),
            rotate=tuple(rotate),
            scale=tuple(scale),
            textures={
                "diffuse": self.diffuse_texture,
                "specular": self.specular_texture,
                "normal": self.normal_texture,
            },
        )

    def to_scene_file(self, side: str = "left", views: bool = True):
        """The :class:`~vislight.scenefile.SceneFile` of this session: the compared object
        carries ``side``'s model; with ``views``, the ``[views]`` table too."""
        from vislight.scene.file import SceneFile, SceneViews

        objects = list(self.others)
        objects.insert(min(max(self.subject, 0), len(objects)), self.subject_object(side))
        camera = (
            dict(self.camera) if self.camera else {"view": "front", "projection": "perspective"}
        )
        sv = None
        if views:
            sv = SceneViews(
                self.name,
                ViewState(self.left.model, dict(self.left.params)),
                ViewState(self.right.model, dict(self.right.params)),
                self.linked,
            )
        amb = tuple(float(c) for c in self.ambient)
        return SceneFile(
            objects=objects,
            lights=list(self.lights),
            shadows=self.light_shadows(),
            ambient=amb,
            background=tuple(self.background),
            camera=camera,
            views=sv,
        )

    def to_dict(self) -> dict[str, Any]:
        """The session as a scene file's tables (see the module docstring)."""
        return self.to_scene_file().to_dict()

    @classmethod
    def _read(cls, text: str, data: dict, registry, base: Path | None, source: str) -> Session:
        head = data.get("vislight")
        if isinstance(head, dict) and head.get("format") == "scene":
            # A scene file (vislight.scenefile): what sessions are saved as.
            from vislight.scene.file import SceneFile

            return SceneFile._read(text, data, registry, base, source).to_session(source)
        return _Reader(text, registry, base).read(data, source)

    def to_toml(self) -> str:
        return "# vislight session: a scene file with the app's two views ([views])\n" + re.sub(
            r"\n{3,}", "\n\n", write_toml(self.to_dict())
        )


# ----------------------------------------------------------------------
class _Reader:
    def __init__(self, text: str, registry, base: Path | None) -> None:
        from vislight.models import default_registry

        self.lines = text.splitlines()
        self.registry = registry if registry is not None else default_registry()
        self.base = base
        self.errors: list[str] = []

    def line_of(self, path: str) -> int | None:
        """Best-effort line of a key path (``views.left.params.sigma``) in the source."""
        parts = path.split(".")
        table: list[str] = []
        array_index: dict[str, int] = {}
        for i, raw in enumerate(self.lines, start=1):
            line = raw.strip()
            if line.startswith("[["):
                name = line.strip("[] ")
                array_index[name] = array_index.get(name, -1) + 1
                table = name.split(".") + [str(array_index[name])]
                if table == parts:
                    return i
                continue
            if line.startswith("["):
                table = line.strip("[] ").split(".")
                # A sub-table of an array-of-tables element ([objects.params] after [[objects]]).
                for j in range(len(table) - 1, 0, -1):
                    head = ".".join(table[:j])
                    if head in array_index:
                        table = table[:j] + [str(array_index[head])] + table[j:]
                        break
                if table == parts:
                    return i
                continue
            if "=" in line and not line.startswith("#"):
                key = line.split("=", 1)[0].strip().strip('"')
                if table + [key] == parts:
                    return i
        return None

    def error(self, path: str, message: str) -> None:
        line = self.line_of(path)
        where = f"{path} (line {line})" if line else path
        self.errors.append(f"{where}: {message}")

    def table(self, data: dict, path: str, allowed: Iterable[str]) -> dict:
        allowed = set(allowed)
        for key in data:
            if key not in allowed:
                full = f"{path}.{key}" if path else key
                self.error(full, f"unknown key (expected one of {', '.join(sorted(allowed))})")
        return data

    def read_values(
        self, params, values: dict, path: str, owner: str | None = None
    ) -> dict[str, Any]:
        """``values`` checked against a schema: every bad value reported at ``path.key``.

        With ``owner`` (a model name) an unknown key is "model X has no
        parameter Y"; without, the table's own unknown-key error.
        """
        by = {p.name: p for p in params}
        if owner is None:
            self.table(values, path, by)
        out: dict[str, Any] = {}
        for key, value in values.items():
            if key not in by:
                if owner is not None:
                    self.error(f"{path}.{key}", f"model {owner!r} has no parameter {key!r}")
                continue
            try:
                out[key] = by[key].coerce(tuple(value) if isinstance(value, list) else value)
            except ParamValueError as exc:
                self.error(f"{path}.{key}", str(exc))
        return out

    def sub(self, data: dict, key: str, path: str) -> dict:
        value = data.get(key, {})
        if not isinstance(value, dict):
            self.error(f"{path}.{key}" if path else key, "must be a table")
            return {}
        return value

    def vec(self, value: Any, path: str, n: int = 3) -> tuple[float, ...] | None:
        if isinstance(value, (int, float)) and not isinstance(value, bool) and n == 3:
            value = [value] * 3
        if (
            not isinstance(value, list)
            or len(value) != n
            or not all(
                isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c)
                for c in value
            )
        ):
            self.error(
                path,
                f"expected {n} finite numbers, got {json.dumps(value) if _jsonable(value) else value!r}",
            )
            return None
        return tuple(float(c) for c in value)

    def path_value(self, value: Any, path: str, allow_special: Iterable[str] = ()) -> str | None:
        if not isinstance(value, str) or not value:
            self.error(path, "expected a name or a file path")
            return None
        if value in allow_special:
            return value
        p = Path(value)
        if self.base is not None and not p.is_absolute() and (self.base / p).exists():
            return str(self.base / p)
        return value

    def read(self, data: dict, source: str) -> Session:
        from vislight.render.meshes import BUILTIN_MESHES

        self.table(data, "", ["vislight", "scene", "views", "camera"])
        head = self.sub(data, "vislight", "")
        self.table(head, "vislight", ["format", "version"])
        if (
            head.get("format", "session") != "session"
        ):  # "scene" files were read by SceneFile already
            self.error(
                "vislight.format", f"expected 'scene' or 'session', got {head.get('format')!r}"
            )
        version = head.get("version", SESSION_VERSION)
        if not isinstance(version, int) or version > SESSION_VERSION or version < 1:
            self.error(
                "vislight.version",
                f"unsupported version {version!r} (this vislight reads 1..{SESSION_VERSION})",
            )
        s = Session()
        scene = self.table(
            self.sub(data, "scene", ""),
            "scene",
            [
                "mesh",
                "ambient",
                "diffuse_texture",
                "specular_texture",
                "normal_texture",
                "material",
                "lights",
            ],
        )
        if "mesh" in scene:
            mesh = self.path_value(scene["mesh"], "scene.mesh", BUILTIN_MESHES)
            if mesh is not None:
                s.mesh = mesh
        if "ambient" in scene:
            amb = self.vec(scene["ambient"], "scene.ambient")
            if amb is not None:
                if min(amb) < 0:
                    self.error("scene.ambient", "must not be negative")
                s.ambient = amb  # type: ignore[assignment]
        for key in ("diffuse_texture", "specular_texture", "normal_texture"):
            if key in scene:
                v = self.path_value(scene[key], f"scene.{key}", ("auto", "none"))
                if v is not None:
                    setattr(s, key, None if v == "none" else v)
        s.material.update(
            self.read_values(
                MATERIAL_PARAMS, self.sub(scene, "material", "scene"), "scene.material"
            )
        )
        if "lights" in scene:
            s.lights = self.read_lights(scene["lights"])
        views = self.table(self.sub(data, "views", ""), "views", ["linked", "left", "right"])
        if "linked" in views:
            if isinstance(views["linked"], bool):
                s.linked = views["linked"]
            else:
                self.error("views.linked", "expected true or false")
        for side in SIDES:
            if side in views:
                v = self.read_view(
                    self.sub(views, side, "views"), f"views.{side}", s.view(side).model
                )
                if v is not None:
                    setattr(s, side, v)
        if "camera" in data:
            s.camera = self.read_camera(self.sub(data, "camera", ""))
        if self.errors:
            raise SessionError(source, self.errors)
        return s

    def read_lights(
        self, value: Any, where: str = "scene.lights", extra: Iterable[str] = ()
    ) -> list[Light]:
        """Lights of an array of tables at key path ``where``; keys in ``extra`` are
        allowed (the caller reads them). A light with an error is left out (and reported)."""
        if not isinstance(value, list) or not all(isinstance(x, dict) for x in value):
            self.error(where, f"must be an array of tables ([[{where}]])")
            return []
        fields = [
            "kind",
            "position",
            "direction",
            "color",
            "intensity",
            "specular_color",
            "cutoff",
            "exponent",
            "attenuation",
            *extra,
        ]
        lights = []
        for i, d in enumerate(value):
            path = f"{where}.{i}"
            self.table(d, path, fields)
            kw: dict[str, Any] = {}
            kind = d.get("kind", "point")
            if kind not in LIGHT_KINDS:
                self.error(
                    f"{path}.kind", f"expected one of {', '.join(LIGHT_KINDS)}, got {kind!r}"
                )
                continue
            kw["kind"] = kind
            ok = True
            for key in ("position", "direction", "color", "specular_color", "attenuation"):
                if key in d:
                    vec = self.vec(d[key], f"{path}.{key}")
                    ok &= vec is not None
                    kw[key] = vec
            if kind == "spot" and "direction" not in d:
                kw["direction"] = None
            for key in ("intensity", "cutoff", "exponent"):
                if key in d:
                    if isinstance(d[key], (int, float)) and not isinstance(d[key], bool):
                        kw[key] = float(d[key])
                    else:
                        self.error(f"{path}.{key}", f"expected a number, got {d[key]!r}")
                        ok = False
            if not ok:
                continue
            try:
                lights.append(Light(**kw))
            except LightError as exc:
                self.error(path, str(exc))
        return lights

    def read_view(self, d: dict, path: str, default_model: str) -> ViewState | None:
        self.table(d, path, ["model", "params"])
        name = d.get("model", default_model)
        try:
            model = self.registry.get(name)
        except KeyError as exc:
            self.error(f"{path}.model", str(exc))
            return None
        params = self.read_values(
            model.all_params(), self.sub(d, "params", path), f"{path}.params", owner=name
        )
        return ViewState(name, params)

    def read_camera(self, d: dict) -> dict[str, Any] | None:
        self.table(
            d,
            "camera",
            ["position", "focal_point", "view_up", "view_angle", "parallel", "parallel_scale"],
        )
        cam: dict[str, Any] = {}
        for key in ("position", "focal_point", "view_up"):
            if key not in d:
                self.error("camera", f"missing {key}")
                continue
            cam[key] = self.vec(d[key], f"camera.{key}")
        for key, default in (("view_angle", 30.0), ("parallel_scale", 1.0)):
            v = d.get(key, default)
            if (
                not isinstance(v, (int, float))
                or isinstance(v, bool)
                or not (v > 0 and math.isfinite(v))
            ):
                self.error(f"camera.{key}", f"expected a positive number, got {v!r}")
            cam[key] = float(v) if isinstance(v, (int, float)) else default
        cam["parallel"] = bool(d.get("parallel", False))
        if cam.get("position") is not None and cam.get("position") == cam.get("focal_point"):
            self.error("camera.position", "equals the focal point")
        order = ("position", "focal_point", "view_up", "view_angle", "parallel", "parallel_scale")
        return {k: cam[k] for k in order if k in cam}


def _jsonable(v: Any) -> bool:
    try:
        json.dumps(v)
        return True
    except (TypeError, ValueError):
        return False


# ----------------------------------------------------------------------
# A small TOML writer (tomllib only reads)
def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"cannot write {v!r} to a session")
        r = repr(v)
        return r if ("." in r or "e" in r or "inf" in r) else r + ".0"
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def write_toml(data: dict[str, Any], prefix: str = "") -> str:
    """Serialise nested dicts (tables), lists of dicts (arrays of tables) and scalars."""
    lines: list[str] = []
    scalars = {
        k: v
        for k, v in data.items()
        if not isinstance(v, dict)
        and not (isinstance(v, list) and v and all(isinstance(x, dict) for x in v))
    }
    for k, v in scalars.items():
        lines.append(f"{_key(k)} = {_toml_value(v)}")
    for k, v in data.items():
        name = f"{prefix}.{_key(k)}" if prefix else _key(k)
        if isinstance(v, dict):
            lines.append("")
            lines.append(f"[{name}]")
            body = write_toml(v, name)
            if body:
                lines.append(body)
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for item in v:
                lines.append("")
                lines.append(f"[[{name}]]")
                body = write_toml(item, name)
                if body:
                    lines.append(body)
    return "\n".join(lines).strip("\n") + "\n" if lines else ""


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else json.dumps(k)
