"""Many lights of one class are shaded by one loop over a mat4 array, with the unrolled image.

With loops from 4 lights on: the sphere of :func:`helpers.rendered_sphere` under 4 directional, 5
attenuated spot and 4 plain point lights (each class looped) and one attenuated point light
(unrolled), compared pixel by pixel with the NumPy shading equation; then the same scene seen
after a camera turn (the loop's positions follow the camera).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from helpers import rendered_sphere

import vislight.shaders.light_code as light_code
from vislight.models import default_registry
from vislight.scene.document import Scene
from vislight.scene.lights import Light
from vislight.shaders.compose import compose
from vislight.shaders.equation import shade

pytestmark = pytest.mark.gpu

#: The loops' threshold in these tests (vislight's own is larger; the code is the same).
LOOP_FROM = 4


@pytest.fixture(autouse=True)
def _loops_from_four(monkeypatch):
    monkeypatch.setattr(light_code, "LOOP_FROM", LOOP_FROM)


TOL = 0.01


def _lights() -> list[Light]:
    rng = np.random.default_rng(7)
    out = []
    for _ in range(LOOP_FROM):
        d = rng.normal(size=3) + (0.0, 0.0, 1.5)
        out.append(Light("directional", direction=tuple(d), intensity=0.15,
                         color=tuple(rng.uniform(0.3, 1.0, 3))))  # fmt: skip
    for _ in range(LOOP_FROM + 1):
        p = rng.normal(size=3) * 0.8 + (0.0, 0.0, 2.5)
        spot = Light("spot", position=tuple(p), direction=tuple(p + rng.normal(size=3) * 0.3),
                     cutoff=float(rng.uniform(15, 40)), exponent=float(rng.uniform(1, 8)),
                     attenuation=tuple(rng.uniform(0.2, 0.6, 3) * (1.0, 0.3, 0.1)),
                     intensity=0.4, specular_color=tuple(rng.uniform(0.2, 1.0, 3)))  # fmt: skip
        out.append(spot)
    for _ in range(LOOP_FROM):
        p = rng.normal(size=3) + (0.0, 0.0, 2.0)
        out.append(Light("point", position=tuple(p), intensity=0.12))
    out.append(Light("point", position=(0.5, -1.0, 2.0), attenuation=(1.0, 0.2, 0.1)))
    return out


def test_classes_of_many_lights_are_looped():
    lights = _lights()
    sh = compose(default_registry().get("blinn-phong"), lights)
    names = dict(sh.uniforms)
    assert names["vl_lights_directional"] == f"mat4[{LOOP_FROM}]"
    assert names["vl_lights_spot_attenuated"] == f"mat4[{LOOP_FROM + 1}]"
    assert names["vl_lights_spot_attenuated_quadratic"] == f"float[{LOOP_FROM + 1}]"
    assert names["vl_lights_point"] == f"mat4[{LOOP_FROM}]"
    n = len(lights) - 1  # the last light is alone in its class: unrolled
    assert "vl_light" + str(n) + "_atten" in names
    assert not any(f"vl_light{i}_" in sh.implementation for i in range(n))
    assert sh.implementation.count("for (int vl_j") == 3
    # The model's terms are compiled once per loop and unrolled block, not once per light.
    assert sh.implementation.count("vl_specular(") == 4


@pytest.mark.parametrize("model_name", ["blinn-phong", "oren-nayar"])
def test_looped_lights_match_numpy(renderer, model_name):
    model = default_registry().get(model_name)
    lights = _lights()
    scene = Scene.single(mesh="sphere", model=model_name, lights=lights, view="front",
                         projection="ortho")  # fmt: skip
    img, rows, cols, n = rendered_sphere(renderer, scene)
    v = np.broadcast_to([0.0, 0.0, 1.0], n.shape)
    ref = shade(model, n, n, v, lights, scene.subject.params, scene.subject.material, scene.ambient)
    got = img[rows, cols].astype(np.float64)
    # Pixels straddling a spot's hard cone edge (or a light's terminator) may fall either way.
    edge = np.zeros(len(n), bool)
    for light in lights:
        if light.kind == "spot":
            to_l = np.asarray(light.position) - n
            cs = (to_l / np.linalg.norm(to_l, axis=1, keepdims=True)) @ light.unit_direction()
            edge |= np.abs(cs - np.cos(np.radians(light.cutoff))) < 2e-3
    err = np.abs(got - ref)[~edge]
    assert (~edge).mean() > 0.6
    assert ref.max() - ref.min() > 0.3  # lit and varied: the comparison is not vacuous
    assert np.isfinite(got).all()
    assert err.max() <= TOL, f"max |GPU - NumPy| = {err.max():.4g}"


def test_looped_lights_follow_the_camera_as_unrolled_ones(renderer, monkeypatch):
    """Seen from a turned camera, the looped lights' image is the unrolled lights' image."""
    scene = Scene.single(mesh="sphere", model="blinn-phong", lights=_lights(), view="front",
                         projection="perspective")  # fmt: skip
    images = []
    for loop_from in (LOOP_FROM, 10_000):
        monkeypatch.setattr(light_code, "LOOP_FROM", loop_from)
        renderer.load(replace(scene, lights=scene.lights[:1]))  # another variant in between
        renderer.load(scene)
        looped = "for (int vl_j" in renderer.shader.shader.implementation
        assert looped == (loop_from == LOOP_FROM)
        cam = renderer.renderer.GetActiveCamera()
        cam.Azimuth(70)
        cam.Elevation(25)
        images.append(renderer.render().linear.astype(np.float64))
    looped, unrolled = images
    assert unrolled.max() > 0.3 and (unrolled.max(axis=2) > 0.05).mean() > 0.2
    assert np.abs(looped - unrolled).max() < 1e-3
