"""Reading scene files: every problem reported at once, each with its key path and line.

:func:`scene_from_toml` and :func:`load_scene` read a scene file into a
:class:`~vislight.scene.document.Scene`, validating everything (models and their
parameters against the registry, meshes and textures on disk, lights,
camera, views); nothing half-read is returned. With ``sessions=True`` they
also read the app's first session format (``format = "session"``, one
object, ``[scene]`` with ``[views.left]``/``[views.right]``,
:mod:`vislight.scene.legacy`).
"""

from __future__ import annotations

import os
import stat
from collections.abc import Callable
from pathlib import Path
from typing import Any

from vislight.scene.assets import BUILTIN_MESHES
from vislight.scene.document import (
    DEFAULT_ATTENUATION,
    DEFAULT_DISPLAY,
    DISPLAY_TRANSFORMS,
    PROJECTIONS,
    SCENE_VERSION,
    TEXTURE_ROLES,
    VIEWS,
    Scene,
    SceneObject,
    Views,
    check_smooth_normals,
)
from vislight.scene.environment import Environment, EnvironmentSpecError
from vislight.scene.images import image_problem
from vislight.scene.legacy import read_legacy_session
from vislight.scene.limits import FLOAT32_SAFE, MAX_SCENE_FILE_BYTES
from vislight.scene.material import MATERIAL_PARAMS
from vislight.scene.validation import SessionError, TomlReader, parse_toml

__all__ = ["SessionError", "SceneReader", "scene_from_toml", "load_scene", "read_bounded"]


class SceneReader(TomlReader):
    """Reads ``format = "scene"`` files (versions 1 and 2)."""

    def read_scene(self, data: dict, source: str) -> Scene:
        """The scene of a parsed scene file (``data``; ``source`` names it in the error).

        Raises
        ------
        SessionError
            Listing every problem found, each with its key path and line.
        """
        self.table(
            data, "", ["vislight", "scene", "camera", "objects", "lights", "environment", "views"]
        )
        head = self.sub(data, "vislight", "")
        self.table(head, "vislight", ["format", "version"])
        if head.get("format") != "scene":
            self.error("vislight.format", f"expected 'scene', got {head.get('format')!r}")
        version = head.get("version")
        if not isinstance(version, int) or isinstance(version, bool) or not 1 <= version <= 2:
            self.error(
                "vislight.version",
                f"unsupported version {version!r} (this vislight reads 1..{SCENE_VERSION})",
            )
        s = Scene(objects=[], lights=[])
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
            cleaned = []
            for i, d in enumerate(raw):
                d = dict(d)
                if isinstance(d.get("attenuation"), bool):
                    if d["attenuation"] and d.get("kind") == "directional":
                        self.error(
                            f"lights.{i}.attenuation", "a directional light does not attenuate"
                        )
                    d["attenuation"] = (
                        list(DEFAULT_ATTENUATION) if d["attenuation"] else [1.0, 0.0, 0.0]
                    )
                cleaned.append(d)
            s.lights = self.read_lights(cleaned, "lights", extra=("casts_shadows",))
        else:
            self.read_lights(raw, "lights")
        if "environment" in data:
            s.environment = self.read_environment(self.sub(data, "environment", ""))
        if "views" in data:
            if isinstance(version, int) and version < 2:
                self.error("views", "needs version = 2 in [vislight]")
            self.read_views(self.sub(data, "views", ""), s)
        self.check_values(s)
        if self.errors:
            raise SessionError(source, self.errors)
        return s

    def read_views(self, d: dict, scene: Scene) -> None:
        """The ``[views]`` table into ``scene``: the left view's model and values become the
        compared object's own."""
        self.table(d, "views", ["object", "linked", "exposure", "mark_clipped", "display",
                                  "left", "right"])  # fmt: skip
        objects = scene.objects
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
        exposure = self.number(d.get("exposure", 1.0), "views.exposure", positive=True)
        if exposure is not None and not 1 / FLOAT32_SAFE <= exposure <= FLOAT32_SAFE:
            self.error("views.exposure", f"expected a number within the float32-safe "
                       f"[{1 / FLOAT32_SAFE:g}, {FLOAT32_SAFE:g}], got {exposure:g}")  # fmt: skip
            exposure = None
        mark_clipped = d.get("mark_clipped", False)
        if not isinstance(mark_clipped, bool):
            self.error("views.mark_clipped", "expected true or false")
            mark_clipped = False
        display = d.get("display", DEFAULT_DISPLAY)
        if display not in DISPLAY_TRANSFORMS:
            self.error("views.display", f"expected one of {', '.join(DISPLAY_TRANSFORMS)}, "
                       f"got {display!r}")  # fmt: skip
            display = DEFAULT_DISPLAY
        subject = next((o for o in objects if o.name == name), None)
        left_default = subject.model if subject else "lambert"
        left = self.read_view(self.sub(d, "left", "views"), "views.left", left_default)
        right = self.read_view(self.sub(d, "right", "views"), "views.right", "oren-nayar")
        if bad_name or left is None or right is None or subject is None:
            return
        subject.model, subject.params = left.model, left.params
        scene.views = Views(name, right, linked, exposure or 1.0, mark_clipped, display)

    def read_environment(self, d: dict) -> Environment | None:
        """The ``[environment]`` table: exactly one of ``file``, ``constant``, ``sky``."""
        self.table(d, "environment", ["file", "constant", "sky", "intensity", "rotate",
                                      "background"])  # fmt: skip
        given = [k for k in ("file", "constant", "sky") if k in d]
        if len(given) != 1:
            self.error(
                "environment",
                'expected exactly one of file = "IMAGE.hdr|.exr", constant = [r, g, b] or '
                f"sky = true, got {', '.join(given) if given else 'none'}",
            )
            return None
        kw: dict[str, Any] = {}
        ok = True
        source = given[0]
        if source == "file":
            f = self.path_value(d["file"], "environment.file")
            if f is None:
                return None
            if not Path(f).is_file():
                self.error("environment.file", f"no such image file: {d['file']!r}")
                ok = False
            kw.update(source="file", file=f)
        elif source == "constant":
            v = self.vec(d["constant"], "environment.constant")
            if v is None:
                return None
            if min(v) < 0:
                self.error("environment.constant", "must not be negative")
                ok = False
            kw.update(source="constant", color=v)
        else:
            if d["sky"] is not True:
                self.error("environment.sky", "expected true (the built-in sky)")
                return None
            kw["source"] = "sky"
        for key in ("intensity", "rotate"):
            if key in d:
                v = self.number(d[key], f"environment.{key}")
                if v is None:
                    ok = False
                elif key == "intensity" and v < 0:
                    self.error("environment.intensity", f"must not be negative, got {v!r}")
                    ok = False
                else:
                    kw[key] = v
        if "background" in d:
            if isinstance(d["background"], bool):
                kw["background"] = d["background"]
            else:
                self.error("environment.background", "expected true or false")
                ok = False
        if not ok:
            return None
        try:
            return Environment(**kw)
        except EnvironmentSpecError as exc:
            self.error(f"environment.{source}", str(exc))
            return None

    def read_scene_camera(self, d: dict) -> dict[str, Any]:
        """The ``[camera]`` table: a preset (``view``, ``projection``) or an explicit camera."""
        if "view" in d or "projection" in d or not d:
            self.table(d, "camera", ["view", "projection"])
            view, proj = d.get("view", "front"), d.get("projection", "perspective")
            if view not in VIEWS:
                self.error("camera.view", f"expected one of {', '.join(VIEWS)}, got {view!r}")
            if proj not in PROJECTIONS:
                self.error(
                    "camera.projection",
                    f"expected one of {', '.join(PROJECTIONS)}, got {proj!r}",
                )
            return {"view": view, "projection": proj}
        return self.read_camera(d) or {}

    def read_object(self, d: dict, path: str, index: int) -> SceneObject | None:
        """The ``[[objects]]`` table at key path ``path``, or None where it has problems
        (reported)."""
        keys = ["name", "mesh", "smooth_normals", "model", "params", "material", "transform",
                "textures"]  # fmt: skip
        self.table(d, path, keys)
        n_before = len(self.errors)
        name = d.get("name", f"object{index}")
        if not isinstance(name, str) or not name.strip():
            self.error(f"{path}.name", f"expected a non-empty string, got {name!r}")
            name = f"object{index}"
        obj = SceneObject(name, mesh="sphere")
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
        if "smooth_normals" in d:
            try:
                obj.smooth_normals = check_smooth_normals(d["smooth_normals"])
            except ValueError as exc:
                self.error(f"{path}.smooth_normals", str(exc).split(": ", 1)[1])
        model_name = d.get("model", obj.model)
        model = self.model(model_name, f"{path}.model")
        if model is not None:
            obj.model = model_name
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
        tex = self.table(self.sub(d, "textures", path), f"{path}.textures", TEXTURE_ROLES)
        for role in TEXTURE_ROLES:
            if role in tex:
                v = self.path_value(tex[role], f"{path}.textures.{role}", ("auto", "none"))
                if v is None:
                    continue
                problem = image_problem(v) if v not in ("auto", "none") else None
                if problem == "no such file":
                    self.error(f"{path}.textures.{role}", f"no such image file: {tex[role]!r}")
                elif problem:
                    self.error(f"{path}.textures.{role}", f"{tex[role]!r}: {problem}")
                if role == "normal" and v == "auto":
                    self.error(f"{path}.textures.normal", "expected 'none' or an image file")
                obj.textures[role] = None if v == "none" else v
        return obj if len(self.errors) == n_before else None


def scene_from_toml(
    text: str,
    registry=None,
    source: str = "<string>",
    base: Path | None = None,
    sessions: bool = False,
) -> Scene:
    """Parse and validate a scene file's text.

    Parameters
    ----------
    text : str
        The TOML text.
    registry : Registry, optional
        Where model names are looked up (default: the default registry).
    source : str
        The file's name, for the error.
    base : Path, optional
        The folder that file names in it are relative to.
    sessions : bool
        Also accept the app's first session format.

    Returns
    -------
    Scene

    Raises
    ------
    SessionError
        Listing every problem (with its key path and line), not only the first.

    Examples
    --------
    >>> scene = scene_from_toml('''
    ... [vislight]
    ... format = "scene"
    ... version = 1
    ... [[objects]]
    ... mesh = "sphere"
    ... model = "phong"
    ... ''')
    >>> scene.objects[0].model, len(scene.lights)
    ('phong', 0)
    """
    if sessions and not text.strip():
        raise SessionError(source, ["the file is empty (not a vislight session or scene file)"])
    data = parse_toml(text, source)
    head = data.get("vislight")
    if sessions and "vislight" not in data:
        raise SessionError(
            source, ["not a vislight session or scene file: it has no [vislight] table"]
        )
    if sessions and not (isinstance(head, dict) and head.get("format") == "scene"):
        return read_legacy_session(text, data, registry, base, source)
    return SceneReader(text, registry, base).read_scene(data, source)


_KINDS = {
    stat.S_IFDIR: "a folder",
    stat.S_IFIFO: "a FIFO",
    stat.S_IFCHR: "a character device",
    stat.S_IFBLK: "a block device",
    stat.S_IFSOCK: "a socket",
}


def read_bounded(
    path: str | os.PathLike, limit: int, error: Callable[[str], Exception] = OSError
) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes, read without blocking.

    The file is opened with ``O_NONBLOCK`` (a FIFO does not hang the open), checked to be a
    regular file on the open descriptor (``fstat``: a symlink to ``/dev/zero`` is a
    character device), and at most ``limit + 1`` bytes are read (a file that grows while
    read is still bounded).

    Parameters
    ----------
    path : path
        The file.
    limit : int
        The most bytes accepted.
    error : callable, optional
        Makes the exception raised from one line (default :class:`OSError`).

    Returns
    -------
    bytes

    Raises
    ------
    Exception
        ``error(line)``: no such file, not a regular file (a folder, a FIFO, a device),
        larger than ``limit``, or unreadable.

    Examples
    --------
    >>> read_bounded("/dev/zero", 10)
    Traceback (most recent call last):
    ...
    OSError: cannot read the file: not a regular file (a character device)
    """
    why = _read_problem(path, limit)
    if isinstance(why, str):
        raise error(why)
    return why


def _read_problem(path: str | os.PathLike, limit: int) -> bytes | str:
    """:func:`read_bounded`'s bytes, or why not."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        return f"cannot read the file: {exc.strerror or exc}"
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            kind = _KINDS.get(stat.S_IFMT(st.st_mode), "not a file")
            return f"cannot read the file: not a regular file ({kind})"
        too_large = f"; vislight reads files of at most {limit} bytes"
        if st.st_size > limit:
            return f"the file is {st.st_size} bytes{too_large}"
        chunks, n = [], 0
        while n <= limit:
            chunk = os.read(fd, min(1 << 20, limit + 1 - n))
            if not chunk:
                break
            chunks.append(chunk)
            n += len(chunk)
        return f"the file is over {limit} bytes{too_large}" if n > limit else b"".join(chunks)
    except OSError as exc:
        return f"cannot read the file: {exc.strerror or exc}"
    finally:
        os.close(fd)


def load_scene(path: str | os.PathLike, registry=None, sessions: bool = False) -> Scene:
    """Read a scene file (relative file names in it are relative to its folder).

    Parameters
    ----------
    path : path
        The file (UTF-8 TOML).
    registry : Registry, optional
        Where model names are looked up (default: the default registry).
    sessions : bool
        Also accept the app's first session format.

    Returns
    -------
    Scene

    Raises
    ------
    SessionError
        The file cannot be read, is too large or not UTF-8, or has problems (each listed).
    """
    path = Path(path)
    raw = read_bounded(path, MAX_SCENE_FILE_BYTES, lambda why: SessionError(str(path), [why]))
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise SessionError(
            str(path),
            [f"line {line}: byte 0x{raw[exc.start]:02x} is not UTF-8 (TOML files are UTF-8)"],
        ) from None
    return scene_from_toml(text, registry, source=str(path), base=path.parent, sessions=sessions)
