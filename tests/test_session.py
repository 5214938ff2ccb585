"""Sessions (TOML), plugin folders and the camera link: the app's Qt-free core."""

from __future__ import annotations

import textwrap

import pytest

from vislight.models import Registry
from vislight.models.plugins import PluginFolders
from vislight.scene.lights import Light
from vislight.scene.session import Session, SessionError, ViewState


def test_round_trip():
    s = Session(
        mesh="rock",
        material={"kd": (1.0, 0.5, 0.2)},
        ambient=(0.2, 0.2, 0.2),
        lights=[
            Light("point", position=(1, 2, 3)),
            Light("spot", position=(0, 4, 0), direction=None, cutoff=20),
            Light("directional", direction=(-1, 0, 0.5), color=(1, 0.5, 0.5), intensity=2),
        ],
        left=ViewState("phong", {"shininess": 80.0}),
        right=ViewState("minnaert", {"k": 1.2, "form": "thesis"}),
        linked=False,
        diffuse_texture=None,
        camera={
            "position": (1.0, 2.0, 3.0),
            "focal_point": (0.0, 0.0, 0.0),
            "view_up": (0.0, 1.0, 0.0),
            "view_angle": 30.0,
            "parallel": True,
            "parallel_scale": 1.5,
        },
    )
    text = s.to_toml()
    assert '[vislight]\nformat = "scene"\nversion = 2\n' in text  # a session is a scene file
    back = Session.from_toml(text)
    assert back.lights == s.lights
    assert back.left == s.left and back.right == s.right
    assert back.material == s.material and back.ambient == s.ambient
    assert back.linked is False and back.diffuse_texture is None and back.specular_texture == "auto"
    assert back.camera == s.camera
    assert back.to_toml() == text
    # The same text is a scene file: the compared object carries the left model, [views] has both.
    from vislight.scene.file import SceneFile

    scene = SceneFile.from_toml(text)
    assert [o.model for o in scene.objects] == ["phong"] and scene.objects[0].mesh == "rock"
    assert (
        scene.views.right == ViewState("minnaert", {"k": 1.2, "form": "thesis"})
        and scene.views.linked is False
    )
    assert scene.for_side("right").objects[0].model == "minnaert"
    assert scene.for_side("right").objects[0].params == {"k": 1.2, "form": "thesis"}


def test_first_session_format_still_reads():
    legacy = textwrap.dedent("""\
        # vislight session
        [vislight]
        format = "session"
        version = 1

        [scene]
        mesh = "cube"
        ambient = [0.2, 0.2, 0.2]

        [[scene.lights]]
        kind = "directional"
        direction = [0.0, 1.0, 0.0]

        [views.left]
        model = "phong"
        [views.left.params]
        shininess = 12.0
        [views.right]
        model = "ward"
        """)
    s = Session.from_toml(legacy)
    assert (s.mesh, s.left, s.right.model) == (
        "cube",
        ViewState("phong", {"shininess": 12.0}),
        "ward",
    )
    assert s.lights[0].kind == "directional" and s.others == []
    again = Session.from_toml(s.to_toml())  # saved again: as a scene file
    assert (again.mesh, again.left, again.right, again.lights) == (
        s.mesh,
        s.left,
        s.right,
        s.lights,
    )


def test_every_error_with_key_path_and_line():
    text = textwrap.dedent("""\
        [vislight]
        version = 1

        [scene]
        mesh = "torus"
        ambient = [0.1, "x", 0.1]
        colour = 3

        [[scene.lights]]
        kind = "laser"

        [[scene.lights]]
        kind = "spot"
        cutoff = 120

        [views.left]
        model = "nope"

        [views.right]
        model = "oren-nayar"

        [views.right.params]
        sigma = 4.0
        gloss = 1
        """)
    with pytest.raises(SessionError) as info:
        Session.from_toml(text, source="bad.toml")
    errors = info.value.errors
    expected = [
        "scene.colour (line 7): unknown key",
        "scene.ambient (line 6): expected 3 finite numbers",
        "scene.lights.0.kind (line 10): expected one of point, directional, spot, got 'laser'",
        "scene.lights.1 (line 12): spot cut-off must be between 0 and 90 degrees",
        "views.left.model (line 17): unknown model 'nope'",
        "views.right.params.sigma (line 23): sigma=4 is above its maximum 1.5708",
        "views.right.params.gloss (line 24): model 'oren-nayar' has no parameter 'gloss'",
    ]
    for e in expected:
        assert any(err.startswith(e) for err in errors), (e, errors)
    assert len(errors) == len(expected)
    assert str(info.value).startswith("invalid session bad.toml: ")


def test_toml_syntax_errors_and_versions(tmp_path):
    with pytest.raises(SessionError, match=r"not valid TOML: .*line 2"):
        Session.from_toml("[vislight]\nversion = = 1\n")
    with pytest.raises(SessionError, match="unsupported version 9"):
        Session.from_toml("[vislight]\nversion = 9\n")
    with pytest.raises(
        SessionError, match=r"vislight.format \(line 2\): expected 'scene' or 'session', got 'mesh'"
    ):
        Session.from_toml('[vislight]\nformat = "mesh"\n')
    with pytest.raises(SessionError, match="cannot read the file"):
        Session.load(tmp_path / "missing.toml")


def test_save_is_atomic_and_relative_paths_resolve(tmp_path):
    mesh = tmp_path / "m.obj"
    mesh.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    path = Session(mesh="m.obj").save(tmp_path / "sub" / "s.toml")
    assert not list(tmp_path.glob("sub/*.tmp"))
    (tmp_path / "sub" / "m.obj").write_text(mesh.read_text())
    assert Session.load(path).mesh == str(tmp_path / "sub" / "m.obj")


def test_scene_for_a_side():
    s = Session(right=ViewState("ward", {"alpha": 0.3}))
    scene = s.scene_for("right")
    assert scene.model == "ward" and scene.params == {"alpha": 0.3} and scene.mesh == "torus"


MODEL_SRC = """
import numpy as np
from vislight.models import LightingModel, FloatParam

class Flat(LightingModel):
    name = "flat-file"
    terms = ("diffuse",)
    params = (FloatParam("level", 0.5, 0.0, 1.0),)
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return u_level * LEVEL_SCALE; }"
    def diffuse(self, n, l, v, p):
        return np.full(n.shape[:-1], p["level"])
"""


def test_plugin_folders_load_and_reload(tmp_path):
    (tmp_path / "flat.py").write_text(MODEL_SRC.replace("LEVEL_SCALE", "1.0"))
    (tmp_path / "broken.py").write_text("raise ValueError('nope')\n")
    (tmp_path / "empty.py").write_text("x = 1\n")
    (tmp_path / "_private.py").write_text("raise SystemExit\n")
    reg = Registry().load_entry_points()
    folders = PluginFolders(reg, [tmp_path, tmp_path / "does-not-exist"])
    errors = folders.load()
    assert "flat-file" in reg and reg.source("flat-file") == f"plugin file {tmp_path / 'flat.py'}"
    by = {e.name: e.reason for e in errors}
    assert by["broken"].startswith("ValueError: nope (line 1)")
    assert by["empty"] == "defines no LightingModel subclass"
    assert "lambert" in reg  # the others keep working
    first = reg.get("flat-file")
    (tmp_path / "flat.py").write_text(MODEL_SRC.replace("LEVEL_SCALE", "0.5"))
    folders.reload()
    second = reg.get("flat-file")
    assert second is not first and "0.5" in second.glsl
    assert sum(1 for e in reg.errors if e.name == "broken") == 1  # not duplicated by the reload
    (tmp_path / "flat.py").unlink()
    folders.reload()
    assert "flat-file" not in reg


def test_camera_link_renders_each_other_view_once_per_move():
    import pyvista as pv

    from vislight.render.link import CameraLink
    from vislight.render.offscreen import configure_vtk

    configure_vtk()
    plotters = [pv.Plotter(off_screen=True, window_size=[64, 64]) for _ in range(2)]
    try:
        for p in plotters:
            p.add_mesh(pv.Sphere())
        a, b = (p.render_window for p in plotters)
        counts = [0, 0]
        for i, w in enumerate((a, b)):
            w.AddObserver("EndEvent", lambda *_a, i=i: counts.__setitem__(i, counts[i] + 1))
        link = CameraLink([p.renderer for p in plotters])
        assert plotters[0].renderer.GetActiveCamera() is plotters[1].renderer.GetActiveCamera()
        counts[:] = [0, 0]
        for _k in range(4):
            link.camera.Azimuth(10)
            a.Render()
        assert counts == [4, 4]
        a.Render()  # no camera change: the other view is not re-rendered
        assert counts == [5, 4]
        link.set_linked(False)
        link.camera.Azimuth(10)
        a.Render()
        assert counts == [6, 4]
        assert plotters[1].renderer.GetActiveCamera() is not link.camera
        link.link_to(1)  # adopt the right view's camera
        assert plotters[1].renderer.GetActiveCamera() is link.camera
        link.close()
    finally:
        for p in plotters:
            p.close()


def test_scene_files_open_as_sessions_and_save_back():
    from vislight.render.meshes import assets_dir
    from vislight.scene.file import SceneFile

    scenes = assets_dir() / "scenes"
    s = Session.load(scenes / "thesis-demo.toml")
    assert (
        s.mesh == "planet"
        and s.left.model == "blinn-phong"
        and s.left.params == {"shininess": 40.0}
    )
    assert s.right.model == "oren-nayar" and len(s.lights) == 1 and s.lights[0].kind == "point"
    rock = Session.load(scenes / "normal-mapped-rock.toml")
    assert rock.normal_texture.endswith("rock_normal.png")
    plane = Session.load(scenes / "rock-on-plane.toml")
    assert (plane.name, plane.mesh, plane.left.model, plane.subject) == (
        "rock",
        "rock",
        "oren-nayar",
        0,
    )
    assert [o.name for o in plane.others] == ["floor"] and plane.light_shadows() == [True]
    torus = Session.load(scenes / "glossy-torus.toml")
    original = SceneFile.load(scenes / "glossy-torus.toml")
    assert torus.transform == (
        original.objects[0].translate,
        original.objects[0].rotate,
        original.objects[0].scale,
    )
    assert torus.transform != ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    # Saved back, the scene is the same scene (plus the views).
    for name in ("rock-on-plane", "glossy-torus", "thesis-demo", "normal-mapped-rock"):
        original = SceneFile.load(scenes / f"{name}.toml")
        back = SceneFile.from_toml(Session.load(scenes / f"{name}.toml").to_toml())
        assert back.objects == original.objects and back.lights == original.lights
        assert (back.shadows, back.ambient, back.background, back.camera) == (
            original.shadows,
            original.ambient,
            original.background,
            original.camera,
        )
        assert back.views.object == original.objects[0].name


def test_views_table_is_validated():
    from vislight.render.meshes import assets_dir

    text = (assets_dir() / "scenes" / "rock-on-plane.toml").read_text()
    bad = text.replace("version = 1", "version = 2") + textwrap.dedent("""
        [views]
        object = "boulder"
        linked = "yes"
        [views.left]
        model = "nope"
        """)
    with pytest.raises(SessionError) as e:
        Session.from_toml(bad)
    assert any("views.object" in m and "'rock', 'floor'" in m for m in e.value.errors)
    assert any(m.startswith("views.linked (line") for m in e.value.errors)
    assert any("views.left.model" in m and "nope" in m for m in e.value.errors)
    old = text + '\n[views]\nobject = "rock"\n'
    with pytest.raises(SessionError, match=r"views.*needs version = 2"):
        Session.from_toml(old)
    ok = text.replace("version = 1", "version = 2") + textwrap.dedent("""
        [views]
        object = "floor"
        [views.right]
        model = "ward"
        """)
    s = Session.from_toml(ok)
    assert (s.name, s.mesh, s.left.model, s.right.model, s.subject) == (
        "floor",
        "plane",
        "lambert",
        "ward",
        1,
    )
    assert [o.name for o in s.others] == ["rock"]
    assert [o.name for o in s.to_scene_file().objects] == ["rock", "floor"]  # the order is kept
