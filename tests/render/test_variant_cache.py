"""Compiled variants are cached: returning to a recent variant costs no compile.

VTK's shader cache keeps every program it compiled, keyed by its source. The
program an actor is drawn with is caught from its mapper's
``UpdateShaderEvent`` (the call data is the ``vtkShaderProgram`` just bound);
``GetShaderCache().GetLastShaderBound()`` would give the float target's
copy-to-window program, bound after the actor.
"""

from __future__ import annotations

import numpy as np
import pytest

from vislight.models.base import LightingModel
from vislight.render.shading import ShaderCompileError
from vislight.scene.document import Scene
from vislight.scene.lights import Light

POINT = Light("point", position=(-2.0, 1.5, 3.0))
DIRECTIONAL = Light("directional", direction=(0.3, 0.4, 1.0))


@pytest.fixture
def fresh():
    """A renderer of its own: no variant rendered yet, an empty shader cache."""
    from vislight.render.offscreen import OffscreenRenderer

    r = OffscreenRenderer((64, 64))
    yield r
    r.close()


class Programs:
    """The ``vtkShaderProgram`` objects the actor was drawn with, render by render."""

    def __init__(self, renderer) -> None:
        from vtkmodules.util.misc import calldata_type
        from vtkmodules.util.vtkConstants import VTK_OBJECT
        from vtkmodules.vtkCommonCore import vtkCommand

        self.renderer = renderer
        self.bound: list = []

        @calldata_type(VTK_OBJECT)
        def on_update(_mapper, _event, program):
            self.bound.append(program)

        self._callback = on_update  # keep it alive
        renderer.shader.actor.GetMapper().AddObserver(vtkCommand.UpdateShaderEvent, on_update)

    def render(self):
        """Render once; the image and the program the actor was drawn with (a reference is kept)."""
        self.bound.clear()
        image = self.renderer.render().linear
        assert self.bound, "the actor was not drawn"
        program = self.bound[-1]
        assert all(p is program for p in self.bound) and program.GetCompiled()
        return image, program


def test_returning_to_a_variant_reuses_its_program(fresh):
    fresh.load(Scene.single(mesh="sphere", model="phong", material={"ks": 0.0}, lights=[POINT]))
    sh = fresh.shader
    programs = Programs(fresh)
    assert "specular" not in sh.effects.compiled
    a, prog_a = programs.render()
    handle_a, key_a = prog_a.GetHandle(), sh.shader.key
    compiles, variants = sh.compile_count, sh.variant_count
    assert compiles == 1

    sh.set_material(ks=(0.5, 0.5, 0.5))  # specular compiled in: a new variant, a new program
    assert "specular" in sh.effects.compiled and sh.shader.key != key_a
    assert (sh.compile_count, sh.variant_count) == (compiles + 1, variants + 1)
    b, prog_b = programs.render()
    assert prog_b is not prog_a and prog_b.GetHandle() != handle_a
    assert np.abs(a - b).max() > 0.1  # the highlight

    sh.set_material(ks=0.0)  # back to A: VTK binds the program it compiled for A
    assert sh.shader.key == key_a
    assert (sh.compile_count, sh.variant_count) == (compiles + 1, variants + 2)
    a2, prog_a2 = programs.render()
    assert prog_a2 is prog_a and prog_a2.GetHandle() == handle_a
    assert np.array_equal(a2, a)
    assert sh.compile_count == compiles + 1  # rendering did not count one either

    sh.set_material(ks=(0.9, 0.1, 0.1))  # and B again, with other values: its program, no compile
    b2, prog_b2 = programs.render()
    assert prog_b2 is prog_b and (sh.compile_count, sh.variant_count) == (
        compiles + 1,
        variants + 3,
    )
    assert not np.array_equal(b2, b)  # the new ks is a uniform of the cached program


def test_light_kinds_through_scene_loads(fresh):
    """Directional <-> point light, each time through a whole ``load``."""

    def scene(light):
        return Scene.single(mesh="sphere", model="blinn-phong", lights=[light])

    fresh.load(scene(DIRECTIONAL))
    sh = fresh.shader
    programs = Programs(fresh)
    d, prog_d = programs.render()
    compiles, variants = sh.compile_count, sh.variant_count

    fresh.load(scene(POINT))
    assert "light0:point" in sh.effects.compiled
    p, prog_p = programs.render()
    assert prog_p is not prog_d and prog_p.GetHandle() != prog_d.GetHandle()
    assert sh.compile_count == compiles + 1 and sh.variant_count == variants + 1
    assert np.abs(p - d).max() > 0.05

    fresh.load(scene(DIRECTIONAL))
    d2, prog_d2 = programs.render()
    assert prog_d2 is prog_d and prog_d2.GetHandle() == prog_d.GetHandle()
    assert sh.compile_count == compiles + 1 and sh.variant_count == variants + 2
    assert np.array_equal(d2, d)

    fresh.load(scene(POINT))
    p2, prog_p2 = programs.render()
    assert (
        prog_p2 is prog_p and sh.compile_count == compiles + 1 and sh.variant_count == variants + 3
    )
    assert np.array_equal(p2, p)


class Broken(LightingModel):
    name = "broken-variant-cache-test"
    terms = ("diffuse",)
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) {\n  return undeclared_thing;\n}\n"

    def diffuse(self, n, l, v, p):
        return np.zeros(np.shape(n)[:-1])


def test_a_failed_variant_is_not_cached_as_good(fresh):
    fresh.load(Scene.single(mesh="sphere", model="lambert", lights=[POINT]))
    sh = fresh.shader
    programs = Programs(fresh)
    good, prog_good = programs.render()
    compiles, variants = sh.compile_count, sh.variant_count

    sh.set_model(Broken)
    assert sh.compile_count == compiles + 1
    with pytest.raises(ShaderCompileError) as err:
        fresh.render()  # restores the last good variant, whose program is cached
    assert any("broken-variant-cache-test line 2" in e for e in err.value.entries)
    assert sh.model.name == "lambert"
    assert (sh.compile_count, sh.variant_count) == (compiles + 1, variants + 2)
    again, prog_again = programs.render()
    assert prog_again is prog_good and np.array_equal(again, good)

    sh.set_model(Broken)  # trying it again is a compile again (VTK retries it), and fails again
    assert sh.compile_count == compiles + 2
    with pytest.raises(ShaderCompileError):
        fresh.render()
    assert sh.model.name == "lambert" and sh.compile_count == compiles + 2
