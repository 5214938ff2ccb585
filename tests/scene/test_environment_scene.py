"""The ``[environment]`` scene element, ``--environment`` text, the effect derivation and the
command line (no GPU except where a command renders)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import OpenEXR
import pytest

from vislight.cli import main
from vislight.models import default_registry
from vislight.render.environment_map import (
    EnvironmentReadError,
    SamplingTables,
    environment_map,
    read_radiance,
)
from vislight.scene import SessionError, load_scene, scene_from_toml
from vislight.scene.document import Scene
from vislight.scene.environment import Environment, EnvironmentSpecError, parse_environment
from vislight.scene.limits import scene_value_problems
from vislight.scene.writing import scene_to_toml
from vislight.shaders.effects import object_effects

ROOT = Path(__file__).resolve().parents[2]
HEAD = '[vislight]\nformat = "scene"\nversion = 1\n[[objects]]\nmesh = "sphere"\nmodel = "{m}"\n'


def test_parse_environment_text():
    assert parse_environment("sky") == Environment("sky")
    assert parse_environment("constant:0.5").color == (0.5, 0.5, 0.5)
    assert parse_environment("constant:1,2,3").color == (1.0, 2.0, 3.0)
    assert parse_environment("constant").color == (1.0, 1.0, 1.0)
    for bad, words in (
        ("constant:1,2", "constant:R or constant:R,G,B"),
        ("constant:x", "numbers"),
        ("constant:-1", ">= 0"),
        ("", "empty"),
        ("nowhere.exr", "no such environment image"),
    ):
        with pytest.raises(EnvironmentSpecError, match=words):
            parse_environment(bad)
    with pytest.raises(EnvironmentSpecError, match="intensity"):
        Environment("sky", intensity=-1.0)
    with pytest.raises(EnvironmentSpecError, match=".hdr"):
        Environment("file", file="x.png")


def test_scene_file_environment_reads_writes_and_reports_errors(tmp_path):
    exr = tmp_path / "room.exr"
    OpenEXR.File(
        {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage},
        {"RGB": np.full((8, 16, 3), 0.5, np.float32)},
    ).write(str(exr))
    text = HEAD.format(m="lambert") + (
        '[environment]\nfile = "room.exr"\nintensity = 2.0\nrotate = 45.0\nbackground = true\n'
    )
    s = scene_from_toml(text, base=tmp_path)
    assert s.environment == Environment(
        "file", file=str(exr), intensity=2.0, rotate=45.0, background=True
    )
    again = scene_from_toml(scene_to_toml(s), base=tmp_path)
    assert again == s
    assert scene_from_toml(HEAD.format(m="lambert")).environment is None
    assert "environment" not in scene_to_toml(scene_from_toml(HEAD.format(m="lambert")))
    for body, where in (
        ("sky = true\nconstant = 1.0\n", "environment (line"),
        ("sky = true\nintensity = -1.0\n", "environment.intensity (line"),
        ("sky = true\nspin = 3\n", "environment.spin"),
        ('file = "missing.exr"\n', "environment.file (line"),
        ("constant = [1.0, -2.0, 0.0]\n", "environment.constant (line"),
        ("sky = false\n", "environment.sky"),
        ("sky = true\nintensity = 1e12\n", "environment.intensity"),
    ):
        with pytest.raises(SessionError, match=where.replace("(", r"\(")):
            scene_from_toml(HEAD.format(m="lambert") + "[environment]\n" + body, base=tmp_path)


def test_limits_check_the_environment():
    s = Scene.single()
    s.environment = Environment("constant", color=(1e6, 1.0, 1.0), intensity=1e4)
    problems = scene_value_problems(s)
    assert [p.path for p in problems] == ["environment.constant"]
    assert "constant x intensity" in problems[0].message
    s.environment = Environment("sky")
    assert scene_value_problems(s) == []


def test_effect_only_where_a_scene_has_an_environment():
    for model, material, variant in (
        ("lambert", {}, "irradiance"),
        ("phong", {"ks": 0.0}, "irradiance"),  # no specular term compiled: Lambert alone
        ("phong", {}, "monte-carlo"),
        ("oren-nayar", {}, "monte-carlo"),
        ("wrap", {}, "monte-carlo"),
    ):
        s = Scene.single(model=model, material=material)
        fx = object_effects(s, 0, default_registry())
        assert not any(name.startswith("environment") for name in fx.names)
        s.environment = Environment("sky")
        fx = object_effects(s, 0, default_registry())
        assert "environment" in fx and f"environment:{variant}" in fx, (model, fx.names)
        assert "sky" in fx.reason("environment")


def test_reading_maps(tmp_path):
    with pytest.raises(EnvironmentReadError, match="no such file"):
        read_radiance(tmp_path / "none.hdr")
    bad = tmp_path / "bad.exr"
    bad.write_bytes(b"not an exr")
    with pytest.raises(EnvironmentReadError, match="bad.exr"):
        read_radiance(bad)
    nan = tmp_path / "nan.exr"
    OpenEXR.File(
        {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage},
        {"RGB": np.full((4, 8, 3), np.nan, np.float32)},
    ).write(str(nan))
    with pytest.raises(EnvironmentReadError, match="NaN"):
        read_radiance(nan)


def test_sampling_tables_follow_luminance_times_sin_theta():
    sky = environment_map(Environment("sky"))
    t = SamplingTables.of(sky.radiance)
    h, w = t.pdf_uv.shape
    assert t.pdf_uv.mean() == pytest.approx(1.0, rel=1e-4)  # a pdf over the unit square
    rng = np.random.default_rng(1)
    uv, pdf = t.sample(rng.random((200_000, 2)))
    assert np.all((uv >= 0) & (uv <= 1)) and np.all(pdf > 0)
    # the histogram of samples over texels follows the pdf
    i = np.minimum((uv[:, 0] * w).astype(int), w - 1)
    j = np.minimum((uv[:, 1] * h).astype(int), h - 1)
    counts = np.bincount(j * w + i, minlength=w * h).reshape(h, w) / len(uv) * w * h
    rows = counts.sum(axis=1) / w
    assert np.abs(rows - t.pdf_uv.mean(axis=1)).max() < 0.1 * t.pdf_uv.mean(axis=1).max()
    # the irradiance of a constant map is the constant
    const = environment_map(Environment("constant", color=(0.5, 0.5, 0.5)))
    assert np.abs(const.irradiance() - 0.5).max() < 1e-3


def test_cli_environment_options(tmp_path, capsys):
    raw = tmp_path / "f.npy"
    args = ["render", "--environment", "constant:1", "--light", "none", "--ambient", "0",
            "--size", "40", "--raw", str(raw), "--samples", "4"]  # fmt: skip
    assert main(args) == 0
    img = np.load(raw)
    lit = img[img.sum(-1) > 0]
    assert len(lit) > 300 and np.abs(lit / 0.8 - 1).max() < 0.01  # Lambert kd 0.8
    capsys.readouterr()
    for bad, words in (
        (["--environment", "constant:1,2"], "--environment: expected constant:R"),
        (["--environment", "sky", "--samples", "0"], "--samples must be at least 1"),
        (["--environment-intensity", "2"], "need --environment"),
        (["--environment", "sky", "--environment-intensity", "1e12"], "--environment-intensity"),
        (["--environment", str(tmp_path / "none.hdr")], "no such environment image"),
    ):
        assert main(["render", "--size", "16", "--out", str(tmp_path / "x.png"), *bad]) == 1
        err = capsys.readouterr().err.strip().splitlines()  # (after other tests' plugin warnings)
        assert err[-1].startswith("vislight: error: ") and words in err[-1], err
        assert "Traceback" not in err and not (tmp_path / "x.png").exists()


def test_cli_scene_info_lists_the_environment(capsys):
    path = ROOT / "assets/scenes/sky-lit.toml"
    assert main(["scene", "info", str(path), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["environment"]["sky"] is True and info["environment"]["label"] == "sky"
    fx = {o["name"]: o["effects"] for o in info["objects"]}
    assert "environment:irradiance" in fx["ball"] and "environment:monte-carlo" in fx["torus"]
    assert main(["scene", "info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "environment: sky, intensity 1, rotated 0 degrees\n" in out
    plain = ROOT / "assets/scenes/glossy-torus.toml"
    assert main(["scene", "info", str(plain), "--json"]) == 0
    assert "environment" not in json.loads(capsys.readouterr().out)
    assert load_scene(path).environment == Environment("sky")


def test_cli_environment_options_override_a_scene_file_s_one_field_by_field():
    import argparse

    from vislight.cli.errors import CliError
    from vislight.cli.options import environment_from_args

    def args(**kw):
        base = {"environment": None, "environment_intensity": None, "environment_rotate": None,
                "environment_background": False, "samples": None}  # fmt: skip
        return argparse.Namespace(**{**base, **kw})

    file_env = Environment("sky", intensity=2.0, rotate=90.0)
    # a new map with one other option: the file's intensity and rotation are kept
    env = environment_from_args(args(environment="constant:0.5", environment_background=True),
                                file_env)  # fmt: skip
    assert (env.source, env.color, env.background) == ("constant", (0.5, 0.5, 0.5), True)
    assert (env.intensity, env.rotate) == (2.0, 90.0)
    env = environment_from_args(args(environment_rotate=45.0), file_env)
    assert (env.source, env.intensity, env.rotate) == ("sky", 2.0, 45.0)
    assert environment_from_args(args(), file_env) == file_env
    bad_values = (
        ({"environment_intensity": -1.0}, "--environment-intensity"),
        ({"environment_rotate": float("nan")}, "--environment-rotate"),
    )
    for bad, option in bad_values:
        with pytest.raises(CliError, match=f"^{option}: environment"):
            environment_from_args(args(**bad), file_env)
