"""The cost study's reference and its image-space fitting table (for :mod:`vislight.analysis.cost`).

A reference is a Mitsuba preset (:data:`vislight.reference.PRESETS`) or a measured
material ``merl:NAME``, ``rgl:NAME``, ``nielsen:NAME``, ``user:NAME`` (a MERL table the
user added, :mod:`vislight.models.user_materials`) or ``merl-binary:PATH`` (a MERL table
file used directly). A measured material under point, directional and spot lights without
shadows (the study's direct case) is exact: its network or table at every pixel
(:func:`vislight.reference.exact.exact_reference`); anything that needs integration (the
path integrator) renders with Mitsuba and a BSDF plugin evaluating the same BRDF
(:mod:`vislight.reference.child`).

A Mitsuba reference is then refined (:func:`refine_study_reference`) until its noise is below a
quarter of the smallest model error, net of that noise (:mod:`vislight.analysis.noise`), or its
time budget (``StudyConfig.reference_budget``) is spent.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from vislight.analysis.fit import ImageTable, object_mask
from vislight.analysis.noise import net_error, reference_noise
from vislight.reference import ReferenceResult, ReferenceSpec, render_reference, spec_from_scene
from vislight.reference.exact import exact_reference, light_in_view, needs_integration
from vislight.reference.presets import is_measured, measured_reference
from vislight.reference.refine import refine_reference
from vislight.render.gbuffer import SurfaceBuffers, surface_buffers

__all__ = [
    "study_reference",
    "refine_study_reference",
    "smallest_error",
    "image_table",
    "MAX_IMAGE_PIXELS",
]

#: Pixels of an image-space fit at most (a regular subsample of the object's interior).
MAX_IMAGE_PIXELS = 8192


def study_reference(
    config, scene, renderer, progress, cancel, need_buffers: bool
) -> tuple[ReferenceResult, SurfaceBuffers | None]:
    """The reference of ``config`` for the study scene ``scene`` (loaded in ``renderer``), and
    the renderer's surface buffers (when the reference is exact or ``need_buffers``)."""
    if is_measured(config.preset):
        m = measured_reference(config.preset)
        if scene.environment is None and not needs_integration(scene.lights, config.integrator):
            progress(0.0, f"reference: {config.preset}, exact (the BRDF at every pixel)")
            ref, buffers = exact_reference(renderer, m, config.brdf_samples)
            progress(0.6, f"reference: exact, {ref.seconds:.1f} s")
            return ref, buffers
    ref = render_reference(
        _spec(config, scene),
        progress=lambda f, m: progress(0.6 * f, m),
        cancel=cancel,
        use_cache=config.use_cache,
    )
    return ref, surface_buffers(renderer) if need_buffers else None


def _spec(config, scene) -> ReferenceSpec:
    """The Mitsuba reference of ``config`` for the study scene ``scene``."""
    return spec_from_scene(
        scene,
        config.size,
        config.preset,
        integrator=config.integrator,
        max_spp=config.max_spp,
        min_spp=config.min_spp,
        target_error=config.target_error,
        brdf_samples=config.brdf_samples,
    )


def smallest_error(reference: ReferenceResult, images, mask) -> float:
    """The smallest error net of ``reference``'s noise of ``images`` (NaN where none is
    finite)."""
    errors = [
        net_error(img, reference.image, reference.variance, mask, reference.chunks).net
        for img in images
    ]
    errors = [e for e in errors if math.isfinite(e)]
    return min(errors) if errors else float("nan")


def refine_study_reference(
    config, scene, reference: ReferenceResult, images, mask, progress, cancel
) -> ReferenceResult:
    """``reference`` refined until its noise is below a quarter of the smallest model error
    (net of the noise) of ``images`` or after ``config.reference_budget`` seconds of rendering
    (:func:`vislight.reference.refine.refine_reference`); as it is where the budget is 0 or
    the reference is exact (``ended_by`` says which)."""
    if reference.variance is None:
        return dataclasses.replace(reference, ended_by="exact")
    budget = float(config.reference_budget or 0.0)
    if budget <= 0:
        return reference
    images = list(images)

    def enough(ref: ReferenceResult) -> bool:
        smallest = smallest_error(ref, images, mask)
        noise = reference_noise(ref.image, ref.variance, mask)
        return math.isfinite(smallest) and noise < smallest / 4.0

    return refine_reference(
        _spec(config, scene),
        reference,
        enough,
        budget,
        progress=lambda f, m: progress(0.7, m),
        cancel=cancel,
        use_cache=config.use_cache,
    )


def image_table(
    buffers: SurfaceBuffers, reference: ReferenceResult, lights, max_pixels: int = MAX_IMAGE_PIXELS
) -> ImageTable:
    """The object's interior pixels (:func:`~vislight.analysis.fit.object_mask`) as an image-space
    fitting table, at most ``max_pixels`` of them (every k-th)."""
    mask = object_mask(buffers.coverage, reference.coverage)
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        raise ValueError("the compared object covers no interior pixel in both the render and "
                         "the reference: nothing to fit to in image space")  # fmt: skip
    if idx.size > max_pixels:
        idx = idx[np.linspace(0, idx.size - 1, max_pixels).astype(int)]
    n = buffers.normal.reshape(-1, 3)[idx].astype(np.float64)
    p = buffers.position.reshape(-1, 3)[idx].astype(np.float64)
    v = buffers.view_vectors().reshape(-1, 3)[idx].astype(np.float64)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    value = np.asarray(reference.image, np.float64).reshape(-1, 3)[idx]
    return ImageTable(n, p, v, [light_in_view(l, buffers.view_matrix) for l in lights], value)
