"""``vislight check``: the hard-case catalogue against the GPU, as a table.

The rows come from :mod:`vislight.analysis.check`; the exit status is 1 if any
row fails.
"""

from __future__ import annotations

import argparse
import math
import numbers
import sys
import time
from dataclasses import asdict
from typing import Any

from vislight.analysis.check import (
    Row,
    check_directions,
    check_physics,
    check_scenes,
    format_table,
)
from vislight.analysis.physics import energy_report, format_energy_report
from vislight.cli.errors import EXIT_ERROR
from vislight.cli.options import add_plugins_option, load_registry
from vislight.cli.outputs import json_text, output_file, write_file
from vislight.cli.values import positive_int
from vislight.render.gpu_eval import GPUEvaluator
from vislight.render.offscreen import OffscreenRenderer
from vislight.scene.limits import MAX_IMAGE_SIDE

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``check`` command to ``vislight``'s sub-parsers."""
    p = subparsers.add_parser(
        "check",
        help="run the hard-case catalogue against the GPU and print a table",
        description="Run every hard case (directions, parameter extremes, degenerate geometry, "
        "odd lights) through each model's GLSL on the GPU and through its NumPy reference, "
        "and print model x case: worst value, worst GPU/NumPy difference, pass or fail. "
        "Exit status 1 on any failure. Works for third-party models too.",
    )
    p.add_argument(
        "--model",
        action="append",
        metavar="NAME",
        help="check only this model (repeatable; default: every registered model)",
    )
    p.add_argument(
        "--kind",
        action="append",
        choices=("direction", "parameter", "geometry", "light"),
        help="only these kinds of case (repeatable; default: all)",
    )
    p.add_argument(
        "--physics",
        action="store_true",
        help="also check the reciprocity and energy conservation each model claims and print "
        "the energy report (directional albedo) of every setting",
    )
    p.add_argument("--json", metavar="FILE", help="also write the rows as JSON")
    p.add_argument(
        "--size",
        type=int,
        default=48,
        metavar="PX",
        help="image size of the rendered geometry and light cases (default: %(default)s)",
    )
    add_plugins_option(p)
    return p


def _finite_or_null(value: Any) -> Any:
    """``value`` with every NaN or infinite number in it null, at any depth (a row's ``worst``
    input and its ``failures`` hold the two sides' values: JSON has no NaN)."""
    if isinstance(value, dict):
        return {k: _finite_or_null(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite_or_null(v) for v in value]
    if hasattr(value, "tolist") and not isinstance(value, numbers.Real):  # NumPy arrays
        return _finite_or_null(value.tolist())
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return value if math.isfinite(value) else None
    return value


def run(args: argparse.Namespace) -> int:
    """Run ``vislight check``; returns the exit status."""
    reg = load_registry(args)
    positive_int(args.size, "--size", MAX_IMAGE_SIDE)
    json_path = output_file(args.json, "--json")
    models = [reg.get(n) for n in args.model] if args.model else list(reg)
    kinds = tuple(args.kind or ("direction", "parameter", "geometry", "light"))
    rows: list[Row] = []
    t0 = time.perf_counter()
    device = "unknown"
    if "direction" in kinds or "parameter" in kinds:
        with GPUEvaluator((128, 128), reg) as gpu:
            for m in models:
                d, p = check_directions(m, gpu)
                if "direction" in kinds:
                    rows += d
                if "parameter" in kinds:
                    rows += p
            device = gpu.device
    scene_kinds = tuple(k for k in kinds if k in ("geometry", "light"))
    if scene_kinds:
        with OffscreenRenderer((args.size, args.size), reg) as r:
            for m in models:
                rows += check_scenes(m, r, kinds=scene_kinds)
            device = r.device
    if args.physics:
        for m in models:
            rows += check_physics(m)
    print(format_table(rows))
    failed = [r for r in rows if not r.ok]
    print(f"\n{len(rows)} rows, {len(failed)} failed, {time.perf_counter() - t0:.1f} s on {device}")
    if args.physics:
        print(
            "\nDirectional albedo (white furnace) of every setting; energy is conserved for every "
            "material with kd + ks <= 1 where both terms are <= 1:"
        )
        print(format_energy_report(energy_report(models)))
    if json_path:
        # A NaN or infinite worst value is null (JSON has no NaN): its row fails and its
        # bad_values counts them.
        doc = {"device": device, "rows": [_finite_or_null(asdict(r)) for r in rows]}
        text = json_text(doc, "--json", indent=1, default=float)
        write_file(json_path, text, "--json")
        print(f"wrote {json_path}", file=sys.stderr)
    return EXIT_ERROR if failed else 0
