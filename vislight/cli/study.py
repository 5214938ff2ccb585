"""``vislight study``: every model fitted to every measured material, against its time per frame.

The study is :func:`vislight.analysis.study.run_materials_study`; this module parses the
options, shows a progress bar on stderr, prints the summary and writes the JSON and plot.
Ctrl-C cancels the jobs still running; those done are cached, so the same command resumes.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from vislight.analysis.ops import missing_tools_message
from vislight.analysis.study import (
    MaterialsStudyConfig,
    default_models,
    format_study_table,
    run_materials_study,
    select_materials,
    write_study_plot,
)
from vislight.cli.errors import CliError
from vislight.cli.options import add_plugins_option, load_registry
from vislight.cli.outputs import ProgressBar, output_file, write_json_and_plot
from vislight.cli.values import MAX_BRDF_SAMPLES, MAX_FRAMES, max_workers, positive_int, size
from vislight.models.measured_data import MeasuredDataError
from vislight.scene.document import Scene
from vislight.scene.reading import load_scene

__all__ = ["add_parser", "run"]

#: A dask scheduler's address: ``[PROTOCOL://]HOST:PORT`` (dask needs the port).
SCHEDULER_ADDRESS = re.compile(
    r"(?:[a-z][a-z0-9+.-]*://)?(?:\[[0-9a-fA-F:.]+\]|[^\s/:\[\]]+):\d{1,5}"
)


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add ``vislight study`` to the command line's subparsers."""
    p = subparsers.add_parser(
        "study",
        help="fit every model to measured materials (as Ngan et al. 2005) against ms/frame",
        description="Fit every model to every measured material (the MERL, RGL and Nielsen "
        "neural BRDFs of vislight materials), in BRDF space (Ngan et al.'s cosine-weighted L2) "
        "or in the image of your scene, and report each model's error distribution over the "
        "materials against its render time. The fits run on a dask.distributed cluster (a "
        "local one of --workers processes, or --scheduler); each result is cached as it "
        "arrives, so an interrupted study (Ctrl-C) resumes.",
    )
    p.add_argument(
        "--materials",
        required=True,
        metavar="merl|rgl|nielsen|all|NAME,NAME",
        help="a source (merl, rgl, nielsen, user: your MERL tables), all, or material names "
        "(see vislight materials)",
    )
    p.add_argument(
        "--models",
        metavar="M,M,...",
        help="models to fit (default: every registered model but measured)",
    )
    p.add_argument(
        "--fit",
        choices=("brdf", "image"),
        default="brdf",
        help="fit in BRDF space or in the scene's image (default: %(default)s)",
    )
    src = p.add_mutually_exclusive_group()
    src.add_argument(
        "--mesh", metavar="NAME|PATH", help="a built-in object or a mesh file (default: sphere)"
    )
    src.add_argument(
        "--scene",
        metavar="FILE",
        help="a vislight scene or session file: the compared object's mesh and the lights",
    )
    p.add_argument("--json", metavar="F.json", help="write the report as JSON")
    p.add_argument(
        "--plot",
        metavar="F.png",
        help="write each model's error distribution against ms/frame, beside Ngan et al.'s "
        "figure (each model's error on every material, the materials sorted by one model's)",
    )
    p.add_argument(
        "--sort-by",
        metavar="MODEL",
        help="the model whose errors order the materials in the plot (default: the one of "
        "the lowest median error)",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=2,
        metavar="N",
        help="processes of the local dask cluster (default: %(default)s; 0: no cluster)",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run the jobs on an existing dask cluster (tcp://host:8786) instead",
    )
    p.add_argument(
        "--size", default="128x128", metavar="W[xH]", help="image size (default: %(default)s)"
    )
    p.add_argument(
        "--frames",
        type=int,
        default=11,
        metavar="N",
        help="timed frames per model (default: %(default)s; 0: no timing)",
    )
    p.add_argument(
        "--brdf-samples",
        type=int,
        default=4096,
        metavar="N",
        help="direction pairs of each material's BRDF table (default: %(default)s)",
    )
    p.add_argument("--no-cache", action="store_true", help="ignore and do not write the cache")
    add_plugins_option(p)
    return p


def run(args: argparse.Namespace) -> int:
    """Run ``vislight study``; returns the exit status."""
    reg = load_registry(args)
    ops_message = missing_tools_message()
    if ops_message is not None:
        print(f"vislight: warning: {ops_message}", file=sys.stderr)
    try:
        mats = select_materials(args.materials)
    except MeasuredDataError as exc:
        raise CliError(str(exc)) from None
    except ValueError as exc:
        message = str(exc)  # some already name the option
        raise CliError(
            message if message.startswith("--materials") else f"--materials: {message}"
        ) from None
    if args.models:
        models = list(dict.fromkeys(s.strip() for s in args.models.split(",") if s.strip()))
        for n in models:
            reg.get(n)
    else:
        models = default_models(reg)
    if not models:
        raise CliError("--models: no model named")
    if args.sort_by is not None and args.sort_by not in models:
        raise CliError(
            f"--sort-by: {args.sort_by!r} is not a model of the study ({', '.join(models)})"
        )
    if args.scheduler is not None and not SCHEDULER_ADDRESS.fullmatch(args.scheduler):
        raise CliError(
            f"--scheduler: expected a dask scheduler's address like tcp://host:8786, "
            f"got {args.scheduler!r}"
        )
    if args.workers < 0:
        raise CliError(f"--workers: {args.workers} is negative")
    if not args.scheduler and args.workers > max_workers():
        raise CliError(
            f"--workers must be at most {max_workers()} (the processors), got {args.workers}"
        )
    if args.frames < 0:
        raise CliError(f"--frames must be at least 0, got {args.frames}")
    positive_int(args.frames or None, "--frames", MAX_FRAMES)
    positive_int(args.brdf_samples, "--brdf-samples", MAX_BRDF_SAMPLES)
    wh = size(args.size)
    json_path = output_file(args.json, "--json")
    plot_path = output_file(args.plot, "--plot")
    if args.scene:
        scene = load_scene(args.scene, reg, sessions=True)
    else:
        scene = Scene.single(mesh=args.mesh or "sphere")
    config = MaterialsStudyConfig(
        materials=[m.name for m in mats],
        models=models,
        fit=args.fit,
        scene=scene,
        size=wh,
        frames=args.frames,
        brdf_samples=max(16, args.brdf_samples),
        workers=args.workers,
        scheduler=args.scheduler,
        use_cache=not args.no_cache,
        plugins=tuple(str(Path(p).resolve()) for p in getattr(args, "plugins", []) or []),
    )
    try:
        with ProgressBar() as bar:
            study = run_materials_study(config, progress=bar, registry=reg)
    except KeyboardInterrupt:
        print(
            "vislight: cancelled (the fits done so far are cached: the same command resumes)",
            file=sys.stderr,
        )
        return 130
    except OSError as exc:
        raise CliError(f"--scheduler: cannot reach {args.scheduler}: {exc}") from None
    for message in study.warnings:  # after the progress bar's line
        print(f"vislight: warning: {message}", file=sys.stderr)
    print(format_study_table(study))
    print(
        f"\n{study.jobs} fits ({study.cached_jobs} from the cache) in {study.seconds:.1f} s, "
        f"{len(models)} models x {len(mats)} materials, {args.fit} fits"
    )
    write_json_and_plot(
        study.to_json(), json_path, plot_path, lambda p: write_study_plot(study, p, args.sort_by)
    )
    return 0
