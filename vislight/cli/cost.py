"""``vislight cost``: each model's render time against its error versus a Mitsuba reference.

The study is :func:`vislight.analysis.cost.run_study`; this module parses the
options, shows its progress on stderr and writes the table, JSON and plot.
"""

from __future__ import annotations

import argparse
import math
import sys

from vislight.analysis.cost import (
    DEFAULT_PRESET,
    FITS,
    StudyConfig,
    run_study,
)
from vislight.analysis.cost_report import format_table, write_plot
from vislight.analysis.model_specs import parse_model_specs
from vislight.analysis.ops import missing_tools_message
from vislight.cli.errors import CliError
from vislight.cli.options import (
    add_environment_options,
    add_plugins_option,
    environment_from_args,
    load_registry,
)
from vislight.cli.outputs import ProgressBar, output_file, write_json_and_plot
from vislight.cli.values import MAX_FRAMES, MAX_SAMPLES, MAX_SPP, positive_int, size
from vislight.models import ParamValueError
from vislight.reference import PRESETS
from vislight.reference.presets import is_measured, measured_reference
from vislight.reference.refine import DEFAULT_BUDGET
from vislight.scene.document import Scene
from vislight.scene.reading import load_scene

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add ``vislight cost`` to the command line's subparsers."""
    p = subparsers.add_parser(
        "cost",
        help="each model's render time against its error versus a Mitsuba reference",
        description="Fit every model to a physically based reference material (Mitsuba 3), "
        "then report render time per frame, time per shaded pixel, ratio to Lambert, image "
        "error (relative RMSE over the object's interior pixels) and BRDF-space error "
        "(Ngan et al. 2005).",
    )
    _add_subject_options(p)
    _add_measurement_options(p)
    add_environment_options(p)
    add_plugins_option(p)
    return p


def _add_subject_options(p: argparse.ArgumentParser) -> None:
    """What is studied: the scene or mesh, the reference material, the fits, the models."""
    src = p.add_mutually_exclusive_group()
    src.add_argument(
        "--scene",
        metavar="FILE",
        help="a vislight session or scene file (TOML): the compared object's mesh and material "
        "and the lights (other objects and transforms are not part of the study)",
    )
    src.add_argument(
        "--mesh", metavar="NAME|PATH", help="a built-in object or a mesh file (default: torus)"
    )
    p.add_argument(
        "--reference",
        default=DEFAULT_PRESET,
        metavar="PRESET",
        help="reference material: a preset (see --list-references) or a measured material "
        "merl:NAME, rgl:NAME, nielsen:NAME, user:NAME (see vislight materials) or a raw MERL "
        "table file merl-binary:PATH (exact under point, directional and spot lights) "
        "(default: %(default)s)",
    )
    p.add_argument(
        "--fit",
        choices=("brdf", "image", "both"),
        help="fit every model in BRDF space (Ngan et al.'s cosine-weighted L2), in image space "
        "(the object's pixels) or both, one row each (default: both for a measured reference, "
        "brdf for a preset)",
    )
    p.add_argument(
        "--list-references",
        action="store_true",
        help="list the reference material presets and exit",
    )
    p.add_argument(
        "--models",
        metavar="A,B,...",
        help="models to study, each NAME or NAME:PARAM=VALUE[:PARAM=VALUE...] to hold values "
        "(one row each; e.g. microfacet:d=beckmann,microfacet:d=ggx:g=implicit) (default: "
        "every registered model)",
    )


def _add_measurement_options(p: argparse.ArgumentParser) -> None:
    """How it is measured and written: outputs, image size, timed frames, the reference's
    sampling and cache, compile times."""
    p.add_argument("--json", metavar="FILE", help="write the report as JSON")
    p.add_argument(
        "--plot", metavar="FILE.png", help="write the Pareto plot (time against error) as PNG"
    )
    p.add_argument(
        "--size", default="256x256", metavar="W[xH]", help="image size (default: %(default)s)"
    )
    p.add_argument(
        "--frames",
        type=int,
        default=21,
        metavar="N",
        help="timed frames per model (default: %(default)s)",
    )
    p.add_argument(
        "--integrator",
        default="direct",
        choices=("direct", "path"),
        help="reference integrator (default: %(default)s)",
    )
    p.add_argument(
        "--spp",
        type=int,
        default=64,
        metavar="N",
        help="most samples per pixel of the reference (default: %(default)s)",
    )
    p.add_argument(
        "--target-error",
        type=float,
        default=0.002,
        metavar="E",
        help="stop the reference once its estimated relative RMSE is below E "
        "(default: %(default)s)",
    )
    p.add_argument(
        "--reference-budget",
        type=float,
        default=DEFAULT_BUDGET,
        metavar="S",
        help="refine the reference (doubling its samples) until its noise is below a quarter of "
        "the smallest model error or after S seconds of rendering in all; 0: no refinement, "
        "it stops at --spp or --target-error (default: %(default)s)",
    )
    p.add_argument(
        "--cost",
        choices=("time", "ops"),
        default="time",
        help="the plot's x-axis: ms per frame, or the weighted instruction count of each "
        "model's composed fragment shader (FMA equivalents) (default: %(default)s)",
    )
    p.add_argument(
        "--no-cache", action="store_true", help="render the reference again, ignoring the cache"
    )
    p.add_argument(
        "--no-compile-times", action="store_true", help="skip measuring shader compile times"
    )


def run(args: argparse.Namespace) -> int:
    """Run ``vislight cost``; returns the exit status."""
    if args.list_references:
        for p in PRESETS.values():
            print(f"{p.name:28s} {p.description}")
        return 0
    if args.reference not in PRESETS:
        if not is_measured(args.reference):
            raise CliError(
                f"--reference: unknown preset {args.reference!r} (see --list-references)"
            )
        try:
            measured_reference(args.reference)
        except ValueError as exc:
            raise CliError(f"--reference: {exc}") from None
    positive_int(args.frames, "--frames", MAX_FRAMES)
    positive_int(args.spp, "--spp", MAX_SPP)
    positive_int(args.samples, "--samples", MAX_SAMPLES)
    if not (math.isfinite(args.target_error) and args.target_error >= 0):
        raise CliError(f"--target-error must be a number >= 0, got {args.target_error!r}")
    if not (math.isfinite(args.reference_budget) and args.reference_budget >= 0):
        raise CliError(
            f"--reference-budget must be a number of seconds >= 0, got {args.reference_budget!r}"
        )
    ops_message = missing_tools_message()
    if ops_message is not None:
        print(f"vislight: warning: {ops_message}", file=sys.stderr)
    wh = size(args.size)
    json_path = output_file(args.json, "--json")
    plot_path = output_file(args.plot, "--plot")
    reg = load_registry(args)
    if args.scene:
        scene = load_scene(args.scene, reg, sessions=True)
    else:
        scene = Scene.single(mesh=args.mesh or "torus")
    environment = environment_from_args(args, scene.environment)
    models = None
    if args.models:
        try:  # NAME or NAME:PARAM=VALUE... (vislight.analysis.model_specs)
            models = [m.name for m in parse_model_specs(args.models, reg)]
        except ParamValueError as exc:
            raise CliError(f"--models: {exc}") from None
        if not models:
            raise CliError("--models: no model named")
    config = StudyConfig(
        scene=scene,
        size=wh,
        preset=args.reference,
        models=models,
        frames=args.frames,
        integrator=args.integrator,
        max_spp=args.spp,
        target_error=args.target_error,
        use_cache=not args.no_cache,
        compile_times=not args.no_compile_times,
        environment=environment,
        samples=args.samples,
        fits=None if args.fit is None else (FITS if args.fit == "both" else (args.fit,)),
        reference_budget=args.reference_budget,
    )
    try:
        with ProgressBar() as bar:
            result = run_study(config, progress=bar, registry=reg)
    except KeyboardInterrupt:
        print("vislight: cancelled", file=sys.stderr)
        return 130
    print(format_table(result))
    for m in result.models:
        for key, why in m.undefined().items():
            print(f"vislight: warning: {m.name} ({m.fit} fit): {key} is undefined: {why} "
                  "(null in --json)", file=sys.stderr)  # fmt: skip
    write_json_and_plot(
        result.to_json(), json_path, plot_path, lambda p: write_plot(result, p, cost=args.cost)
    )
    return 0
