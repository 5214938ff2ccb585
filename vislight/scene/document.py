"""The scene document: objects, lights, ambient light, background, camera and the app's views.

One document serves the command line, the renderers and the app. A scene
file is this document as TOML (:mod:`vislight.scene.reading`,
:mod:`vislight.scene.writing`)::

    [vislight]
    format = "scene"
    version = 1                   # 2 when the file has a [views] table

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
    smooth_normals = 30.0         # optional, a mesh file without normals: crease angle or false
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

    [environment]                 # optional: light from every direction (scene/environment.py)
    file = "studio.exr"           # a lat-long .hdr/.exr, or constant = [r, g, b], or sky = true
    intensity = 1.0
    rotate = 0.0                  # degrees about +y
    background = false

    [views]                       # optional (version 2): the app's two views
    object = "planet"             # the object whose model the two views compare
    linked = true                 # one camera
    exposure = 1.0                # the views' display: the colour shown is the colour times it
    mark_clipped = false          # mark pixels clipped on screen
    display = "srgb"              # the display transform: srgb, linear or filmic (the three
                                  # written only where not the default)
    [views.left]                  # the left view: the compared object's own model and values
    model = "minnaert"
    [views.left.params]
    k = 0.8
    [views.right]
    model = "lambert"

The app's session is this document with its :class:`Views`. The compared
object carries the left view's model and values (there is no other copy of
them), so ``vislight scene render session.toml`` draws what the left view
shows; :meth:`Scene.for_side` gives the document as the right view shows it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vislight.scene.assets import BUILTIN_MESHES, BUILTIN_TEXTURES
from vislight.scene.environment import Environment
from vislight.scene.lights import Light
from vislight.scene.transform import IDENTITY, Transform, check_transform, transform_matrix

__all__ = [
    "VIEWS",
    "PROJECTIONS",
    "SIDES",
    "TEXTURE_ROLES",
    "SCENE_VERSION",
    "DEFAULT_ATTENUATION",
    "DEFAULT_RIGHT_MODEL",
    "CREASE_ANGLE",
    "SMOOTH_BY_DEFAULT",
    "check_smooth_normals",
    "DISPLAY_TRANSFORMS",
    "DEFAULT_DISPLAY",
    "SceneObject",
    "ViewState",
    "Views",
    "Scene",
]

#: Camera presets: ``front`` on +z looking at the scene centre, up +y; ``side`` on +x;
#: ``top`` on +y, up -z; ``iso`` on (1, 1, 1).
VIEWS = ("front", "side", "top", "iso")
PROJECTIONS = ("perspective", "ortho")
#: The app's two views.
SIDES = ("left", "right")
TEXTURE_ROLES = ("diffuse", "specular", "normal")
#: Version 2 added the optional ``[views]`` table; version 1 files read unchanged.
SCENE_VERSION = 2
#: Attenuation of ``attenuation = true``: (constant, linear, quadratic).
DEFAULT_ATTENUATION = (1.0, 0.09, 0.032)
#: The right view's model where a document has no views yet (the app's default comparison).
DEFAULT_RIGHT_MODEL = "oren-nayar"
#: The crease angle (degrees) of smooth normals where none is given: edges whose faces meet at
#: more than this stay sharp.
CREASE_ANGLE = 30.0
#: Mesh files smoothed unless an object says otherwise (``smooth_normals`` absent): formats that
#: hold one normal per face and no shared vertices, so their own normals show every facet.
SMOOTH_BY_DEFAULT = (".stl",)


def check_smooth_normals(value: Any) -> float | bool | None:
    """An object's ``smooth_normals`` as the document holds it.

    Parameters
    ----------
    value : None, bool or number
        None: the file format's default (:data:`SMOOTH_BY_DEFAULT`); False: off; True: on at
        :data:`CREASE_ANGLE`; a number: on at that crease angle, in degrees (0 < angle <= 180).

    Returns
    -------
    float, False or None

    Raises
    ------
    ValueError
        Anything else.

    Examples
    --------
    >>> check_smooth_normals(True), check_smooth_normals(45), check_smooth_normals(False)
    (30.0, 45.0, False)
    """
    if value is None or value is False:
        return value
    if value is True:
        return CREASE_ANGLE
    if isinstance(value, (int, float, np.integer, np.floating)) and 0.0 < float(value) <= 180.0:
        return float(value)
    raise ValueError(
        f"smooth_normals: expected false, true or a crease angle in degrees (0 < angle <= 180), "
        f"got {value!r}"
    )


#: The views' display transforms (:mod:`vislight.shaders.display`: sRGB, linear, ACES filmic).
DISPLAY_TRANSFORMS = ("srgb", "linear", "filmic")
#: The display transform of a view, a session and a PNG file unless told otherwise.
DEFAULT_DISPLAY = "srgb"


def _default_textures() -> dict[str, Any]:
    return {"diffuse": "auto", "specular": "auto", "normal": None}


def _plain(value: Any) -> Any:
    """Tuples as lists, for TOML and JSON."""
    return list(value) if isinstance(value, (tuple, list)) else value


@dataclass
class SceneObject:
    """One object: a mesh, its transform, its lighting model with values, material and textures.

    Parameters
    ----------
    name : str
        Unique within the scene.
    mesh : str or MeshData
        A built-in name (:data:`~vislight.scene.assets.BUILTIN_MESHES`), a mesh
        file path, or a mesh built in code (:class:`vislight.render.meshes.MeshData`;
        such a scene cannot be saved).
    model : str or LightingModel subclass
        A registered model name (or a model class built in code, which cannot be saved).
    params, material : dict
        Model parameter values and ``ka``/``kd``/``ks`` (defaults fill the rest).
    translate, rotate, scale : (x, y, z)
        The object-to-world transform: scale, then rotate about x, y and z
        (degrees, in that order), then translate.
    textures : dict
        By role (``diffuse``, ``specular``, ``normal``): an image path,
        ``"auto"`` (the built-in object's own) or None.
    smooth_normals : None, False or float
        For a mesh file without vertex normals: the crease angle in degrees of the normals
        computed for it (smooth across edges whose faces meet at less than it), False for the
        faces' own normals averaged at shared vertices, None (the default) for the format's
        choice: smooth at :data:`CREASE_ANGLE` for STL (:data:`SMOOTH_BY_DEFAULT`), off for the
        rest. A file's own normals and the built-in objects' are always used as they are.
    """

    name: str = "object"
    mesh: Any = "torus"
    model: str = "lambert"
    params: dict[str, Any] = field(default_factory=dict)
    material: dict[str, Any] = field(default_factory=dict)
    translate: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotate: tuple[float, float, float] = (0.0, 0.0, 0.0)
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    textures: dict[str, Any] = field(default_factory=_default_textures)
    smooth_normals: float | bool | None = None

    @property
    def crease_angle(self) -> float | None:
        """The crease angle its mesh file's missing normals are computed with, or None (off,
        or a built-in object: exact normals of its own).

        Examples
        --------
        >>> SceneObject(mesh="part.stl").crease_angle, SceneObject(mesh="part.obj").crease_angle
        (30.0, None)
        >>> SceneObject(mesh="part.obj", smooth_normals=60.0).crease_angle
        60.0
        """
        if not isinstance(self.mesh, str) or self.mesh in BUILTIN_MESHES:
            return None
        if self.smooth_normals is None:
            return CREASE_ANGLE if self.mesh.lower().endswith(SMOOTH_BY_DEFAULT) else None
        return None if self.smooth_normals is False else float(self.smooth_normals)

    @property
    def transform(self) -> Transform:
        """``(translate, rotate, scale)``."""
        return (tuple(self.translate), tuple(self.rotate), tuple(self.scale))

    def with_transform(self, transform: Any) -> SceneObject:
        """A copy placed by ``transform``.

        Parameters
        ----------
        transform : (translate, rotate, scale)
            As :attr:`transform` gives it; ``scale`` may be one number.

        Returns
        -------
        SceneObject

        Raises
        ------
        ValueError
            A bad transform (the message names the problem).

        Examples
        --------
        >>> SceneObject().with_transform(((0, 1, 0), (0, 90, 0), 2.0)).scale
        (2.0, 2.0, 2.0)
        """
        t, r, s = check_transform(transform)
        return dataclasses.replace(self.copy(), translate=t, rotate=r, scale=s)

    def matrix(self) -> np.ndarray:
        """The 4x4 object-to-world matrix."""
        return transform_matrix(self.translate, self.rotate, self.scale)

    @property
    def placed(self) -> bool:
        """Whether the transform is not the identity."""
        return self.transform != IDENTITY

    def has_texture(self, role: str) -> bool:
        """Whether the texture of ``role`` resolves to an image.

        Parameters
        ----------
        role : str
            One of :data:`TEXTURE_ROLES`.

        Returns
        -------
        bool
            ``"auto"`` is the built-in object's own texture, if it has one.
        """
        spec = self.textures.get(role)
        if spec is None or spec == "none":
            return False
        if spec == "auto":
            return isinstance(self.mesh, str) and role in BUILTIN_TEXTURES.get(self.mesh, {})
        return True

    def copy(self) -> SceneObject:
        """A copy whose dicts can be changed freely (a mesh built in code is shared)."""
        return dataclasses.replace(
            self,
            params=dict(self.params),
            material=dict(self.material),
            textures=dict(self.textures),
        )

    def to_dict(self) -> dict[str, Any]:
        """The ``[[objects]]`` table (``smooth_normals`` only where it is set)."""
        smooth = {} if self.smooth_normals is None else {"smooth_normals": self.smooth_normals}
        return {
            "name": self.name,
            "mesh": str(self.mesh) if not isinstance(self.mesh, str) else self.mesh,
            **smooth,
            "model": self.model if isinstance(self.model, str) else self.model.name,
            "params": {k: _plain(v) for k, v in self.params.items()},
            "material": {k: _plain(v) for k, v in self.material.items()},
            "transform": {
                "translate": list(self.translate),
                "rotate": list(self.rotate),
                "scale": list(self.scale),
            },
            "textures": {
                r: "none" if self.textures.get(r) is None else str(self.textures[r])
                for r in TEXTURE_ROLES
            },
        }

    @property
    def builtin(self) -> bool:
        """Whether the mesh is a built-in object (:data:`~vislight.scene.assets.BUILTIN_MESHES`)."""
        return isinstance(self.mesh, str) and self.mesh in BUILTIN_MESHES


@dataclass
class ViewState:
    """A model and its parameter values (the right view's; the left view's are the compared
    object's own).

    Parameters
    ----------
    model : str
        A registered model name.
    params : dict
        Its parameter values (defaults fill the rest).
    """

    model: str
    params: dict[str, Any] = field(default_factory=dict)

    def copy(self) -> ViewState:
        """A copy whose ``params`` can be changed freely."""
        return ViewState(self.model, dict(self.params))


@dataclass
class Views:
    """The app's two views of a scene: the object they compare, the right view's model, whether
    their cameras are linked, and how they display their pictures. The left view shows the
    compared object with its own model.

    Parameters
    ----------
    object : str
        The name of the compared object.
    right : ViewState
        The right view's model and values (default: :data:`DEFAULT_RIGHT_MODEL`).
    linked : bool
        One camera for both views.
    exposure : float
        The display's exposure: the colour shown is the colour times it (neither it nor
        ``mark_clipped`` changes what is measured or written to image files).
    mark_clipped : bool
        Whether pixels clipped on screen are marked.
    display : str
        The display transform the views show the colour through after the exposure (one of
        :data:`DISPLAY_TRANSFORMS`; :mod:`vislight.shaders.display`).
    """

    object: str
    right: ViewState = field(default_factory=lambda: ViewState(DEFAULT_RIGHT_MODEL))
    linked: bool = True
    exposure: float = 1.0
    mark_clipped: bool = False
    display: str = DEFAULT_DISPLAY

    def copy(self) -> Views:
        """A copy whose parts can be changed freely."""
        return Views(self.object, self.right.copy(), self.linked, self.exposure,
                     self.mark_clipped, self.display)  # fmt: skip


def _default_objects() -> list[SceneObject]:
    return [SceneObject()]


def _default_lights() -> list[Light]:
    return [Light(kind="point")]


def _default_camera() -> dict[str, Any]:
    return {"view": "front", "projection": "perspective"}


@dataclass
class Scene:
    """A whole scene; see the module docstring for its file format.

    Parameters
    ----------
    objects : list of SceneObject
        At least one; names unique.
    lights : list of Light
        Shared by every object; positions of ``None`` are placed automatically
        around the scene (:meth:`vislight.scene.lights.Light.resolved`).
    ambient, background : (r, g, b)
        Ambient light ``Ia`` and background colour.
    camera : dict
        A preset ``{"view": ..., "projection": ...}`` (:data:`VIEWS`,
        :data:`PROJECTIONS`) or an explicit camera (``position``,
        ``focal_point``, ``view_up``, ``view_angle``, ``parallel``,
        ``parallel_scale``).
    views : Views or None
        The app's two views (``[views]``).
    environment : Environment or None
        Light from every direction (``[environment]``, :mod:`vislight.scene.environment`).
    """

    objects: list[SceneObject] = field(default_factory=_default_objects)
    lights: list[Light] = field(default_factory=_default_lights)
    ambient: tuple[float, float, float] = (0.1, 0.1, 0.1)
    background: tuple[float, float, float] = (0.0, 0.0, 0.0)
    camera: dict[str, Any] = field(default_factory=_default_camera)
    views: Views | None = None
    environment: Environment | None = None

    @classmethod
    def single(
        cls,
        mesh: Any = "torus",
        model: str = "lambert",
        params: dict[str, Any] | None = None,
        material: dict[str, Any] | None = None,
        lights: list[Light] | None = None,
        ambient: Any = 0.1,
        diffuse_texture: Any = "auto",
        specular_texture: Any = "auto",
        normal_texture: Any = None,
        view: str = "front",
        projection: str = "perspective",
        name: str = "object",
    ) -> Scene:
        """A scene of one untransformed object (what ``vislight render`` draws).

        Parameters
        ----------
        mesh, model, params, material, name
            The object's (:class:`SceneObject`).
        lights : list of Light, optional
            Default: one point light, placed automatically.
        ambient : float or (r, g, b)
            Ambient light ``Ia``; one number is a grey.
        diffuse_texture, specular_texture, normal_texture : str or None
            The object's textures: an image path, ``"auto"`` or None.
        view, projection : str
            The camera preset (:data:`VIEWS`, :data:`PROJECTIONS`).

        Returns
        -------
        Scene

        Raises
        ------
        ValueError
            An unknown view or projection.

        Examples
        --------
        >>> scene = Scene.single("sphere", "oren-nayar", {"sigma": 0.5}, ambient=0.2)
        >>> scene.subject.model, scene.ambient, scene.camera["view"]
        ('oren-nayar', (0.2, 0.2, 0.2), 'front')
        """
        if view not in VIEWS:
            raise ValueError(f"unknown view {view!r} (expected {', '.join(VIEWS)})")
        if projection not in PROJECTIONS:
            raise ValueError(
                f"unknown projection {projection!r} (expected {', '.join(PROJECTIONS)})"
            )
        amb = ambient if isinstance(ambient, (tuple, list)) else (ambient,) * 3
        obj = SceneObject(
            name=name,
            mesh=mesh,
            model=model,
            params=dict(params or {}),
            material=dict(material or {}),
            textures={
                "diffuse": diffuse_texture,
                "specular": specular_texture,
                "normal": normal_texture,
            },
        )
        return cls(
            objects=[obj],
            lights=list(lights) if lights is not None else _default_lights(),
            ambient=tuple(float(c) for c in amb),
            camera={"view": view, "projection": projection},
        )

    # ------------------------------------------------------------------
    # The compared object and the views
    def subject_index(self) -> int:
        """Index of the object the views compare (``views.object``; the first one without)."""
        if self.views is not None:
            for i, o in enumerate(self.objects):
                if o.name == self.views.object:
                    return i
        return 0

    @property
    def subject(self) -> SceneObject:
        """The object the views compare."""
        return self.objects[self.subject_index()]

    def view(self, side: str) -> SceneObject | ViewState:
        """What ``side`` shows on the compared object.

        Parameters
        ----------
        side : str
            ``"left"`` or ``"right"`` (:data:`SIDES`).

        Returns
        -------
        SceneObject or ViewState
            Its ``.model`` and ``.params``: the compared object itself (left) or the right
            view's.

        Raises
        ------
        ValueError
            An unknown side, or the right side of a scene without views.
        """
        if side not in SIDES:
            raise ValueError(f"unknown view {side!r} (expected left or right)")
        if side == "left":
            return self.subject
        if self.views is None:
            raise ValueError("this scene has no [views] table")
        return self.views.right

    def for_side(self, side: str) -> Scene:
        """The scene as the app's ``side`` view shows it.

        Parameters
        ----------
        side : str
            ``"left"`` or ``"right"``.

        Returns
        -------
        Scene
            A copy whose compared object has that view's model and values; the scene itself
            for the left view or a scene without views.

        Examples
        --------
        >>> scene = Scene.single(model="phong").with_views(right="ward")
        >>> scene.subject.model, scene.for_side("right").subject.model
        ('phong', 'ward')
        """
        if side == "left" or self.views is None:
            return self
        out = self.copy()
        i = out.subject_index()
        right = self.views.right
        out.objects[i] = dataclasses.replace(
            out.objects[i], model=right.model, params=dict(right.params)
        )
        return out

    def with_views(self, right: str = DEFAULT_RIGHT_MODEL, linked: bool = True) -> Scene:
        """This scene with views, if it has none.

        Parameters
        ----------
        right : str
            The right view's model.
        linked : bool
            One camera for both views.

        Returns
        -------
        Scene
            The scene itself if it has views, else a copy whose views compare the first object,
            its own model on the left and ``right`` on the right.
        """
        if self.views is not None:
            return self
        out = self.copy()
        out.views = Views(out.objects[0].name, ViewState(right), linked)
        return out

    def object_index(self, name: str) -> int:
        """Index of the object called ``name``.

        Parameters
        ----------
        name : str
            An object's name.

        Returns
        -------
        int

        Raises
        ------
        ValueError
            No object has that name.
        """
        for i, o in enumerate(self.objects):
            if o.name == name:
                return i
        raise ValueError(f"no object named {name!r} in this scene")

    def unique_name(self, base: str) -> str:
        """``base``, or ``base2``, ``base3``... whichever no object has.

        Examples
        --------
        >>> Scene().unique_name("object"), Scene().unique_name("planet")
        ('object2', 'planet')
        """
        names = {o.name for o in self.objects}
        if base not in names:
            return base
        return next(f"{base}{k}" for k in range(2, 10**6) if f"{base}{k}" not in names)

    # ------------------------------------------------------------------
    @property
    def casts_shadows(self) -> bool:
        """Whether the scene calls for shadows: a light casts them and an object can shade
        another."""
        return any(light.casts_shadows for light in self.lights) and len(self.objects) > 1

    def copy(self) -> Scene:
        """A copy whose parts can be changed freely (lights are immutable; meshes built in code
        are shared)."""
        return Scene(
            objects=[o.copy() for o in self.objects],
            lights=list(self.lights),
            ambient=tuple(self.ambient),
            background=tuple(self.background),
            camera=dict(self.camera),
            views=self.views.copy() if self.views is not None else None,
            environment=self.environment,
        )

    # ------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The scene file's tables (:func:`vislight.scene.writing.scene_to_toml` writes them)."""
        lights = []
        for light in self.lights:
            d = {k: v for k, v in light.to_dict().items() if v is not None}
            d["attenuation"] = list(light.attenuation) if light.attenuated else False
            if light.kind == "directional":
                d.pop("attenuation")
            d["casts_shadows"] = light.casts_shadows
            lights.append(d)
        out: dict[str, Any] = {
            # Version 1 where it says all (older vislight reads it); 2 only for the [views] table.
            "vislight": {"format": "scene", "version": 2 if self.views is not None else 1},
            "scene": {"ambient": list(self.ambient), "background": list(self.background)},
            "camera": {k: _plain(v) for k, v in self.camera.items()},
            "objects": [o.to_dict() for o in self.objects],
            "lights": lights,
        }
        if self.environment is not None:
            out["environment"] = self.environment.to_dict()
        if self.views is not None:
            subject = self.subject
            out["views"] = {
                "object": self.views.object,
                "linked": self.views.linked,
                "left": {
                    "model": subject.model,
                    "params": {k: _plain(v) for k, v in subject.params.items()},
                },
                "right": {
                    "model": self.views.right.model,
                    "params": {k: _plain(v) for k, v in self.views.right.params.items()},
                },
            }
            # The display where it is not the default (sessions without it read unchanged).
            if self.views.exposure != 1.0:
                out["views"]["exposure"] = float(self.views.exposure)
            if self.views.mark_clipped:
                out["views"]["mark_clipped"] = True
            if self.views.display != DEFAULT_DISPLAY:
                out["views"]["display"] = self.views.display
        return out
