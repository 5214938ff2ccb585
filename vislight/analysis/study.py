"""``vislight study``: every model fitted to every measured material, against its time per frame.

Ngan, Durand and Matusik ("Experimental analysis of BRDF models", EGSR 2005) fitted
analytic models to the 100 MERL materials. :func:`run_materials_study` redoes that for
any set of materials and models, on the user's mesh and lights, and puts the time axis
beside it:

1. the study scene (:func:`vislight.analysis.cost.study_scene`: the compared object, no
   shadows, no ambient) is rendered once off screen; its per-pixel normals and positions
   (:func:`vislight.render.gbuffer.surface_buffers`) become a :class:`StudyGeometry`;
2. every model is timed there (frames interleaved round-robin, median ``ms_per_frame``,
   multisampling off, ``Render()`` + ``WaitForCompletion()``);
3. one job per material x model (:mod:`vislight.analysis.study_jobs`) fits the model and
   measures ``brdf_l2`` and ``rel_rmse``. Jobs run through ``dask.distributed``: a local
   cluster of ``workers`` processes (one thread each) or an existing cluster
   (``scheduler``). Each result is cached by a hash of its inputs
   (:meth:`~vislight.analysis.study_jobs.FitJob.key`) as soon as it arrives, so an
   interrupted study resumes where it stopped;
4. the summary per model: median and 90th percentile of ``brdf_l2``, median ``rel_rmse``,
   ``ms_per_frame`` and ``ops``, the instruction counts of its composed fragment shader in the
   study scene (:mod:`vislight.shaders.spirv`; null without the tools).

The report (:meth:`MaterialsStudy.to_json`) is exactly ``{"device", "materials": [{"name",
"source", "models": [{"name", "params", "brdf_l2", "rel_rmse"}]}], "summary": [{"model",
"median_brdf_l2", "p90_brdf_l2", "median_rel_rmse", "ms_per_frame", "ops"}]}``.
"""

from __future__ import annotations

import dataclasses
import io
import logging
import math
import os
import statistics
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vislight.analysis.cost import study_scene
from vislight.analysis.cost_reference import MAX_IMAGE_PIXELS
from vislight.analysis.cost_report import format_ops
from vislight.analysis.fit import object_mask
from vislight.analysis.ops import renderer_ops
from vislight.analysis.study_jobs import (
    FitJob,
    StudyGeometry,
    read_cached,
    result_problem,
    run_job,
    write_cached,
)
from vislight.files import atomic_write
from vislight.models import default_registry, measured_data
from vislight.reference.exact import light_in_view
from vislight.render.gbuffer import surface_buffers
from vislight.render.offscreen import OffscreenRenderer
from vislight.scene.document import Scene

__all__ = [
    "MaterialsStudyConfig",
    "MaterialsStudy",
    "select_materials",
    "default_models",
    "study_geometry",
    "time_models",
    "run_materials_study",
    "write_study_plot",
    "sort_model",
    "study_figure",
    "format_study_table",
]

#: Thread variables of every local worker: one BLAS thread, so that the numbers do not
#: depend on the number of workers (and two workers do not fight over the cores).
WORKER_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def select_materials(spec: str) -> list[measured_data.Material]:
    """``merl``, ``rgl``, ``nielsen``, ``user`` (the user's MERL tables), ``all`` or
    ``NAME,NAME,...`` as materials (unknown
    names raise :class:`~vislight.models.measured_data.UnknownMaterialError`, closest names
    listed)."""
    spec = spec.strip()
    if spec == "all":
        return measured_data.materials()
    if spec in measured_data.SOURCES:
        found = measured_data.materials(spec)
        if not found:
            raise ValueError(
                f"--materials {spec}: none (add your MERL tables with vislight materials --add)"
            )
        return found
    names = [s.strip() for s in spec.split(",") if s.strip()]
    if not names:
        raise ValueError("--materials: no material named")
    return [measured_data.material(n) for n in dict.fromkeys(names)]


def default_models(registry=None) -> list[str]:
    """Every registered model but ``measured`` (fitting the materials to themselves)."""
    reg = registry if registry is not None else default_registry()
    return [m.name for m in reg if m.name != "measured"]


@dataclass
class MaterialsStudyConfig:
    """What to study (see the module docstring).

    Attributes
    ----------
    materials : list of str
        Material names (:func:`select_materials`).
    models : list of str
        Model names.
    fit : {"brdf", "image"}
        Where to fit: Ngan's BRDF space or the study scene's pixels.
    scene : Scene
        The object's mesh and the lights (:func:`vislight.analysis.cost.study_scene`).
    size : (width, height)
    frames : int
        Timed frames per model (median); 0 skips timing (``ms_per_frame`` null).
    brdf_samples, grid :
        The BRDF table's size; grid points per fitted parameter.
    workers : int
        Processes of the local cluster (ignored with ``scheduler``); 0 runs the jobs in
        this process (no dask).
    scheduler : str, optional
        Address of an existing dask scheduler.
    use_cache : bool
        Read and write the per-job cache.
    cache : Path, optional
        Cache folder (default :func:`~vislight.analysis.study_jobs.study_cache_dir`).
    plugins : tuple of str
        Model plugin folders the workers load too.
    """

    materials: list[str]
    models: list[str]
    fit: str = "brdf"
    scene: Scene = field(default_factory=lambda: Scene.single(mesh="sphere"))
    size: tuple[int, int] = (128, 128)
    frames: int = 11
    brdf_samples: int = 4096
    grid: int = 12
    workers: int = 2
    scheduler: str | None = None
    use_cache: bool = True
    cache: Path | None = None
    plugins: tuple[str, ...] = ()


@dataclass
class MaterialsStudy:
    """The study's outcome: per-material rows and the per-model summary."""

    device: str
    materials: list[dict[str, Any]]
    summary: list[dict[str, Any]]
    seconds: float = 0.0
    cached_jobs: int = 0
    jobs: int = 0
    #: What the study could not use and did again (cache entries of the wrong shape).
    warnings: list[str] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        """Exactly ``{"device", "materials", "summary"}`` (module docstring)."""
        return {"device": self.device, "materials": self.materials, "summary": self.summary}


def study_geometry(renderer, max_pixels: int = MAX_IMAGE_PIXELS) -> StudyGeometry:
    """The loaded scene's interior pixels (every k-th, at most ``max_pixels``) as a
    :class:`StudyGeometry`."""
    buffers = surface_buffers(renderer)
    idx = np.flatnonzero(object_mask(buffers.coverage))
    if idx.size > max_pixels:
        idx = idx[np.linspace(0, idx.size - 1, max_pixels).astype(int)]
    n = buffers.normal.reshape(-1, 3)[idx].astype(np.float64)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return StudyGeometry(
        n=n,
        p=buffers.position.reshape(-1, 3)[idx].astype(np.float64),
        v=np.array(buffers.view_vectors().reshape(-1, 3)[idx], dtype=np.float64),
        lights=[light_in_view(l, buffers.view_matrix) for l in renderer.view.resolved_lights()],
    )


def _show(renderer, scene: Scene, model: str, params=None) -> None:
    s = scene.copy()
    s.objects[0] = dataclasses.replace(s.objects[0], model=model, params=dict(params or {}))
    renderer.load(s)


def time_models(renderer, scene: Scene, models: Sequence[str], frames: int) -> dict[str, float]:
    """Median ms per frame of each model in ``scene`` (round-robin, each timed frame after an
    untimed one that switches the program)."""
    times: dict[str, list[float]] = {m: [] for m in models}
    for _ in range(max(1, int(frames))):
        for m in models:
            _show(renderer, scene, m)
            renderer.render()
            t0 = time.perf_counter()
            renderer.window.Render()
            renderer.window.WaitForCompletion()
            times[m].append((time.perf_counter() - t0) * 1000.0)
    renderer.release_context()
    return {m: statistics.median(t) for m, t in times.items()}


def _percentile(values: Sequence[float], q: float) -> float:
    vals = [v for v in values if v is not None and math.isfinite(v)]
    return float(np.percentile(vals, q)) if vals else math.nan


def _start_client(config: MaterialsStudyConfig):
    """A dask client: of the scheduler at ``config.scheduler`` or of a new local cluster."""
    from distributed import Client, LocalCluster

    if config.scheduler:
        return Client(config.scheduler, timeout="20s"), None
    saved = {k: os.environ.get(k) for k in WORKER_ENV}
    os.environ.update(WORKER_ENV)  # inherited by the worker processes
    try:
        cluster = LocalCluster(
            n_workers=max(1, int(config.workers)),
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.CRITICAL,
        )
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return Client(cluster), cluster


def _run_jobs(config, todo, geometry, done: Callable[[FitJob, dict], None]) -> None:
    """Run ``todo`` on dask (or here, with ``workers = 0``), calling ``done`` as each ends."""
    if not todo:
        return
    if config.workers == 0 and not config.scheduler:
        for job in todo:
            done(job, run_job(job, geometry))
        return
    from distributed import as_completed

    client, cluster = _start_client(config)
    futures = []
    try:
        geo = client.scatter(geometry, broadcast=True)
        futures = [client.submit(run_job, job, geo, pure=False) for job in todo]
        jobs = {f.key: job for f, job in zip(futures, todo)}
        for fut in as_completed(futures):
            done(jobs[fut.key], fut.result())
    finally:
        pending = [f for f in futures if not f.done()]
        if pending:
            client.cancel(pending, force=True)
        # Closing logs the workers' connections going away: not news to the user.
        quiet = [logging.getLogger(n) for n in ("distributed", "tornado", "asyncio")]
        levels = [q.level for q in quiet]
        for q in quiet:
            q.setLevel(logging.CRITICAL + 1)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                client.close(timeout=10)
                if cluster is not None:
                    cluster.close(timeout=10)
        finally:
            for q, level in zip(quiet, levels):
                q.setLevel(level)


def run_materials_study(
    config: MaterialsStudyConfig,
    progress: Callable[[float, str], None] | None = None,
    registry=None,
) -> MaterialsStudy:
    """Run the study (module docstring). ``progress(fraction, message)`` is called in this
    thread; KeyboardInterrupt cancels the jobs still running (those done stay cached)."""
    report = progress or (lambda f, m: None)
    reg = registry if registry is not None else default_registry()
    if config.fit not in ("brdf", "image"):
        raise ValueError(f"--fit: {config.fit!r} is not brdf or image")
    mats = [measured_data.material(n) for n in config.materials]
    models = [reg.get(n).name for n in config.models]
    t0 = time.perf_counter()
    scene = study_scene(config.scene)
    if not scene.lights:
        raise ValueError("the scene has no light on the compared object: every image error "
                         "would be undefined")  # fmt: skip
    report(0.0, "study scene: rendering its pixels")
    with OffscreenRenderer(config.size, reg) as r:
        _show(r, scene, "lambert")
        r.render()
        geometry = study_geometry(r)
        if geometry.n.shape[0] == 0:
            w, h = config.size
            raise ValueError(f"the compared object covers no pixel of the {w}x{h} image (a "
                             "zero-area, collinear or tiny mesh, or one out of view): nothing "
                             "to compare")  # fmt: skip
        ops = _model_ops(r, scene, models)
        ms: dict[str, float | None] = {m: None for m in models}
        if config.frames > 0:
            report(0.02, f"timing {len(models)} models")
            ms.update(time_models(r, scene, models, config.frames))
        device = r.device
    digest = geometry.digest()
    jobs = [
        FitJob(m.name, model, config.fit, config.brdf_samples, config.grid, tuple(config.plugins))
        for m in mats
        for model in models
    ]
    keys = {job: job.key(digest, reg) for job in jobs}
    damaged: list[str] = []  # cache entries of the wrong shape
    results = _cached_results(config, jobs, keys, damaged)
    cached = len(results)
    todo = [j for j in jobs if j not in results]

    def done(job: FitJob, result: dict) -> None:
        problem = result_problem(result)
        if problem is not None:  # a NaN reaches neither the cache nor the report
            raise ValueError(f"model {job.model!r} fitted to {job.material}: {problem} (its "
                             "NumPy twin gives NaN or infinity, or no light reaches the "
                             "object)")  # fmt: skip
        results[job] = result
        if config.use_cache:
            write_cached(keys[job], result, config.cache)
        k = len(results)
        report(0.05 + 0.95 * k / len(jobs), f"{k}/{len(jobs)} fits ({cached} cached)")

    report(0.05, f"{cached}/{len(jobs)} fits cached, {len(todo)} to run")
    _run_jobs(config, todo, geometry, done)
    materials = _material_rows(config, mats, models, results)
    summary = _summary(models, materials, ms, ops)
    report(1.0, "study done")
    return MaterialsStudy(
        device, materials, summary, time.perf_counter() - t0, cached, len(jobs), damaged
    )


def _cached_results(config: MaterialsStudyConfig, jobs, keys, damaged) -> dict[FitJob, dict]:
    """The jobs' results already in the cache (none without ``config.use_cache``); entries of
    the wrong shape are left out, each a line in ``damaged``."""
    results: dict[FitJob, dict] = {}
    if config.use_cache:
        for job in jobs:
            hit = read_cached(keys[job], config.cache, damaged)
            if hit is not None:
                results[job] = hit
    return results


def _material_rows(config: MaterialsStudyConfig, mats, models, results) -> list[dict[str, Any]]:
    """The report's ``materials``: each material with its models' results, in order."""
    return [
        {
            "name": m.name,
            "source": m.source,
            "models": [
                results[
                    FitJob(
                        m.name,
                        x,
                        config.fit,
                        config.brdf_samples,
                        config.grid,
                        tuple(config.plugins),
                    )
                ]
                for x in models
            ],
        }
        for m in mats
    ]


def _model_ops(renderer, scene: Scene, models: Sequence[str]) -> dict[str, dict | None]:
    """Each model's instruction counts at its default values in ``scene``."""
    out: dict[str, dict | None] = {}
    for m in models:
        _show(renderer, scene, m)
        out[m] = renderer_ops(renderer)
    return out


def _summary(models, materials, ms, ops) -> list[dict[str, Any]]:
    """The report's ``summary``: per model, its errors' median and 90th percentile over the
    materials, its ms per frame and its instruction counts."""
    summary = []
    for i, x in enumerate(models):
        l2 = [row["models"][i]["brdf_l2"] for row in materials]
        rr = [row["models"][i]["rel_rmse"] for row in materials]
        summary.append(
            {
                "model": x,
                "median_brdf_l2": _percentile(l2, 50),
                "p90_brdf_l2": _percentile(l2, 90),
                "median_rel_rmse": _percentile(rr, 50),
                "ms_per_frame": ms[x],
                "ops": ops.get(x),
            }
        )
    return summary


# ----------------------------------------------------------------------
# Output
def format_study_table(study: MaterialsStudy | dict) -> str:
    """The summary as a text table, by median BRDF error."""
    doc = study.to_json() if isinstance(study, MaterialsStudy) else study
    rows = sorted(doc["summary"], key=lambda s: s["median_brdf_l2"])
    head = ("model", "median BRDF L2", "p90 BRDF L2", "median image err", "ms/frame", "ops")
    out = [head] + [
        (
            s["model"],
            f"{s['median_brdf_l2']:.4f}",
            f"{s['p90_brdf_l2']:.4f}",
            f"{s['median_rel_rmse']:.2%}",
            "-" if s["ms_per_frame"] is None else f"{s['ms_per_frame']:.2f}",
            format_ops(s.get("ops")),
        )
        for s in rows
    ]
    widths = [max(len(r[i]) for r in out) for i in range(len(head))]
    lines = [f"device: {doc['device']}, {len(doc['materials'])} materials", ""]
    for j, r in enumerate(out):
        lines.append(
            "  ".join(
                c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths))
            )
        )
        if j == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)


def sort_model(study: MaterialsStudy | dict, sort_by: str | None = None) -> str:
    """The model whose errors order the materials of Ngan's figure: ``sort_by``, or the one
    of the lowest median BRDF error (``ValueError`` naming the models for one not in the study)."""
    doc = study.to_json() if isinstance(study, MaterialsStudy) else study
    names = [s["model"] for s in doc["summary"]]
    if sort_by is not None:
        if sort_by not in names:
            raise ValueError(f"--sort-by: {sort_by!r} is not a model of the study "
                             f"({', '.join(names)})")  # fmt: skip
        return sort_by
    finite = [s for s in doc["summary"] if math.isfinite(s["median_brdf_l2"])]
    return min(finite or doc["summary"], key=lambda s: s["median_brdf_l2"])["model"]


def _colour(i: int, count: int) -> str:
    """Model ``i``'s colour: matplotlib's ten-colour cycle (past ten models the markers and line
    styles of Ngan's figure tell them apart)."""
    return f"C{i % 10}"


def _cost_panel(ax, doc: dict) -> None:
    """Each model's error distribution (quartiles, whiskers at 10 and 90 %, the median marked)
    against its ms/frame, log axes."""
    names = [s["model"] for s in doc["summary"]]
    xs = []
    for i, s in enumerate(doc["summary"]):
        l2 = np.array([row["models"][i]["brdf_l2"] for row in doc["materials"]], dtype=float)
        l2 = np.maximum(l2[np.isfinite(l2)], 1e-6)
        x = s["ms_per_frame"] if s["ms_per_frame"] else float(i + 1)
        xs.append(x)
        if not l2.size:
            continue
        p10, q1, med, q3, p90 = np.percentile(l2, [10, 25, 50, 75, 90])
        colour = _colour(i, len(names))
        ax.vlines(x, p10, p90, color=colour, lw=1)
        ax.vlines(x, q1, q3, color=colour, lw=7, alpha=0.55)
        ax.plot([x], [med], "o", color=colour, ms=5, zorder=3)
        ax.annotate(
            names[i], (x, med), xytext=(7, 0), textcoords="offset points", fontsize=8, va="center"
        )
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(
        "time per frame [ms]" if any(s["ms_per_frame"] for s in doc["summary"]) else "model"
    )
    ax.set_ylabel("BRDF-space L2 after fitting [1/sr] (10/25/50/75/90 %)")
    ax.set_title("What accuracy costs", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    if xs:
        ax.set_xlim(min(xs) / 1.5, max(xs) * 2.5)


#: Line styles of Ngan's figure: colour and marker cycle, so that ten and more models stay apart.
_MARKERS = ("o", "s", "^", "v", "D", "x", "+", "*", "<", ">", "p", "h")


def _ngan_panel(ax, doc: dict, key: str) -> None:
    """Ngan et al.'s figure: each model's error on every material, the materials sorted by the
    error of model ``key``, log scale."""
    names = [s["model"] for s in doc["summary"]]
    errors = np.array(
        [[row["models"][i]["brdf_l2"] for i in range(len(names))] for row in doc["materials"]],
        dtype=float,
    ).reshape(len(doc["materials"]), len(names))
    k = names.index(key)
    order = np.argsort(np.where(np.isfinite(errors[:, k]), errors[:, k], np.inf), kind="stable")
    x = np.arange(len(order))
    medians = np.nanmedian(np.where(np.isfinite(errors), errors, np.nan), axis=0)
    for i in np.argsort(medians):  # the legend from the best model down
        y = np.maximum(errors[order, i], 1e-6)
        ax.plot(
            x,
            y,
            marker=_MARKERS[i % len(_MARKERS)],
            ms=3,
            lw=2.0 if i == k else 0.8,
            ls="-" if i < 10 or i == k else "--",
            color="black" if i == k else _colour(i, len(names)),
            label=names[i],
            zorder=3 if i == k else 2,
        )
    ax.set_yscale("log")
    ax.set_xlabel(f"material, sorted by the error of {key}")
    ax.set_ylabel("BRDF-space L2 after fitting [1/sr]")
    ax.set_title("Each model's error on every material (as Ngan et al. 2005 plot it)", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.set_xlim(-1, max(len(order), 1))
    ax.legend(fontsize=7, ncol=2, loc="upper left", framealpha=0.8)


def study_figure(study: MaterialsStudy | dict, sort_by: str | None = None):
    """The study's figure (a matplotlib ``Figure``, no GUI backend): each model's error
    distribution over the materials against its ms/frame (log axes: what accuracy costs in time
    over real materials), and beside it Ngan et al.'s figure (each model's error on every
    material, the materials sorted by the error of ``sort_by``, default the model of the lowest
    median error, :func:`sort_model`; log scale)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    doc = study.to_json() if isinstance(study, MaterialsStudy) else study
    key = sort_model(doc, sort_by)
    fig = Figure(figsize=(15, 6), dpi=100)
    _cost_panel(fig.add_subplot(1, 2, 1), doc)
    _ngan_panel(fig.add_subplot(1, 2, 2), doc, key)
    sources = sorted({row["source"] for row in doc["materials"]})
    fig.suptitle(
        f"{len(doc['summary'])} models fitted to {len(doc['materials'])} measured materials "
        f"({', '.join(sources)}), on {doc['device']}",
        fontsize=10,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        fig.tight_layout()
    return fig


def write_study_plot(
    study: MaterialsStudy | dict, path: str | Path, sort_by: str | None = None
) -> Path:
    """:func:`study_figure` as a PNG (1500 x 600 pixels), written atomically."""
    buf = io.BytesIO()
    study_figure(study, sort_by).savefig(buf, format="png")
    return atomic_write(Path(path), buf.getvalue())
