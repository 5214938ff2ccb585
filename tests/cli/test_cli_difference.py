"""``vislight compare --difference --json``: the image metrics of a real small compare, equal to
the metrics computed by hand from the two renders' ``--raw`` outputs."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vislight import cli

SCENE = ["--mesh", "sphere", "--size", "64x48", "--ambient", "0.2"]


def metrics_by_hand(left, right, region):
    a, b = left[region].astype(np.float64), right[region].astype(np.float64)
    d = b - a
    mse = np.mean(d**2)
    return {
        "mae": np.mean(np.abs(d)),
        "rmse": np.sqrt(mse),
        "rel_rmse": np.sqrt(mse) / np.sqrt(np.mean(a**2)),
        "max": np.max(np.abs(d)),
        "psnr": 10 * np.log10(1.0 / mse),
    }


def test_the_json_holds_the_metrics_of_the_two_renders(tmp_path, run_cli):
    out = tmp_path / "m.json"
    diff = tmp_path / "d.npy"
    proc = run_cli("compare", "--left", "lambert", "--right", "oren-nayar", *SCENE,
                   "--difference", "--json", str(out), "--raw", str(diff))  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert not (tmp_path / "difference.png").exists()  # --json alone writes no heat map
    text = out.read_text()
    assert "NaN" not in text and "Infinity" not in text  # strict JSON (json.loads takes both)
    doc = json.loads(text)
    assert (doc["left"], doc["right"], doc["pixels"], doc["size"]) == (
        "lambert", "oren-nayar", 64 * 48, [64, 48],
    )  # fmt: skip
    renders = {}
    for side, model in (("left", "lambert"), ("right", "oren-nayar")):
        raw = tmp_path / f"{side}.npy"
        proc = run_cli("render", "--model", model, *SCENE, "--raw", str(raw))
        assert proc.returncode == 0, proc.stderr
        renders[side] = np.load(raw)
    left, right = renders["left"], renders["right"]
    # The compare's own --raw is |right - left| of those very renders.
    np.testing.assert_array_equal(np.load(diff), np.abs(left - right))
    # Lit by an ambient term, every object pixel is > 0 and the background is 0.
    obj = (left.max(axis=-1) > 0) | (right.max(axis=-1) > 0)
    assert 0.2 < obj.mean() < 0.9
    assert doc["object_pixels"] == doc["object"]["pixels"] == int(obj.sum())
    assert doc["image"]["pixels"] == 64 * 48
    for region, mask in (("object", obj), ("image", np.ones_like(obj))):
        got = doc[region]
        assert (got["compared"], got["non_finite"]) == (int(mask.sum()), 0)
        assert "undefined" not in got
        for name, want in metrics_by_hand(left, right, mask).items():
            assert got[name] == pytest.approx(want, rel=1e-6), (region, name)
    # Background pixels agree: the image's error is the object's spread over more pixels.
    assert doc["image"]["mae"] < doc["object"]["mae"]
    assert doc["image"]["max"] == doc["object"]["max"]


def test_identical_models_write_psnr_null_with_its_reason(tmp_path):
    out = tmp_path / "m.json"
    assert cli.main(["compare", "--left", "phong", "--right", "phong", *SCENE,
                     "--difference", "--json", str(out)]) == 0  # fmt: skip
    doc = json.loads(out.read_text())
    for region in ("object", "image"):
        assert doc[region]["mae"] == 0.0 and doc[region]["psnr"] is None
        assert "identical" in doc[region]["undefined"]["psnr"]


def test_a_bad_json_path_fails_before_any_render(tmp_path, capsys):
    (tmp_path / "a-file").write_text("not a folder")
    out = tmp_path / "a-file" / "m.json"
    raw = tmp_path / "d.npy"
    assert cli.main(["compare", *SCENE, "--difference", "--json", str(out),
                     "--raw", str(raw)]) == 1  # fmt: skip
    err = capsys.readouterr().err
    assert "--json" in err and str(out) in err
    assert not raw.exists()  # checked before the work: not even --raw (written first) exists


def test_json_needs_difference(tmp_path, capsys):
    assert cli.main(["compare", *SCENE, "--json", str(tmp_path / "m.json")]) == 1
    assert "--json needs --difference" in capsys.readouterr().err
