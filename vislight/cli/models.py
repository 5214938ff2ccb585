"""``vislight models [--json] [--check]``: the registered models and their parameters."""

from __future__ import annotations

import argparse
import json
import sys

from vislight.analysis.ops import all_model_ops, missing_tools_message
from vislight.cli.errors import EXIT_ERROR
from vislight.cli.options import add_plugins_option, load_registry
from vislight.models import Registry
from vislight.models.schema import LONG_CHOICES
from vislight.render.offscreen import OffscreenRenderer
from vislight.render.shading import ShaderCompileError
from vislight.scene.document import Scene
from vislight.scene.lights import Light

__all__ = ["add_parser", "run", "check_models"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``models`` command to the CLI's subparsers."""
    p = subparsers.add_parser(
        "models",
        help="list the registered lighting models and their parameters",
        description="List every registered lighting model (built-in and third-party) "
        "with its terms and full parameter schema.",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print a JSON list of "
        "{name, label, terms, params: [{name, type, default, min, max, ...}], ops: {arithmetic, "
        "transcendental, texture, control, weighted}} (ops: the instruction counts of the "
        "model's composed fragment shader at its default values; null without glslangValidator "
        "and spirv-tools)",
    )
    add_plugins_option(p)
    p.add_argument(
        "--check",
        action="store_true",
        help="also compile every model's GLSL off screen and report failures (exit 1 on any)",
    )
    return p


def run(args: argparse.Namespace) -> int:
    """Run ``vislight models``; returns the exit status."""
    reg = load_registry(args)
    failures: dict[str, str] = {}
    if args.check:
        failures = check_models(reg)
    if args.json:
        out = []
        ops = _model_ops(reg, failures)
        for m in reg:
            d = m.describe()
            if args.check:
                d["compiles"] = m.name not in failures
            d["ops"] = ops.get(m.name)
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
                elif p.type == "choice" and len(p.choices) > LONG_CHOICES:  # the measured materials
                    rng = f" {{{', '.join(p.choices[:3])}, ... {len(p.choices)} choices}}"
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


def _model_ops(reg: Registry, failures: dict[str, str]) -> dict[str, dict | None]:
    """Each model's instruction counts at its default values (None where the tools are missing,
    with one line saying so on stderr, or where its GLSL fails)."""
    message = missing_tools_message()
    if message is not None:
        print(f"vislight: warning: {message}", file=sys.stderr)
        return {}
    names = [m.name for m in reg if m.name not in failures]
    try:
        return all_model_ops(names, reg)
    except ShaderCompileError as exc:
        print(f"vislight: warning: instruction counts left out: {exc}", file=sys.stderr)
        return {}


def check_models(reg: Registry) -> dict[str, str]:
    """Compile every model on a small sphere; ``{name: reason}`` of those that fail."""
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
