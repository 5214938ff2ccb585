"""``vislight plot``: the JSON contract of every kind, the PNGs, --compare, --plugins, errors."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from vislight import cli
from vislight.analysis.brdf_plots import VIEW_COLOURS

PLUGIN = """
import numpy as np
from vislight.models import LightingModel, FloatParam

class Half(LightingModel):
    name = "half-lambert"
    terms = ("diffuse",)
    params = (FloatParam("level", 0.5, 0.0, 1.0),)
    needs = ()
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return u_level * max(dot(n, l), 0.0); }"
    def diffuse(self, n, l, v, p):
        return p["level"] * np.maximum(np.sum(n * l, axis=-1), 0.0)
"""


def plot(tmp_path, *args, png=True):
    """Run ``vislight plot ARGS --json F --out F``; the JSON document."""
    out = tmp_path / "plot.json"
    argv = ["plot", *args, "--json", str(out)]
    if png:
        argv += ["--out", str(tmp_path / "plot.png")]
    assert cli.main(argv) == 0
    return json.loads(out.read_text())


def has_colour(png, hex_colour, tolerance=40):
    from matplotlib.image import imread

    img = imread(png)[..., :3].astype(float) * 255.0
    want = np.array([int(hex_colour[i : i + 2], 16) for i in (1, 3, 5)], dtype=float)
    return int(np.sum(np.all(np.abs(img - want) < tolerance, axis=-1)))


def test_polar_contract(tmp_path):
    doc = plot(tmp_path, "--model", "lambert", "--set", "kd=1", "--kind", "polar",
               "--theta-in", "30")  # fmt: skip
    assert {"kind", "model", "params", "theta_in_deg", "samples"} <= set(doc)
    assert doc["kind"] == "polar" and doc["model"] == "lambert" and doc["theta_in_deg"] == 30.0
    assert doc["params"] == {}
    to = [s["theta_out_deg"] for s in doc["samples"]]
    assert to[0] == -90.0 and to[-1] == 90.0 and max(np.diff(to)) <= 1.0
    assert 30.0 in to  # the mirror direction is sampled
    for s in doc["samples"]:
        assert set(s) == {"theta_out_deg", "brdf"}
        assert s["brdf"] == pytest.approx(1 / math.pi, rel=1e-12)  # a number: grey kd, ks


def test_polar_peaks_at_mirror_and_colours_are_rgb(tmp_path):
    doc = plot(tmp_path, "--model", "phong", "--set", "kd=0.1,0.2,0.3", "--set", "ks=1",
               "--kind", "polar", "--theta-in", "40")  # fmt: skip
    assert doc["params"] == {"shininess": 32.0}
    values = np.array([s["brdf"] for s in doc["samples"]])
    assert values.shape == (361, 3)
    assert doc["samples"][int(np.argmax(values[:, 0]))]["theta_out_deg"] == 40.0
    # f = (kd D + ks S) / (pi cos ti): far from the highlight only the diffuse part is left
    far = doc["samples"][0]["brdf"]
    np.testing.assert_allclose(far, np.array([0.1, 0.2, 0.3]) / math.pi, rtol=1e-9)


def test_albedo_contract(tmp_path):
    doc = plot(tmp_path, "--model", "lambert", "--set", "kd=1", "--kind", "albedo",
               "--samples", "1000")  # fmt: skip
    assert {"kind", "model", "params", "samples"} <= set(doc) and doc["kind"] == "albedo"
    t = [s["theta_in_deg"] for s in doc["samples"]]
    assert t[0] == 0.0 and t[-1] == 89.0 and max(np.diff(t)) <= 5.0
    assert {0.0, 30.0, 60.0} <= set(t)
    for s in doc["samples"]:
        assert set(s) == {"theta_in_deg", "albedo", "stderr"}
        assert s["albedo"] == pytest.approx(1.0, abs=1e-12) and s["stderr"] < 1e-12


@pytest.mark.parametrize("kind", ["lobe", "slice", "theta-h"])
def test_other_kinds_and_compare(tmp_path, kind):
    doc = plot(tmp_path, "--model", "blinn-phong", "--kind", kind, "--theta-in", "35",
               "--compare", "ward", "--compare-set", "form=normalized")  # fmt: skip
    assert doc["kind"] == kind and doc["model"] == "blinn-phong"
    assert doc["compare"]["model"] == "ward" and doc["compare"]["params"]["form"] == "normalized"
    assert len(doc["compare"]["samples"]) == len(doc["samples"])
    s = doc["samples"]
    if kind == "lobe":
        assert doc["theta_in_deg"] == 35.0 and set(s[0]) == {"theta_out_deg", "phi_out_deg", "brdf"}
        tri = np.array(doc["triangles"])
        assert tri.shape[1] == 3 and tri.max() == len(s) - 1
        assert max(x["theta_out_deg"] for x in s) == pytest.approx(90.0)
    elif kind == "slice":
        assert doc["phi_d_deg"] == 90.0 and len(s) == 90 * 90
        assert set(s[0]) == {"theta_h_deg", "theta_d_deg", "brdf"}
        assert s[0]["theta_h_deg"] == 0.5 and s[-1]["theta_d_deg"] == 89.5
    else:
        assert doc["theta_d_deg"] == 35.0 and doc["phi_d_deg"] == 90.0
        h = [x["theta_h_deg"] for x in s]
        assert h[0] == 0.0 and h[-1] == 90.0
        assert int(np.argmax([x["brdf"] for x in s])) == 0  # Blinn-Phong: highest at h = n
    png = tmp_path / "plot.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_png_draws_both_models_in_the_views_colours(tmp_path):
    plot(tmp_path, "--model", "phong", "--kind", "polar", "--compare", "oren-nayar")
    png = tmp_path / "plot.png"
    assert has_colour(png, VIEW_COLOURS["left"]) > 50
    assert has_colour(png, VIEW_COLOURS["right"]) > 50
    plot(tmp_path, "--model", "phong", "--kind", "polar")
    assert has_colour(png, VIEW_COLOURS["right"]) < 5  # only the compared model is orange


@pytest.mark.parametrize(
    "args,fragment",
    [
        (["--model", "nope", "--kind", "polar"], "unknown model 'nope'"),
        (["--model", "phong", "--set", "shininess=-3", "--kind", "polar"], "shininess"),
        (["--model", "phong", "--set", "colour=3", "--kind", "polar"], "no parameter 'colour'"),
        (["--model", "lambert", "--kind", "polar", "--theta-in", "95"], "--theta-in must be"),
        (["--model", "lambert", "--kind", "polar", "--compare", "nope"], "unknown model 'nope'"),
        (["--model", "lambert", "--kind", "polar", "--compare-set", "kd=1"], "needs --compare"),
        (["--model", "lambert", "--kind", "polar", "--samples", "500"], "--kind albedo only"),
        (["--model", "lambert", "--kind", "albedo", "--samples", "10"], "--samples must be"),
        (
            ["--model", "phong", "--kind", "lobe", "--compare", "ward", "--compare-set", "alpha=7"],
            "alpha",
        ),  # fmt: skip
    ],
)
def test_errors_are_one_line_exit_1(tmp_path, capsys, args, fragment):
    argv = ["plot", *args, "--json", str(tmp_path / "x.json")]
    assert cli.main(argv) == 1
    err = capsys.readouterr().err
    assert err.startswith("vislight: error: ") and fragment in err, err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.json").exists()


def test_needs_an_output(capsys):
    assert cli.main(["plot", "--model", "lambert", "--kind", "polar"]) == 1
    assert "give --json" in capsys.readouterr().err


def test_plugins_as_a_user_runs_it(tmp_path):
    folder = tmp_path / "models"
    folder.mkdir()
    (folder / "half.py").write_text(PLUGIN)
    exe = os.path.join(os.path.dirname(sys.executable), "vislight")
    out = tmp_path / "p.json"
    proc = subprocess.run(
        [exe, "plot", "--plugins", str(folder), "--model", "half-lambert", "--set", "kd=1",
         "--kind", "polar", "--json", str(out), "--out", str(tmp_path / "p.png")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(out.read_text())
    assert doc["model"] == "half-lambert" and doc["params"] == {"level": 0.5}
    assert doc["samples"][100]["brdf"] == pytest.approx(0.5 / math.pi)
