"""The command line: models --json, render for every built-in object and model, error cases."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vislight import cli
from vislight.render.meshes import BUILTIN_MESHES

BUILTINS = ["lambert", "wrap", "oren-nayar", "minnaert", "phong", "blinn-phong", "ward"]


def test_models_json_schema(run_cli):
    proc = run_cli("models", "--json")
    assert proc.returncode == 0, proc.stderr
    models = json.loads(proc.stdout)
    assert [m["name"] for m in models][:7] == BUILTINS
    by = {m["name"]: m for m in models}
    for m in models:
        assert {"name", "label", "terms", "params"} <= set(m)
        for p in m["params"]:
            assert {"name", "type", "default", "min", "max"} <= set(p)
    assert by["lambert"]["terms"] == ["diffuse"]
    assert by["phong"]["terms"] == ["diffuse", "specular"]
    assert [p["name"] for p in by["oren-nayar"]["params"]] == ["sigma"]
    sigma = by["oren-nayar"]["params"][0]
    assert sigma["type"] == "float" and sigma["min"] == 0 and abs(sigma["max"] - np.pi / 2) < 1e-12
    assert {p["name"] for p in by["minnaert"]["params"]} == {"k", "form"}
    assert by["ward"]["params"][1]["choices"] == ["thesis", "normalized"]
    assert by["wrap"]["params"][0]["default"] == 0.5


def test_models_text_and_check(capsys):
    assert cli.main(["models", "--check"]) == 0
    out = capsys.readouterr().out
    for name in BUILTINS:
        assert f"\n{name} " in "\n" + out
    assert out.count("[GLSL ok]") >= 7


@pytest.mark.parametrize("mesh", BUILTIN_MESHES)
def test_render_every_builtin_object_with_every_model(mesh, tmp_path):
    for model in BUILTINS:
        png, raw = tmp_path / f"{model}.png", tmp_path / f"{model}.npy"
        assert (
            cli.main(
                [
                    "render",
                    "--mesh",
                    mesh,
                    "--model",
                    model,
                    "--size",
                    "64x48",
                    "--out",
                    str(png),
                    "--raw",
                    str(raw),
                ]
            )
            == 0
        )
        img = np.load(raw)
        assert img.shape == (48, 64, 3) and img.dtype == np.float32
        assert np.isfinite(img).all() and img.min() >= 0
        covered = img.max(axis=2) > 0
        assert 0.05 < covered.mean() < 0.95, (mesh, model)
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_render_options_end_to_end(tmp_path, run_cli):
    raw = tmp_path / "x.npy"
    proc = run_cli(
        "render",
        "--mesh",
        "sphere",
        "--model",
        "blinn-phong",
        "--set",
        "shininess=64",
        "--set",
        "kd=1,0.2,0.1",
        "--set",
        "ks=0.9",
        "--light",
        "directional",
        "--light-dir",
        "-0.6,0.1,0.55",
        "--light-color",
        "1,0.9,0.8",
        "--light-intensity",
        "1.5",
        "--ambient",
        "0.05",
        "--view",
        "front",
        "--projection",
        "ortho",
        "--size",
        "96x64",
        "--raw",
        str(raw),
        "--frames",
        "3",
    )
    assert proc.returncode == 0, proc.stderr
    timing = json.loads(proc.stdout.strip().splitlines()[-1])
    assert timing["frames"] == 3 and timing["ms_per_frame"] > 0 and timing["device"]
    img = np.load(raw)
    assert img.shape == (64, 96, 3)
    # Light from the left (-x): the left half of the sphere is brighter, red dominates (kd).
    lit = img[:, :48].sum(), img[:, 48:].sum()
    assert lit[0] > 1.5 * lit[1]
    assert img[..., 0].sum() > 2 * img[..., 2].sum()


def test_help_documents_every_option(run_cli):
    proc = run_cli("render", "--help")
    assert proc.returncode == 0
    for opt in [
        "--mesh",
        "--model",
        "--set",
        "--light",
        "--light-pos",
        "--light-dir",
        "--light-color",
        "--light-intensity",
        "--ambient",
        "--view",
        "--projection",
        "--size",
        "--out",
        "--raw",
        "--frames",
    ]:
        assert opt in proc.stdout
    text = " ".join(proc.stdout.split())  # argparse wraps lines
    assert (
        "(default: torus)" in text and "(default: lambert)" in text and "(default: 800x600)" in text
    )


@pytest.mark.parametrize(
    "args,fragment",
    [
        (["--model", "nope"], "unknown model 'nope'"),
        (["--set", "sigma=3", "--model", "oren-nayar"], "sigma=3 is above its maximum"),
        (["--set", "shininess=abc", "--model", "phong"], "cannot read 'abc' as float"),
        (["--set", "bogus=1"], "has no parameter 'bogus'"),
        (["--set", "kd=1,2"], "expected a grey value or R,G,B"),
        (["--mesh", "/no/such/file.obj"], "cannot read mesh '/no/such/file.obj': no such file"),
        (["--mesh", "teapot"], "unknown mesh 'teapot'"),
        (["--light-dir", "1,2"], "--light-dir: expected 3 comma-separated numbers"),
        (["--size", "0x10"], "--size"),
        (["--light", "spot", "--light-cutoff", "120"], "cut-off must be between 0 and 90"),
    ],
)
def test_errors_exit_non_zero_with_one_line(args, fragment, tmp_path, run_cli):
    proc = run_cli("render", "--out", str(tmp_path / "x.png"), *args)
    assert proc.returncode != 0
    lines = [l for l in proc.stderr.splitlines() if l.strip()]
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("vislight: error: ") and fragment in lines[0], lines[0]
    assert not (tmp_path / "x.png").exists()


def test_unreadable_mesh_files(tmp_path, run_cli):
    bad = tmp_path / "broken.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nthis is not obj\n")
    empty = tmp_path / "empty.ply"
    empty.write_bytes(b"")
    for path in (bad, empty):
        proc = run_cli("render", "--mesh", str(path), "--out", str(tmp_path / "x.png"))
        assert proc.returncode != 0
        assert proc.stderr.count("\n") == 1 and path.name in proc.stderr, proc.stderr


def test_compare_writes_both_and_side_by_side(tmp_path):
    assert (
        cli.main(
            [
                "compare",
                "--left",
                "lambert",
                "--right",
                "oren-nayar",
                "--size",
                "80x60",
                "--out",
                str(tmp_path),
            ]
        )
        == 0
    )
    for f in ("lambert.png", "oren-nayar.png", "comparison.png"):
        assert (tmp_path / f).stat().st_size > 100


def test_render_saves_a_scene_file_that_renders_the_same(tmp_path):
    a, b, toml = tmp_path / "a.npy", tmp_path / "b.npy", tmp_path / "a.toml"
    assert (
        cli.main(
            [
                "render",
                "--mesh",
                "torus",
                "--model",
                "ward",
                "--set",
                "alpha=0.3",
                "--set",
                "kd=0.9,0.5,0.2",
                "--light",
                "spot",
                "--light-pos",
                "1,2,3",
                "--light-cutoff",
                "25",
                "--ambient",
                "0.2",
                "--size",
                "64",
                "--raw",
                str(a),
                "--save-scene",
                str(toml),
                "--no-markers",
            ]
        )
        == 0
    )
    from vislight.scene import load_scene

    sf = load_scene(toml)
    (obj,) = sf.objects
    assert (obj.mesh, obj.model, obj.params) == ("torus", "ward", {"alpha": 0.3})
    assert (
        sf.lights[0].kind == "spot"
        and sf.lights[0].cutoff == 25.0
        and sf.ambient == (0.2, 0.2, 0.2)
    )
    assert cli.main(["scene", "render", str(toml), "--size", "64", "--raw", str(b)]) == 0
    assert np.abs(np.load(a) - np.load(b)).max() < 1e-6


def test_scene_commands_read_app_sessions_with_side(tmp_path, capsys):
    from vislight.render.meshes import assets_dir
    from vislight.scene import ViewState, load_scene, save_scene

    s = load_scene(assets_dir() / "scenes" / "rock-on-plane.toml").with_views()
    s.views.right = ViewState("ward", {"alpha": 0.4})
    path = save_scene(s, tmp_path / "session.toml")
    capsys.readouterr()
    assert cli.main(["scene", "info", str(path), "--json"]) == 0
    left = json.loads(capsys.readouterr().out)
    assert cli.main(["scene", "info", str(path), "--json", "--side", "right"]) == 0
    right = json.loads(capsys.readouterr().out)
    assert [o["model"] for o in left["objects"]] == ["oren-nayar", "lambert"] and left[
        "shadows"
    ] is True
    assert [o["model"] for o in right["objects"]] == ["ward", "lambert"]
    assert left["views"] == {
        "object": "rock",
        "left": "oren-nayar",
        "right": "ward",
        "linked": True,
    }
    assert right["objects"][1] == left["objects"][1]  # the floor is the same in both views
    a, b = tmp_path / "l.npy", tmp_path / "r.npy"
    assert cli.main(["scene", "render", str(path), "--size", "48", "--raw", str(a)]) == 0
    assert (
        cli.main(["scene", "render", str(path), "--size", "48", "--raw", str(b), "--side", "right"])
        == 0
    )
    assert np.abs(np.load(a) - np.load(b)).max() > 0.01
    assert (
        cli.main(
            ["scene", "info", str(assets_dir() / "scenes" / "glossy-torus.toml"), "--side", "left"]
        )
        == 1
    )
    assert "has no [views] table" in capsys.readouterr().err


def test_the_progress_bar_ends_its_line_once_however_the_work_ends():
    import io

    from vislight.cli.outputs import ProgressBar

    for stop in (KeyboardInterrupt, OSError, None):
        out = io.StringIO()
        try:
            with ProgressBar(out) as bar:
                bar(0.25, "one")
                bar(0.5, "two")
                if stop is not None:
                    raise stop()
        except (KeyboardInterrupt, OSError):
            pass
        bar.done()  # and again: nothing more
        text = out.getvalue()
        assert text.endswith("]  50% two\n") and text.count("\n") == 1, (stop, text)
