"""vislight.analysis.study_jobs: a study job's cache key and the per-job cache."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from vislight.analysis.study_jobs import (
    FitJob,
    StudyGeometry,
    read_cached,
    study_cache_dir,
    write_cached,
)
from vislight.models import Registry, default_registry
from vislight.models.glsl import dot
from vislight.scene.lights import Light


def _geometry(shift=0.0):
    n = np.tile([0.0, 0.0, 1.0], (4, 1))
    p = np.arange(12, dtype=float).reshape(4, 3) + shift
    return StudyGeometry(n, p, np.tile([0.0, 0.0, 1.0], (4, 1)), [Light("directional")])


def test_geometry_digest_follows_the_pixels_and_lights():
    g = _geometry()
    assert g.digest() == _geometry().digest()
    assert g.digest() != _geometry(1e-9).digest()
    other = replace(g, lights=[Light("directional", intensity=2.0)])
    assert other.digest() != g.digest()
    assert g.table().n.shape == (4, 3)


def test_job_key_follows_the_job_the_geometry_and_the_models_code():
    job = FitJob("alum-bronze", "lambert")
    digest = _geometry().digest()
    key = job.key(digest)
    assert key == FitJob("alum-bronze", "lambert").key(digest) and len(key) == 64
    assert FitJob("alum-bronze", "lambert", grid=8).key(digest) != key
    assert FitJob("chrome", "lambert").key(digest) != key
    assert job.key(_geometry(1.0).digest()) != key

    class Edited(default_registry().get("lambert")):
        """Lambert under the same name, its NumPy code changed: the cached fit is stale."""

        name = "lambert"

        def diffuse(self, n, l, v, p):
            return np.maximum(dot(n, l), 0.0) * 0.5

    reg = Registry()
    reg.register(Edited)
    assert job.key(digest, reg) != key


def test_cache_round_trip_and_unreadable_entries(tmp_path, monkeypatch):
    entry = {"name": "oren-nayar", "params": {"sigma": 0.3}, "brdf_l2": 0.25, "rel_rmse": 0.1}
    write_cached("k1", entry, tmp_path)
    assert read_cached("k1", tmp_path) == entry
    assert read_cached("absent", tmp_path) is None
    (tmp_path / "bad.json").write_text("{not json")
    warnings: list[str] = []
    assert read_cached("bad", tmp_path, warnings) is None
    write_cached("short", {"error": 0.25}, tmp_path)  # not a job's result: fitted again
    assert read_cached("short", tmp_path, warnings) is None
    assert len(warnings) == 2
    assert "not JSON" in warnings[0] and "no model name" in warnings[1]
    monkeypatch.setenv("VISLIGHT_CACHE", str(tmp_path / "c"))
    assert study_cache_dir() == tmp_path / "c" / "study"
    write_cached("k2", entry)
    assert read_cached("k2") == entry
