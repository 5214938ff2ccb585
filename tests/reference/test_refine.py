"""Refining a reference (vislight.reference.refine): a batch continuing a render merges into
exactly the render of all its chunks; refinement stops by its rule or its time budget."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

pytest.importorskip("mitsuba")

from vislight.reference import render_reference, spec_from_scene  # noqa: E402
from vislight.reference.refine import merge, refine_reference  # noqa: E402
from vislight.scene.document import Scene  # noqa: E402
from vislight.scene.environment import Environment  # noqa: E402


@pytest.fixture(scope="module")
def spec():
    scene = Scene.single(mesh="sphere", ambient=0.0)
    scene.environment = Environment("sky")
    return spec_from_scene(
        scene, (16, 16), "diffuse", min_spp=4, max_spp=4, chunk_spp=2, brdf_samples=0,
        target_error=0.0,
    )  # fmt: skip


def test_a_continuing_batch_merges_into_the_render_of_all_chunks(spec, tmp_path):
    first = render_reference(spec, cache=tmp_path)
    more = render_reference(dataclasses.replace(spec, first_chunk=2), cache=tmp_path)
    whole = render_reference(dataclasses.replace(spec, min_spp=8, max_spp=8), cache=tmp_path)
    assert (first.chunks, more.chunks, whole.chunks) == (2, 2, 4)
    assert not np.array_equal(first.image, more.image)  # chunks of their own seeds
    merged = merge(first, more)
    assert merged.spp == 8 and merged.chunks == 4
    np.testing.assert_allclose(merged.image, whole.image, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(merged.variance, whole.variance, rtol=1e-3, atol=1e-7)
    assert merged.estimated_error == pytest.approx(whole.estimated_error, rel=1e-3)
    assert merged.estimated_error < first.estimated_error


def test_refinement_stops_by_its_rule_or_its_budget(spec, tmp_path, monkeypatch):
    monkeypatch.setenv("VISLIGHT_CACHE", str(tmp_path))  # the batches' cache
    first = render_reference(spec, cache=tmp_path)
    seen = []

    def below(target):
        def enough(ref):
            seen.append(ref.spp)
            return ref.estimated_error < target

        return enough

    done = refine_reference(spec, first, below(first.estimated_error / 1.9), 600)
    assert done.ended_by == "noise" and done.spp >= 16 and seen == [4, 8, 16][: len(seen)]
    assert done.estimated_error < first.estimated_error / 1.9
    assert done.history[-1]["spp"] == done.spp
    never = refine_reference(spec, first, lambda ref: False, 0.0)
    assert never.ended_by == "budget" and never.spp == first.spp  # no time for a batch
    exact = dataclasses.replace(first, variance=None)
    assert refine_reference(spec, exact, lambda ref: False, 600).ended_by == "exact"
