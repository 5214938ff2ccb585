"""Numbers the GPU cannot render (float32 overflow, NaN, far-away geometry, cameras that cannot
be built, too many lights or objects), from the command line and from scene files: refused,
naming the option or the key path (and line), before anything is rendered."""

from __future__ import annotations

import numpy as np
import pytest

from reliability.catalogue import TRIANGLE, Case, check_case, params, scene
from vislight.render.meshes import MeshData, from_arrays
from vislight.scene.document import Scene, SceneObject
from vislight.scene.lights import Light
from vislight.scene.limits import (
    MAX_LIGHTS,
    MAX_OBJECTS,
    SceneValueError,
    check_scene_values,
    scene_value_problems,
)

pytestmark = pytest.mark.gpu  # children of these tests may render

# Every refused render would have written over old.png (and old.npy): they must stay.
R = ["render", "--size", "16", "--out", "old.png", "--raw", "old.npy"]
STUDY = ["study", "--materials", "notebook", "--models", "lambert", "--workers", "0"]
TOO_LARGE = "is too large (the float32-safe maximum is 1e+09)"
FAR = "is too far from the origin"

CLI_CASES = [
    Case("ambient-nan", [*R, "--ambient", "nan"], ["--ambient", "not finite"]),
    Case("ambient-inf", [*R, "--ambient", "inf"], ["--ambient", "not finite"]),
    Case("ambient-1e39", [*R, "--ambient", "1e39"], ["--ambient", TOO_LARGE]),
    Case("ambient-negative", [*R, "--ambient", "-1"], ["--ambient must not be negative"]),
    Case("ambient-not-a-number", [*R, "--ambient", "x"], ["--ambient", "'x'"]),
    Case("light-intensity-1e39", [*R, "--light-intensity", "1e39"], ["--light-intensity", "1e+39"]),
    Case("light-intensity-nan", [*R, "--light-intensity", "nan"], ["intensity", "nan"]),
    Case("light-intensity-inf", [*R, "--light-intensity", "inf"], ["intensity", "inf"]),
    Case("light-intensity-negative", [*R, "--light-intensity", "-1"], ["intensity", "-1"]),
    Case(
        "light-colour-times-intensity",
        [*R, "--light-color", "1e5", "--light-intensity", "1e5"],
        ["--light-color", "color x intensity = 1e+10", TOO_LARGE],
    ),
    Case("light-colour-nan", [*R, "--light-color", "nan,0,0"], ["colour", "nan"]),
    Case("light-colour-1e39", [*R, "--light-color", "1e39"], ["--light-color", TOO_LARGE]),
    Case(
        "light-specular-colour-1e39",
        [*R, "--light-specular-color", "1e39"],
        ["--light-specular-color", TOO_LARGE],
    ),
    Case("light-at-1e30", [*R, "--light-pos", "1e30,0,0"], ["--light-pos", FAR]),
    Case("light-pos-nan", [*R, "--light-pos", "nan,0,0"], ["position", "nan"]),
    Case("light-pos-two-numbers", [*R, "--light-pos", "1,2"], ["--light-pos", "3"]),
    Case("light-dir-inf", [*R, "--light-dir", "inf,0,0"], ["direction", "inf"]),
    Case(
        "attenuation-vanishing-constant",
        [*R, "--light-attenuation", "1e-45,0,0"],
        ["--light-attenuation", "constant term 1e-45"],
    ),
    Case(
        "attenuation-1e39",
        [*R, "--light-attenuation", "1,0,1e39"],
        ["--light-attenuation", "quadratic term 1e+39"],
    ),
    Case("attenuation-all-zero", [*R, "--light-attenuation", "0,0,0"], ["attenuation"]),
    Case(
        "spot-exponent-1e39",
        [*R, "--light", "spot", "--light-exponent", "1e39"],
        ["--light-exponent", "float32-safe"],
    ),
    Case("spot-cutoff-120", [*R, "--light", "spot", "--light-cutoff", "120"], ["cut-off", "120"]),
    Case("set-kd-1e39", [*R, "--set", "kd=1e39"], ["--set kd", TOO_LARGE]),
    Case("set-ka-1e39", [*R, "--set", "ka=1e39,0,0"], ["--set ka", TOO_LARGE]),
    Case("set-kd-nan", [*R, "--set", "kd=nan"], ["--set kd: nan is not finite"]),
    Case("set-ks-inf", [*R, "--set", "ks=inf"], ["--set ks: inf is not finite"]),
    Case("set-kd-negative", [*R, "--set", "kd=-1"], ["kd=-1 is below its minimum 0"]),
    Case(
        "set-sigma-above-max",
        [*R, "--model", "oren-nayar", "--set", "sigma=9"],
        ["sigma=9 is above its maximum"],
    ),
    Case("set-unknown-parameter", [*R, "--set", "gloss=1"], ["no parameter 'gloss'"]),
    Case("set-without-value", [*R, "--set", "kd"], ["--set: expected PARAM=VALUE"]),
    Case("unknown-model", [*R, "--model", "nope"], ["unknown model 'nope'"]),
    Case("size-zero", [*R, "--size", "0"], ["--size", "outside 1..8192"]),
    Case("size-9000", [*R, "--size", "9000x10"], ["--size", "9000x10"]),
    Case("size-not-a-size", [*R, "--size", "big"], ["--size", "'big'"]),
    Case("render-frames-negative", [*R, "--frames", "-1"], ["--frames must be at least 1"]),
    Case(
        "scene-render-frames-zero",
        ["scene", "render", "old.toml", "--frames", "0", "--out", "old.png"],
        ["--frames must be at least 1, got 0"],
    ),
    Case(
        "cost-frames-negative",
        ["cost", "--models", "lambert", "--frames", "-1", "--json", "old.toml"],
        ["--frames must be at least 1, got -1"],
    ),
    Case("cost-spp-zero", ["cost", "--spp", "0"], ["--spp must be at least 1"]),
    Case("cost-target-error-nan", ["cost", "--target-error", "nan"], ["--target-error", "nan"]),
    Case("cost-size-zero", ["cost", "--size", "0"], ["--size", "outside 1..8192"]),
    Case("cost-unknown-model", ["cost", "--models", "lambert,nope"], ["unknown model 'nope'"]),
    Case("cost-unknown-reference", ["cost", "--reference", "gold"], ["--reference", "'gold'"]),
    Case("study-frames-negative", [*STUDY, "--frames", "-1"], ["--frames must be at least 0"]),
    Case(
        "study-brdf-samples-zero", [*STUDY, "--brdf-samples", "0"], ["--brdf-samples", "at least 1"]
    ),
    Case("study-size-zero", [*STUDY, "--size", "0"], ["--size", "outside 1..8192"]),
    Case("study-workers-negative", [*STUDY, "--workers", "-2"], ["--workers", "negative"]),
    Case("check-size-zero", ["check", "--size", "0"], ["--size must be at least 1"]),
    Case("check-size-huge", ["check", "--size", "100000"], ["--size must be at most 8192"]),
    Case("check-unknown-model", ["check", "--model", "nope"], ["unknown model 'nope'"]),
    Case(
        "mesh-at-1e30-on-the-command-line",
        [*R, "--mesh", "far.obj"],
        ["far.obj", "reaches 1e+30 from the origin"],
        {"far.obj": TRIANGLE.replace("v 0 ", "v 1e30 ").replace("v 1 ", "v 1e30 ")},
    ),
]


@pytest.mark.bad_input
@pytest.mark.parametrize("case", params(CLI_CASES))
def test_bad_value_on_the_command_line(case, ws, cli):
    check_case(case, ws, cli)


def _scene_case(id, text, *says, argv=None, files=None):
    files = dict(files or {})
    files["s.toml"] = text
    argv = argv or ["scene", "render", "s.toml", "--size", "16", "--out", "old.png"]
    return Case(id, argv, ["s.toml", *says], files)


def _camera(**kw) -> str:
    cam = {"position": "[0, 0, 5]", "focal_point": "[0, 0, 0]", "view_up": "[0, 1, 0]"}
    cam.update(kw)
    return "[camera]\n" + "".join(f"{k} = {v}\n" for k, v in cam.items())


def _lights(n: int) -> str:
    return "".join(f'[[lights]]\nkind = "point"\nposition = [{i}, 3, 4]\n' for i in range(n))


def _objects(n: int) -> str:
    return "".join(f'[[objects]]\nname = "o{i}"\nmesh = "plane"\n' for i in range(n))


SCENE_CASES = [
    _scene_case(
        "kd-1e39",
        scene("[objects.material]\nkd = 1e39\n"),
        "objects.0.material.kd (line 7)",
        TOO_LARGE,
    ),
    _scene_case(
        "ks-1e39-in-a-session",
        scene("[objects.material]\nks = [0, 1e39, 0]\n[views.right]\nmodel = 'phong'\n").replace(
            "version = 1", "version = 2"
        ),
        "objects.0.material.ks (line 7)",
        TOO_LARGE,
    ),
    _scene_case("ambient-nan", scene("[scene]\nambient = nan\n"), "scene.ambient", "finite"),
    _scene_case("ambient-1e39", scene("[scene]\nambient = 1e39\n"), "scene.ambient", TOO_LARGE),
    _scene_case(
        "background-inf", scene("[scene]\nbackground = inf\n"), "scene.background", "finite"
    ),
    _scene_case(
        "light-intensity-1e39",
        scene('[[lights]]\nkind = "point"\nintensity = 1e39\n'),
        "lights.0.intensity (line 8)",
        TOO_LARGE,
    ),
    _scene_case(
        "light-colour-times-intensity",
        scene('[[lights]]\nkind = "point"\ncolor = [1e6, 1, 1]\nintensity = 1e6\n'),
        "lights.0.color",
        "color x intensity = 1e+12",
    ),
    _scene_case(
        "light-at-1e30",
        scene('[[lights]]\nkind = "point"\nposition = [1e30, 0, 0]\n'),
        "lights.0.position (line 8)",
        FAR,
    ),
    _scene_case(
        "translate-1e39",
        scene("[objects.transform]\ntranslate = [1e39, 0, 0]\n"),
        "objects.0.transform.translate (line 7)",
        FAR,
    ),
    _scene_case(
        "translate-1e30",
        scene("[objects.transform]\ntranslate = [0, 1e30, 0]\n"),
        "objects.0.transform.translate",
        FAR,
    ),
    _scene_case(
        "scale-1e300",
        scene("[objects.transform]\nscale = 1e300\n"),
        "objects.0.transform.scale (line 7)",
        "outside 1e-06..1e+06",
    ),
    _scene_case(
        "scale-1e-300",
        scene("[objects.transform]\nscale = [1, 1e-300, 1]\n"),
        "objects.0.transform.scale",
        "outside 1e-06..1e+06",
    ),
    _scene_case(
        "scale-zero", scene("[objects.transform]\nscale = 0\n"), "scale", "must be positive"
    ),
    _scene_case(
        "view-angle-180",
        _camera(view_angle=180) + scene(),
        "camera.view_angle (line 5)",
        "180 degrees is outside 0..179",
    ),
    _scene_case(
        "view-angle-1e6", _camera(view_angle="1e6") + scene(), "camera.view_angle", "1e+06"
    ),
    _scene_case(
        "view-up-parallel",
        _camera(view_up="[0, 0, -3]") + scene(),
        "camera.view_up (line 4)",
        "parallel to the view direction",
    ),
    _scene_case(
        "view-up-zero", _camera(view_up="[0, 0, 0]") + scene(), "camera.view_up", "(0, 0, 0)"
    ),
    _scene_case(
        "camera-at-1e30",
        _camera(position="[0, 0, 1e30]") + scene(),
        "camera.position",
        FAR,
    ),
    _scene_case(
        "camera-on-its-focal-point",
        _camera(position="[0, 0, 0]") + scene(),
        "camera.position",
        "equals the focal point",
    ),
    _scene_case(
        "parallel-scale-1e30",
        _camera(parallel="true", parallel_scale="1e30") + scene(),
        "camera.parallel_scale",
    ),
    _scene_case(
        "too-many-lights",
        scene(_lights(MAX_LIGHTS + 1)),
        f"{MAX_LIGHTS + 1} lights; vislight renders at most {MAX_LIGHTS}",
    ),
    _scene_case(
        "too-many-objects",
        scene("", objects=_objects(MAX_OBJECTS + 1)),
        f"{MAX_OBJECTS + 1} objects; vislight renders at most {MAX_OBJECTS}",
    ),
    _scene_case(
        "legacy-session-kd-1e39",
        '[vislight]\nformat = "session"\nversion = 1\n[scene.material]\nkd = 1e39\n',
        "scene.material.kd (line 5)",
        TOO_LARGE,
        argv=["cost", "--scene", "s.toml", "--models", "lambert"],
    ),
    _scene_case(
        "legacy-session-light-at-1e30",
        '[vislight]\nformat = "session"\n[[scene.lights]]\nkind = "point"\n'
        "position = [1e30, 0, 0]\n",
        "scene.lights.0.position",
        FAR,
        argv=["cost", "--scene", "s.toml", "--models", "lambert"],
    ),
    Case(
        "mesh-file-at-1e30",
        ["scene", "render", "s.toml", "--size", "16", "--out", "old.png"],
        ["objects.0 (mesh", "far.obj", "reaches 1e+30 from the origin"],
        {
            "far.obj": TRIANGLE.replace("v 0 ", "v 1e30 ").replace("v 1 ", "v 1e30 "),
            "s.toml": scene("", objects='[[objects]]\nmesh = "far.obj"\n'),
        },
    ),
    Case(
        "scale-times-mesh-beyond-reach",
        ["scene", "render", "s.toml", "--size", "16", "--out", "old.png"],
        ["objects.0 (mesh", "reaches 2e+07 from the origin"],
        {
            "big.obj": TRIANGLE.replace("1 0 0", "20 0 0"),
            "s.toml": scene(
                "[objects.transform]\nscale = 1e6\n", objects='[[objects]]\nmesh = "big.obj"\n'
            ),
        },
    ),
]


@pytest.mark.bad_input
@pytest.mark.parametrize("case", params(SCENE_CASES))
def test_bad_value_in_a_scene_file(case, ws, cli):
    check_case(case, ws, cli)


# ----------------------------------------------------------------------
# The one check, in process
def test_the_check_lists_every_problem_with_its_key_path():
    s = Scene(
        objects=[SceneObject(material={"kd": 1e39}, translate=(1e30, 0, 0), scale=(1e300,) * 3)],
        lights=[Light("point", position=(1e30, 0, 0), intensity=1e39)],
        ambient=(float("nan"),) * 3,
    )
    paths = [p.path for p in scene_value_problems(s)]
    assert paths == [
        "scene.ambient",
        "objects.0.material.kd",
        "objects.0.transform.translate",
        "objects.0.transform.scale",
        "lights.0.intensity",
        "lights.0.position",
    ]
    with pytest.raises(SceneValueError, match=r"^scene.ambient: \[nan, nan, nan\] is not finite"):
        check_scene_values(s)


def test_what_is_within_the_limits_is_accepted():
    """The hard cases' own extremes (intensity 1e6, a sphere 1e5 from the origin, a zero
    light direction, 1/d^2 attenuation) and the limits themselves pass."""
    s = Scene(
        objects=[SceneObject(translate=(1e5, 0, 0), scale=(1e6, 1e-6, 1.0))],
        lights=[Light("directional", direction=(0, 0, 0), intensity=1e6)]
        + [Light("point", attenuation=(0, 0, 1))] * (MAX_LIGHTS - 1),
        camera={
            "position": (0.0, 0.0, 1e7),
            "focal_point": (0.0, 0.0, 0.0),
            "view_up": (0.0, 1.0, 1e-3),
            "view_angle": 179.0,
        },
    )
    assert scene_value_problems(s) == []


def test_the_renderer_refuses_and_keeps_the_previous_scene(renderer):
    """Scenes built in code (the app's) go through the same check: the renderer raises one
    line with the key path, and renders what it showed before."""
    good = Scene.single(mesh="sphere", lights=[Light("directional", direction=(0, 0, 1))])
    renderer.load(good)
    first = renderer.render().linear
    bad = good.copy()
    bad.objects[0].material = {"kd": (1e39, 0.0, 0.0)}
    with pytest.raises(SceneValueError, match=r"objects.0.material.kd: \[1e\+39, 0, 0\] is too"):
        renderer.load(bad)
    far = good.copy()
    tri = from_arrays(np.array([[1e30, 0, 0], [1e30, 1, 0], [1e30, 0, 1]]), [[0, 1, 2]])
    far.objects[0].mesh = MeshData("far", tri)
    with pytest.raises(SceneValueError, match="reaches 1e\\+30 from the origin"):
        renderer.load(far)
    np.testing.assert_array_equal(renderer.render().linear, first)


@pytest.mark.parametrize("n", [MAX_LIGHTS])
def test_the_most_lights_render(renderer, n):
    lights = [Light("point", position=(np.cos(k), 2.0, 3.0), intensity=1.0 / n) for k in range(n)]
    renderer.load(Scene.single(mesh="sphere", lights=lights))
    res = renderer.render()
    assert res.coverage.any() and np.isfinite(res.linear).all() and not res.bad_pixels
