"""``--display``: the PNG files a command writes are the linear render through the display
transform's NumPy twin (sRGB unless told otherwise); ``--raw`` stays linear."""

from __future__ import annotations

import zlib

import numpy as np
import pytest

from vislight.shaders.display import display_encode

SCENE = ["--mesh", "sphere", "--model", "lambert", "--size", "64x48", "--no-markers"]


def read_png(path) -> np.ndarray:
    """An 8-bit RGB PNG as vislight writes it (one IDAT, filter 0 on every row)."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, size = 8, b"", None
    while pos < len(data):
        n = int.from_bytes(data[pos : pos + 4], "big")
        tag, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + n]
        if tag == b"IHDR":
            size = int.from_bytes(body[:4], "big"), int.from_bytes(body[4:8], "big")
            assert body[8:10] == b"\x08\x02"  # 8 bits, RGB
        elif tag == b"IDAT":
            idat += body
        pos += 12 + n
    w, h = size
    rows = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, 1 + 3 * w)
    assert not rows[:, 0].any()
    return rows[:, 1:].reshape(h, w, 3)


def render(run_cli, tmp_path, name, *display):
    png, raw = tmp_path / f"{name}.png", tmp_path / f"{name}.npy"
    proc = run_cli("render", *SCENE, "--out", str(png), "--raw", str(raw), *display)
    assert proc.returncode == 0, proc.stderr
    return read_png(png), np.load(raw)


def test_render_png_is_srgb_by_default_and_the_raw_stays_linear(tmp_path, run_cli):
    default, raw = render(run_cli, tmp_path, "default")
    linear, raw_linear = render(run_cli, tmp_path, "linear", "--display", "linear")
    filmic, raw_filmic = render(run_cli, tmp_path, "filmic", "--display", "filmic")
    assert np.array_equal(raw, raw_linear) and np.array_equal(raw, raw_filmic)  # --raw: linear
    for png, name in ((default, "srgb"), (linear, "linear"), (filmic, "filmic")):
        want = np.round(display_encode(raw, name) * 255).astype(int)
        assert np.abs(png.astype(int) - want).max() <= 1, name
    mid = (raw > 0.05) & (raw < 0.5)
    assert mid.sum() > 100  # mid-tones to tell the transforms apart
    assert (default[mid].astype(int) - linear[mid]).min() > 20  # sRGB lifts them


@pytest.mark.parametrize("command", ["compare", "scene"])
def test_compare_and_scene_render_take_display(tmp_path, command, run_cli):
    if command == "compare":
        args = ["compare", "--mesh", "sphere", "--size", "64x48", "--out", str(tmp_path)]
        pngs = [tmp_path / "lambert.png", tmp_path / "oren-nayar.png"]
    else:
        scene = tmp_path / "s.toml"
        assert run_cli("render", *SCENE, "--save-scene", str(scene)).returncode == 0
        pngs = [tmp_path / "scene.png"]
        args = ["scene", "render", str(scene), "--size", "64x48", "--out", str(pngs[0])]
    shown = []
    for display in ("srgb", "linear"):
        proc = run_cli(*args, "--display", display)
        assert proc.returncode == 0, proc.stderr
        shown.append([read_png(p).astype(int) for p in pngs])
    for srgb, linear in zip(*shown):
        assert srgb.sum() > linear.sum() * 1.3  # the same render, sRGB-encoded
        assert np.array_equal(srgb == 0, linear == 0)
    bad = run_cli(*args, "--display", "gamma")
    assert bad.returncode == 2 and "srgb" in bad.stderr


def test_help_says_what_a_png_is(run_cli):
    for command in (["render"], ["compare"], ["scene", "render"]):
        out = run_cli(*command, "--help").stdout
        assert "--display" in out and "sRGB" in out, command
    assert "--display" in run_cli("--help").stdout
