#!/usr/bin/env python3
"""Environment lighting: error against samples per pixel against time, per model.

For each model a sphere lit by an environment alone (the built-in sky by default) is rendered
off screen as one frame of N environment samples per pixel (N = 1, 4, 16, 64, 256) and compared
with the converged image (``--truth`` samples, accumulated from other sample indices than the
measured frames'): relative RMSE over the object's
pixels, and ms per frame (median of ``--frames`` frames, ``Render()`` + ``WaitForCompletion()``).
The truth's own noise is part of the smallest errors (about ``1/sqrt(truth/N)`` of them).
Lambert takes the irradiance map (one exact frame) and is listed once. Prints a table and
writes JSON::

    python benchmarks/environment.py [--environment sky] [--models phong,ward,...] [--size 128]
        [--truth 2048] [--frames 5] [--json environment.json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import numpy as np

from vislight.files import atomic_write
from vislight.models import default_registry
from vislight.render.accumulate import render_converged
from vislight.render.offscreen import OffscreenRenderer
from vislight.scene.document import Scene
from vislight.scene.environment import parse_environment

STEPS = (1, 4, 16, 64, 256)
#: The truth's first sample index (after every measured frame's).
TRUTH_FIRST = 4096


def frame_ms(r, frames: int) -> float:
    ms = []
    for _ in range(frames):
        t0 = time.perf_counter()
        r.window.Render()
        r.window.WaitForCompletion()
        ms.append((time.perf_counter() - t0) * 1000.0)
    return statistics.median(ms)


def truth_image(r, samples: int, per_frame: int = 16) -> np.ndarray:
    """The mean of ``samples`` samples per pixel with sample indices from :data:`TRUTH_FIRST`
    on: none of them is one of the measured frames' (indices 0 .. 255)."""
    total = None
    for first in range(TRUTH_FIRST, TRUTH_FIRST + samples, per_frame):
        r.view.set_env_samples(first, per_frame)
        img = r.render().linear.astype(np.float64)
        total = img if total is None else total + img
    return total / (samples // per_frame)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--environment", default="sky")
    ap.add_argument("--models", default="lambert,oren-nayar,phong,ward,cook-torrance")
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--truth", type=int, default=2048)
    ap.add_argument("--frames", type=int, default=5)
    ap.add_argument("--json", default="environment.json")
    args = ap.parse_args(argv)
    env = parse_environment(args.environment)
    reg = default_registry()
    rows = []
    with OffscreenRenderer((args.size, args.size), reg) as r:
        for name in [m.strip() for m in args.models.split(",") if m.strip()]:
            scene = Scene.single(mesh="sphere", model=name, lights=[], ambient=0.0)
            scene.environment = env
            r.load(scene)
            sampled = r.view.env_sampled
            t0 = time.perf_counter()
            truth = truth_image(r, args.truth) if sampled else render_converged(r, 1).linear
            truth_s = time.perf_counter() - t0
            mask = truth.sum(-1) > 0
            norm = float(np.sqrt(np.mean(truth[mask] ** 2)))
            for n in STEPS if sampled else (1,):
                r.view.set_env_samples(0, n)
                img = r.render().linear.astype(np.float64)
                err = float(np.sqrt(np.mean((img - truth)[mask] ** 2))) / norm
                rows.append(
                    {
                        "model": name,
                        "variant": "monte-carlo" if sampled else "irradiance",
                        "spp": n,
                        "rel_rmse": err,
                        "ms_per_frame": frame_ms(r, args.frames),
                        "truth_spp": args.truth if sampled else 1,
                        "truth_seconds": truth_s,
                    }
                )
            device = r.device
    print(
        f"device: {device}; environment {env.label()}; sphere {args.size}x{args.size}; "
        f"truth {args.truth} spp (accumulated)"
    )
    print(f"{'model':<16} {'variant':<12} {'spp':>5} {'ms/frame':>10} {'rel RMSE':>9}")
    for row in rows:
        print(
            f"{row['model']:<16} {row['variant']:<12} {row['spp']:>5} "
            f"{row['ms_per_frame']:>10.2f} {row['rel_rmse']:>9.2%}"
        )
    out = {"device": device, "environment": env.to_dict(), "size": args.size, "rows": rows}
    print(f"wrote {atomic_write(args.json, json.dumps(out, indent=2) + chr(10))}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
