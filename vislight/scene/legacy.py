"""The app's first session format (``format = "session"``, version 1), read into a scene.

Sessions are saved as scene files with a ``[views]`` table today; files of
the first format still open in the app::

    [vislight]
    format = "session"
    version = 1
    [scene]
    mesh = "torus"
    ambient = [0.1, 0.1, 0.1]
    diffuse_texture = "auto"      # "auto", "none" or an image file (also specular_, normal_)
    [scene.material]
    kd = [0.8, 0.8, 0.8]
    [[scene.lights]]
    kind = "point"
    [views]
    linked = true
    [views.left]
    model = "lambert"
    [views.right]
    model = "oren-nayar"
    [views.right.params]
    sigma = 0.4
    [camera]                      # optional: position, focal_point, view_up, ...
"""

from __future__ import annotations

from pathlib import Path

from vislight.scene.assets import BUILTIN_MESHES
from vislight.scene.document import SIDES, Scene, SceneObject, Views, ViewState
from vislight.scene.material import MATERIAL_PARAMS
from vislight.scene.validation import SessionError, TomlReader

__all__ = ["SESSION_VERSION", "read_legacy_session"]

SESSION_VERSION = 1


class LegacySessionReader(TomlReader):
    """Reads the first session format."""

    def read(self, data: dict, source: str) -> Scene:
        """The scene of a parsed file of the first session format, with its views.

        Raises
        ------
        SessionError
            Listing every problem found.
        """
        self.table(data, "", ["vislight", "scene", "views", "camera"])
        head = self.sub(data, "vislight", "")
        self.table(head, "vislight", ["format", "version"])
        if head.get("format", "session") != "session":
            self.error(
                "vislight.format", f"expected 'scene' or 'session', got {head.get('format')!r}"
            )
        version = head.get("version", SESSION_VERSION)
        if not isinstance(version, int) or version > SESSION_VERSION or version < 1:
            self.error(
                "vislight.version",
                f"unsupported version {version!r} (this vislight reads 1..{SESSION_VERSION})",
            )
        obj = SceneObject("object")
        s = Scene(objects=[obj], views=Views("object"))
        keys = [
            "mesh", "ambient", "diffuse_texture", "specular_texture", "normal_texture",
            "material", "lights",
        ]  # fmt: skip
        scene = self.table(self.sub(data, "scene", ""), "scene", keys)
        if "mesh" in scene:
            mesh = self.path_value(scene["mesh"], "scene.mesh", BUILTIN_MESHES)
            if mesh is not None:
                obj.mesh = mesh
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
                    obj.textures[key.split("_")[0]] = None if v == "none" else v
        obj.material.update(
            self.read_values(
                MATERIAL_PARAMS, self.sub(scene, "material", "scene"), "scene.material"
            )
        )
        if "lights" in scene:
            s.lights = self.read_lights(scene["lights"])
        views = self.table(self.sub(data, "views", ""), "views", ["linked", "left", "right"])
        if "linked" in views:
            if isinstance(views["linked"], bool):
                s.views.linked = views["linked"]
            else:
                self.error("views.linked", "expected true or false")
        defaults = {"left": obj.model, "right": s.views.right.model}
        for side in SIDES:
            if side in views:
                v = self.read_view(self.sub(views, side, "views"), f"views.{side}", defaults[side])
                if v is None:
                    continue
                if side == "left":
                    obj.model, obj.params = v.model, v.params
                else:
                    s.views.right = ViewState(v.model, v.params)
        if "camera" in data:
            s.camera = self.read_camera(self.sub(data, "camera", "")) or s.camera
        self.check_values(s, _legacy_path)
        if self.errors:
            raise SessionError(source, self.errors)
        return s


def _legacy_path(path: str) -> str:
    """A scene file's key path as this format's (the object's material and the lights are in
    ``[scene]``)."""
    for new, old in (("objects.0.", "scene."), ("lights.", "scene.lights.")):
        if path.startswith(new):
            return old + path[len(new) :]
    return path


def read_legacy_session(text: str, data: dict, registry, base: Path | None, source: str) -> Scene:
    """A file of the first session format as a scene with views.

    Parameters
    ----------
    text : str
        The file's text (for line numbers).
    data : dict
        The text, parsed.
    registry : Registry or None
        Where model names are looked up.
    base : Path or None
        The folder relative file names are relative to.
    source : str
        The file's name, for the error.

    Returns
    -------
    Scene

    Raises
    ------
    SessionError
        Listing every problem found.
    """
    return LegacySessionReader(text, registry, base).read(data, source)
