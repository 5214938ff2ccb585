"""Broken model plugins: an import that raises anything (SystemExit and KeyboardInterrupt
included) is one warning naming the file and the reason, and the command goes on; a model
whose GLSL produces NaN, Inf or negative values is announced (render, compare, scene render)
or failed (check)."""

from __future__ import annotations

import numpy as np
import pytest

from reliability.catalogue import (
    assert_warned,
    child_env,
    run_cli,
    snapshot,
    write_files,
)
from vislight.models import LightingModel, Registry
from vislight.models.plugins import load_plugins
from vislight.scene.document import Scene, SceneObject
from vislight.scene.lights import Light

pytestmark = pytest.mark.gpu  # children of these tests render

MODEL = """
import numpy as np
from vislight.models import LightingModel, FloatParam

class {cls}(LightingModel):
    name = "{name}"
    terms = ("diffuse",)
    params = (FloatParam("level", 0.5, 0.0, 1.0),)
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) {{ return {expr}; }}"
    def diffuse(self, n, l, v, p):
        return np.full(n.shape[:-1], p["level"])
"""


def model(name: str, expr: str = "u_level", cls: str = "M") -> str:
    return MODEL.format(name=name, expr=expr, cls=cls)


R = ["render", "--plugins", "plugins", "--size", "16", "--out", "new.png"]

#: (id, plugin file content, what the warning says); the render goes on with exit 0.
BROKEN = [
    ("sys-exit", "import sys\nsys.exit()\n", "called sys.exit(None) while being imported (line 2)"),
    ("sys-exit-3", "import sys\nsys.exit(3)\n", "called sys.exit(3) while being imported"),
    ("system-exit-text", 'raise SystemExit("bye")\n', "called sys.exit('bye')"),
    ("keyboard-interrupt", "raise KeyboardInterrupt\n", "raised KeyboardInterrupt"),
    ("syntax-error", "def (:\n", "SyntaxError"),
    ("missing-import", "import vislight_no_such_module\n", "ModuleNotFoundError"),
    ("runtime-error", "x = 1 / 0\n", "ZeroDivisionError: division by zero (line 1)"),
    ("recursion", "def f():\n    return f()\nf()\n", "RecursionError"),
    ("no-model", "x = 1\n", "defines no LightingModel subclass"),
    ("duplicate-name", model("lambert"), "model name 'lambert' is taken"),
    (
        "uniform-mid-line",
        model(
            "uni",
            "u_level; } float x() { return 1.0; } const float a = 1.0; uniform float b; "
            "float y() { return a",
        ),
        "declares a uniform",
    ),
    ("bad-schema", model("schema").replace("0.5, 0.0, 1.0", "5.0, 0.0, 1.0"), "outside"),
]


@pytest.mark.bad_input
@pytest.mark.parametrize("id,source,says", BROKEN, ids=[b[0] for b in BROKEN])
def test_broken_plugin_file_is_a_warning(id, source, says, ws, plugin_cli):
    write_files(ws, {f"plugins/{id.replace('-', '_')}.py": source})
    proc = plugin_cli(R)
    line = assert_warned(proc, [says])
    assert f"plugins/{id.replace('-', '_')}.py" in line
    assert (ws / "new.png").is_file(), "the render went on"


@pytest.mark.bad_input
def test_broken_plugin_asked_for_by_name_is_one_error(ws, plugin_cli):
    write_files(ws, {"plugins/gone.py": "import sys\nsys.exit(3)\n"})
    before = snapshot(ws)
    proc = plugin_cli(["render", "--plugins", "plugins", "--model", "gone", "--out", "old.png"])
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    warning, error = proc.stderr.strip().splitlines()
    assert warning.startswith("vislight: warning: model plugin 'gone' (plugin file plugins/gone")
    assert error.startswith("vislight: error: model 'gone' is not available")
    assert "called sys.exit(3)" in error
    assert snapshot(ws) == before


@pytest.mark.bad_input
@pytest.mark.parametrize(
    "how,says",
    [("SystemExit", "called sys.exit(4)"), ("KeyboardInterrupt", "raised KeyboardInterrupt")],
)
def test_entry_point_that_exits_is_a_broken_plugin(how, says, ws, tmp_path):
    site = tmp_path / "site"
    write_files(
        site,
        {
            "exiting_plugin.py": f"raise {how}(4)\n",
            "exiting_plugin-0.1.dist-info/METADATA": "Metadata-Version: 2.1\n"
            "Name: exiting-plugin\nVersion: 0.1\n",
            "exiting_plugin-0.1.dist-info/entry_points.txt": "[vislight.models]\n"
            "exiter = exiting_plugin:Exiter\n",
        },
    )
    proc = run_cli(["models"], ws, child_env(tmp_path, PYTHONPATH=str(site)))
    assert_warned(proc, ["model plugin 'exiter'", "entry point exiter", says, "plugin.py:1"])
    assert "lambert" in proc.stdout


@pytest.mark.bad_input
def test_missing_plugin_folder_is_a_warning(plugin_cli):
    proc = plugin_cli(["render", "--plugins", "nowhere", "--size", "8", "--out", "new.png"])
    assert_warned(proc, ["plugin folder 'nowhere' does not exist"])


# ----------------------------------------------------------------------
# Models whose GLSL produces NaN, Inf or negative values
BAD_PIXELS = [
    ("nan", "sqrt(-1.0 - u_level)", "NaN"),
    ("inf", "1.0 / (u_level - 0.5)", "Inf"),
    ("negative", "-1.0 - u_level", "negative"),
]


@pytest.mark.bad_input
@pytest.mark.parametrize("kind,expr,what", BAD_PIXELS, ids=[b[0] for b in BAD_PIXELS])
def test_render_warns_of_bad_pixels_with_the_model_and_count(kind, expr, what, ws, plugin_cli):
    write_files(ws, {"plugins/bad.py": model(f"bad-{kind}", expr)})
    proc = plugin_cli([*R, "--model", f"bad-{kind}", "--raw", "new.npy"])
    line = assert_warned(proc, [f"model 'bad-{kind}' (object 'torus') produced", what])
    count = int(line.split("produced ")[1].split()[0])
    raw = np.load(ws / "new.npy")
    bad = ~np.isfinite(raw).all(-1) | (raw < 0).any(-1)
    assert count == int(bad.sum()) > 0


@pytest.mark.bad_input
def test_scene_render_names_the_object_whose_model_is_bad(ws, plugin_cli):
    write_files(
        ws,
        {
            "plugins/bad.py": model("bad-nan", "sqrt(-1.0 - u_level)"),
            "s.toml": '[vislight]\nformat = "scene"\nversion = 1\n'
            '[[objects]]\nname = "good"\nmesh = "sphere"\n'
            "[objects.transform]\ntranslate = [-1.2, 0, 0]\n"
            '[[objects]]\nname = "broken"\nmesh = "cube"\nmodel = "bad-nan"\n'
            "[objects.transform]\ntranslate = [1.2, 0, 0]\n"
            '[[lights]]\nkind = "directional"\ndirection = [0, 0, 1]\n',
        },
    )
    cmd = ["scene", "render", "s.toml", "--plugins", "plugins", "--size", "48", "--out", "x.png"]
    proc = plugin_cli(cmd)
    assert_warned(proc, ["model 'bad-nan' (object 'broken') produced", "NaN"])
    assert "'good'" not in proc.stderr


@pytest.mark.bad_input
def test_compare_warns_of_bad_pixels(ws, plugin_cli):
    write_files(ws, {"plugins/bad.py": model("bad-neg", "-u_level")})
    cmd = ["compare", "--plugins", "plugins", "--left", "bad-neg", "--right", "lambert"]
    proc = plugin_cli([*cmd, "--size", "16", "--out", "pair"])
    assert_warned(proc, ["model 'bad-neg'", "negative"])


@pytest.mark.bad_input
def test_check_fails_a_model_with_bad_pixels(ws, plugin_cli):
    write_files(ws, {"plugins/bad.py": model("bad-nan", "sqrt(-1.0 - u_level)")})
    cmd = ["check", "--plugins", "plugins", "--model", "bad-nan", "--kind", "light"]
    proc = plugin_cli([*cmd, "--size", "16"])
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    rows = [l for l in proc.stdout.splitlines() if l.startswith("bad-nan ")]
    assert rows and all("FAIL" in r and "non-finite or negative" in r for r in rows)


def test_render_result_summarises_bad_pixels_per_object(renderer):
    """The public summary the app's badge reads: per object, with counts and a mask."""

    class Negative(LightingModel):
        name = "test-negative"
        terms = ("diffuse",)
        glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return -1.0; }"

        def diffuse(self, n, l, v, p):
            return -np.ones(n.shape[:-1])

    good = SceneObject("good", mesh="sphere", translate=(-1.5, 0.0, 0.0))
    bad = SceneObject("bad", mesh="sphere", model=Negative, translate=(1.5, 0.0, 0.0))
    sun = Light("directional", direction=(0, 0, 1))
    renderer.load(Scene([good, bad], [sun], ambient=(0, 0, 0)))
    res = renderer.render()
    assert [(b.object, b.model, b.nan, b.inf) for b in res.bad_pixels] == [
        ("bad", "test-negative", 0, 0)
    ]
    assert res.bad_pixels[0].negative == res.bad_count == int(res.bad_mask().sum()) > 0
    renderer.load(Scene.single(mesh="sphere"))
    assert renderer.render().bad_pixels == ()


def test_load_plugins_survives_exits(tmp_path):
    (tmp_path / "a.py").write_text("import sys\nsys.exit(2)\n")
    (tmp_path / "b.py").write_text("raise KeyboardInterrupt\n")
    (tmp_path / "c.py").write_text(model("fine"))
    reg = Registry().load_entry_points()
    load_plugins(reg, [tmp_path], user=False)
    assert "fine" in reg
    reasons = {e.name: e.reason for e in reg.errors}
    assert reasons["a"] == "called sys.exit(2) while being imported (line 2)"
    assert reasons["b"] == "raised KeyboardInterrupt while being imported (line 1)"
