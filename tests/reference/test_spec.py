"""vislight.reference.spec: what a reference render is, its settings and its cache key."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from vislight.reference.spec import (
    BRDF_MAX_THETA_DEG,
    ReferenceSpec,
    brdf_directions,
    spec_from_scene,
)
from vislight.scene.document import Scene
from vislight.scene.lights import Light


def _spec(**kw):
    tri = dict(
        points=np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=np.float64),
        normals=np.array([[0, 0, 1]] * 3, dtype=np.float64),
        faces=np.array([[0, 1, 2]]),
        size=(8.0, 6),
        camera={"position": [0, 0, 3], "focal_point": [0, 0, 0], "up": [0, 1, 0]},
        lights=[Light("directional").to_dict()],
    )
    return ReferenceSpec(**{**tri, **kw})


def test_fields_are_checked_and_normalised():
    s = _spec(chunk_spp=0, min_spp=1, max_spp=1)
    assert s.points.dtype == np.float32 and s.faces.dtype == np.int32
    assert s.size == (8, 6)
    assert (s.chunk_spp, s.min_spp, s.max_spp) == (1, 2, 2)  # at least two chunks, cap >= min
    assert not s.use_shadows and _spec(integrator="path").use_shadows
    assert _spec(integrator="path", shadows=False).use_shadows is False
    with pytest.raises(ValueError, match="unknown reference preset 'plastic'"):
        _spec(preset="plastic")
    with pytest.raises(ValueError, match="unknown integrator 'bidir'"):
        _spec(integrator="bidir")


def test_settings_leave_out_the_arrays_and_the_key_follows_everything_else():
    s = _spec()
    settings = s.settings()
    assert not {"points", "normals", "faces", "env_radiance", "environment"} & set(settings)
    assert settings["size"] == [8, 6] and settings["shadows"] is False
    key = s.key()
    assert key == _spec().key() and len(key) == 64
    assert _spec(kd=(0.8, 0.8, 0.7)).key() != key
    assert _spec(max_spp=128).key() != key
    moved = s.points.copy()
    moved[0, 0] = 1e-3
    assert replace(s, points=moved).key() != key
    measured = _spec(preset="merl:alum-bronze").settings()
    assert len(measured["measured"]) == 64  # the network's digest: new weights, new key


def test_spec_from_scene_takes_mesh_lights_and_kd():
    scene = Scene.single(
        mesh="sphere",
        model="lambert",
        material={"kd": (0.9, 0.6, 0.3)},
        lights=[Light("point", position=(1.0, 2.0, 3.0), intensity=1.3)],
    )
    s = spec_from_scene(scene, (16, 12), preset="principled", max_spp=16)
    assert s.size == (16, 12) and s.preset == "principled" and s.max_spp == 16
    assert s.kd == pytest.approx((0.9, 0.6, 0.3))
    assert len(s.lights) == 1 and s.lights[0]["kind"] == "point"
    assert s.points.shape[1] == 3 and s.faces.shape[1] == 3 and len(s.normals) == len(s.points)
    assert {"position", "focal_point", "up"} <= set(s.camera)


def test_brdf_directions_uniform_up_to_80_degrees():
    wi, wo = brdf_directions(20000, seed=3)
    assert wi.shape == wo.shape == (20000, 3)
    for w in (wi, wo):
        np.testing.assert_allclose(np.linalg.norm(w, axis=1), 1.0)
        assert w[:, 2].min() >= math.cos(math.radians(BRDF_MAX_THETA_DEG)) - 1e-12
        # uniform in solid angle: z uniform on [cos 80, 1], its mean halfway
        assert w[:, 2].mean() == pytest.approx((1 + math.cos(math.radians(80))) / 2, abs=0.01)
    again, _ = brdf_directions(20000, seed=3)
    np.testing.assert_array_equal(again, wi)
