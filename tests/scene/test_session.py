"""Sessions (the scene document with its views, as TOML), plugin folders and the camera link."""

from __future__ import annotations

import textwrap

import pytest

from vislight.models import Registry
from vislight.models.plugins import PluginFolders
from vislight.scene import (
    Scene,
    SceneObject,
    SessionError,
    Views,
    ViewState,
    load_scene,
    save_scene,
    scene_from_toml,
    scene_to_toml,
)
from vislight.scene.lights import Light


def test_round_trip():
    obj = SceneObject(
        "object",
        mesh="rock",
        model="phong",
        params={"shininess": 80.0},
        material={"kd": (1.0, 0.5, 0.2)},
        textures={"diffuse": None, "specular": "auto", "normal": None},
    )
    s = Scene(
        objects=[obj],
        ambient=(0.2, 0.2, 0.2),
        lights=[
            Light("point", position=(1, 2, 3)),
            Light("spot", position=(0, 4, 0), direction=None, cutoff=20),
            Light("directional", direction=(-1, 0, 0.5), color=(1, 0.5, 0.5), intensity=2),
        ],
        views=Views("object", ViewState("minnaert", {"k": 1.2, "form": "thesis"}), linked=False),
        camera={
            "position": (1.0, 2.0, 3.0),
            "focal_point": (0.0, 0.0, 0.0),
            "view_up": (0.0, 1.0, 0.0),
            "view_angle": 30.0,
            "parallel": True,
            "parallel_scale": 1.5,
        },
    )
    text = scene_to_toml(s)
    assert '[vislight]\nformat = "scene"\nversion = 2\n' in text  # a session is a scene file
    back = scene_from_toml(text, sessions=True)
    assert back.lights == s.lights
    assert back.view("left").model == "phong" and back.view("left").params == {"shininess": 80.0}
    assert back.view("right") == s.views.right
    assert back.subject.material == obj.material and back.ambient == s.ambient
    assert back.views.linked is False
    assert back.subject.textures["diffuse"] is None and back.subject.textures["specular"] == "auto"
    assert back.camera == s.camera
    assert scene_to_toml(back) == text
    # The same text is a scene file: the compared object carries the left model, [views] has both.
    scene = scene_from_toml(text)
    assert [o.model for o in scene.objects] == ["phong"] and scene.objects[0].mesh == "rock"
    assert (
        scene.views.right == ViewState("minnaert", {"k": 1.2, "form": "thesis"})
        and scene.views.linked is False
    )
    assert scene.for_side("right").objects[0].model == "minnaert"
    assert scene.for_side("right").objects[0].params == {"k": 1.2, "form": "thesis"}
    assert scene.objects[0].model == "phong"  # for_side copies


def test_every_field_round_trips_in_both_file_versions(tmp_path):
    """Every field of the document, a normal map included, saved and read back: as a plain
    scene file (version 1) and as an app session (version 2)."""
    image = tmp_path / "n.png"
    import numpy as np

    from vislight.render.imageio import write_png

    write_png(image, np.full((4, 4, 3), 128, np.uint8))
    a = SceneObject(
        "a",
        mesh="sphere",
        model="ward",
        params={"alpha": 0.3, "form": "normalized"},
        material={"ka": (0.1, 0.2, 0.3), "kd": (0.4, 0.5, 0.6), "ks": (0.7, 0.8, 0.9)},
        translate=(1.0, 2.0, 3.0),
        rotate=(10.0, 20.0, 30.0),
        scale=(0.5, 1.5, 2.0),
        textures={"diffuse": str(image), "specular": "auto", "normal": str(image)},
    )
    b = SceneObject(
        "b",
        mesh="plane",
        model="lambert",
        textures={"diffuse": None, "specular": None, "normal": None},
    )
    lights = [
        Light(
            "spot",
            position=(0, 4, 0),
            direction=(0, 1, 0),
            cutoff=20,
            exponent=3,
            attenuation=(1.0, 0.09, 0.032),
            casts_shadows=True,
            specular_color=(1, 0, 0),
        ),
        Light("directional", direction=(-1, 0, 0.5), color=(1, 0.5, 0.5), intensity=2),
    ]
    plain = Scene(
        [a, b],
        lights,
        ambient=(0.2, 0.3, 0.4),
        background=(0.1, 0.1, 0.2),
        camera={"view": "iso", "projection": "ortho"},
    )
    session = plain.copy()
    session.views = Views("b", ViewState("oren-nayar", {"sigma": 0.4}), linked=False)
    for scene, version in ((plain, 1), (session, 2)):
        path = save_scene(scene, tmp_path / f"v{version}.toml")
        assert f"version = {version}\n" in path.read_text()
        back = load_scene(path, sessions=True)
        assert back == scene, version
        assert back.objects[0].textures["normal"] == str(image)


def test_toml_syntax_errors_and_versions(tmp_path):
    with pytest.raises(SessionError, match=r"not valid TOML: .*line 2"):
        scene_from_toml("[vislight]\nversion = = 1\n", sessions=True)
    with pytest.raises(SessionError, match="unsupported version 9"):
        scene_from_toml("[vislight]\nversion = 9\n", sessions=True)
    with pytest.raises(
        SessionError, match=r"vislight.format \(line 2\): expected 'scene' or 'session', got 'mesh'"
    ):
        scene_from_toml('[vislight]\nformat = "mesh"\n', sessions=True)
    with pytest.raises(SessionError, match="cannot read the file"):
        load_scene(tmp_path / "missing.toml", sessions=True)


def test_save_is_atomic_and_relative_paths_resolve(tmp_path):
    mesh = tmp_path / "m.obj"
    mesh.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    path = save_scene(Scene.single(mesh="m.obj").with_views(), tmp_path / "sub" / "s.toml")
    assert not list(tmp_path.glob("sub/*.tmp")) and not list(tmp_path.glob("sub/.*"))
    (tmp_path / "sub" / "m.obj").write_text(mesh.read_text())
    assert load_scene(path, sessions=True).subject.mesh == str(tmp_path / "sub" / "m.obj")


def test_scene_for_a_side():
    s = Scene(views=Views("object", ViewState("ward", {"alpha": 0.3})))
    right = s.for_side("right").subject
    assert right.model == "ward" and right.params == {"alpha": 0.3} and right.mesh == "torus"
    assert s.for_side("left") is s and s.subject.model == "lambert"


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

    from vislight.render.camera import CameraLink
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
    from vislight.scene.assets import assets_dir

    scenes = assets_dir() / "scenes"

    def session(name):
        return load_scene(scenes / f"{name}.toml", sessions=True).with_views()

    s = session("thesis-demo")
    assert (
        s.subject.mesh == "planet"
        and s.view("left").model == "blinn-phong"
        and s.view("left").params == {"shininess": 40.0}
    )
    assert s.view("right").model == "oren-nayar"
    assert len(s.lights) == 1 and s.lights[0].kind == "point"
    rock = session("normal-mapped-rock")
    assert rock.subject.textures["normal"].endswith("rock_normal.png")
    plane = session("rock-on-plane")
    assert (plane.subject.name, plane.subject.mesh, plane.view("left").model) == (
        "rock",
        "rock",
        "oren-nayar",
    )
    assert plane.subject_index() == 0
    assert [o.name for o in plane.objects[1:]] == ["floor"]
    assert [light.casts_shadows for light in plane.lights] == [True]
    torus = session("glossy-torus")
    original = load_scene(scenes / "glossy-torus.toml")
    assert torus.subject.transform == original.objects[0].transform
    assert torus.subject.transform != ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    # Saved back, the scene is the same scene (plus the views).
    for name in ("rock-on-plane", "glossy-torus", "thesis-demo", "normal-mapped-rock"):
        original = load_scene(scenes / f"{name}.toml")
        back = scene_from_toml(scene_to_toml(session(name)))
        assert back.objects == original.objects and back.lights == original.lights
        assert (back.ambient, back.background, back.camera) == (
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
        scene_from_toml(bad, sessions=True)
    assert any("views.object" in m and "'rock', 'floor'" in m for m in e.value.errors)
    assert any(m.startswith("views.linked (line") for m in e.value.errors)
    assert any("views.left.model" in m and "nope" in m for m in e.value.errors)
    old = text + '\n[views]\nobject = "rock"\n'
    with pytest.raises(SessionError, match=r"views.*needs version = 2"):
        scene_from_toml(old, sessions=True)
    ok = text.replace("version = 1", "version = 2") + textwrap.dedent("""
        [views]
        object = "floor"
        [views.right]
        model = "ward"
        """)
    s = scene_from_toml(ok, sessions=True)
    assert (s.subject.name, s.subject.mesh, s.view("left").model, s.view("right").model) == (
        "floor",
        "plane",
        "lambert",
        "ward",
    )
    assert s.subject_index() == 1
    assert [o.name for o in s.objects] == ["rock", "floor"]  # the order is kept
