"""``vislight render`` (one image off screen) and ``vislight compare`` (two models side by side)."""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from vislight.app.difference import (
    CHANNELS,
    PSNR_PEAK,
    SCALES,
    difference_metrics,
    write_difference_png,
)
from vislight.cli.errors import CliError
from vislight.cli.options import (
    add_display_option,
    add_scene_options,
    load_registry,
    scene_from_args,
)
from vislight.cli.outputs import (
    PendingOutputs,
    json_text,
    output_file,
    output_folder,
    warn_bad_pixels,
    write_outputs,
)
from vislight.cli.values import MAX_FRAMES, positive_int, size
from vislight.render.accumulate import render_converged
from vislight.render.imageio import png_bytes
from vislight.render.offscreen import OffscreenRenderer
from vislight.scene.writing import scene_to_toml

__all__ = ["add_parsers", "run_render", "run_compare"]


def add_parsers(subparsers) -> None:
    """Add the ``render`` and ``compare`` commands to the CLI's subparsers."""
    pr = subparsers.add_parser(
        "render",
        help="render one image off screen",
        description="Render one image off screen with one lighting model.",
    )
    add_scene_options(pr)
    pr.add_argument(
        "--out",
        metavar="FILE.png",
        help="write the image as PNG, through --display (sRGB unless told otherwise) "
        "(default: render.png unless --raw or --frames is given)",
    )
    add_display_option(pr)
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

    pc = subparsers.add_parser(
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
    add_scene_options(pc, model_option=False)
    pc.add_argument(
        "--out",
        default=None,
        metavar="DIR|FILE.png",
        help="folder for LEFT.png, RIGHT.png and comparison.png, through --display (sRGB "
        "unless told otherwise) (default: out); with --difference the heat map with its scale "
        "(default: difference.png unless --raw or --json)",
    )
    add_display_option(pc)
    dg = pc.add_argument_group("difference")
    dg.add_argument(
        "--difference",
        action="store_true",
        help="compare the two float renders pixel by pixel: |left - right| per channel",
    )
    dg.add_argument(
        "--raw",
        metavar="FILE.npy",
        help="with --difference: float32 H x W x 3, per-channel |left - right| of the two float "
        "renders at one camera",
    )
    dg.add_argument(
        "--json",
        metavar="FILE.json",
        help="with --difference: the image metrics of the two float renders, over the object's "
        'pixels and over the whole image: {"left": M, "right": M, "pixels": N, '
        '"object": {...}, "image": {...}}, each with mae, rmse, rel_rmse (against the '
        "left render), max and psnr (peak 1.0, dB); non-finite pixels are counted and left "
        "out, an undefined metric is null with its reason (docs/cli.md)",
    )
    dg.add_argument("--channel", choices=CHANNELS, default="max",
                    help="what the heat map shows (default: %(default)s)")  # fmt: skip
    dg.add_argument("--scale", choices=SCALES, default="linear",
                    help="the heat map's scale (default: %(default)s)")  # fmt: skip


def run_render(args: argparse.Namespace) -> int:
    """Run ``vislight render``; returns the exit status."""
    reg = load_registry(args)
    wh = size(args.size)
    positive_int(args.frames, "--frames", MAX_FRAMES)
    scene = scene_from_args(args, args.model, reg)
    out = args.out or (None if (args.raw or args.frames or args.save_scene) else "render.png")
    # Every output is checked before the work: a bad one costs no render and leaves no file.
    out_path = output_file(out, "--out")
    raw_path = output_file(args.raw, "--raw", ".npy")
    scene_path = output_file(args.save_scene, "--save-scene")
    scene_text = scene_to_toml(scene) if scene_path else None
    with OffscreenRenderer(wh, reg) as r:
        r.load(scene, markers=not args.no_markers)
        result = render_converged(r, args.samples)
        warn_bad_pixels(result)
        if args.frames is not None:
            timing = r.time_frames(args.frames)
            timing.update(
                {
                    "model": scene.subject.model,
                    "mesh": str(scene.subject.mesh),
                    "size": list(wh),
                    "triangles": r.mesh.n_triangles,
                }
            )
            print(json.dumps(timing))
    # All or none: a --save-scene that cannot be written leaves no --out PNG either.
    outputs = PendingOutputs()
    write_outputs(result, out_path, raw_path, outputs, display=args.display)
    if scene_path:
        outputs.add(scene_path, scene_text, "--save-scene")
    outputs.commit()
    return 0


def run_difference(args: argparse.Namespace) -> int:
    """``vislight compare --difference``: |left - right| of the two float renders."""
    reg = load_registry(args)
    wh = size(args.size)
    out = args.out or (None if (args.raw or args.json) else "difference.png")
    out_path = output_file(out, "--out")
    raw_path = output_file(args.raw, "--raw", ".npy")
    json_path = output_file(args.json, "--json")
    scenes = [scene_from_args(args, name, reg) for name in (args.left, args.right)]
    renders, coverage = [], np.zeros((wh[1], wh[0]), bool)
    with OffscreenRenderer(wh, reg) as r:
        for scene in scenes:
            r.load(scene)
            result = render_converged(r, args.samples)
            warn_bad_pixels(result)
            renders.append(result.linear)
            coverage |= result.coverage
    diff = np.abs(renders[0] - renders[1]).astype(np.float32)
    outputs = PendingOutputs()  # both or neither
    if raw_path:
        outputs.add(raw_path, lambda f: np.save(f, diff), "--raw")
    if json_path:
        doc = metrics_document(args, wh, renders, coverage)
        outputs.add(json_path, json_text(doc, "--json", indent=2) + "\n", "--json")
    if out_path:
        title = f"|{args.left} \u2212 {args.right}|"
        outputs.add_call(
            out_path,
            lambda p: write_difference_png(diff, p, args.channel, args.scale, title=title),
            "--out",
        )
    outputs.commit()
    finite = diff[np.isfinite(diff)]
    print(json.dumps({"left": args.left, "right": args.right, "size": list(wh),
                      "max": float(finite.max()) if finite.size else None,
                      "mean": float(finite.mean()) if finite.size else None}))  # fmt: skip
    return 0


def metrics_document(args: argparse.Namespace, wh, renders, coverage: np.ndarray) -> dict:
    """``compare --difference --json``: the two renders' :func:`difference_metrics` with what
    was compared (models, size, pixel counts, mesh and camera)."""
    metrics = difference_metrics(renders[0], renders[1], coverage)
    return {
        "left": args.left,
        "right": args.right,
        "pixels": int(wh[0] * wh[1]),
        "object_pixels": int(coverage.sum()),
        "size": list(wh),
        "mesh": str(args.mesh),
        "view": args.view,
        "projection": args.projection,
        "psnr_peak": PSNR_PEAK,
        "object": metrics["object"].to_json(),
        "image": metrics["image"].to_json(),
    }


def run_compare(args: argparse.Namespace) -> int:
    """Run ``vislight compare``; returns the exit status."""
    if args.difference:
        return run_difference(args)
    if args.raw:
        raise CliError("--raw needs --difference (compare writes PNGs)")
    if args.json:
        raise CliError("--json needs --difference (the metrics are of the difference)")
    reg = load_registry(args)
    wh = size(args.size)
    outdir = output_folder(args.out or "out", "--out")
    names = (f"{args.left}.png", f"{args.right}.png", "comparison.png")
    for name in names:  # each of the three files, before any work
        output_file(str(outdir / name), "--out")
    scenes = [scene_from_args(args, name, reg) for name in (args.left, args.right)]
    images = []
    with OffscreenRenderer(wh, reg) as r:
        for scene in scenes:
            r.load(scene, markers=not args.no_markers)
            result = render_converged(r, args.samples)
            warn_bad_pixels(result)
            images.append(result.rgb8(args.display))
    gap = np.full((wh[1], 4, 3), 40, dtype=np.uint8)
    images.append(np.concatenate([images[0], gap, images[1]], axis=1))
    outputs = PendingOutputs()  # the three images all or none
    about = ("", "", f"  ({args.left} left, {args.right} right, mesh {args.mesh})")
    for name, img, more in zip(names, images, about):
        path = outdir / name
        outputs.add(path, png_bytes(img), "--out", f"wrote {path}{more}", sys.stdout)
    outputs.commit()
    return 0
