"""Refining a reference render: more samples until a rule says enough or a time budget runs out.

A reference of ``k`` chunks is continued by a batch of chunks ``k, k + 1, ...`` (their own
seeds: :attr:`ReferenceSpec.first_chunk`), rendered and cached as a reference of its own, and
merged (:func:`merge`: the mean and the per-pixel variance of all chunks, exactly those of one
render of them all). Each batch doubles the samples. :func:`refine_reference` stops before a
batch when ``enough(result)`` is true (``ended_by = "noise"``) or when the batch, predicted to
take as long as the samples so far took to render, would end past ``budget`` seconds
(``"budget"``): the first render's seconds plus the wall-clock time of the refinement so far
(each batch's child process included).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from vislight.reference.run import render_reference
from vislight.reference.spec import ReferenceResult, ReferenceSpec

__all__ = ["merge", "refine_reference", "render_seconds", "DEFAULT_BUDGET"]

#: Seconds of reference rendering the cost study allows by default (``--reference-budget``).
DEFAULT_BUDGET = 60.0


def render_seconds(result: ReferenceResult) -> float:
    """The seconds ``result``'s samples took to render (also when it came from the cache)."""
    if result.history:
        return float(result.history[-1]["seconds"])
    return float(result.seconds)


def _estimated_error(mean: np.ndarray, var: np.ndarray, coverage: np.ndarray) -> float:
    """The relative RMS standard error over the fully covered pixels (as the child's)."""
    inside = coverage > 0.999
    if not inside.any():
        return 0.0
    rms = math.sqrt(float(np.mean(mean[inside] ** 2)))
    return math.sqrt(float(np.mean(var[inside]))) / rms if rms > 0 else 0.0


def merge(a: ReferenceResult, b: ReferenceResult) -> ReferenceResult:
    """One reference of the chunks of ``a`` and of ``b`` (independent renders of one scene):
    their pooled mean and variance of the mean; ``a``'s BRDF table and key."""
    if a.variance is None or b.variance is None:
        raise ValueError("an exact reference has no samples to merge")
    ka, kb = a.chunks, b.chunks
    k = ka + kb
    ma, mb = np.asarray(a.image, np.float64), np.asarray(b.image, np.float64)
    mean = (ka * ma + kb * mb) / k

    def squares(m, v, n):  # the sum of the chunks' squares from their mean and variance
        return (n - 1) * np.asarray(v, np.float64) * n + n * m * m

    chunk_var = np.maximum(
        (squares(ma, a.variance, ka) + squares(mb, b.variance, kb) - k * mean**2) / (k - 1), 0.0
    )
    var = chunk_var / k
    coverage = (ka * np.asarray(a.coverage, np.float64) + kb * b.coverage) / k
    err = _estimated_error(mean, var, coverage)
    seconds = render_seconds(a) + render_seconds(b)
    history = [*a.history, {"spp": a.spp + b.spp, "estimated_error": err, "seconds": seconds}]
    return dataclasses.replace(
        a,
        image=mean.astype(np.float32),
        coverage=coverage.astype(np.float32),
        variance=var.astype(np.float32),
        spp=a.spp + b.spp,
        chunks=k,
        estimated_error=err,
        history=history,
        seconds=a.seconds + b.seconds,
        cached=a.cached and b.cached,
    )


def refine_reference(
    spec: ReferenceSpec,
    result: ReferenceResult,
    enough: Callable[[ReferenceResult], bool],
    budget: float = DEFAULT_BUDGET,
    progress: Callable[[float, str], None] | None = None,
    cancel: Any = None,
    use_cache: bool = True,
) -> ReferenceResult:
    """``result`` (a render of ``spec``) refined by doubling batches until ``enough`` or
    ``budget`` seconds of rendering (see the module docstring).

    Parameters
    ----------
    spec : ReferenceSpec
        What ``result`` rendered.
    result : ReferenceResult
    enough : callable(ReferenceResult) -> bool
        Whether a reference is good enough (checked before each batch).
    budget : float
        Seconds of rendering in all (``result``'s own included).
    progress, cancel, use_cache :
        As :func:`vislight.reference.render_reference`.

    Returns
    -------
    ReferenceResult
        With ``ended_by`` ``"noise"``, ``"budget"`` or ``"exact"`` (an exact ``result``).
    """
    if result.variance is None:
        return dataclasses.replace(result, ended_by="exact")
    report = progress or (lambda f, m: None)
    t0 = time.perf_counter()
    first_seconds = render_seconds(result)
    while True:
        if enough(result):
            return dataclasses.replace(result, ended_by="noise")
        spent = first_seconds + (time.perf_counter() - t0)
        if spent + render_seconds(result) > budget:  # the batch: as long as all samples so far
            return dataclasses.replace(result, ended_by="budget")
        n = result.spp
        batch = dataclasses.replace(
            spec,
            first_chunk=result.chunks,
            min_spp=n,
            max_spp=n,
            target_error=0.0,
            brdf_samples=0,
        )
        report(min(spent / budget, 1.0), f"reference: refining, {n} more spp ({2 * n} in all)")
        more = render_reference(batch, cancel=cancel, use_cache=use_cache)
        result = merge(result, more)
        report(
            min(render_seconds(result) / budget, 1.0),
            f"reference: {result.spp} spp, estimated error {result.estimated_error:.2%}, "
            f"{time.perf_counter() - t0:.1f} s refining",
        )
