"""``vislight scene info|render``: the effects of a scene file, and renders of it."""

from __future__ import annotations

import argparse
import json
import sys

from vislight.cli.errors import CliError
from vislight.cli.options import (
    add_display_option,
    add_environment_options,
    add_plugins_option,
    environment_from_args,
    load_registry,
)
from vislight.cli.outputs import output_file, warn_bad_pixels, write_outputs
from vislight.cli.values import MAX_FRAMES, positive_int, size
from vislight.render.accumulate import render_converged
from vislight.render.offscreen import OffscreenRenderer
from vislight.scene.reading import load_scene
from vislight.shaders.compose import compose_effects
from vislight.shaders.effects import object_effects

__all__ = ["add_parser", "run", "scene_info"]


def add_parser(subparsers) -> None:
    """Add the ``scene`` command (with ``info`` and ``render``) to the CLI's subparsers."""
    p = subparsers.add_parser(
        "scene",
        help="inspect or render a scene file (objects, lights, effects)",
        description="Scene files (TOML): the effects each object calls for, and renders.",
    )
    sub = p.add_subparsers(dest="scene_command", metavar="ACTION", required=True)
    pi = sub.add_parser(
        "info", help="per object: the effects it calls for and why, variant, GLSL lines, uniforms"
    )
    pi.add_argument("file", metavar="FILE")
    pi.add_argument(
        "--json",
        action="store_true",
        help="print {objects: [{name, model, effects, variant, glsl_lines}], shadows}",
    )
    pi.add_argument(
        "--all-effects", action="store_true", help="describe the all-effects uber-shader instead"
    )
    pr = sub.add_parser("render", help="render a scene file off screen")
    pr.add_argument("file", metavar="FILE")
    pr.add_argument(
        "--out",
        metavar="FILE.png",
        help="write the image as PNG, through --display (sRGB unless told otherwise) "
        "(default: scene.png unless --raw or --frames)",
    )
    add_display_option(pr)
    pr.add_argument(
        "--raw", metavar="FILE.npy", help="write float32 H x W x 3 linear values, unclamped"
    )
    pr.add_argument(
        "--size", default="800x600", metavar="WxH", help="image size (default: %(default)s)"
    )
    pr.add_argument(
        "--all-effects",
        action="store_true",
        help="shade with the uber-shader (every effect compiled in, switched off by uniforms)",
    )
    pr.add_argument(
        "--frames",
        type=int,
        metavar="N",
        help="render N frames and print one JSON line: ms_per_frame (median), frames, device",
    )
    add_environment_options(pr)
    for q in (pi, pr):
        q.add_argument(
            "--side",
            choices=("left", "right"),
            help="a session (a scene file with [views]): the compared object with that view's "
            "model (default: as written, which is the left view's)",
        )
        add_plugins_option(q)


def scene_info(scene, registry, all_effects: bool = False) -> dict:
    """The JSON description of a scene's objects: effects, reasons, variant, GLSL, uniforms."""
    objects = []
    for i, obj in enumerate(scene.objects):
        fx = object_effects(scene, i, registry)
        sh = compose_effects(fx, all_effects)
        objects.append(
            {
                "name": obj.name,
                "model": obj.model,
                "effects": list(fx.names),
                "variant": sh.key.variant,
                "glsl_lines": sh.glsl_lines,
                "reasons": {e.name: e.reason for e in fx.effects},
                "not_compiled": [e.name for e in fx.effects if not e.compiled],
                "uniforms": [f"{t} {n}" for n, t in sh.uniforms]
                + [f"sampler2D {s}" for s in sh.samplers],
            }
        )
    out = {"objects": objects, "shadows": scene.casts_shadows, "views": views_info(scene)}
    env = scene.environment
    if env is not None:  # added only where a scene has one: the JSON of others is unchanged
        out["environment"] = {**env.to_dict(), "label": env.label()}
    return out


def views_info(scene) -> dict | None:
    """What an app session's two views compare (None for a plain scene file)."""
    if scene.views is None:
        return None
    return {
        "object": scene.views.object,
        "left": scene.subject.model,
        "right": scene.views.right.model,
        "linked": scene.views.linked,
    }


def run(args: argparse.Namespace) -> int:
    """Run ``vislight scene info|render``; returns the exit status."""
    reg = load_registry(args)
    scene = load_scene(args.file, reg)
    views = views_info(scene)
    if args.side:
        if scene.views is None:
            raise CliError(
                f"--side {args.side}: {args.file} has no [views] table (it is not an app session)"
            )
        scene = scene.for_side(args.side)
    if args.scene_command == "render":
        scene.environment = environment_from_args(args, scene.environment)
    if args.scene_command == "info":
        info = scene_info(scene, reg, args.all_effects)
        info["views"] = views
        if args.json:
            print(json.dumps(info, indent=2))
            return 0
        for o in info["objects"]:
            print(
                f"{o['name']}: model {o['model']}, variant {o['variant']}, "
                f"{o['glsl_lines']} GLSL lines"
            )
            for name in o["effects"]:
                flag = "  (reported, not compiled)" if name in o["not_compiled"] else ""
                print(f"  {name:<22} {o['reasons'][name]}{flag}")
            print(f"  uniforms: {', '.join(o['uniforms'])}")
        print(f"shadows: {'yes' if info['shadows'] else 'no'}")
        if info.get("environment"):
            e = info["environment"]
            shown = ", shown as the background" if e["background"] else ""
            print(
                f"environment: {e['label']}, intensity {e['intensity']:g}, rotated "
                f"{e['rotate']:g} degrees{shown}"
            )
        if info["views"]:
            v = info["views"]
            print(f"views: {v['left']} (left) and {v['right']} (right) on {v['object']!r}")
        return 0

    wh = size(args.size)
    out = args.out or (None if (args.raw or args.frames) else "scene.png")
    positive_int(args.frames, "--frames", MAX_FRAMES)
    out_path = output_file(out, "--out")
    raw_path = output_file(args.raw, "--raw", ".npy")
    with OffscreenRenderer(wh, reg) as r:
        r.load(scene, all_effects=args.all_effects)
        result = render_converged(r, args.samples)
        warn_bad_pixels(result)
        for message in r.view.shadow_warnings:
            print(f"warning: {message}", file=sys.stderr)
        if args.frames is not None:
            timing = r.time_frames(args.frames)
            timing.update(
                {
                    "scene": str(args.file),
                    "all_effects": bool(args.all_effects),
                    "size": list(wh),
                    "objects": len(r.objects),
                    "triangles": sum(o.mesh.n_triangles for o in r.objects),
                }
            )
            print(json.dumps(timing))
    write_outputs(result, out_path, raw_path, display=args.display)
    return 0
