"""The full MERL study: every registered model fitted to the 100 MERL materials, wall time.

Usage::

    .venv/bin/python benchmarks/measured_study.py [--materials merl] [--workers 2]
        [--fit brdf] [--json benchmarks/measured_study.json]

Runs :func:`vislight.analysis.study.run_materials_study` exactly as ``vislight study
--materials merl --fit brdf --workers 2`` does (every registered model but ``measured``)
(default mesh, size and BRDF table), with an empty cache of its own (every fit is
computed), and prints the wall time of the whole study (start-up of the local dask
cluster, the scene's pixels, the timing of every model and all the fits) and the
summary table, with the CPU time (this process and the cluster's workers) and the load
average at the start and the end (the machine is shared); ``--json`` writes them all. Issue
24 asks for the full MERL study of every model (Ngan's seven and the others) with BRDF-space
fits in at most 10 minutes on 2 workers.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from vislight.analysis.study import (  # noqa: E402
    MaterialsStudyConfig,
    default_models,
    format_study_table,
    run_materials_study,
    select_materials,
)
from vislight.files import atomic_write  # noqa: E402


def _cpu() -> float:
    """CPU seconds of this process and its waited-for children (the dask workers)."""
    t = 0.0
    for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN):
        r = resource.getrusage(who)
        t += r.ru_utime + r.ru_stime
    return t


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--materials", default="merl")
    ap.add_argument("--models", default=None, help="default: every registered model but measured")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--fit", default="brdf", choices=("brdf", "image"))
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    mats = [m.name for m in select_materials(args.materials)]
    models = args.models.split(",") if args.models else default_models()
    with tempfile.TemporaryDirectory(prefix="vislight-study-bench-") as cache:
        config = MaterialsStudyConfig(
            materials=mats,
            models=models,
            fit=args.fit,
            workers=args.workers,
            cache=Path(cache),
        )
        load0 = os.getloadavg()[0]
        cpu0 = _cpu()
        t0 = time.perf_counter()
        study = run_materials_study(config)
        wall = time.perf_counter() - t0
        cpu = _cpu() - cpu0  # this process and the cluster's (ended) worker processes
        load1 = os.getloadavg()[0]
    jobs = len(mats) * len(models)
    print(format_study_table(study))
    print()
    print(
        "| materials | models | fits | workers | fit | wall time | CPU time | per fit (x workers) "
        "| load average (start, end) |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    print(
        f"| {len(mats)} {args.materials} | {len(models)} | {jobs} | {args.workers} | {args.fit} "
        f"| {wall:.1f} s | {cpu:.1f} s | {wall * max(args.workers, 1) / jobs:.2f} s "
        f"| {load0:.1f}, {load1:.1f} |"
    )
    if args.json:
        doc = {
            "command": " ".join(["benchmarks/measured_study.py", *sys.argv[1:]]),
            "device": study.device,
            "materials": len(mats),
            "models": models,
            "fits": jobs,
            "workers": args.workers,
            "fit": args.fit,
            "wall_s": wall,
            "cpu_s": cpu,
            "load_average": [load0, load1],
            "summary": study.summary,
        }
        atomic_write(Path(args.json), json.dumps(doc, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
