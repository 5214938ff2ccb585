"""The cost study's reference and image-space table (vislight.analysis.cost_reference): which
reference a study gets (exact or Mitsuba) and the interior pixels it fits, without rendering."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from vislight.analysis import cost_reference
from vislight.analysis.cost_reference import MAX_IMAGE_PIXELS, image_table, study_reference
from vislight.analysis.fit import ImageTable, object_mask
from vislight.reference.spec import ReferenceResult
from vislight.render.gbuffer import SurfaceBuffers
from vislight.scene import Light


def _reference(image, coverage, seconds=0.0):
    return ReferenceResult(
        image=np.asarray(image, np.float32),
        coverage=np.asarray(coverage, np.float32),
        spp=1,
        estimated_error=0.0,
        history=[],
        seconds=seconds,
        variant="scalar_rgb",
        integrator="direct",
        brdf=None,
        key="test",
    )


def _buffers(h=6, w=7, parallel=True, view_matrix=None):
    rng = np.random.default_rng(1)
    normal = rng.normal(size=(h, w, 3)).astype(np.float32) * 3.0  # not unit: the table normalises
    position = rng.normal(size=(h, w, 3)).astype(np.float32) - np.array([0, 0, 5], np.float32)
    coverage = np.ones((h, w), bool)
    return SurfaceBuffers(
        normal=normal,
        position=position,
        coverage=coverage,
        view_matrix=np.eye(4) if view_matrix is None else view_matrix,
        parallel=parallel,
    )


def test_the_image_table_is_the_interior_pixels_fully_covered_in_the_reference():
    buffers = _buffers(parallel=False)
    buffers.coverage[0, 3] = False  # its neighbour (1, 3) is no longer interior
    ref_cov = np.ones(buffers.coverage.shape)
    ref_cov[2, 2] = 0.5  # partly covered in the reference: left out
    image = np.arange(buffers.coverage.size * 3, dtype=np.float32).reshape(*ref_cov.shape, 3)
    table = image_table(buffers, _reference(image, ref_cov), lights=[])
    mask = object_mask(buffers.coverage, ref_cov)
    assert isinstance(table, ImageTable)
    assert not mask[1, 3] and not mask[2, 2] and mask[3, 3]
    assert table.value.shape == (int(mask.sum()), 3) and table.value.dtype == np.float64
    np.testing.assert_array_equal(table.value, image[mask])
    np.testing.assert_allclose(table.p, buffers.position[mask])
    np.testing.assert_allclose(np.linalg.norm(table.n, axis=1), 1.0)
    n = buffers.normal[mask].astype(np.float64)
    np.testing.assert_allclose(table.n, n / np.linalg.norm(n, axis=1, keepdims=True))
    p = -buffers.position[mask].astype(np.float64)  # perspective: towards the camera
    np.testing.assert_allclose(table.v, p / np.linalg.norm(p, axis=1, keepdims=True))


def test_the_image_table_subsamples_regularly_and_puts_the_lights_in_view_coordinates():
    view = np.eye(4)
    view[:3, 3] = (0.0, 0.0, -4.0)  # the camera 4 in front of the origin
    buffers = _buffers(h=12, w=12, view_matrix=view)
    ref = _reference(np.ones((12, 12, 3)), np.ones((12, 12)))
    light = Light("point", position=(1.0, 2.0, 3.0))
    full = image_table(buffers, ref, [light])
    assert len(full.n) == 100  # the 10 x 10 interior, under MAX_IMAGE_PIXELS
    part = image_table(buffers, ref, [light], max_pixels=7)
    assert len(part.n) == 7
    np.testing.assert_array_equal(part.n[[0, -1]], full.n[[0, -1]])  # first and last kept
    keep = np.linspace(0, 99, 7).astype(int)
    np.testing.assert_array_equal(part.p, full.p[keep])
    np.testing.assert_array_equal(part.v, np.broadcast_to([0.0, 0.0, 1.0], (7, 3)))  # parallel
    assert part.lights[0].position == (1.0, 2.0, -1.0)
    assert MAX_IMAGE_PIXELS == 8192


class _Calls:
    """Stand-ins for the renders study_reference chooses between, recording the calls."""

    def __init__(self, monkeypatch):
        self.calls: list = []
        self.exact = _reference(np.zeros((2, 2, 3)), np.ones((2, 2)), seconds=1.5)
        self.mitsuba = _reference(np.ones((2, 2, 3)), np.ones((2, 2)))
        self.buffers = object()
        monkeypatch.setattr(cost_reference, "measured_reference", self.measured)
        monkeypatch.setattr(cost_reference, "exact_reference", self.exact_reference)
        monkeypatch.setattr(cost_reference, "spec_from_scene", self.spec_from_scene)
        monkeypatch.setattr(cost_reference, "render_reference", self.render_reference)
        monkeypatch.setattr(cost_reference, "surface_buffers", self.surface_buffers)

    def measured(self, name):
        self.calls.append(("measured", name))
        return f"material {name}"

    def exact_reference(self, renderer, m, samples):
        self.calls.append(("exact", renderer, m, samples))
        return self.exact, "exact buffers"

    def spec_from_scene(self, scene, size, preset, **kw):
        self.calls.append(("spec", scene, size, preset, kw))
        return "spec"

    def render_reference(self, spec, progress, cancel, use_cache):
        self.calls.append(("mitsuba", spec, cancel, use_cache))
        progress(1.0, "converged")
        return self.mitsuba

    def surface_buffers(self, renderer):
        self.calls.append(("buffers", renderer))
        return self.buffers


def _config(preset, integrator="direct"):
    return SimpleNamespace(
        preset=preset,
        integrator=integrator,
        size=(32, 24),
        max_spp=64,
        min_spp=8,
        target_error=0.01,
        brdf_samples=512,
        use_cache=False,
    )


POINT = Light("point", position=(0, 2, 2))


def _study(config, environment=None, lights=(POINT,), need=False):
    scene = SimpleNamespace(environment=environment, lights=list(lights))
    progress: list = []
    report = lambda f, m: progress.append((f, m))  # noqa: E731
    got = study_reference(config, scene, "renderer", report, "stop", need)
    return scene, got, progress


def test_a_measured_material_under_direct_light_is_its_exact_reference(monkeypatch):
    calls = _Calls(monkeypatch)
    _, (ref, buffers), progress = _study(_config("merl:blue-acrylic"))
    assert ref is calls.exact and buffers == "exact buffers"
    assert calls.calls == [
        ("measured", "merl:blue-acrylic"),
        ("exact", "renderer", "material merl:blue-acrylic", 512),
    ]
    assert [f for f, _ in progress] == [0.0, 0.6]
    assert "exact" in progress[0][1] and "1.5 s" in progress[1][1]


@pytest.mark.parametrize(
    "preset, integrator, environment, lights",
    [
        ("merl:blue-acrylic", "path", None, [Light("point", position=(0, 2, 2))]),
        ("merl:blue-acrylic", "direct", "an environment", [Light()]),
        ("plastic", "direct", None, [Light()]),  # a Mitsuba preset: always Mitsuba
    ],
)
def test_anything_needing_integration_renders_with_mitsuba(
    monkeypatch, preset, integrator, environment, lights
):
    calls = _Calls(monkeypatch)
    config = _config(preset, integrator)
    scene, (ref, buffers), progress = _study(config, environment, lights)
    assert ref is calls.mitsuba and buffers is None  # no buffers asked for
    spec = [c for c in calls.calls if c[0] == "spec"]
    assert spec == [
        (
            "spec",
            scene,
            (32, 24),
            preset,
            dict(integrator=integrator, max_spp=64, min_spp=8, target_error=0.01, brdf_samples=512),
        )
    ]
    assert ("mitsuba", "spec", "stop", False) in calls.calls
    assert progress == [(0.6, "converged")]  # Mitsuba's progress is the first 60 %
    assert not any(c[0] in ("exact", "buffers") for c in calls.calls)


def test_a_mitsuba_reference_brings_the_renderers_buffers_when_asked(monkeypatch):
    calls = _Calls(monkeypatch)
    _, (ref, buffers), _ = _study(_config("plastic"), need=True)
    assert ref is calls.mitsuba and buffers is calls.buffers
    assert calls.calls[-1] == ("buffers", "renderer")
