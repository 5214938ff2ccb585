"""Scene files: format, validation (every error, key path and line), renders, the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from vislight.cli import main
from vislight.scene import Light, Scene, SceneObject, SessionError, load_scene, scene_from_toml
from vislight.scene.document import DEFAULT_ATTENUATION
from vislight.scene.writing import scene_to_toml
from vislight.shaders.effects import object_effects

ROOT = Path(__file__).resolve().parents[2]
SCENES = sorted((ROOT / "assets" / "scenes").glob("*.toml"))


def test_example_scenes_load_and_round_trip(tmp_path):
    assert {p.stem for p in SCENES} >= {
        "thesis-demo",
        "rock-on-plane",
        "glossy-torus",
        "normal-mapped-rock",
    }
    for path in SCENES:
        s = load_scene(path)
        again = scene_from_toml(scene_to_toml(s), base=path.parent)
        assert again == s, path.name
    torus = load_scene(ROOT / "assets/scenes/glossy-torus.toml")
    assert [l.kind for l in torus.lights] == ["directional", "point", "spot"]
    assert torus.lights[2].attenuation == DEFAULT_ATTENUATION and not torus.lights[1].attenuated
    rock = load_scene(ROOT / "assets/scenes/rock-on-plane.toml")
    assert rock.casts_shadows and [x.casts_shadows for x in rock.lights] == [True]
    assert len(rock.objects) == 2
    assert rock.objects[1].rotate == (-90.0, 0.0, 0.0) and rock.objects[1].scale == (3.0, 3.0, 1.0)
    nm = load_scene(ROOT / "assets/scenes/normal-mapped-rock.toml")
    assert Path(nm.objects[0].textures["normal"]).is_file()
    fx = object_effects(nm, 0)
    assert "normal-map" in fx.compiled and "normal-map" in fx.key().effects


BAD = """\
[vislight]
format = "scene"
version = 7

[scene]
ambient = [0.1, -0.2]
fog = 3

[[objects]]
name = "a"
mesh = "no-such-mesh.obj"
model = "lambert"
[objects.params]
sigma = 0.3
[objects.transform]
scale = [1.0, 0.0, 1.0]
rotate = "a lot"

[[objects]]
name = "a"
model = "oren-nayar"
[objects.params]
sigma = 9.0
[objects.material]
kd = [0.5, 0.5]

[[lights]]
kind = "laser"

[[lights]]
kind = "spot"
cutoff = 120.0
casts_shadows = "yes"
"""


def test_every_error_with_key_path_and_line():
    with pytest.raises(SessionError) as info:
        scene_from_toml(BAD, source="bad.toml")
    errors = info.value.errors
    lines = BAD.splitlines()

    def find(path):
        hits = [e for e in errors if e.startswith(path + " ") or e.startswith(path + ":")]
        assert hits, f"no error for {path}: {errors}"
        return hits[0]

    expected = {
        "vislight.version": "version = 7",
        "scene.ambient": "ambient = [0.1, -0.2]",
        "scene.fog": "fog = 3",
        "objects.0.mesh": 'mesh = "no-such-mesh.obj"',
        "objects.0.params.sigma": "sigma = 0.3",
        "objects.0.transform.scale": "scale = [1.0, 0.0, 1.0]",
        "objects.0.transform.rotate": 'rotate = "a lot"',
        "objects.1.name": 'name = "a"',
        "objects.1.params.sigma": "sigma = 9.0",
        "objects.1.material.kd": "kd = [0.5, 0.5]",
        "lights.0.kind": 'kind = "laser"',
        "lights.1.casts_shadows": 'casts_shadows = "yes"',
    }
    for path, text in expected.items():
        err = find(path)
        line = int(err.split("(line ")[1].split(")")[0])
        assert lines[line - 1] == text, (path, err)
    # The second objects.1.name line (the duplicate) is line 20, not the first object's.
    assert "(line 20)" in find("objects.1.name")
    assert any(e.startswith("lights.1") and "cut-off" in e for e in errors)
    assert len(errors) >= len(expected) + 1


def test_nothing_half_loaded_and_required_parts():
    with pytest.raises(SessionError, match="at least one object"):
        scene_from_toml('[vislight]\nformat = "scene"\nversion = 1\n')
    with pytest.raises(SessionError, match="expected 'scene'"):
        scene_from_toml(
            '[vislight]\nformat = "session"\nversion = 1\n[[objects]]\nmesh = "sphere"\n'
        )
    with pytest.raises(SessionError, match="not valid TOML"):
        scene_from_toml("[[objects]\n")


# ----------------------------------------------------------------------
@pytest.fixture(scope="module")
def scene_renderer():
    from vislight.render.offscreen import OffscreenRenderer

    r = OffscreenRenderer((64, 64))
    yield r
    r.close()


@pytest.mark.parametrize("path", SCENES, ids=lambda p: p.stem)
def test_example_scene_specialised_equals_all_effects(scene_renderer, path):
    scene = load_scene(path)
    scene_renderer.load(scene)
    spec = scene_renderer.render()
    fx = [o.effects.compiled for o in scene_renderer.objects]
    assert fx == [
        object_effects(scene, i).compiled for i in range(len(scene.objects))
    ]  # the renderer's textures agree
    scene_renderer.load(scene, all_effects=True)
    assert all(o.shader.shader.key.all_effects for o in scene_renderer.objects)
    uber = scene_renderer.render()
    assert spec.linear.max() > 0.05 and spec.coverage.mean() > 0.1
    assert np.abs(spec.linear - uber.linear).max() <= 2e-6 * max(1.0, float(spec.linear.max()))


def test_transforms_move_objects_and_rotate_normals(scene_renderer):
    """A plane rotated to face +y, lit from +y (Lambert, kd 1, no ambient), is 1.0 wherever seen
    from the top."""
    plane = SceneObject(
        "p",
        mesh="plane",
        model="lambert",
        material={"kd": 1.0, "ka": 0.0, "ks": 0.0},
        rotate=(-90.0, 0.0, 0.0),
        textures={"diffuse": None, "specular": None, "normal": None},
    )
    scene = Scene(
        [plane],
        [Light("directional", direction=(0.0, 1.0, 0.0))],
        ambient=(0, 0, 0),
        camera={"view": "top", "projection": "ortho"},
    )
    scene_renderer.load(scene)
    img = scene_renderer.render()
    assert img.coverage.mean() > 0.3  # the square inside its framed bounding circle
    assert np.abs(img.linear[img.coverage] - 1.0).max() < 1e-5
    # Unrotated its normal is +z: perpendicular to the light, black.
    scene.objects[0] = SceneObject(
        "p", mesh="plane", model="lambert", material=plane.material, textures=plane.textures
    )
    scene.camera = {"view": "front", "projection": "ortho"}
    scene_renderer.load(scene)
    assert scene_renderer.render().linear.max() < 1e-6
    # Two spheres side by side: translate puts them left and right of the centre.
    a = SceneObject("a", mesh="sphere", translate=(-1.5, 0, 0), textures=plane.textures)
    b = SceneObject(
        "b", mesh="sphere", translate=(1.5, 0, 0), scale=(0.5, 0.5, 0.5), textures=plane.textures
    )
    two = Scene(
        [a, b],
        [Light("directional", direction=(0, 0, 1))],
        camera={"view": "front", "projection": "ortho"},
    )
    scene_renderer.load(two)
    cov = scene_renderer.render().coverage
    left, right = cov[:, :32].sum(), cov[:, 32:].sum()
    assert left > 0 and right > 0 and 3.0 < left / right < 5.0  # area ratio 4 (radius 1 vs 0.5)
    assert not cov[:, 31:33].any()


def test_normal_map_bends_the_normals(scene_renderer):
    scene = load_scene(ROOT / "assets/scenes/normal-mapped-rock.toml")
    scene_renderer.load(scene)
    o = scene_renderer.objects[0]
    assert "normal-map" in o.effects.compiled
    assert o.actor.GetProperty().GetTexture("vl_tex_normal") is not None
    bumpy_key = o.shader.shader.key
    bumpy = scene_renderer.render().linear
    plain = scene.copy()
    plain.objects[0].textures["normal"] = None
    assert "normal-map" not in object_effects(plain, 0)
    scene_renderer.load(plain)
    o2 = scene_renderer.objects[0]
    assert o2.actor.GetProperty().GetTexture("vl_tex_normal") is None
    assert o2.shader.shader.key != bumpy_key
    smooth = scene_renderer.render().linear
    diff = np.abs(bumpy - smooth)
    assert (
        diff.max() > 0.02 and diff.mean() > 1e-4
    )  # the map changes the shading, not the silhouette
    assert (
        np.array_equal(bumpy.sum(-1) > 0, smooth.sum(-1) > 0)
        or ((bumpy.sum(-1) > 0) != (smooth.sum(-1) > 0)).mean() < 0.01
    )


def test_shadows_only_darken_and_are_a_variant(scene_renderer):
    scene = load_scene(ROOT / "assets/scenes/rock-on-plane.toml")
    scene_renderer.load(scene)
    shadowed = scene_renderer.render().linear
    keys = [o.shader.shader.key for o in scene_renderer.objects]
    assert all(o.shader.shader.vtk_shadows for o in scene_renderer.objects)
    off = scene.copy()
    off.lights = [light.with_(casts_shadows=False) for light in scene.lights]
    assert not off.casts_shadows and "shadows" not in object_effects(off, 0)
    scene_renderer.load(off)
    lit = scene_renderer.render().linear
    assert [o.shader.shader.key for o in scene_renderer.objects] != keys
    darker = (lit - shadowed).sum(-1)
    assert (shadowed - lit).max() <= 1e-5  # a shadow never brightens
    assert (darker > 0.05).mean() > 0.005  # the rock's shadow on the floor
    # One object alone shades nothing: no shadow pass, same picture as without.
    alone = scene.copy()
    alone.objects = alone.objects[1:]
    assert not alone.casts_shadows and "shadows" not in object_effects(alone, 0)


# ----------------------------------------------------------------------
def test_cli_info_json_schema(capsys):
    path = ROOT / "assets/scenes/rock-on-plane.toml"
    assert main(["scene", "info", str(path), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert set(info) == {"objects", "shadows", "views"} and info["shadows"] is True
    assert info["views"] is None  # a plain scene file, not an app session
    assert [o["name"] for o in info["objects"]] == ["rock", "floor"]
    for o in info["objects"]:
        assert {"name", "model", "effects", "variant", "glsl_lines"} <= set(o)
        assert (
            isinstance(o["effects"], list)
            and isinstance(o["glsl_lines"], int)
            and o["glsl_lines"] > 20
        )
    rock, floor = info["objects"]
    assert (
        rock["model"] == "oren-nayar"
        and "view-vector" in rock["effects"]
        and "specular" not in rock["effects"]
    )
    assert "view-vector" not in floor["effects"] and rock["variant"] != floor["variant"]
    assert main(["scene", "info", str(path)]) == 0
    text = capsys.readouterr().out
    assert "light0:spot" in text and "shadows: yes" in text and "uniforms:" in text


def test_cli_render_raw_and_frames(tmp_path, capsys):
    path = ROOT / "assets/scenes/glossy-torus.toml"
    raw, raw_all = tmp_path / "s.npy", tmp_path / "a.npy"
    assert (
        main(["scene", "render", str(path), "--size", "48x40", "--raw", str(raw), "--frames", "2"])
        == 0
    )
    timing = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert {"ms_per_frame", "frames", "device"} <= set(timing) and timing["frames"] == 2
    assert (
        main(
            [
                "scene",
                "render",
                str(path),
                "--size",
                "48x40",
                "--raw",
                str(raw_all),
                "--all-effects",
                "--out",
                str(tmp_path / "a.png"),
            ]
        )
        == 0
    )
    a, b = np.load(raw), np.load(raw_all)
    assert a.shape == (40, 48, 3) and a.max() > 0.05 and np.abs(a - b).max() <= 2e-6
    assert (tmp_path / "a.png").is_file()
    bad = tmp_path / "bad.toml"
    bad.write_text('[vislight]\nformat = "scene"\nversion = 1\n[[objects]]\nmodel = "nope"\n')
    assert main(["scene", "info", str(bad)]) == 1
    assert "objects.0.model (line 5)" in capsys.readouterr().err


def test_new_objects_are_placed_on_the_ground_beside_the_subject(scene_renderer):
    scene_renderer.load(
        Scene([SceneObject("t", mesh="torus", rotate=(90.0, 0.0, 0.0))], [Light("directional")])
    )
    view = scene_renderer.view
    (lo, hi), r = view.bounds, view.radius
    floor = view.new_object("plane", "floor")
    m = floor.matrix()
    corners = np.array([[-1, -1, 0], [1, 1, 0]]) @ m[:3, :3].T + m[:3, 3]
    assert np.allclose(corners[:, 1], lo[1] - 0.01 * r)  # flat, just under the torus
    assert (corners.min(axis=0)[[0, 2]] < lo[[0, 2]]).all() and (
        corners.max(axis=0)[[0, 2]] > hi[[0, 2]]
    ).all()
    cube = view.new_object("cube", "box")
    m = cube.matrix()
    pts = (
        np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) @ m[:3, :3].T
        + m[:3, 3]
    )
    assert (
        np.isclose(pts[:, 1].min(), lo[1]) and pts[:, 0].min() > hi[0]
    )  # on the same ground, beside it
    cube_r = np.linalg.norm(pts - pts.mean(axis=0), axis=1).max()
    assert np.isclose(cube_r, 0.6 * 1.4)  # 0.6 times the torus's radius (1.4)
    with pytest.raises(Exception, match="nothing.obj"):
        view.new_object("nothing.obj", "x")


@pytest.mark.parametrize("tilt", [0.0, 0.5])
def test_a_normal_map_tilts_the_normal_in_the_texture_frame(scene_renderer, tmp_path, tilt):
    """A constant map (n_ts = normalize(tilt, 0, 1), red along +u) on a plane whose u runs along
    +x: Lambert under a light from +x/+z is kd (n.l) with the tilted normal, every pixel; a flat
    map (tilt 0) is the plane without one."""
    from vislight.render.imageio import write_png

    n_ts = np.array([tilt, 0.0, 1.0]) / np.linalg.norm([tilt, 0.0, 1.0])
    rgb = np.round((n_ts + 1) / 2 * 255).astype(np.uint8)
    write_png(tmp_path / "n.png", np.tile(rgb, (16, 16, 1)))
    n_ts = np.asarray(rgb, float) / 255 * 2 - 1  # what the texture holds
    n_ts /= np.linalg.norm(n_ts)
    light = np.array([0.6, 0.0, 0.8])
    maps = {"diffuse": None, "specular": None, "normal": str(tmp_path / "n.png")}
    plane = SceneObject("p", mesh="plane", model="lambert",
                        material={"kd": 1.0, "ka": 0.0, "ks": 0.0}, textures=maps)  # fmt: skip
    scene = Scene([plane], [Light("directional", direction=tuple(light))], ambient=(0, 0, 0),
                  camera={"view": "front", "projection": "ortho"})  # fmt: skip
    scene_renderer.load(scene)
    img = scene_renderer.render()
    inside = img.coverage.copy()
    inside[[0, -1], :] = inside[:, [0, -1]] = False
    got = img.linear[inside][:, 0]
    assert got.size > 500
    assert np.abs(got - max(float(n_ts @ light), 0.0)).max() < 2e-3
