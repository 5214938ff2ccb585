"""vislight.reference.run: the cache folder, the Mitsuba variant, results from the cache."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from vislight.reference import run
from vislight.reference.run import cache_dir, probe_variant, render_reference
from vislight.reference.spec import ReferenceSpec
from vislight.scene.lights import Light


def test_cache_dir_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("VISLIGHT_CACHE", str(tmp_path / "v"))
    assert cache_dir() == tmp_path / "v" / "reference"
    assert cache_dir("study") == tmp_path / "v" / "study"
    monkeypatch.delenv("VISLIGHT_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "x"))
    assert cache_dir() == tmp_path / "x" / "vislight" / "reference"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert cache_dir() == Path.home() / ".cache" / "vislight" / "reference"


def test_the_variant_can_be_forced(monkeypatch):
    monkeypatch.setenv("VISLIGHT_MITSUBA_VARIANT", "scalar_spectral")
    assert probe_variant() == "scalar_spectral"
    monkeypatch.delenv("VISLIGHT_MITSUBA_VARIANT")
    monkeypatch.setattr(run, "_VARIANT", "llvm_ad_rgb")  # remembered for the process
    assert probe_variant() == "llvm_ad_rgb"


def _spec():
    return ReferenceSpec(
        points=np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]]),
        normals=np.array([[0, 0, 1]] * 3),
        faces=np.array([[0, 1, 2]]),
        size=(4, 3),
        camera={"position": [0, 0, 3], "focal_point": [0, 0, 0], "up": [0, 1, 0]},
        lights=[Light("directional").to_dict()],
    )


def test_a_cached_result_is_read_without_rendering(tmp_path, monkeypatch):
    """A result in the cache under the spec's key is returned as it is (no child, no Mitsuba):
    ``cached`` set, no render time, the progress told once at 1.0."""
    spec = _spec()
    image = np.arange(36, dtype=np.float32).reshape(3, 4, 3)
    np.savez(
        tmp_path / f"{spec.key()}.npz",
        image=image,
        coverage=np.ones((3, 4), np.float32),
        variance=np.full((3, 4, 3), 1e-4, np.float32),
        chunks=np.int64(8),
        spp=np.int64(32),
        estimated_error=np.float64(0.0015),
        history=np.array(json.dumps([{"spp": 32, "estimated_error": 0.0015, "seconds": 1.0}])),
        seconds=np.float64(7.5),
        variant=np.array("scalar_rgb"),
        integrator=np.array("vislight_direct"),
    )
    monkeypatch.setattr(run.subprocess, "Popen", None)  # a render would fail loudly
    told = []
    res = render_reference(spec, progress=lambda f, m: told.append((f, m)), cache=tmp_path)
    assert res.cached and res.seconds == 0.0 and res.spp == 32 and res.key == spec.key()
    np.testing.assert_array_equal(res.image, image)
    assert res.brdf is None and res.history[0]["spp"] == 32
    assert res.chunks == 8 and res.variance.shape == (3, 4, 3)
    assert told == [(1.0, "reference from cache: 32 spp, estimated error 0.15%")]


def test_a_damaged_cache_entry_is_removed(tmp_path, monkeypatch):
    spec = _spec()
    entry = tmp_path / f"{spec.key()}.npz"
    entry.write_bytes(b"not a npz")

    class Stop(Exception):
        pass

    def no_child(*args, **kwargs):
        raise Stop

    monkeypatch.setattr(run.subprocess, "Popen", no_child)
    monkeypatch.setattr(run, "probe_variant", lambda: "scalar_rgb")
    pytest.importorskip("mitsuba")
    with pytest.raises(Stop):  # it went on to render
        render_reference(spec, cache=tmp_path)
    assert not entry.exists()
