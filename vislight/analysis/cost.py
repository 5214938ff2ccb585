"""What accuracy costs: each model's render time against its error versus a Mitsuba reference.

The study (:func:`run_study`) for one scene:

1. renders the physically based reference (:mod:`vislight.reference`,
   Mitsuba, ``direct`` by default, progressive, cached) with the preset
   material, together with a BRDF table of the material (Mitsuba's
   ``bsdf.eval``); a measured material (``merl:NAME``...) under local lights is
   exact instead, its network at every pixel (:mod:`vislight.analysis.references`);
2. fits every model's parameters and ``kd``, ``ks`` to the table
   (:func:`vislight.analysis.fit.fit_model`), and/or to the object's pixels
   (``fits``: one row per model and fit, ``fit`` ``"brdf"`` or ``"image"``);
3. renders every fitted model off screen at the reference's size and
   camera (ambient 0: the ambient term is the same for every model and is not
   part of the reference) and measures the relative RMSE over the object's
   interior pixels (:func:`vislight.analysis.fit.object_mask`) and the BRDF-space
   error (:func:`vislight.analysis.fit.brdf_l2`);
4. times every model: frames interleaved round-robin (each model's timed
   frame follows an untimed one that switches the program), median of
   ``frames``, multisampling off, ``Render()`` + ``WaitForCompletion()``. A
   flat baseline (the same glue and geometry with ``D = 1``, ``S = 0``) is
   timed in the same rounds and subtracted: ``ns_per_pixel = (ms - baseline)
   / shaded pixels``, ``ratio_to_lambert`` the same difference over
   Lambert's. Shader compile time: first frame in a fresh window minus a
   warm frame.

The API is Qt-free and meant to run in a worker thread: ``progress(fraction,
message)`` is called from that thread and ``cancel`` (a
``threading.Event`` or a callable) is polled; :class:`StudyCancelled` is
raised when it is set. The command (``vislight cost``) is :mod:`vislight.cli.cost`.
"""

from __future__ import annotations

import dataclasses
import math
import statistics
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vislight.analysis.fit import BRDFTable, brdf_l2, fit_model, object_mask, rel_rmse
from vislight.analysis.references import image_table, study_reference
from vislight.models import default_registry
from vislight.models.base import LightingModel
from vislight.reference import ReferenceCancelled, ReferenceResult
from vislight.reference.presets import check_reference, is_measured
from vislight.render.gbuffer import surface_buffers
from vislight.render.offscreen import OffscreenRenderer
from vislight.scene.document import Scene
from vislight.scene.transform import IDENTITY

__all__ = [
    "StudyConfig",
    "ModelCost",
    "StudyResult",
    "StudyCancelled",
    "run_study",
    "write_plot",
    "format_table",
    "FlatBaseline",
    "study_scene",
    "pareto_front",
    "DEFAULT_PRESET",
    "FITS",
]

#: Where a model can be fitted: Ngan's BRDF space, or the study's image.
FITS = ("brdf", "image")
#: The reference material of ``vislight cost`` when none is named.
DEFAULT_PRESET = "roughplastic-ggx-0.2"

StudyCancelled = ReferenceCancelled


class FlatBaseline(LightingModel, abstract=True):
    """The timing baseline: vislight's shading glue on the same geometry, ``D = 1``, no specular."""

    name = "flat-baseline"
    terms = ("diffuse",)
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 1.0; }\n"

    def diffuse(self, n, l, v, p):
        return np.ones(np.shape(n)[:-1])


FlatBaseline.label = "flat baseline"
FlatBaseline.params = ()


@dataclass
class StudyConfig:
    """What to study.

    Attributes
    ----------
    scene : Scene
        The compared object's mesh, material and textures, the lights and the camera preset
        (:func:`study_scene`; the object's model and the ambient light are ignored).
    size : (width, height)
    preset : str
        Reference material: a :data:`vislight.reference.PRESETS` name, or a measured
        material ``merl:NAME``, ``rgl:NAME``, ``nielsen:NAME`` (``vislight materials``).
    models : list of str or None
        Model names (default: every registered model).
    frames : int
        Timed frames per model (median).
    integrator, max_spp, min_spp, target_error, brdf_samples :
        Passed to the reference (:class:`vislight.reference.ReferenceSpec`).
    compile_times : bool
        Also measure each model's shader compile time.
    fits : tuple of str, optional
        Where to fit every model, of :data:`FITS`: ``"brdf"`` (the BRDF table) and/or
        ``"image"`` (the object's pixels); default both for a measured reference, BRDF space
        for a Mitsuba preset. Each model has one row per fit.
    use_cache : bool
        Use the reference cache.
    """

    scene: Scene = field(default_factory=Scene)
    size: tuple[int, int] = (256, 256)
    preset: str = DEFAULT_PRESET
    models: list[str] | None = None
    frames: int = 21
    integrator: str = "direct"
    max_spp: int = 64
    min_spp: int = 8
    target_error: float = 0.002
    brdf_samples: int = 4096
    compile_times: bool = True
    use_cache: bool = True
    fits: tuple[str, ...] | None = None


@dataclass
class ModelCost:
    """One model's row of the study."""

    name: str
    label: str
    params: dict[str, Any]
    material: dict[str, tuple[float, float, float]]
    ms_per_frame: float
    ns_per_pixel: float
    ratio_to_lambert: float | None
    rel_rmse: float
    brdf_l2: float
    compile_ms: float | None
    image: np.ndarray | None = None
    #: Where the parameters were fitted: ``"brdf"`` (Ngan's BRDF-space L2) or ``"image"``
    #: (least squares over the object's pixels in the study's scene).
    fit: str = "brdf"

    def to_json(self) -> dict[str, Any]:
        values = dict(self.params)
        values.update({k: [round(float(c), 6) for c in v] for k, v in self.material.items()})
        return {
            "name": self.name,
            "label": self.label,
            "params": _jsonable(values),
            "ms_per_frame": self.ms_per_frame,
            "ns_per_pixel": self.ns_per_pixel,
            "ratio_to_lambert": self.ratio_to_lambert,
            "rel_rmse": self.rel_rmse,
            "brdf_l2": self.brdf_l2,
            "compile_ms": self.compile_ms,
            "fit": self.fit,
        }


@dataclass
class StudyResult:
    """The study's outcome (see :func:`run_study`)."""

    device: str
    preset: str
    reference: ReferenceResult
    models: list[ModelCost]
    baseline_ms: float
    shaded_pixels: int
    size: tuple[int, int]
    mask: np.ndarray

    def to_json(self) -> dict[str, Any]:
        """The report: ``device``, ``reference`` {preset, spp, ...}, ``models`` [...], ..."""
        ref = self.reference
        return {
            "device": self.device,
            "reference": {
                "preset": self.preset,
                "spp": ref.spp,
                "estimated_error": ref.estimated_error,
                "integrator": ref.integrator,
                "variant": ref.variant,
                "seconds": ref.seconds,
                "cached": ref.cached,
                "history": ref.history,
            },
            "models": [m.to_json() for m in self.models],
            "baseline_ms_per_frame": self.baseline_ms,
            "shaded_pixels": self.shaded_pixels,
            "size": list(self.size),
        }

    def model(self, name: str, fit: str | None = None) -> ModelCost:
        """The row of model ``name`` (of fit ``fit``; default: its first row)."""
        for m in self.models:
            if m.name == name and (fit is None or m.fit == fit):
                return m
        raise KeyError(name)


def _jsonable(v: Any) -> Any:
    if isinstance(v, dict):
        return {k: _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, (np.floating, float)):
        return float(v)
    if isinstance(v, (np.integer,)):
        return int(v)
    return v


def _check_cancel(cancel) -> None:
    if cancel is not None and (cancel.is_set() if hasattr(cancel, "is_set") else cancel()):
        raise StudyCancelled("study cancelled")


def study_scene(scene: Scene) -> Scene:
    """What a study renders of ``scene``: the compared object, untransformed, under the scene's
    lights (no shadows), without ambient light, seen through the camera preset (front where
    the camera is explicit)."""
    obj = scene.subject.with_transform(IDENTITY)
    camera = scene.camera if "view" in scene.camera else {"view": "front"}
    lights = [dataclasses.replace(light, casts_shadows=False) for light in scene.lights]
    return Scene(objects=[obj], lights=lights, ambient=(0.0, 0.0, 0.0), camera=dict(camera))


def _setup(renderer, scene: Scene, model: type[LightingModel], params, material) -> None:
    """Show the study scene's object with ``model`` and these values."""
    s = scene.copy()
    s.objects[0] = dataclasses.replace(
        s.objects[0], model=model, params=dict(params or {}), material=dict(material or {})
    )
    renderer.load(s)


def _compile_ms(model: type[LightingModel], scene: Scene) -> float:
    """First frame in a fresh window (compile and link) minus the median warm frame."""
    with OffscreenRenderer((64, 64)) as r:
        _setup(r, scene, model, None, None)
        t0 = time.perf_counter()
        r.window.Render()
        r.window.WaitForCompletion()
        first = time.perf_counter() - t0
        warm = []
        for _ in range(5):
            t0 = time.perf_counter()
            r.window.Render()
            r.window.WaitForCompletion()
            warm.append(time.perf_counter() - t0)
    return max(first - statistics.median(warm), 0.0) * 1000.0


def run_study(
    config: StudyConfig,
    progress: Callable[[float, str], None] | None = None,
    cancel: Any = None,
    registry=None,
    reference: ReferenceResult | None = None,
) -> StudyResult:
    """Run the whole study; see the module docstring.

    Parameters
    ----------
    config : StudyConfig
    progress : callable(fraction, message), optional
        Called from the calling thread (0..1 over the whole study).
    cancel : threading.Event or callable, optional
        Raises :class:`StudyCancelled` soon after it is set (the reference
        child process is terminated).
    registry : Registry, optional
        Where model names are looked up (default: the process-wide one).
    reference : ReferenceResult, optional
        A reference already rendered for this scene and size (skips step 1).

    Returns
    -------
    StudyResult
    """
    report = progress or (lambda f, m: None)
    reg = registry if registry is not None else default_registry()
    names = list(config.models) if config.models else [m.name for m in reg]
    models = [reg.get(n) for n in names]
    check_reference(config.preset)
    fits_wanted = tuple(config.fits or (FITS if is_measured(config.preset) else ("brdf",)))
    for f in fits_wanted:
        if f not in FITS:
            raise ValueError(f"unknown fit {f!r} (fits: {', '.join(FITS)})")
    scene = study_scene(config.scene)
    with OffscreenRenderer(config.size) as r:
        # 1. reference (exact for a measured material under local lights; else Mitsuba)
        _setup(r, scene, FlatBaseline, {}, {})
        buffers = None
        if reference is None:
            reference, buffers = study_reference(
                config, scene, r, report, cancel, need_buffers="image" in fits_wanted
            )
        elif "image" in fits_wanted:
            buffers = surface_buffers(r)
        if reference.brdf is None:
            raise ValueError(
                "the reference has no BRDF table (brdf_samples = 0): nothing to fit to"
            )
        table = BRDFTable.from_reference(reference.brdf)
        tables = {"brdf": table}
        if "image" in fits_wanted:
            tables["image"] = image_table(buffers, reference, r.view.resolved_lights())

        # 2. fits, in each space asked for
        fits: dict[tuple[str, str], Any] = {}
        jobs = [(f, m) for f in fits_wanted for m in models]
        for i, (f, m) in enumerate(jobs):
            _check_cancel(cancel)
            report(0.6 + 0.1 * i / len(jobs), f"fitting {m.name} ({f} space)")
            fits[f, m.name] = fit_model(m, tables[f], cancel=cancel)

        # 3. images and errors; 4. timing (the first fit's parameters)
        images: dict[tuple[str, str], np.ndarray] = {}
        mask = None
        for f, m in jobs:
            _check_cancel(cancel)
            _setup(r, scene, m, fits[f, m.name].params, fits[f, m.name].material)
            res = r.render()
            images[f, m.name] = res.linear
            if mask is None:
                mask = object_mask(res.coverage, reference.coverage)
                shaded = int(res.coverage.sum())
        first = fits_wanted[0]
        configs: list[tuple[str, type[LightingModel], dict, dict]] = [
            ("flat-baseline", FlatBaseline, {}, {})
        ]
        configs += [
            (m.name, m, fits[first, m.name].params, fits[first, m.name].material) for m in models
        ]
        times: dict[str, list[float]] = {c[0]: [] for c in configs}
        device = r.device  # known once a frame is rendered
        rounds = max(1, int(config.frames))
        for k in range(rounds):
            _check_cancel(cancel)
            report(0.7 + 0.25 * k / rounds, f"timing: round {k + 1} of {rounds}")
            for name, model, params, material in configs:
                _setup(r, scene, model, params, material)
                r.render()  # untimed: switches the program
                t0 = time.perf_counter()
                r.window.Render()
                r.window.WaitForCompletion()
                times[name].append((time.perf_counter() - t0) * 1000.0)
    assert mask is not None
    compile_ms: dict[str, float | None] = {}
    for i, m in enumerate(models):
        _check_cancel(cancel)
        if config.compile_times:
            report(0.95 + 0.05 * i / len(models), f"compile time: {m.name}")
            compile_ms[m.name] = _compile_ms(m, scene)
        else:
            compile_ms[m.name] = None
    base = statistics.median(times["flat-baseline"])
    lam = statistics.median(times["lambert"]) - base if "lambert" in times else None
    rows = []
    for f, m in jobs:
        ms = statistics.median(times[m.name])
        fr = fits[f, m.name]
        rows.append(
            ModelCost(
                name=m.name,
                label=m.label,
                params=fr.params,
                material=fr.material,
                ms_per_frame=ms,
                ns_per_pixel=(ms - base) * 1e6 / max(shaded, 1),
                ratio_to_lambert=((ms - base) / lam) if lam is not None and lam > 0 else None,
                rel_rmse=rel_rmse(images[f, m.name], reference.image, mask),
                brdf_l2=brdf_l2(m, fr.params, fr.material["kd"], fr.material["ks"], table),
                compile_ms=compile_ms[m.name],
                image=images[f, m.name],
                fit=f,
            )
        )
    report(1.0, "study done")
    return StudyResult(
        device=device,
        preset=config.preset,
        reference=reference,
        models=rows,
        baseline_ms=base,
        shaded_pixels=shaded,
        size=tuple(config.size),
        mask=mask,
    )


# ----------------------------------------------------------------------
# Output
def _fmt_params(m: ModelCost) -> str:
    parts = []
    for k, v in m.params.items():
        parts.append(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}")
    for k, v in m.material.items():
        parts.append(
            f"{k}={np.mean(v):.3g}"
            if np.ptp(v) < 1e-3
            else f"{k}=" + ",".join(f"{c:.3g}" for c in v)
        )
    return " ".join(parts)


def format_table(result: StudyResult) -> str:
    """The study as a text table (the rows of ``vislight cost``)."""
    ref = result.reference
    sampling = (
        f"{ref.spp} spp, estimated error {ref.estimated_error:.2%}"
        if ref.variant != "exact"
        else "no sampling"
    )
    lines = [
        f"device: {result.device}",
        f"reference: {result.preset}, {ref.integrator}, {ref.variant}, {sampling}"
        f"{' (cached)' if ref.cached else f', {ref.seconds:.1f} s'}",
        f"{result.size[0]}x{result.size[1]}, {result.shaded_pixels} shaded pixels, flat baseline "
        f"{result.baseline_ms:.2f} ms/frame",
        "",
    ]
    head = (
        "model",
        "fitted parameters",
        "ms/frame",
        "ns/pixel",
        "x Lambert",
        "image err",
        "BRDF err",
    )
    both = any(m.fit != "brdf" for m in result.models)
    rows = [head]
    for m in result.models:
        rows.append(
            (
                f"{m.name} ({m.fit} fit)" if both else m.name,
                _fmt_params(m),
                f"{m.ms_per_frame:.2f}",
                f"{m.ns_per_pixel:.1f}",
                "-" if m.ratio_to_lambert is None else f"{m.ratio_to_lambert:.2f}",
                f"{m.rel_rmse:.2%}",
                f"{m.brdf_l2:.4f}",
            )
        )
    widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
    for j, r in enumerate(rows):
        lines.append(
            "  ".join(
                c.ljust(w) if i < 2 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths))
            )
        )
        if j == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)


def pareto_front(points: Sequence[tuple[float, float]]) -> list[int]:
    """Indices of the points no other point beats in both time and error, by increasing time."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def write_plot(result: StudyResult | dict, path: str | Path) -> Path:
    """The Pareto plot: ms/frame against relative RMSE, log axes, one labelled point per model,
    the reference's own error against its render time (spp doubling), and the Pareto front.

    ``result`` is a :class:`StudyResult` or its JSON report (:meth:`StudyResult.to_json`).
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    doc = result.to_json() if isinstance(result, StudyResult) else result
    models = doc["models"]
    ref = doc["reference"]
    fig = Figure(figsize=(8, 5.5), dpi=110)
    ax = fig.add_subplot(1, 1, 1)
    pts = [(m["ms_per_frame"], max(m["rel_rmse"], 1e-6)) for m in models]
    ax.scatter(
        [p[0] for p in pts],
        [p[1] for p in pts],
        color="tab:blue",
        zorder=3,
        label="local models (fitted)",
    )
    # Labels in a column to the right, spread in log(error) so that close points stay readable.
    order = sorted(range(len(pts)), key=lambda i: pts[i][1])
    ys, last = {}, None
    for i in order:
        y = pts[i][1] if last is None else max(pts[i][1], last * 1.22)
        ys[i] = last = y
    shift = (math.log(last) - math.log(pts[order[-1]][1])) / 2 if order else 0.0
    xmax = max(p[0] for p in pts) if pts else 1.0
    for i in order:
        ax.annotate(
            models[i]["name"],
            pts[i],
            xytext=(xmax * 2.2, ys[i] * math.exp(-shift)),
            fontsize=8,
            va="center",
            arrowprops={"arrowstyle": "-", "color": "0.6", "lw": 0.6},
        )
    front = pareto_front(pts)
    if front:
        fx = [pts[i][0] for i in front]
        fy = [pts[i][1] for i in front]
        sx, sy = [fx[0]], [fy[0]]
        for x, y in zip(fx[1:], fy[1:]):
            sx += [x, x]
            sy += [sy[-1], y]
        ax.plot(sx, sy, color="tab:green", lw=1.5, ls="--", zorder=2, label="Pareto front")
    hist = [h for h in ref.get("history", []) if h["estimated_error"] > 0 and h["seconds"] > 0]
    if hist:
        hx = [h["seconds"] * 1000.0 for h in hist]
        hy = [h["estimated_error"] for h in hist]
        ax.plot(
            hx,
            hy,
            "o-",
            color="tab:red",
            ms=4,
            zorder=3,
            label=f"reference ({ref['preset']}, {ref.get('variant', 'mitsuba')}): "
            "estimated error vs render time",
        )
        for h, x, y in zip(hist, hx, hy):
            ax.annotate(
                f"{h['spp']} spp",
                (x, y),
                textcoords="offset points",
                xytext=(4, -10),
                fontsize=7,
                color="tab:red",
            )
    ax.set_xscale("log")
    ax.set_yscale("log")
    tops = [p[1] for p in pts] + [ys[i] * math.exp(-shift) for i in order] + (hy if hist else [])
    if tops:
        ax.set_ylim(top=max(tops) * 2.5)  # room for the label column below the title
    ax.set_xlabel("time per frame [ms]")
    ax.set_ylabel("relative RMSE vs converged reference")
    size = doc.get("size", ["?", "?"])
    ax.set_title(
        f"What accuracy costs: {size[0]}x{size[1]}, reference {ref['preset']}, on {doc['device']}",
        fontsize=9,
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    with warnings.catch_warnings():
        warnings.simplefilter(
            "ignore", UserWarning
        )  # labels far outside a tiny plot: keep the figure as it is
        fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    return path
