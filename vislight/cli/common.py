"""What the commands share: errors and exit codes, value parsing, option groups, outputs.

Every command module (:mod:`vislight.cli.models`, :mod:`~vislight.cli.render`,
:mod:`~vislight.cli.check`, :mod:`~vislight.cli.cost`, :mod:`~vislight.cli.scene`,
:mod:`~vislight.cli.app`) builds its parser and runs its command with these.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vislight.files import atomic_write, check_writable
from vislight.models import Registry, default_registry
from vislight.models.plugins import load_plugins
from vislight.models.schema import parse_value
from vislight.render.imageio import png_bytes
from vislight.render.offscreen import RenderResult
from vislight.scene.document import PROJECTIONS, VIEWS, Scene
from vislight.scene.environment import Environment, parse_environment
from vislight.scene.images import image_problem
from vislight.scene.lights import LIGHT_KINDS, Light
from vislight.scene.limits import MAX_IMAGE_SIDE, scene_value_problems
from vislight.scene.material import MATERIAL_PARAMS

__all__ = [
    "ProgressBar",
    "write_json_and_plot",
    "EXIT_ERROR",
    "EXIT_USAGE",
    "CliError",
    "floats",
    "colour",
    "size",
    "split_sets",
    "join_negative_values",
    "add_plugins_option",
    "add_scene_options",
    "add_environment_options",
    "environment_from_args",
    "load_registry",
    "scene_from_args",
    "option_for",
    "positive_int",
    "output_file",
    "output_folder",
    "write_file",
    "write_outputs",
    "warn_bad_pixels",
]

EXIT_ERROR = 1
EXIT_USAGE = 2


class CliError(Exception):
    """A user error: printed as one line, exit status 1."""


# ----------------------------------------------------------------------
# Value parsing
def floats(text: str, n: int, what: str) -> tuple[float, ...]:
    """``n`` comma-separated numbers; ``what`` (the option) names them in the error."""
    try:
        parts = tuple(float(s) for s in text.split(","))
    except ValueError:
        raise CliError(f"{what}: expected {n} comma-separated numbers, got {text!r}") from None
    if len(parts) != n:
        raise CliError(f"{what}: expected {n} comma-separated numbers, got {text!r}")
    return parts


def colour(text: str, what: str) -> tuple[float, float, float]:
    """A colour: one grey value or ``R,G,B``."""
    parts = text.split(",")
    if len(parts) == 1:
        (g,) = floats(text, 1, what)
        return (g, g, g)
    return floats(text, 3, what)  # type: ignore[return-value]


def size(text: str) -> tuple[int, int]:
    """``--size W`` or ``WxH`` in pixels, each 1..8192
    (:data:`~vislight.scene.limits.MAX_IMAGE_SIDE`)."""
    m = re.fullmatch(r"(\d+)(?:[xX](\d+))?", text.strip())
    if not m:
        raise CliError(f"--size: expected W or WxH in pixels, got {text!r}")
    w = int(m.group(1))
    h = int(m.group(2) or w)
    if not (1 <= w <= MAX_IMAGE_SIDE and 1 <= h <= MAX_IMAGE_SIDE):
        raise CliError(f"--size: {w}x{h} is outside 1..{MAX_IMAGE_SIDE} pixels")
    return w, h


def positive_int(value: int | None, option: str, most: int | None = None) -> int | None:
    """``value`` of an integer option that must be at least 1 (and at most ``most``)."""
    if value is None:
        return None
    if value < 1:
        raise CliError(f"{option} must be at least 1, got {value}")
    if most is not None and value > most:
        raise CliError(f"{option} must be at most {most}, got {value}")
    return value


def split_sets(model, sets: Sequence[str]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``--set NAME=VALUE`` into model parameters and material colours."""
    mparams = {p.name: p for p in model.all_params()}
    matparams = {p.name: p for p in MATERIAL_PARAMS}
    params: dict[str, Any] = {}
    material: dict[str, Any] = {}
    for item in sets:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise CliError(f"--set: expected PARAM=VALUE, got {item!r}")
        if name in mparams:
            params[name] = parse_value(mparams[name], value)
        elif name in matparams:
            material[name] = parse_value(matparams[name], value)
        else:
            known = ", ".join(list(mparams) + list(matparams))
            raise CliError(
                f"--set: model {model.name!r} has no parameter {name!r} (parameters: {known})"
            )
    return params, material


def join_negative_values(argv: Sequence[str], parser: argparse.ArgumentParser) -> list[str]:
    """Let ``--light-dir -0.6,0.1,0.55`` work: argparse would take the value for an option."""
    takes_value = set()
    for action in parser._actions:  # noqa: SLF001 - argparse offers no public API for this
        if action.option_strings and action.nargs != 0:
            takes_value.update(action.option_strings)
    for sub in parser._subparsers._group_actions if parser._subparsers else []:  # noqa: SLF001
        for p in sub.choices.values():
            for action in p._actions:  # noqa: SLF001
                if action.option_strings and action.nargs != 0:
                    takes_value.update(action.option_strings)
    out: list[str] = []
    i = 0
    argv = list(argv)
    while i < len(argv):
        tok = argv[i]
        if tok in takes_value and i + 1 < len(argv) and re.match(r"^-(\d|\.\d)", argv[i + 1]):
            out.append(f"{tok}={argv[i + 1]}")
            i += 2
            continue
        out.append(tok)
        i += 1
    return out


# ----------------------------------------------------------------------
# Option groups
def add_plugins_option(p: argparse.ArgumentParser, default: Any = argparse.SUPPRESS) -> None:
    """``--plugins DIR`` (repeatable).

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


def add_scene_options(p: argparse.ArgumentParser, model_option: bool = True) -> None:
    """``--plugins`` and the scene, light and camera options of ``render`` and ``compare``."""
    add_plugins_option(p)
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
    add_environment_options(p)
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
    positive_int(getattr(args, "samples", None), "--samples")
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


# ----------------------------------------------------------------------
# Set-up and outputs
def load_registry(args: argparse.Namespace | None = None) -> Registry:
    """The process-wide registry with the ``--plugins`` folders of ``args`` loaded.

    Prints one ``vislight: warning:`` line on stderr per ``--plugins`` folder that does
    not exist and per model plugin that could not be used. The per-user plugin folder
    is the app's, not the command line's.
    """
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


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc)


def output_file(path: str | None, option: str, suffix: str | None = None) -> Path | None:
    """The file an output option names, checked before any work is done.

    ``suffix`` is appended when the name lacks it (``--raw x`` writes ``x.npy``, as
    NumPy always has). Raises :class:`CliError` naming the option, the file and the
    problem: a folder, a missing or read-only folder above it.
    """
    if path is None:
        return None
    p = Path(path)
    if p.is_dir():
        raise CliError(f"{option}: {path} is a folder, not a file")
    if suffix and p.suffix != suffix:
        p = p.with_name(p.name + suffix)
    try:
        check_writable(p)
    except OSError as exc:
        raise CliError(f"{option}: cannot write {p}: {_reason(exc)}") from None
    return p


def output_folder(path: str, option: str) -> Path:
    """The folder an output option names (created when written), checked before any work."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise CliError(f"{option}: {path} is a file, not a folder")
    try:
        check_writable(p / "probe")
    except OSError as exc:
        raise CliError(f"{option}: cannot write into {p}: {_reason(exc)}") from None
    return p


def write_file(path: str | Path, data, option: str) -> Path:
    """:func:`vislight.files.atomic_write` with the error as one :class:`CliError` line."""
    try:
        return atomic_write(path, data)
    except OSError as exc:
        raise CliError(f"{option}: cannot write {path}: {_reason(exc)}") from None


def write_json_and_plot(
    doc: dict, json_path: Path | None, plot_path: Path | None, plot: Callable[[Path], Any]
) -> None:
    """``--json`` (``doc``) and ``--plot`` (``plot(path)``, which writes atomically) of a study
    (paths from :func:`output_file`); an error is one :class:`CliError` naming the option."""
    if json_path:
        write_file(json_path, json.dumps(doc, indent=2) + "\n", "--json")
    if plot_path:
        try:
            plot(plot_path)
        except OSError as exc:
            raise CliError(f"--plot: cannot write {plot_path}: {exc.strerror or exc}") from None


def write_outputs(result: RenderResult, out: Path | None, raw: Path | None) -> None:
    """``--out`` (8-bit PNG) and ``--raw`` (float32 .npy) of a render (paths from
    :func:`output_file`), each written atomically and reported on stderr."""
    if out:
        path = write_file(out, png_bytes(result.rgb8()), "--out")
        print(f"wrote {path}", file=sys.stderr)
    if raw:
        linear = np.ascontiguousarray(result.linear, dtype=np.float32)
        path = write_file(raw, lambda f: np.save(f, linear), "--raw")
        print(f"wrote {path}", file=sys.stderr)


def warn_bad_pixels(result: RenderResult) -> None:
    """One ``vislight: warning:`` line per model that produced NaN, Inf or negative pixels."""
    for bad in result.bad_pixels:
        print(f"vislight: warning: {bad}", file=sys.stderr)


class ProgressBar:
    """A one-line terminal progress bar on stderr (``vislight cost`` and ``study``): called
    with ``(fraction, message)``; :meth:`done` ends the line once, however often called, and
    so does leaving a ``with ProgressBar() as bar:`` block, whatever ends it."""

    def __init__(self, stream=None) -> None:
        self._stream = stream
        self.last = ""

    @property
    def stream(self):
        return self._stream if self._stream is not None else sys.stderr

    def __call__(self, fraction: float, message: str) -> None:
        n = int(round(30 * max(0.0, min(1.0, fraction))))
        line = f"\r[{'#' * n}{'.' * (30 - n)}] {fraction:4.0%} {message}"[:110]
        self.stream.write(line + " " * max(0, len(self.last) - len(line)))
        self.stream.flush()
        self.last = line

    def done(self) -> None:
        if self.last:
            self.stream.write("\n")
            self.stream.flush()
            self.last = ""

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.done()
