"""The ``vislight`` command line (no Qt).

``vislight models [--json] [--check]``
    List every registered model with its terms and parameter schema.
``vislight render [options]``
    Render one image off screen (PNG, raw float32 ``.npy``, frame timings).
``vislight compare --left MODEL --right MODEL [options]``
    Render the same scene with two models, side by side.
``vislight [--left MODEL] [--right MODEL] [--mesh NAME|PATH] [--session FILE] [--screenshot FILE.png]``
    Open the desktop app (Qt; imported only here).

Errors (unknown model, bad value, unreadable mesh, GLSL that does not
compile) exit non-zero with one clear line on stderr.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from vislight import __version__

__all__ = ["main", "build_parser"]

EXIT_ERROR = 1
EXIT_USAGE = 2


class CliError(Exception):
    """A user error: printed as one line, exit status 1."""


# ----------------------------------------------------------------------
# Value parsing
def _floats(text: str, n: int, what: str) -> tuple[float, ...]:
    try:
        parts = tuple(float(s) for s in text.split(","))
    except ValueError:
        raise CliError(f"{what}: expected {n} comma-separated numbers, got {text!r}") from None
    if len(parts) != n:
        raise CliError(f"{what}: expected {n} comma-separated numbers, got {text!r}")
    return parts


def _colour(text: str, what: str) -> tuple[float, float, float]:
    parts = text.split(",")
    if len(parts) == 1:
        (g,) = _floats(text, 1, what)
        return (g, g, g)
    return _floats(text, 3, what)  # type: ignore[return-value]


def _size(text: str) -> tuple[int, int]:
    m = re.fullmatch(r"(\d+)(?:[xX](\d+))?", text.strip())
    if not m:
        raise CliError(f"--size: expected W or WxH in pixels, got {text!r}")
    w = int(m.group(1))
    h = int(m.group(2) or w)
    if not (1 <= w <= 8192 and 1 <= h <= 8192):
        raise CliError(f"--size: {w}x{h} is outside 1..8192 pixels")
    return w, h


def _split_sets(model, sets: Sequence[str]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``--set NAME=VALUE`` into model parameters and material colours."""
    from vislight.models.schema import parse_value
    from vislight.scene.material import MATERIAL_PARAMS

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


def _join_negative_values(argv: Sequence[str], parser: argparse.ArgumentParser) -> list[str]:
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
# Parser
def _add_plugins_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--plugins",
        action="append",
        default=argparse.SUPPRESS,
        metavar="DIR",
        help="also load model plugins from the .py files in DIR (repeatable)",
    )


def _add_scene_options(p: argparse.ArgumentParser, model_option: bool = True) -> None:
    _add_plugins_option(p)
    from vislight.scene.document import PROJECTIONS, VIEWS
    from vislight.scene.lights import LIGHT_KINDS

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
        "--light", default="point", choices=LIGHT_KINDS, help="light kind (default: %(default)s)"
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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="vislight",
        description="Analyse meshes under local lighting models and compare the models side by side.",
    )
    parser.add_argument("--version", action="version", version=f"vislight {__version__}")
    parser.add_argument(
        "--plugins",
        action="append",
        default=[],
        metavar="DIR",
        help="also load model plugins from the .py files in DIR (repeatable)",
    )
    app = parser.add_argument_group("the desktop app (no COMMAND)")
    app.add_argument("--left", metavar="MODEL", help="model of the left view (default: lambert)")
    app.add_argument(
        "--right", metavar="MODEL", help="model of the right view (default: oren-nayar)"
    )
    app.add_argument(
        "--mesh",
        metavar="NAME|PATH",
        dest="app_mesh",
        help="object to open: a built-in name or a mesh file (default: torus)",
    )
    app.add_argument("--session", metavar="FILE", help="open a saved session (TOML)")
    app.add_argument(
        "--screenshot",
        metavar="FILE.png",
        help="render the window, save it as PNG and exit (for scripts and documentation)",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    pm = sub.add_parser(
        "models",
        help="list the registered lighting models and their parameters",
        description="List every registered lighting model (built-in and third-party) "
        "with its terms and full parameter schema.",
    )
    pm.add_argument(
        "--json",
        action="store_true",
        help="print a JSON list of {name, label, terms, params: [{name, type, default, min, max, ...}]}",
    )
    _add_plugins_option(pm)
    pm.add_argument(
        "--check",
        action="store_true",
        help="also compile every model's GLSL off screen and report failures (exit 1 on any)",
    )

    pr = sub.add_parser(
        "render",
        help="render one image off screen",
        description="Render one image off screen with one lighting model.",
    )
    _add_scene_options(pr)
    pr.add_argument(
        "--out",
        metavar="FILE.png",
        help="write the image as PNG (linear values clamped to [0, 1]) "
        "(default: render.png unless --raw or --frames is given)",
    )
    pr.add_argument(
        "--raw",
        metavar="FILE.npy",
        help="write float32 H x W x 3 linear values from a float framebuffer, unclamped, "
        "row 0 at the top, background 0",
    )
    pr.add_argument(
        "--frames",
        type=int,
        metavar="N",
        help="render N frames and print one JSON line: ms_per_frame (median), frames, device",
    )
    pr.add_argument(
        "--save-scene",
        metavar="FILE.toml",
        help="also save the scene as a scene file (for 'vislight scene render|info')",
    )

    pc = sub.add_parser(
        "compare",
        help="render one scene with two models side by side",
        description="Render the same scene with two models and write both images and "
        "a side-by-side comparison.",
    )
    pc.add_argument(
        "--left", default="lambert", metavar="MODEL", help="left model (default: %(default)s)"
    )
    pc.add_argument(
        "--right", default="oren-nayar", metavar="MODEL", help="right model (default: %(default)s)"
    )
    _add_scene_options(pc, model_option=False)
    pc.add_argument(
        "--out",
        default="out",
        metavar="DIR",
        help="folder for LEFT.png, RIGHT.png and comparison.png (default: %(default)s)",
    )
    from vislight.analysis import check

    check.add_parser(sub)
    from vislight.analysis import cost

    cost.add_parser(sub)
    from vislight.cli import scene as scenecli

    scenecli.add_parser(sub)
    return parser


# ----------------------------------------------------------------------
# Commands
def _registry(args=None):
    from vislight.models import default_registry
    from vislight.models.plugins import PluginFolders

    reg = default_registry()
    if args is not None and getattr(args, "plugins", None):
        PluginFolders(reg, args.plugins).load()
    for err in reg.errors:
        print(f"vislight: warning: {err}", file=sys.stderr)
    return reg


def _cmd_models(args) -> int:
    reg = _registry(args)
    failures: dict[str, str] = {}
    if args.check:
        failures = _check_models(reg)
    if args.json:
        out = []
        for m in reg:
            d = m.describe()
            if args.check:
                d["compiles"] = m.name not in failures
            out.append(d)
        print(json.dumps(out, indent=2))
    else:
        for m in reg:
            terms = ", ".join(m.supplied_terms())
            reuse = f" (diffuse from {m.diffuse_model.name})" if m.diffuse_model else ""
            status = ""
            if args.check:
                status = "  [GLSL ok]" if m.name not in failures else "  [GLSL FAILS]"
            print(f"{m.name:<14} {m.label}  [{terms}]{reuse}{status}")
            if m.formula:
                print(f"    {m.formula}")
            for p in m.all_params():
                rng = ""
                if p.type in ("float", "int"):
                    rng = f" [{p.min:g}, {p.max:g}]"
                elif p.type == "choice":
                    rng = f" {{{', '.join(p.choices)}}}"
                unit = f" {p.unit}" if p.unit else ""
                if p.type == "color":
                    default = ",".join(f"{c:g}" for c in p.default)
                elif p.type in ("float", "int"):
                    default = f"{p.default:g}"
                else:
                    default = p.default
                print(f"    {p.name:<10} {p.type:<6} default {default}{unit}{rng}  {p.description}")
            print(f"    source: {reg.source(m.name)}")
    for _name, reason in failures.items():
        print(f"vislight: error: {reason}", file=sys.stderr)
    return EXIT_ERROR if failures else 0


def _check_models(reg) -> dict[str, str]:
    """Compile every model on a small sphere; ``{name: reason}`` of those that fail."""
    from vislight.render.offscreen import OffscreenRenderer
    from vislight.render.shading import ShaderCompileError
    from vislight.scene.document import Scene
    from vislight.scene.lights import Light

    failures = {}
    with OffscreenRenderer((32, 32), reg) as r:
        for m in reg:
            try:
                r.load(
                    Scene.single(
                        mesh="sphere",
                        model=m.name,
                        lights=[Light("directional", direction=(0, 0, 1))],
                    )
                )
                r.render()
            except ShaderCompileError as exc:
                failures[m.name] = str(exc)
    return failures


def _scene_from_args(args, model_name: str, reg):
    from vislight.scene.document import Scene
    from vislight.scene.lights import Light

    model = reg.get(model_name)
    params, material = _split_sets(model, args.set)
    model.resolve(params)
    kw: dict[str, Any] = {
        "kind": args.light,
        "color": _colour(args.light_color, "--light-color"),
        "intensity": args.light_intensity,
        "cutoff": args.light_cutoff,
        "exponent": args.light_exponent,
        "attenuation": _floats(args.light_attenuation, 3, "--light-attenuation"),
    }
    if args.light_pos:
        kw["position"] = _floats(args.light_pos, 3, "--light-pos")
    if args.light_dir:
        kw["direction"] = _floats(args.light_dir, 3, "--light-dir")
    elif args.light == "spot":
        kw["direction"] = None
    if args.light_specular_color:
        kw["specular_color"] = _colour(args.light_specular_color, "--light-specular-color")
    ambient = _colour(args.ambient, "--ambient")
    if min(ambient) < 0:
        raise CliError(f"--ambient must not be negative, got {args.ambient!r}")

    def tex(v: str):
        return None if v.lower() == "none" else v

    return Scene.single(
        mesh=args.mesh,
        model=model_name,
        params=params,
        material=material,
        lights=[Light(**kw)],
        ambient=ambient,
        diffuse_texture=tex(args.diffuse_texture),
        specular_texture=tex(args.specular_texture),
        view=args.view,
        projection=args.projection,
        name=Path(str(args.mesh)).stem or "object",
    )


def _cmd_render(args) -> int:
    from vislight.render.offscreen import OffscreenRenderer

    reg = _registry(args)
    size = _size(args.size)
    scene = _scene_from_args(args, args.model, reg)
    out = args.out or (None if (args.raw or args.frames or args.save_scene) else "render.png")
    with OffscreenRenderer(size, reg) as r:
        r.load(scene, markers=not args.no_markers)
        result = r.render()
        if args.frames is not None:
            if args.frames < 1:
                raise CliError(f"--frames must be at least 1, got {args.frames}")
            timing = r.time_frames(args.frames)
            timing.update(
                {
                    "model": scene.subject.model,
                    "mesh": str(scene.subject.mesh),
                    "size": list(size),
                    "triangles": r.mesh.n_triangles,
                }
            )
            print(json.dumps(timing))
    write_outputs(result, out, args.raw)
    if args.save_scene:
        from vislight.scene.writing import save_scene

        path = save_scene(scene, args.save_scene)
        print(f"wrote {path}", file=sys.stderr)
    return 0


def write_outputs(result, out: str | None, raw: str | None) -> None:
    """``--out`` (8-bit PNG) and ``--raw`` (float32 .npy) of a render, each reported on stderr."""
    import numpy as np

    from vislight.render.imageio import write_png

    if out:
        write_png(out, result.rgb8())
        print(f"wrote {out}", file=sys.stderr)
    if raw:
        Path(raw).parent.mkdir(parents=True, exist_ok=True)
        np.save(raw, result.linear.astype(np.float32))
        print(f"wrote {raw}", file=sys.stderr)


def _cmd_compare(args) -> int:
    import numpy as np

    from vislight.render.imageio import write_png
    from vislight.render.offscreen import OffscreenRenderer

    reg = _registry(args)
    size = _size(args.size)
    outdir = Path(args.out)
    images = []
    with OffscreenRenderer(size, reg) as r:
        for name in (args.left, args.right):
            scene = _scene_from_args(args, name, reg)
            r.load(scene, markers=not args.no_markers)
            img = r.render().rgb8()
            images.append(img)
            path = write_png(outdir / f"{name}.png", img)
            print(f"wrote {path}")
    gap = np.full((size[1], 4, 3), 40, dtype=np.uint8)
    both = write_png(outdir / "comparison.png", np.concatenate([images[0], gap, images[1]], axis=1))
    print(f"wrote {both}  ({args.left} left, {args.right} right, mesh {args.mesh})")
    return 0


def _cmd_app(args) -> int:
    from vislight.ui.launch import NoDisplayError, run_app

    try:
        return run_app(
            args.left,
            args.right,
            args.app_mesh,
            args.session,
            args.screenshot,
            args.plugins,
            argv=args.argv,
        )
    except NoDisplayError as exc:
        raise CliError(str(exc)) from None


def main(argv: Sequence[str] | None = None) -> int:
    from vislight.models.registry import DuplicateModelError, UnknownModelError
    from vislight.models.schema import ParamValueError
    from vislight.render.meshes import MeshError
    from vislight.render.shading import ShaderCompileError
    from vislight.scene.lights import LightError
    from vislight.scene.reading import SessionError

    parser = build_parser()
    argv = _join_negative_values(sys.argv[1:] if argv is None else argv, parser)
    args = parser.parse_args(argv)
    args.argv = list(argv)
    from vislight.analysis import check, cost
    from vislight.cli import scene as scenecli

    handler = {
        "models": _cmd_models,
        "render": _cmd_render,
        "compare": _cmd_compare,
        "check": check.run,
        "cost": cost.run,
        "scene": scenecli.run,
        None: _cmd_app,
    }[args.command]
    try:
        return handler(args)
    except ShaderCompileError as exc:
        print(
            f"vislight: error: {exc.args[0].splitlines()[0]} {'; '.join(exc.entries)}",
            file=sys.stderr,
        )
        return EXIT_ERROR
    except (
        CliError,
        ParamValueError,
        UnknownModelError,
        DuplicateModelError,
        MeshError,
        LightError,
        SessionError,
        FileNotFoundError,
        ValueError,
    ) as exc:
        print(f"vislight: error: {exc}", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
