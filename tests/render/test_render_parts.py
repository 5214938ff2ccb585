"""Three parts of a rendered view by themselves: the surface buffers (vislight.render.gbuffer),
the light markers (vislight.render.markers) and the shadow maps (vislight.render.shadows)."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.render.gbuffer import SurfaceBuffers, surface_buffers
from vislight.render.markers import LightMarkers
from vislight.render.shadows import SUN_DISTANCE, ShadowMaps
from vislight.scene import Light, Scene

pytestmark = pytest.mark.gpu


@pytest.fixture(scope="module")
def renderer():
    """A renderer of this module's own: its tests take the view apart (the surface buffers'
    shaders, markers moved by hand, shadow passes), so the session's shared renderer is not
    theirs to change (in a whole run, tests after these drew wrong with it)."""
    from vislight.render.offscreen import OffscreenRenderer

    r = OffscreenRenderer((160, 160))
    yield r
    r.close()


def test_surface_buffers_of_a_sphere_are_its_normals(renderer):
    renderer.load(Scene.single(mesh="sphere", model="lambert", view="front", projection="ortho"))
    before = renderer.render().linear
    buf = surface_buffers(renderer)
    assert isinstance(buf, SurfaceBuffers) and buf.parallel
    cov = buf.coverage
    assert 0.2 < cov.mean() < 0.9
    n = buf.normal[cov].astype(np.float64)
    np.testing.assert_allclose(np.linalg.norm(n, axis=-1), 1.0, atol=2e-3)
    assert (n[:, 2] > -1e-3).all()  # a front view sees the half facing it
    # the centre pixel looks straight at the sphere: n = +z; left of it the normals point left
    h, w = cov.shape
    np.testing.assert_allclose(buf.normal[h // 2, w // 2], [0, 0, 1], atol=0.05)
    assert buf.normal[h // 2, w // 4, 0] < -0.3
    assert (buf.view_vectors()[cov] == [0.0, 0.0, 1.0]).all()
    np.testing.assert_array_equal(renderer.render().linear, before)  # the shader is put back


def test_markers_follow_the_positional_lights(renderer):
    lights = [
        Light("directional"),
        Light("point", position=(1.0, 2.0, 3.0)),
        Light("spot", position=(-1.0, 0.0, 2.0), direction=(0, 0, -1)),
    ]
    renderer.load(Scene.single(mesh="sphere", model="lambert", lights=lights, view="front"))
    markers = renderer.view.markers
    assert isinstance(markers, LightMarkers)
    assert markers.indices == [1, 2]  # a directional light has no place to mark
    np.testing.assert_allclose(markers.positions, [[1, 2, 3], [-1, 0, 2]])
    markers.move(1, (0.3, 0.2, 1.2))  # by the light's index
    np.testing.assert_allclose(markers.positions[0], [0.3, 0.2, 1.2])
    renderer.render()
    x, y, z = markers.display_position(0)
    np.testing.assert_allclose(markers.world_at(x, y, z), [0.3, 0.2, 1.2], atol=1e-6)
    markers.set_visible(False)
    assert markers.hit(x, y) is None  # hidden markers are not picked
    markers.set_visible(True)
    assert markers.hit(x, y) == 1 and markers.hit(x + 40, y + 40) is None  # the light's index
    markers.set_visible(False)


def test_shadow_maps_only_where_a_light_casts_onto_another_object(renderer):
    from vislight.render.meshes import assets_dir
    from vislight.scene import load_scene

    scene = load_scene(assets_dir() / "scenes" / "rock-on-plane.toml")
    scene.lights = [Light("directional", casts_shadows=True)]
    renderer.load(scene)
    maps = renderer.view._shadows
    assert isinstance(maps, ShadowMaps) and maps.rendered and renderer.view.shadows_rendered
    scene.lights = [Light("directional")]
    renderer.load(scene)
    assert not maps.rendered
    one = Scene.single(mesh="sphere", model="lambert", lights=[Light("point", casts_shadows=True)])
    renderer.load(one)  # nothing for the sphere's shadow to fall on
    assert not maps.rendered
    assert SUN_DISTANCE > 1.0
