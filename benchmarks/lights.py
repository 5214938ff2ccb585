#!/usr/bin/env python3
"""Many lights: one unrolled block per light against one loop per class of lights.

For each number of point lights ``n`` (``--lights``) and each way of compiling them (``unrolled``:
a block per light, as vislight compiles fewer than ``LOOP_FROM`` lights of a class; ``loop``: one
loop over a ``mat4`` array, :mod:`vislight.shaders.light_code`, as vislight compiles more; here
both for every ``n``), a fresh off-screen window draws
the default torus (Blinn-Phong) under the lights: the first frame (program compile and link
included, Mesa's shader disk cache off) and the median of the next frames. Configurations are
interleaved round by round; every figure is a median with its bootstrap 95 % interval and the
loop's time over the unrolled one's is a paired ratio. The two images are checked to be the same
before any time is kept. Prints a table and writes JSON::

    python benchmarks/lights.py [--lights 1,4,8,16,24,32,64,100] [--rounds 3] [--size 512x512]
        [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))
os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")

import numpy as np  # noqa: E402
from _stats import fmt_ci, median_ci, paired_ratio  # noqa: E402

import vislight.shaders.light_code as light_code  # noqa: E402
from vislight.files import atomic_write  # noqa: E402
from vislight.render.offscreen import OffscreenRenderer  # noqa: E402
from vislight.scene.document import Scene  # noqa: E402
from vislight.scene.lights import Light  # noqa: E402

MODES = ("unrolled", "loop")
LOOP_FROM = light_code.LOOP_FROM


def lights(n: int) -> list[Light]:
    """``n`` point lights spread over the upper half of a sphere of radius 4 (golden angle)."""
    k = np.arange(n)
    phi = k * np.pi * (3 - np.sqrt(5))
    z = 1 - (k + 0.5) / n
    rho = np.sqrt(1 - z * z)
    pos = 4.0 * np.stack([rho * np.cos(phi), rho * np.sin(phi), z + 0.2], -1)
    return [Light("point", position=tuple(float(c) for c in p), intensity=1.0 / n**0.5)
            for p in pos]  # fmt: skip


def _frame(r: OffscreenRenderer) -> float:
    t0 = time.perf_counter()
    r.window.Render()
    r.window.WaitForCompletion()
    return (time.perf_counter() - t0) * 1000.0


def measure(n: int, mode: str, size: tuple[int, int], frames: int) -> dict:
    """First frame and median next frame (ms) of a fresh window, its image and the device."""
    light_code.LOOP_FROM = 1 if mode == "loop" else 10**9
    try:
        r = OffscreenRenderer(size)
        r.load(Scene.single(model="blinn-phong", lights=lights(n)))
        looped = "for (int vl_j" in r.shader.shader.implementation
        if looped != (mode == "loop"):
            raise RuntimeError(f"{n} lights, {mode}: the shader is not what was asked for")
        first = _frame(r)
        after = statistics.median(_frame(r) for _ in range(frames))
        out = {"first": first, "next": after, "image": r.render().linear, "device": r.device}
        r.close()
    finally:
        light_code.LOOP_FROM = LOOP_FROM
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--lights", default="1,4,8,16,24,32,64,100")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--frames", type=int, default=5)
    ap.add_argument("--size", default="512x512")
    ap.add_argument("--json", default=str(ROOT / "benchmarks" / "lights.json"))
    args = ap.parse_args(argv)
    ns = [int(x) for x in args.lights.split(",")]
    w, h = (int(x) for x in args.size.split("x"))
    first = {(n, m): [] for n in ns for m in MODES}
    after = {(n, m): [] for n in ns for m in MODES}
    device = ""
    for k in range(args.rounds):
        for n in ns:
            images = {}
            for mode in MODES if k % 2 == 0 else MODES[::-1]:
                got = measure(n, mode, (w, h), args.frames)
                first[n, mode].append(got["first"])
                after[n, mode].append(got["next"])
                images[mode], device = got["image"], got["device"]
            diff = float(np.abs(images["loop"] - images["unrolled"]).max())
            if diff > 1e-3:
                raise RuntimeError(f"{n} lights: the loop's image differs by {diff}")
        print(f"round {k + 1}/{args.rounds} done", file=sys.stderr)
    rows = []
    print(f"device: {device}; {w}x{h}, Blinn-Phong torus, point lights; loop from {LOOP_FROM}")
    head = f"{'lights':>6}  {'mode':<9}{'first frame (ms)':>26}{'next frames (ms)':>24}"
    print(head + f"{'loop / unrolled: first':>26}{'next':>22}")
    for n in ns:
        ratio = paired_ratio(first[n, "loop"], first[n, "unrolled"])
        ratio_next = paired_ratio(after[n, "loop"], after[n, "unrolled"])
        for mode in MODES:
            fc, ac = median_ci(first[n, mode]), median_ci(after[n, mode])
            tail = f"{fmt_ci(ratio, 2, 'x'):>26}{fmt_ci(ratio_next, 2, 'x'):>22}"
            print(f"{n:>6}  {mode:<9}{fmt_ci(fc, 1):>26}{fmt_ci(ac, 1):>24}"
                  + (tail if mode == "loop" else ""))  # fmt: skip
            rows.append({"lights": n, "mode": mode, "first_ms": fc, "next_ms": ac,
                         "loop_over_unrolled_first": ratio if mode == "loop" else None,
                         "loop_over_unrolled_next": ratio_next if mode == "loop" else None})  # fmt: skip
    doc = {"device": device, "size": [w, h], "loop_from": LOOP_FROM, "rounds": args.rounds,
           "rows": rows}  # fmt: skip
    atomic_write(args.json, json.dumps(doc, indent=2) + "\n")
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
