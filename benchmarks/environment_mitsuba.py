#!/usr/bin/env python3
"""Environment light: vislight's Monte Carlo noise against Mitsuba 3's, the same scene and spp.

A sphere (``--size`` pixels square) under the built-in sky, lit by the environment alone:
vislight's Cook-Torrance GGX alpha 0.1 and three measured materials, each rendered at
``--spp`` samples per pixel with its sampling routine (BRDF importance sampling, MIS with the
environment's samples) and without (the same model with ``sampling = None``: cosine samples,
the balance heuristic, what every model had before); Mitsuba 3 (``scalar_rgb``, vislight's
reference integrator: one ``envmap`` sample and one BSDF sample per vertex, balance heuristic)
renders the matching material (``roughplastic`` GGX alpha 0.1; the measured material's own
network as a Mitsuba BSDF, cosine-sampled) at the same spp. Each renderer's error is its noise:
the relative RMSE over the object's pixels of one of two independent images at ``--spp``
(``rms(a - b) / sqrt(2)``: a different index range for vislight, another seed for Mitsuba), so
neither the models' difference nor a converged image's own noise is in it. Fireflies: the
largest ratio of a pixel at ``--spp`` to its converged value (vislight's ``--truth`` spp;
pixels above 2 % of the mean), for vislight's command-line accumulation (frames of 16) and the
app's (frames of 4, :data:`vislight.app.environment.PER_FRAME`).

    python benchmarks/environment_mitsuba.py [--size 32] [--spp 64] [--truth 1024]
        [--json environment_mitsuba.json]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np

from vislight.app.environment import PER_FRAME
from vislight.files import atomic_write
from vislight.models import Registry
from vislight.reference import render_reference, spec_from_scene
from vislight.render.accumulate import Accumulation
from vislight.render.offscreen import OffscreenRenderer
from vislight.scene.document import Scene
from vislight.scene.environment import Environment

#: (label, vislight model, its parameters, Mitsuba reference)
CASES = (
    ("cook-torrance ggx 0.1", "cook-torrance", {"alpha": 0.1}, "roughplastic-ggx-0.1"),
    ("gold-metallic-paint", "measured", {"material": "gold-metallic-paint"},
     "merl:gold-metallic-paint"),
    ("alum-bronze", "measured", {"material": "alum-bronze"}, "merl:alum-bronze"),
    ("blue-acrylic", "measured", {"material": "blue-acrylic"}, "merl:blue-acrylic"),
)  # fmt: skip
#: vislight's converged image takes sample indices from here on (after the measured ones).
TRUTH_FIRST = 1 << 16


def unsampled(model):
    """``model`` without its sampling routine (cosine BRDF samples, the balance heuristic)."""
    body = {
        "name": model.name + "-unsampled",
        "sampling": None,
        "rgb_terms": model.rgb_terms,
        "data": model.data,
    }  # (rgb_terms and data are read from the class's own dict)
    return type(model.__name__ + "Unsampled", (model,), body)


def rel_rmse(img, truth, mask) -> float:
    norm = float(np.sqrt(np.mean(truth[mask] ** 2)))
    return float(np.sqrt(np.mean((img - truth)[mask] ** 2))) / norm


def worst_ratio(img, truth, mask) -> float:
    t = truth.mean(-1)
    m = mask & (t > 0.02 * t[mask].mean())
    return float((img.mean(-1)[m] / t[m]).max())


def accumulate(r, first: int, samples: int, per_frame: int) -> np.ndarray:
    acc = Accumulation(r, per_frame)
    total = None
    for k in range(0, samples, per_frame):
        r.view.set_env_samples(first + k, per_frame)
        img = r.render().linear.astype(np.float64)
        total = img if total is None else total + img
    del acc
    return total / (samples // per_frame)


def vislight_case(reg, name, params, args, env):
    out = {}
    for label, model in (("sampled", name), ("unsampled", name + "-unsampled")):
        scene = Scene.single(mesh="sphere", model=model, params=params, lights=[], ambient=0.0)
        scene.environment = env
        with OffscreenRenderer((args.size, args.size), reg) as r:
            r.load(scene, markers=False)
            t0 = time.perf_counter()
            truth = accumulate(r, TRUTH_FIRST, args.truth, 16)
            t_truth = time.perf_counter() - t0
            t0 = time.perf_counter()
            cli = accumulate(r, 0, args.spp, 16)
            t_spp = time.perf_counter() - t0
            app = accumulate(r, 0, args.spp, PER_FRAME)
            other = accumulate(r, 1 << 15, args.spp, 16)  # independent: other indices
        mask = truth.sum(-1) > 0
        out[label] = {
            "rel_rmse": pair_noise(cli, other, mask),
            "rel_rmse_vs_truth": rel_rmse(cli, truth, mask),
            "worst_ratio_cli": worst_ratio(cli, truth, mask),
            "worst_ratio_app": worst_ratio(app, truth, mask),
            "app_equals_cli": float(np.abs(app - cli).max()),
            "nan": int(np.isnan(cli).sum()),
            "seconds": t_spp,
            "truth_seconds": t_truth,
        }
    return out


def pair_noise(a, b, mask) -> float:
    """The relative RMSE of one of two independent estimates of the same image:
    ``rms(a - b) / sqrt(2)`` over the mask, relative to their mean's RMS (no converged image
    needed, no converged image's noise in it)."""
    mean = 0.5 * (a + b)
    norm = float(np.sqrt(np.mean(mean[mask] ** 2)))
    return float(np.sqrt(np.mean((a - b)[mask] ** 2)) / math.sqrt(2)) / norm


def mitsuba_case(scene, preset, args):
    def run(spp, seed):
        spec = spec_from_scene(scene, (args.size, args.size), preset=preset, min_spp=spp,
                               max_spp=spp, chunk_spp=max(1, spp // 8), target_error=0.0,
                               seed=seed)  # fmt: skip
        return render_reference(spec, use_cache=False)

    t0 = time.perf_counter()
    a = run(args.spp, 1)
    t_spp = time.perf_counter() - t0
    b = run(args.spp, 2)
    ia, ib = a.image.astype(np.float64), b.image.astype(np.float64)
    mask = (a.coverage > 0.999) & (b.coverage > 0.999) & (ia.sum(-1) + ib.sum(-1) > 0)
    return {"rel_rmse": pair_noise(ia, ib, mask), "seconds": t_spp, "variant": a.variant}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=32)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--truth", type=int, default=1024)
    ap.add_argument("--cases", default="all", help="comma-separated labels (default: all)")
    ap.add_argument("--json", default="environment_mitsuba.json")
    args = ap.parse_args(argv)
    env = Environment("sky")
    reg = Registry().load_entry_points()
    for model in {c[1] for c in CASES}:
        reg.register(unsampled(reg.get(model)))
    rows = []
    for label, name, params, preset in CASES:
        if args.cases != "all" and label not in args.cases.split(","):
            continue
        scene = Scene.single(mesh="sphere", model=name, params=params, lights=[], ambient=0.0)
        scene.environment = env
        row = {"case": label, "model": name, "params": params, "mitsuba": preset}
        row["vislight"] = vislight_case(reg, name, params, args, env)
        row["mitsuba_result"] = mitsuba_case(scene, preset, args)
        rows.append(row)
        print(json.dumps(row), file=sys.stderr, flush=True)
    print(f"sky, sphere {args.size}x{args.size}, {args.spp} spp: noise (relative RMSE of one "
          f"of two independent images); worst pixel / vislight's {args.truth}-spp image")  # fmt: skip
    head = (f"{'case':<24} {'vislight':>9} {'no sampler':>11} {'Mitsuba':>9} "
            f"{'worst cli':>10} {'worst app':>10} {'no sampler':>11}")  # fmt: skip
    print(head)
    for row in rows:
        v, u, m = row["vislight"]["sampled"], row["vislight"]["unsampled"], row["mitsuba_result"]
        print(f"{row['case']:<24} {v['rel_rmse']:>9.2%} {u['rel_rmse']:>11.2%} "
              f"{m['rel_rmse']:>9.2%} {v['worst_ratio_cli']:>9.2f}x {v['worst_ratio_app']:>9.2f}x "
              f"{u['worst_ratio_cli']:>10.2f}x")  # fmt: skip
    out = {"size": args.size, "spp": args.spp, "truth": args.truth, "rows": rows}
    print(f"wrote {atomic_write(args.json, json.dumps(out, indent=2) + chr(10))}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
