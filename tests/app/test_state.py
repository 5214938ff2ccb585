"""The app's model without Qt: two off-screen views, every user action, undo, F5, autosave."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from vislight.app.autosave import Autosave, crashed_sessions
from vislight.app.history import History
from vislight.models.schema import ParamValueError
from vislight.render.meshes import MeshError
from vislight.render.shading import ShaderCompileError
from vislight.scene import Light, Scene, load_scene


def shown(app, side):
    """The shown image of a view, 0..255 float (read from its window)."""
    app.render_now(side)
    return _window_image(app.views[side].plotter.render_window).astype(float)


def _window_image(window):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter

    f = vtkWindowToImageFilter()
    f.SetInput(window)
    f.ReadFrontBufferOff()
    f.Update()
    out = f.GetOutput()
    w, h, _ = out.GetDimensions()
    return vtk_to_numpy(out.GetPointData().GetScalars()).reshape(h, w, -1)[::-1, :, :3]


def counts(app):
    return [(sh.compile_count, sh.variant_count) for sv in app.views.values() for sh in sv.shaders]


def test_the_default_document_is_shown_in_both_views(make_app):
    app = make_app()
    assert app.views["left"].shader.model.name == "lambert"
    assert app.views["right"].shader.model.name == "oren-nayar"
    a, b = shown(app, "left"), shown(app, "right")
    assert (a.max(-1) > 10).mean() > 0.1 and np.abs(a - b).max() > 5  # two models, both lit


def test_values_only_update_uniforms_and_slider_drags_are_one_undo_step(make_app):
    app = make_app()
    before = counts(app)
    for sigma in (0.3, 0.2, 0.1):
        change = app.set_params("right", sigma=sigma)
    assert change.aspects == {"params:right"}
    assert counts(app) == before  # no variant anywhere
    assert app.views["right"].shader.params["sigma"] == 0.1
    assert app.history.undo_text() == "right view: sigma" and app.modified
    app.undo()  # the whole drag at once
    assert "sigma" not in app.scene.views.right.params
    assert app.views["right"].shader.params["sigma"] == pytest.approx(np.pi / 2)
    assert not app.modified
    app.redo()
    assert app.scene.views.right.params["sigma"] == 0.1


def test_a_new_model_keeps_the_values_it_also_has(make_app):
    app = make_app()
    app.set_model("left", "blinn-phong")
    app.set_params("left", shininess=30.0)
    app.set_model("left", "phong")  # has shininess too
    assert app.scene.subject.params == {"shininess": 30.0}
    assert app.views["left"].shader.params["shininess"] == 30.0
    app.set_model("left", "lambert")  # has none: dropped
    assert app.scene.subject.params == {}


def test_bad_input_leaves_the_document_and_both_views_as_they_were(make_app, tmp_path):
    app = make_app()
    scene, img = app.scene, shown(app, "left")
    with pytest.raises(ParamValueError, match="sigma"):
        app.set_params("right", sigma=9.0)
    with pytest.raises(MeshError):
        app.set_mesh(tmp_path / "nothing.obj")
    bad = tmp_path / "bad.obj"
    bad.write_text("v 1 2\nf 1 2 3 4 5\n")
    with pytest.raises(MeshError, match="bad.obj"):
        app.add_object(str(bad))
    with pytest.raises(ValueError, match="at least one object"):
        app.remove_object()
    with pytest.raises(FileNotFoundError):
        app.set_textures(str(tmp_path / "none.png"), "auto", None)
    assert app.scene == scene and not app.history.can_undo
    assert np.abs(shown(app, "left") - img).max() <= 1
    assert app.views["left"].mesh.name == "torus"


def test_glsl_that_does_not_compile_keeps_the_last_good_model(make_app, tmp_path):
    (tmp_path / "broken.py").write_text(
        textwrap.dedent("""
        import numpy as np
        from vislight.models import LightingModel

        class Broken(LightingModel):
            name = "broken-glsl"
            terms = ("diffuse",)
            needs = ()
            glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return nope(n); }"
            def diffuse(self, n, l, v, p):
                return np.zeros(n.shape[:-1])
        """)
    )
    app = make_app(plugins=[tmp_path])
    img = shown(app, "left")
    with pytest.raises(ShaderCompileError, match="broken-glsl"):
        app.set_model("left", "broken-glsl")
    assert app.scene.subject.model == "lambert" and app.views["left"].shader.model.name == "lambert"
    assert np.abs(shown(app, "left") - img).max() <= 1
    app.set_model("left", "wrap")  # and the view still works
    assert app.views["left"].shader.model.name == "wrap"


GAIN = """
import numpy as np
from vislight.models import FloatParam, LightingModel

class Gain(LightingModel):
    name = "gain-test"
    terms = ("diffuse",)
    needs = ()
    params = (PARAMS)
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return BODY; }"
    def diffuse(self, n, l, v, p):
        return p["gain"] * np.maximum(np.sum(n * l, -1), 0)
"""


def gain(params="FloatParam('gain', 0.5, 0.0, 1.0), FloatParam('extra', 0.1, 0.0, 1.0),",
         body="u_gain * max(dot(n, l), 0.0)"):  # fmt: skip
    return GAIN.replace("PARAMS", params).replace("BODY", body)


def test_reload_keeps_values_that_still_exist_and_drops_the_others(make_app, tmp_path):
    (tmp_path / "gain.py").write_text(gain())
    app = make_app(plugins=[tmp_path])
    app.set_model("right", "gain-test")
    app.set_params("right", gain=0.8, extra=0.5)
    (tmp_path / "gain.py").write_text(gain("FloatParam('gain', 0.5, 0.0, 1.0),", "u_gain * 0.25"))
    assert app.reload_models() == []
    assert app.scene.views.right.params == {"gain": 0.8}  # extra is gone, silently
    assert app.views["right"].shader.params["gain"] == 0.8
    lit = shown(app, "right")
    lit = lit[lit.max(-1) > 40]
    assert np.allclose(lit / 255, 0.8 * 0.25 * 0.8 + 0.08, atol=3 / 255)  # the new code


def test_reload_with_a_syntax_error_a_deleted_plugin_and_broken_glsl(make_app, tmp_path):
    (tmp_path / "gain.py").write_text(gain())
    app = make_app(plugins=[tmp_path])
    app.set_model("right", "gain-test")
    good = app.views["right"].shader.model
    (tmp_path / "gain.py").write_text(gain(body="u_gain * nope"))  # GLSL that does not compile
    problems = app.reload_models()
    assert len(problems) == 1 and "gain-test" in problems[0] and "does not compile" in problems[0]
    assert "last good code" in problems[0]
    assert app.views["right"].shader.model is good  # still drawn with the code that compiled
    app.set_params("right", gain=0.3)  # and the view keeps working
    (tmp_path / "gain.py").write_text(gain() + "\ndef broken(:\n")
    problems = app.reload_models()
    assert any("gain.py" in p and "line" in p and "SyntaxError" in p for p in problems), problems
    assert any("is gone" in p and "Lambert" in p for p in problems)
    assert app.scene.views.right.model == "lambert"
    (tmp_path / "gain.py").unlink()
    assert app.reload_models() == []  # nothing more to say


def test_objects_subject_and_shadows(make_app):
    app = make_app()
    app.add_object("plane")
    assert [o.name for o in app.scene.objects] == ["object", "floor"]
    floor = app.scene.objects[1]
    assert floor.model == "lambert" and floor.translate[1] < app.views["left"].bounds[0][1] + 0.1
    app.set_shadows([True])
    assert app.views["left"].shadows_rendered and app.views["right"].shadows_rendered
    app.set_model("left", "phong")
    app.set_subject("floor")  # the views keep their models; the torus keeps the left one
    assert app.scene.subject.name == "floor" and app.scene.subject.model == "phong"
    assert app.scene.objects[0].model == "phong"
    assert app.views["left"].shader.model.name == "phong"
    assert app.views["right"].subject.obj.name == "floor"
    app.remove_object()
    assert [o.name for o in app.scene.objects] == ["object"]
    assert not app.views["left"].shadows_rendered  # one object shades nothing
    app.undo()  # the floor is back, compared, with shadows
    assert [o.name for o in app.scene.objects] == ["object", "floor"]
    assert app.scene.subject.name == "floor" and app.views["left"].shadows_rendered
    for _ in range(4):
        app.undo()
    assert [o.name for o in app.scene.objects] == ["object"] and not app.history.can_undo
    assert app.views["left"].shader.model.name == "lambert"


def test_lights_move_without_recompiling(make_app):
    app = make_app()
    before = counts(app)
    img = shown(app, "left")
    app.move_light(0, (3.0, -1.0, 2.0))
    app.move_light(0, (3.5, -1.0, 2.0))
    assert counts(app) == before and app.scene.lights[0].position == (3.5, -1.0, 2.0)
    assert app.views["right"].shader.lights[0].position == (3.5, -1.0, 2.0)
    assert np.abs(shown(app, "left") - img).max() > 20
    app.set_lights([Light("point"), Light("directional")])
    assert [light.kind for light in app.views["left"].shader.lights] == ["point", "directional"]


def test_save_and_open_give_the_same_document(make_app, tmp_path):
    app = make_app()
    app.set_model("left", "ward")
    app.set_params("left", alpha=0.3)
    app.set_material("kd", (0.9, 0.4, 0.2))
    app.set_view("iso")
    path = app.save(tmp_path / "s.toml")
    assert not app.modified and app.path == path
    other = make_app(load_scene(path, sessions=True))
    assert other.scene.subject.params == {"alpha": 0.3}
    assert other.scene.subject.material["kd"] == (0.9, 0.4, 0.2)
    assert other.camera_state()["position"] == pytest.approx(app.camera_state()["position"])


def test_history_merges_only_consecutive_changes_of_one_slider():
    h = History()
    s = [Scene() for _ in range(4)]
    from vislight.app.history import Change

    h.push(Change("a", s[0], s[1], frozenset(), merge="x"))
    h.push(Change("a", s[1], s[2], frozenset(), merge="x"))
    h.push(Change("b", s[2], s[3], frozenset(), merge="y"))
    assert h.undo().before is s[2] and h.undo().before is s[0] and h.undo() is None


def test_autosaves_of_two_instances_never_share_a_file(tmp_path):
    a, b = Autosave(tmp_path), Autosave(tmp_path)
    assert a.path != b.path
    a.write(Scene.single(mesh="cube"))
    b.write(Scene.single(mesh="sphere"))
    assert load_scene(a.path).subject.mesh == "cube" and load_scene(b.path).subject.mesh == "sphere"
    assert crashed_sessions(tmp_path) == []  # both are running
    a.close(clean=True)
    assert not a.path.exists() and crashed_sessions(tmp_path) == []
    b.close(clean=False)  # as if it had died: its session is recoverable, and stays
    (found,) = crashed_sessions(tmp_path)
    assert found.path == b.path and "sphere" in found.summary()
    c = Autosave(tmp_path)  # a new instance never writes over it
    c.write(Scene.single(mesh="torus"))
    assert load_scene(found.path).subject.mesh == "sphere"
    c.close()


def test_a_killed_instance_leaves_its_session_recoverable(tmp_path):
    code = textwrap.dedent(f"""
        import os, sys, time
        from vislight.app.autosave import Autosave
        from vislight.scene import Scene
        a = Autosave({str(tmp_path)!r})
        a.write(Scene.single(mesh="rock"))
        print("ready", flush=True)
        time.sleep(60)
    """)
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "ready"
    assert crashed_sessions(tmp_path) == []  # alive: not crashed
    os.kill(child.pid, signal.SIGKILL)
    child.wait()
    (found,) = crashed_sessions(tmp_path)
    assert load_scene(found.path, sessions=True).subject.mesh == "rock"


def test_the_difference_is_computed_again_only_when_what_it_shows_changed():
    from vtkmodules.vtkRenderingCore import vtkCamera

    from vislight.app.difference import DifferenceRenderer
    from vislight.render.camera import apply_camera, camera_for

    scene = Scene.single(mesh="sphere", model="lambert").with_views(right="phong")
    camera = vtkCamera()
    apply_camera(camera, camera_for("front", "perspective", (0, 0, 0), 1.0))
    d = DifferenceRenderer()
    renders = []
    try:
        first = d.update(scene, camera, (48, 40))
        for r in d.renderers.values():
            r.window.AddObserver("StartEvent", lambda *_: renders.append(1))
        assert d.update(scene, camera, (48, 40)) is first and not renders  # nothing new
        assert first.max() > 0.01  # Lambert and Phong differ
        camera.Azimuth(20)
        moved = d.update(scene, camera, (48, 40))
        assert moved is not first and len(renders) == 2 and np.any(moved != first)
        scene.views.right.model = "lambert"
        assert d.update(scene, camera, (48, 40)).max() < 1e-6  # the same model: no difference
        assert d.update(scene, camera, (40, 48)).shape == (48, 40, 3)  # a new size
    finally:
        d.close()


def test_every_action_tells_its_listeners_with_a_declared_kind(make_app, tmp_path):
    from vislight.app.events import EventKind

    app = make_app()
    events = []
    app.subscribe(events.append)

    def kinds(action):
        events.clear()
        action()
        return [e.kind for e in events]

    assert kinds(lambda: app.open(Scene())) == [EventKind.CAMERA, EventKind.OPENED]
    assert kinds(lambda: app.set_params("right", sigma=0.2)) == [EventKind.CHANGED]
    assert kinds(lambda: app.set_view("side")) == [EventKind.CAMERA]
    assert kinds(lambda: app.save(tmp_path / "k.toml"))[-1] is EventKind.SAVED
    assert kinds(lambda: app.set_mesh("sphere"))[0] is EventKind.CHANGED
    assert EventKind.STATUS in kinds(lambda: app.set_mesh("torus"))
    assert all(isinstance(e.kind, EventKind) for e in events)
