"""The option groups the commands share, and what each one's values make: ``--plugins``
(the registry), the scene, light and camera options of ``render`` and ``compare`` (the scene)
and the environment options (the environment).

An option group is added to a parser by its ``add_*`` function and read back by its
``*_from_args`` function (:func:`load_registry` for ``--plugins``); a bad value is a
:class:`~vislight.cli.errors.CliError` naming its option.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from vislight.cli.errors import CliError
from vislight.cli.values import MAX_SAMPLES, colour, floats, positive_int, split_sets
from vislight.models import Registry, default_registry
from vislight.models.guard import CALL_TIMEOUT, IMPORT_TIMEOUT, TIMEOUT_ENV, set_timeout
from vislight.models.plugins import load_plugins
from vislight.scene.document import DISPLAY_TRANSFORMS, PROJECTIONS, VIEWS, Scene
from vislight.scene.environment import Environment, parse_environment
from vislight.scene.images import image_problem
from vislight.scene.lights import LIGHT_KINDS, Light
from vislight.scene.limits import scene_value_problems

__all__ = [
    "add_plugins_option",
    "add_scene_options",
    "add_environment_options",
    "add_display_option",
    "load_registry",
    "scene_from_args",
    "environment_from_args",
    "option_for",
]


def add_plugins_option(p: argparse.ArgumentParser, default: Any = argparse.SUPPRESS) -> None:
    """``--plugins DIR`` (repeatable) and ``--plugin-timeout SECONDS``.

    A command's default is :data:`argparse.SUPPRESS`, so that ``vislight --plugins DIR
    COMMAND`` (the top-level option, default ``[]``) keeps its value.
    """
    p.add_argument(
        "--plugins",
        action="append",
        default=default,
        metavar="DIR",
        help="also load model plugins from the .py files in DIR (repeatable)",
    )
    p.add_argument(
        "--plugin-timeout",
        type=plugin_seconds,
        default=None if default is not argparse.SUPPRESS else default,
        metavar="SECONDS",
        help=f"time budget of a plugin's import and of each call of its NumPy twin (default "
        f"{IMPORT_TIMEOUT:g} s and {CALL_TIMEOUT:g} s, ${TIMEOUT_ENV}; 0: none)",
    )


def plugin_seconds(text: str) -> float:
    """``--plugin-timeout``'s value: 0 or more seconds, at most a day."""
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not 0 <= value <= 86400:
        raise argparse.ArgumentTypeError(f"expected 0 to 86400 seconds, got {text!r}")
    return value


def add_scene_options(p: argparse.ArgumentParser, model_option: bool = True) -> None:
    """``--plugins`` and the scene, light and camera options of ``render`` and ``compare``."""
    add_plugins_option(p)
    _add_object_options(p, model_option)
    _add_light_options(p)
    add_environment_options(p)
    _add_camera_options(p)


#: What ``--display`` says of each transform.
DISPLAY_HELP = (
    "the display transform of the PNG files: srgb, the sRGB curve (IEC 61966-2-1), as image "
    "viewers show a linear render; linear, the values clamped to [0, 1] (the thesis's "
    "pictures); filmic, the ACES filmic curve (Narkowicz's fit) then sRGB, highlights rolled "
    "off. --raw and every figure stay linear"
)


def add_display_option(
    p: argparse.ArgumentParser, default: str | None = "srgb", help: str | None = None
) -> None:
    """``--display srgb|linear|filmic``: the display transform of the PNGs written (default:
    ``default``; :mod:`vislight.shaders.display`)."""
    text = help or f"{DISPLAY_HELP} (default: %(default)s: a PNG written without it is sRGB)"
    p.add_argument("--display", choices=DISPLAY_TRANSFORMS, default=default, help=text)


def _add_object_options(p: argparse.ArgumentParser, model_option: bool) -> None:
    """The ``scene`` group: the mesh, its model (``model_option``), ``--set`` and textures."""
    g = p.add_argument_group("scene")
    g.add_argument(
        "--mesh",
        default="torus",
        metavar="NAME|PATH",
        help="built-in object (sphere, planet, cube, rock, torus, plane) or a mesh file "
        "(OBJ, PLY, STL, OFF, GLB, glTF) (default: %(default)s)",
    )
    if model_option:
        g.add_argument(
            "--model",
            default="lambert",
            metavar="NAME",
            help="lighting model, see 'vislight models' (default: %(default)s)",
        )
    g.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="PARAM=VALUE",
        help="set a model parameter or a material colour ka, kd, ks (repeatable); a colour "
        "takes one grey value or R,G,B; e.g. --set sigma=0.3 --set kd=1,0.5,0.2",
    )
    g.add_argument(
        "--diffuse-texture",
        default="auto",
        metavar="FILE|auto|none",
        help="diffuse texture image; 'auto' uses the mesh's own (planet) (default: %(default)s)",
    )
    g.add_argument(
        "--specular-texture",
        default="auto",
        metavar="FILE|auto|none",
        help="specular map image; 'auto' uses the mesh's own (planet) (default: %(default)s)",
    )


def _add_light_options(p: argparse.ArgumentParser) -> None:
    """The ``light`` group: the one light's kind, placement, colour, fall-off; ambient."""
    lg = p.add_argument_group("light")
    lg.add_argument(
        "--light",
        default="point",
        choices=(*LIGHT_KINDS, "none"),
        help="light kind; none: no light (the environment alone) (default: %(default)s)",
    )
    lg.add_argument(
        "--light-pos",
        metavar="X,Y,Z",
        help="world position of a point or spot light (default: above, left of and in "
        "front of the mesh at three times its radius)",
    )
    lg.add_argument(
        "--light-dir",
        metavar="X,Y,Z",
        help="world direction from the surface towards the light (directional: default "
        "-0.5,0.6,0.65; spot: default aims at the mesh centre)",
    )
    lg.add_argument(
        "--light-color",
        default="1,1,1",
        metavar="R,G,B",
        help="light colour, linear (default: %(default)s)",
    )
    lg.add_argument(
        "--light-specular-color",
        metavar="R,G,B",
        help="specular light colour Is if it differs from the light colour",
    )
    lg.add_argument(
        "--light-intensity",
        type=float,
        default=1.0,
        metavar="F",
        help="light intensity, multiplies the colour (default: %(default)s)",
    )
    lg.add_argument(
        "--light-cutoff",
        type=float,
        default=30.0,
        metavar="DEG",
        help="spot cut-off half-angle, 0-90 degrees (default: %(default)s)",
    )
    lg.add_argument(
        "--light-exponent",
        type=float,
        default=1.0,
        metavar="E",
        help="spot angular fall-off exponent (default: %(default)s)",
    )
    lg.add_argument(
        "--light-attenuation",
        default="1,0,0",
        metavar="C,L,Q",
        help="distance attenuation 1/(C + L d + Q d^2); 1,0,0 is none (default: %(default)s)",
    )
    lg.add_argument(
        "--ambient",
        default="0.1",
        metavar="F|R,G,B",
        help="ambient light intensity Ia (default: %(default)s)",
    )
    lg.add_argument(
        "--no-markers", action="store_true", help="do not draw spheres at point and spot lights"
    )


def _add_camera_options(p: argparse.ArgumentParser) -> None:
    """The ``camera and output`` group: the camera preset, projection and image size."""
    cg = p.add_argument_group("camera and output")
    cg.add_argument(
        "--view",
        default="front",
        choices=VIEWS,
        help="camera preset; front: on +z looking at the mesh centre, up +y (default: %(default)s)",
    )
    cg.add_argument(
        "--projection",
        default="perspective",
        choices=PROJECTIONS,
        help="camera projection (default: %(default)s)",
    )
    cg.add_argument(
        "--size",
        default="800x600",
        metavar="W[xH]",
        help="image size in pixels (default: %(default)s)",
    )


def add_environment_options(p: argparse.ArgumentParser, samples: bool = True) -> None:
    """``--environment`` and its intensity, rotation and background, and ``--samples``."""
    eg = p.add_argument_group("environment")
    eg.add_argument(
        "--environment",
        metavar="FILE|constant:R[,G,B]|sky",
        help="light from every direction: a lat-long .hdr/.exr image (linear radiance), a "
        "constant radiance or the built-in sky (orientation as Mitsuba's envmap, "
        "see docs/environment.md); replaces the scene file's [environment]",
    )
    eg.add_argument(
        "--environment-intensity",
        type=float,
        default=None,
        metavar="F",
        help="multiplies the environment's radiance (default: 1, or the file's)",
    )
    eg.add_argument(
        "--environment-rotate",
        type=float,
        default=None,
        metavar="DEG",
        help="turns the environment about the up axis +y (default: 0, or the file's)",
    )
    eg.add_argument("--environment-background", action="store_true",
                    help="draw the environment behind the objects")  # fmt: skip
    if samples:
        eg.add_argument(
            "--samples",
            type=int,
            default=256,
            metavar="N",
            help="environment samples per pixel of a Monte Carlo object: the image is the "
            "estimate of N samples (default: %(default)s)",
        )


def environment_from_args(
    args: argparse.Namespace, current: Environment | None = None
) -> Environment | None:
    """The environment of ``--environment`` and its options over ``current`` (a scene file's):
    ``--environment`` alone replaces the map and keeps ``current``'s intensity, rotation and
    background; each other option overrides its field. A bad value is a :class:`CliError`
    naming its option."""
    spec = getattr(args, "environment", None)
    changes = {
        "intensity": (getattr(args, "environment_intensity", None), "--environment-intensity"),
        "rotate": (getattr(args, "environment_rotate", None), "--environment-rotate"),
        "background": (getattr(args, "environment_background", False) or None,
                       "--environment-background"),
    }  # fmt: skip
    positive_int(getattr(args, "samples", None), "--samples", MAX_SAMPLES)
    if spec is None and current is None:
        if any(value is not None for value, _ in changes.values()):
            raise CliError("--environment-intensity/-rotate/-background need --environment")
        return None
    try:
        env = parse_environment(spec) if spec is not None else current
        if spec is not None and current is not None:
            env = env.with_(intensity=current.intensity, rotate=current.rotate,
                            background=current.background)  # fmt: skip
    except ValueError as exc:
        raise CliError(f"--environment: {exc}") from None
    for name, (value, option) in changes.items():
        if value is not None:
            try:
                env = env.with_(**{name: value})
            except ValueError as exc:
                raise CliError(f"{option}: {exc}") from None
    return env


def load_registry(args: argparse.Namespace | None = None) -> Registry:
    """The process-wide registry with the ``--plugins`` folders of ``args`` loaded.

    Prints one ``vislight: warning:`` line on stderr per ``--plugins`` folder that does
    not exist and per model plugin that could not be used. The per-user plugin folder
    is the app's, not the command line's.
    """
    set_timeout(getattr(args, "plugin_timeout", None))  # before any plugin is imported
    reg = default_registry()
    folders = getattr(args, "plugins", None)
    if folders:
        for warning in load_plugins(reg, folders, user=False).warnings:
            print(f"vislight: warning: {warning}", file=sys.stderr)
    for err in reg.errors:
        print(f"vislight: warning: {err}", file=sys.stderr)
    return reg


def scene_from_args(args: argparse.Namespace, model_name: str, reg: Registry) -> Scene:
    """The scene of the scene, light and camera options (:func:`add_scene_options`)."""
    model = reg.get(model_name)
    params, material = split_sets(model, args.set)
    model.resolve(params)
    environment = environment_from_args(args)
    if args.light == "none" and environment is None:
        print("vislight: warning: --light none without --environment: only the ambient term "
              "lights the object", file=sys.stderr)  # fmt: skip
    kw: dict[str, Any] = {
        "kind": "point" if args.light == "none" else args.light,
        "color": colour(args.light_color, "--light-color"),
        "intensity": args.light_intensity,
        "cutoff": args.light_cutoff,
        "exponent": args.light_exponent,
        "attenuation": floats(args.light_attenuation, 3, "--light-attenuation"),
    }
    if args.light_pos:
        kw["position"] = floats(args.light_pos, 3, "--light-pos")
    if args.light_dir:
        kw["direction"] = floats(args.light_dir, 3, "--light-dir")
    elif args.light == "spot":
        kw["direction"] = None
    if args.light_specular_color:
        kw["specular_color"] = colour(args.light_specular_color, "--light-specular-color")
    ambient = colour(args.ambient, "--ambient")
    if min(ambient) < 0:
        raise CliError(f"--ambient must not be negative, got {args.ambient!r}")

    def tex(v: str, option: str):
        if v.lower() in ("none", "auto"):
            return None if v.lower() == "none" else "auto"
        problem = image_problem(v)
        if problem:
            raise CliError(f"{option}: cannot use {v!r}: {problem}")
        return v

    scene = Scene.single(
        mesh=args.mesh,
        model=model_name,
        params=params,
        material=material,
        lights=[] if args.light == "none" else [Light(**{**kw, "kind": args.light})],
        ambient=ambient,
        diffuse_texture=tex(args.diffuse_texture, "--diffuse-texture"),
        specular_texture=tex(args.specular_texture, "--specular-texture"),
        view=args.view,
        projection=args.projection,
        name=Path(str(args.mesh)).stem or "object",
    )
    scene.environment = environment
    problems = scene_value_problems(scene)
    if problems:
        raise CliError(f"{option_for(problems[0].path)}: {problems[0].message}")
    return scene


#: The options of :func:`add_scene_options` by the key path of what they set.
_OPTIONS = {
    "scene.ambient": "--ambient",
    "lights.0.intensity": "--light-intensity",
    "lights.0.color": "--light-color",
    "lights.0.specular_color": "--light-specular-color",
    "lights.0.position": "--light-pos",
    "lights.0.direction": "--light-dir",
    "lights.0.attenuation": "--light-attenuation",
    "lights.0.exponent": "--light-exponent",
    "environment.intensity": "--environment-intensity",
    "environment.rotate": "--environment-rotate",
    "environment.constant": "--environment",
}


def option_for(path: str) -> str:
    """The option of :func:`add_scene_options` that sets the scene value at key ``path``
    (``lights.0.intensity``: ``--light-intensity``; ``objects.0.material.kd``: ``--set kd``)."""
    if path in _OPTIONS:
        return _OPTIONS[path]
    for table in ("objects.0.material.", "objects.0.params.", "views.left.params."):
        if path.startswith(table):
            return f"--set {path[len(table) :]}"
    return path
