"""What accuracy costs: each model's render time against its error versus a Mitsuba reference.

The study (:func:`run_study`) for one scene:

1. renders the physically based reference (:mod:`vislight.reference`,
   Mitsuba, ``direct`` by default, progressive, cached) with the preset
   material, together with a BRDF table of the material (Mitsuba's
   ``bsdf.eval``); a measured material (``merl:NAME``...) under local lights is
   exact instead, its network at every pixel (:mod:`vislight.analysis.cost_reference`);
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
   / shaded pixels`` (the baseline never has an environment), ``ratio_to_lambert``
   the same difference over Lambert's. Shader compile time: first frame in a fresh window minus a
   warm frame.

Under an environment (the scene's ``[environment]`` or ``StudyConfig.environment``) the
reference is lit by Mitsuba's ``envmap`` emitter of the same radiance, each model's image is the
estimate of ``samples`` environment samples per pixel (timed as one frame of them), and each
Monte Carlo model adds rows of samples per pixel (:data:`SPP_STEPS`: error and ms per frame of
one frame of that many samples), shown beside the reference's own convergence. Without an
environment nothing of this runs and the figures are those of a study before environments.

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
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vislight.analysis.cost_reference import image_table, refine_study_reference, study_reference
from vislight.analysis.fit import BRDFTable, brdf_l2, fit_model, object_mask, rel_rmse
from vislight.analysis.model_specs import ModelSpec, parse_model_specs
from vislight.analysis.noise import net_error, reference_noise
from vislight.analysis.ops import renderer_ops
from vislight.models import default_registry
from vislight.models.base import LightingModel
from vislight.reference import ReferenceCancelled, ReferenceResult
from vislight.reference.presets import check_reference, is_measured
from vislight.reference.refine import DEFAULT_BUDGET
from vislight.render.accumulate import DEFAULT_SAMPLES, render_converged
from vislight.render.gbuffer import surface_buffers
from vislight.render.offscreen import OffscreenRenderer
from vislight.scene.document import Scene
from vislight.scene.environment import Environment
from vislight.scene.transform import IDENTITY

__all__ = [
    "StudyConfig",
    "ModelCost",
    "StudyResult",
    "StudyCancelled",
    "run_study",
    "FlatBaseline",
    "study_scene",
    "median_interval",
    "shading_cost",
    "DEFAULT_PRESET",
    "SPP_STEPS",
    "FITS",
]

#: The samples per pixel of the environment rows.
SPP_STEPS = (1, 4, 16, 64, 256)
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
        Model names, or model specs fixing some values (``microfacet:d=beckmann``, one row
        each: :mod:`vislight.analysis.model_specs`) (default: every registered model).
    frames : int
        Timed frames per model (median).
    integrator, max_spp, min_spp, target_error, brdf_samples :
        Passed to the reference (:class:`vislight.reference.ReferenceSpec`).
    compile_times : bool
        Also measure each model's shader compile time.
    use_cache : bool
        Use the reference cache.
    environment : Environment or None
        Light the study by this environment (None: the scene's own, if any).
    samples : int
        Environment samples per pixel of each Monte Carlo model's image and timed frame.
    spp_steps : tuple of int
        The samples per pixel of the environment rows.
    reference_budget : float
        Seconds of rendering the Mitsuba reference may take in all: it is refined (samples
        doubled) until its noise is below a quarter of the smallest model error net of it, or
        this budget is spent (0: no refinement, it stops at ``max_spp`` or ``target_error``).
    fits : tuple of str, optional
        Where to fit every model, of :data:`FITS`: ``"brdf"`` (the BRDF table) and/or
        ``"image"`` (the object's pixels); default both for a measured reference, BRDF space
        for a Mitsuba preset and under an environment (the image of an environment is an integral,
        not a sum over lights). Each model has one row per fit.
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
    environment: Environment | None = None
    samples: int = DEFAULT_SAMPLES
    spp_steps: tuple[int, ...] = SPP_STEPS
    fits: tuple[str, ...] | None = None
    reference_budget: float = DEFAULT_BUDGET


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
    #: 95 % intervals (bootstrap over the interleaved rounds) of ms/frame and ns/pixel.
    ms_per_frame_ci: tuple[float, float] = (0.0, 0.0)
    ns_per_pixel_ci: tuple[float, float] = (0.0, 0.0)
    #: 95 % interval of :attr:`ratio_to_lambert` (the upper end infinite where Lambert's own
    #: shading cost is within noise of 0).
    ratio_to_lambert_ci: tuple[float, float] = (math.nan, math.nan)
    #: Where the parameters were fitted: ``"brdf"`` (Ngan's BRDF-space L2) or ``"image"``
    #: (least squares over the object's pixels in the study's scene).
    fit: str = "brdf"
    #: The instruction counts of the program the row's image was rendered with
    #: (:mod:`vislight.shaders.spirv`); None without the tools.
    ops: dict[str, float] | None = None
    #: The reference's own relative noise over the object's pixels, and ``rel_rmse`` net of it
    #: with its 95 % interval (:mod:`vislight.analysis.noise`).
    reference_noise: float = 0.0
    rel_rmse_net: float = math.nan
    rel_rmse_net_ci: tuple[float, float] = (math.nan, math.nan)

    @property
    def below_noise(self) -> bool:
        """Whether the shading cost is below measurement noise (its interval reaches 0)."""
        return self.ns_per_pixel_ci[0] <= 0.0

    def undefined(self) -> dict[str, str]:
        """The errors this row cannot state (NaN or infinite), each with the reason."""
        out = {}
        if not math.isfinite(self.rel_rmse):
            out["rel_rmse"] = (
                "the model's image has NaN or infinite pixels on the object"
                if self.image is not None and not np.isfinite(self.image).all()
                else "the reference is black on the object's pixels (no light reaches them)"
            )
        if not math.isfinite(self.brdf_l2):
            out["brdf_l2"] = "the model's NumPy twin returns NaN or infinity"
        return out

    def to_json(self) -> dict[str, Any]:
        """The row as JSON; an error that is undefined is ``null``, its reason in
        ``"undefined"`` (JSON has no NaN)."""
        values = dict(self.params)
        values.update({k: [round(float(c), 6) for c in v] for k, v in self.material.items()})
        undefined = self.undefined()
        row = {
            "name": self.name,
            "label": self.label,
            "params": _jsonable(values),
            "ms_per_frame": self.ms_per_frame,
            "ns_per_pixel": self.ns_per_pixel,
            "ms_per_frame_ci": list(self.ms_per_frame_ci),
            "ns_per_pixel_ci": list(self.ns_per_pixel_ci),
            "below_noise": self.below_noise,
            "ratio_to_lambert": self.ratio_to_lambert,
            "ratio_to_lambert_ci": [_finite_or_none(x) for x in self.ratio_to_lambert_ci],
            "rel_rmse": None if "rel_rmse" in undefined else self.rel_rmse,
            "reference_noise": _finite_or_none(self.reference_noise),
            "rel_rmse_net": None if "rel_rmse" in undefined else _finite_or_none(self.rel_rmse_net),
            "rel_rmse_net_ci": None
            if "rel_rmse" in undefined or not all(map(math.isfinite, self.rel_rmse_net_ci))
            else list(self.rel_rmse_net_ci),
            "brdf_l2": None if "brdf_l2" in undefined else self.brdf_l2,
            "compile_ms": self.compile_ms,
            "fit": self.fit,
            "ops": self.ops,
        }
        if undefined:  # only where there is one: other reports unchanged
            row["undefined"] = undefined
        return row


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
    #: The environment (its ``[environment]`` table and label) and samples per pixel, or None.
    environment: dict[str, Any] | None = None
    #: Rows ``{"model", "spp", "rel_rmse", "ms_per_frame"}`` of each Monte Carlo model.
    samples: list[dict[str, Any]] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        """The report: ``device``, ``reference`` {preset, spp, ...}, ``models`` [...], ..."""
        ref = self.reference
        out = {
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
                "ended_by": ref.ended_by,
                "noise": _finite_or_none(self.reference_noise()),
            },
            "models": [m.to_json() for m in self.models],
            "baseline_ms_per_frame": self.baseline_ms,
            "shaded_pixels": self.shaded_pixels,
            "size": list(self.size),
        }
        if self.environment is not None:  # only where there is one: other reports unchanged
            out["environment"] = self.environment
            out["samples"] = self.samples
        return out

    def reference_noise(self) -> float:
        """The reference's relative noise over the object's interior pixels (0: exact)."""
        return reference_noise(self.reference.image, self.reference.variance, self.mask)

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


def _finite_or_none(x: float) -> float | None:
    """``x``, or None where it is NaN or infinite (JSON has no NaN)."""
    return x if math.isfinite(x) else None


def _check_cancel(cancel) -> None:
    if cancel is not None and (cancel.is_set() if hasattr(cancel, "is_set") else cancel()):
        raise StudyCancelled("study cancelled")


def median_interval(samples, level: float = 0.95, resamples: int = 2000, seed: int = 0):
    """A ``level`` confidence interval of the median of ``samples`` (percentile bootstrap)."""
    x = np.asarray(samples, dtype=float)
    if x.size < 2:
        v = float(x[0]) if x.size else 0.0
        return (v, v)
    rng = np.random.default_rng(seed)
    medians = np.median(x[rng.integers(0, x.size, (resamples, x.size))], axis=1)
    a = (1.0 - level) / 2.0
    return (float(np.quantile(medians, a)), float(np.quantile(medians, 1.0 - a)))


def shading_cost(times, baseline, level: float = 0.95):
    """``(median, interval)`` of a model's ms per frame over the flat baseline's, from rounds
    timed interleaved (round ``k`` of both in the same pass: paired differences)."""
    d = np.asarray(times, dtype=float) - np.asarray(baseline, dtype=float)
    return float(np.median(d)), median_interval(d, level)


def cost_ratio(shading, shading_ci, lam, lam_ci) -> tuple[float | None, tuple[float, float]]:
    """A model's shading cost over Lambert's: ``(ratio, (lo, hi))``, from both costs and their
    95 % intervals (``lo`` the smallest cost over the largest Lambert's, ``hi`` the other way
    round, infinite where Lambert's reaches 0).

    The ratio is a number wherever its interval excludes 1 (the model measurably dearer or
    cheaper than Lambert), or both costs are measurably above 0: ``shading / lam``, or ``lo``
    where Lambert's own cost is 0 or below (a lower bound). None: the two are within noise of
    each other and Lambert's of 0.
    """
    s_lo, s_hi = max(shading_ci[0], 0.0), max(shading_ci[1], 0.0)
    l_lo, l_hi = lam_ci
    lo = s_lo / l_hi if l_hi > 0 else math.inf
    hi = s_hi / l_lo if l_lo > 0 else math.inf
    if l_hi <= 0:
        lo = math.inf if s_lo > 0 else math.nan
    excludes = lo > 1 or hi < 1
    if lam > 0 and (excludes or (shading_ci[0] > 0 and l_lo > 0)):
        return shading / lam, (lo, hi)
    if excludes and math.isfinite(lo):
        return lo, (lo, hi)
    return None, (lo, hi)


def study_scene(scene: Scene) -> Scene:
    """What a study renders of ``scene``: the compared object, untransformed, under the scene's
    lights (no shadows), without ambient light, seen through the camera preset (front where
    the camera is explicit)."""
    obj = scene.subject.with_transform(IDENTITY)
    camera = scene.camera if "view" in scene.camera else {"view": "front"}
    lights = [dataclasses.replace(light, casts_shadows=False) for light in scene.lights]
    return Scene(
        objects=[obj],
        lights=lights,
        ambient=(0.0, 0.0, 0.0),
        camera=dict(camera),
        environment=scene.environment,
    )


def _setup(renderer, scene: Scene, model: type[LightingModel], params, material) -> None:
    """Show the study scene's object with ``model`` and these values."""
    s = scene.copy()
    s.objects[0] = dataclasses.replace(
        s.objects[0], model=model, params=dict(params or {}), material=dict(material or {})
    )
    renderer.load(s)


def _compile_ms(model: type[LightingModel], scene: Scene, values=None) -> float:
    """First frame in a fresh window (compile and link) minus the median warm frame (of the
    variant ``values`` select, for a specialised model)."""
    with OffscreenRenderer((64, 64)) as r:
        _setup(r, scene, model, values, None)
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
    models = parse_model_specs(config.models or [m.name for m in reg], reg)
    scene, fits_wanted = _checked_scene_and_fits(config)
    jobs = [(f, m) for f in fits_wanted for m in models]
    with OffscreenRenderer(config.size) as r:
        # 1. reference (exact for a measured material under local lights; else Mitsuba)
        reference, tables = _reference_and_tables(
            config, scene, r, report, cancel, reference, fits_wanted
        )
        # 2. fits, in each space asked for
        fits = _fit_all(jobs, tables, report, cancel)
        # 3. images and errors (converged under an environment); 4. timing (first fit's values)
        images, mask, shaded, ops = _fitted_images(r, scene, jobs, fits, reference, config, cancel)
        # 3b. the reference refined until its noise is below the models' errors (or its budget)
        reference = refine_study_reference(
            config, scene, reference, images.values(), mask, report, cancel
        )
        configs = _timing_configs(models, fits, fits_wanted[0])
        device = r.device  # known once a frame is rendered
        spp_rows = (
            _spp_rows(r, scene, configs[1:], reference, mask, config.spp_steps, cancel)
            if scene.environment is not None
            else []
        )
        times = _timed_rounds(r, scene, configs, config, report, cancel)
    assert mask is not None
    compile_ms = _compile_times(models, scene, config, report, cancel)
    rows = [
        _model_row(m, fit, fits[fit, m.name], times, images[fit, m.name], shaded, compile_ms,
                   reference, mask, tables["brdf"], ops[fit, m.name])
        for fit, m in jobs
    ]  # fmt: skip
    report(1.0, "study done")
    return StudyResult(
        device=device,
        preset=config.preset,
        reference=reference,
        models=rows,
        baseline_ms=statistics.median(times["flat-baseline"]),
        shaded_pixels=shaded,
        size=tuple(config.size),
        mask=mask,
        environment=None if scene.environment is None else _environment_doc(scene, config),
        samples=spp_rows,
    )


def _environment_doc(scene: Scene, config: StudyConfig) -> dict[str, Any]:
    """The report's environment: its ``[environment]`` table, label and samples per pixel."""
    return {
        **scene.environment.to_dict(),
        "label": scene.environment.label(),
        "samples": int(config.samples),
    }


def _checked_scene_and_fits(config: StudyConfig) -> tuple[Scene, tuple[str, ...]]:
    """The study scene of ``config`` and the fits it asks for, checked (ValueError)."""
    check_reference(config.preset)
    scene = study_scene(config.scene)
    if config.environment is not None:
        scene.environment = config.environment
    if int(config.samples) < 1:
        raise ValueError(f"samples must be at least 1, got {config.samples!r}")
    if not scene.lights and scene.environment is None:
        raise ValueError("the scene has no light on the compared object (no lights and no "
                         "environment): every error would be undefined")  # fmt: skip
    lit = scene.environment is None  # lights alone: a pixel is a sum over them
    fits_wanted = tuple(config.fits or (FITS if is_measured(config.preset) and lit else ("brdf",)))
    for f in fits_wanted:
        if f not in FITS:
            raise ValueError(f"unknown fit {f!r} (fits: {', '.join(FITS)})")
    if "image" in fits_wanted and not lit:
        raise ValueError("an image-space fit needs a scene lit by its lights alone, not by an "
                         "environment (fit in BRDF space)")  # fmt: skip
    return scene, fits_wanted


def check_covers_pixels(coverage: np.ndarray, size) -> None:
    """Raise ValueError where the compared object covers no interior pixel of the image
    (:func:`~vislight.analysis.fit.object_mask`): its errors would be undefined (NaN)."""
    if not object_mask(coverage).any():
        w, h = size
        raise ValueError(
            f"the compared object covers no pixel of the {w}x{h} image (a zero-area, "
            "collinear or tiny mesh, or one out of view): nothing to compare"
        )


def _reference_and_tables(
    config: StudyConfig, scene: Scene, r, report, cancel, reference, fits_wanted
) -> tuple[ReferenceResult, dict[str, Any]]:
    """Step 1: the reference (``reference`` if given) and the fitting table of each fit."""
    _setup(r, scene, FlatBaseline, {}, {})
    check_covers_pixels(r.render().coverage, config.size)
    buffers = None
    if reference is None:
        reference, buffers = study_reference(
            config, scene, r, report, cancel, need_buffers="image" in fits_wanted
        )
    elif "image" in fits_wanted:
        buffers = surface_buffers(r)
    if reference.brdf is None:
        raise ValueError("the reference has no BRDF table (brdf_samples = 0): nothing to fit to")
    tables: dict[str, Any] = {"brdf": BRDFTable.from_reference(reference.brdf)}
    if "image" in fits_wanted:
        tables["image"] = image_table(buffers, reference, r.view.resolved_lights())
    return reference, tables


def _fit_all(jobs, tables, report, cancel) -> dict[tuple[str, str], Any]:
    """Step 2: every ``(fit, model spec)`` job fitted to its table (the spec's values fixed)."""
    fits: dict[tuple[str, str], Any] = {}
    for i, (f, m) in enumerate(jobs):
        _check_cancel(cancel)
        report(0.6 + 0.1 * i / len(jobs), f"fitting {m.name} ({f} space)")
        fits[f, m.name] = fit_model(
            m.model, tables[f], start=m.values, fixed=m.values, cancel=cancel
        )
    return fits


def _fitted_images(r, scene, jobs, fits, reference, config, cancel):
    """Step 3: each job's image with its fitted values (``samples`` per pixel under an
    environment), the object's interior mask, its shaded pixels and each job's instruction
    counts (of the program the image was rendered with)."""
    images: dict[tuple[str, str], np.ndarray] = {}
    ops: dict[tuple[str, str], dict[str, float] | None] = {}
    mask, shaded = None, 0
    for f, m in jobs:
        _check_cancel(cancel)
        _setup(r, scene, m.model, fits[f, m.name].params, fits[f, m.name].material)
        res = render_converged(r, config.samples)
        images[f, m.name] = res.linear
        ops[f, m.name] = renderer_ops(r)
        if mask is None:
            mask = object_mask(res.coverage, reference.coverage)
            shaded = int(res.coverage.sum())
    return images, mask, shaded, ops


def _timing_configs(
    models: list[ModelSpec], fits, first: str
) -> list[tuple[str, type[LightingModel], dict, dict]]:
    """``(name, model, params, material)`` of the timed frames: the flat baseline, then each
    model spec with the values of its ``first`` fit."""
    configs: list[tuple[str, type[LightingModel], dict, dict]] = [
        ("flat-baseline", FlatBaseline, {}, {})
    ]
    configs += [
        (m.name, m.model, fits[first, m.name].params, fits[first, m.name].material) for m in models
    ]
    return configs


def _timed_rounds(r, scene, configs, config, report, cancel) -> dict[str, list[float]]:
    """Step 4: ms of each model's frame in ``config.frames`` interleaved rounds, the flat
    baseline's among them (without the environment)."""
    bare = scene.copy()
    bare.environment = None
    times: dict[str, list[float]] = {c[0]: [] for c in configs}
    rounds = max(1, int(config.frames))
    for k in range(rounds):
        _check_cancel(cancel)
        report(0.7 + 0.25 * k / rounds, f"timing: round {k + 1} of {rounds}")
        for name, model, params, material in configs:
            # the baseline is the glue alone: without the environment's integral
            _setup(r, bare if model is FlatBaseline else scene, model, params, material)
            r.view.set_env_samples(0, config.samples)  # (no environment: nothing)
            r.render()  # untimed: switches the program
            t0 = time.perf_counter()
            r.window.Render()
            r.window.WaitForCompletion()
            times[name].append((time.perf_counter() - t0) * 1000.0)
    return times


def _compile_times(models, scene, config, report, cancel) -> dict[str, float | None]:
    """Each model's shader compile time (None without ``config.compile_times``)."""
    compile_ms: dict[str, float | None] = {}
    for i, m in enumerate(models):
        _check_cancel(cancel)
        if config.compile_times:
            report(0.95 + 0.05 * i / len(models), f"compile time: {m.name}")
            compile_ms[m.name] = _compile_ms(m.model, scene, m.values)
        else:
            compile_ms[m.name] = None
    return compile_ms


def _model_row(
    m, fit, f, times, image, shaded, compile_ms, reference, mask, table, ops
) -> ModelCost:
    """The row of model spec ``m`` fitted in ``fit`` space (values ``f``): its costs over the
    flat baseline's, its ratio to Lambert's, its errors."""
    per_pixel = 1e6 / max(shaded, 1)
    shading, shading_ci = shading_cost(times[m.name], times["flat-baseline"])
    ratio, ratio_ci = None, (math.nan, math.nan)
    if m.name == "lambert":
        ratio, ratio_ci = 1.0, (1.0, 1.0)
    elif "lambert" in times:
        lam = shading_cost(times["lambert"], times["flat-baseline"])
        ratio, ratio_ci = cost_ratio(shading, shading_ci, *lam)
    err = net_error(image, reference.image, reference.variance, mask, reference.chunks)
    return ModelCost(
        name=m.name,
        label=m.label,
        params=f.params,
        material=f.material,
        ms_per_frame=statistics.median(times[m.name]),
        ns_per_pixel=max(shading, 0.0) * per_pixel,
        ratio_to_lambert=ratio,
        ratio_to_lambert_ci=ratio_ci,
        rel_rmse=rel_rmse(image, reference.image, mask),
        brdf_l2=brdf_l2(m.model, f.params, f.material["kd"], f.material["ks"], table),
        compile_ms=compile_ms[m.name],
        image=image,
        ms_per_frame_ci=median_interval(times[m.name]),
        ns_per_pixel_ci=(max(shading_ci[0], 0.0) * per_pixel, shading_ci[1] * per_pixel),
        fit=fit,
        ops=ops,
        reference_noise=err.noise,
        rel_rmse_net=err.net,
        rel_rmse_net_ci=err.net_ci,
    )


def _spp_rows(r, scene, configs, reference, mask, steps, cancel) -> list[dict[str, Any]]:
    """Each Monte Carlo model's error and ms per frame at each of ``steps`` samples per pixel
    (one frame of that many; median of 3 timed frames)."""
    rows = []
    for name, model, params, material in configs:
        _setup(r, scene, model, params, material)
        if not r.view.env_sampled:
            continue
        for n in steps:
            _check_cancel(cancel)
            r.view.set_env_samples(0, int(n))
            img = r.render().linear
            err = net_error(img, reference.image, reference.variance, mask, reference.chunks)
            ms = []
            for _ in range(3):
                t0 = time.perf_counter()
                r.window.Render()
                r.window.WaitForCompletion()
                ms.append((time.perf_counter() - t0) * 1000.0)
            rows.append(
                {
                    "model": name,
                    "spp": int(n),
                    "rel_rmse": _finite_or_none(rel_rmse(img, reference.image, mask)),
                    "rel_rmse_net": _finite_or_none(err.net),
                    "ms_per_frame": statistics.median(ms),
                }
            )
    return rows
