"""The app's cost study and BRDF plots without Qt (vislight.app.cost, vislight.app.brdf)."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest

from vislight.analysis.brdf_albedo import albedo
from vislight.analysis.brdf_plots import Brdf, polar
from vislight.app import cost
from vislight.app.events import EventKind
from vislight.models.registry import UnknownModelError


def _record(app):
    events = []
    app.subscribe(events.append)
    return events


def test_the_cost_config_is_the_document_seen_from_the_views_preset(make_app):
    app = make_app()
    app.set_view("side")
    config = app.cost_config(models=["lambert", "phong"], size=48, max_spp=4, frames=2)
    assert config.size == (48, 48) and config.models == ["lambert", "phong"]
    assert config.scene.camera == {"view": "side", "projection": app.projection}
    assert config.preset == cost.DEFAULT_PRESET and (config.max_spp, config.min_spp) == (4, 4)
    assert config.scene.subject.mesh == app.scene.subject.mesh
    with pytest.raises(UnknownModelError, match="nope"):
        app.cost_config(models=["lambert", "nope"])
    assert app.jobs == []


def test_the_cost_study_runs_as_a_job_with_the_apps_registry(make_app, monkeypatch):
    app = make_app()
    calls = []

    def fake_run_study(config, progress=None, cancel=None, registry=None):
        calls.append((config, registry, threading.current_thread() is threading.main_thread()))
        progress(0.5, "reference")
        assert not cancel.is_set()
        return "result"

    monkeypatch.setattr(cost, "run_study", fake_run_study)
    events = _record(app)
    config = app.cost_config(models=["lambert"])
    job = app.start_cost_study(config)
    assert job.wait(10)
    assert calls == [(config, app.registry, False)]  # off this thread, the app's models
    kinds = [e.kind for e in events]
    assert kinds == [EventKind.JOB_STARTED, EventKind.JOB_PROGRESS, EventKind.JOB_DONE]
    assert events[1].fraction == 0.5 and events[1].message == "reference"
    assert events[-1].result == "result" and job.result == "result"


def test_brdf_plots_are_both_views_models_with_their_values(make_app):
    app = make_app()
    app.set_model("left", "phong")
    app.set_params("left", shininess=20.0)
    left, right = app.brdfs()
    assert (left.label, right.label) == ("Phong", "Oren-Nayar")
    material = app.scene.subject.material
    want = polar(Brdf.of(app.models.get("phong"), {"shininess": 20.0}, material), 30.0)
    got = app.brdf_plot("polar", 30.0)
    np.testing.assert_allclose(got[0].values, want.values)
    assert len(got) == 2
    with pytest.raises(ValueError, match="no BRDF plot 'nope'"):
        app.brdf_plot("nope", 30.0)


def test_the_albedo_job_is_the_albedo_of_the_brdfs_taken_at_its_start(make_app):
    app = make_app()
    events = _record(app)
    job = app.start_brdf_albedo(samples=300, angles=(0.0, 45.0))
    brdfs = app.brdfs()  # the same document as at the start
    app.set_model("left", "phong")  # after the start: not what the job computes
    assert job.wait(20)
    events = [e for e in events if e.job is job]
    assert events[-1].kind is EventKind.JOB_DONE and events[-1].result is job.result
    assert [e.kind for e in events].count(EventKind.JOB_PROGRESS) == 2
    for got, b in zip(job.result, brdfs):
        np.testing.assert_allclose(got.albedo, albedo(b, (0.0, 45.0), samples=300).albedo)


def test_the_incident_direction_of_a_light_at_a_point(make_app):
    app = make_app()
    light = app.views["left"].resolved_lights()[0]
    p, n = np.zeros(3), np.array([0.0, 0.0, 1.0])
    theta, _ = app.incident_from_light(0, p, n)
    to = np.asarray(light.position) - p
    assert theta == pytest.approx(math.degrees(math.acos(to @ n / np.linalg.norm(to))))
    assert app.incident_from_light(len(app.scene.lights), p, n) is None


def test_fitted_values_go_into_a_view_and_the_material(make_app):
    app = make_app()
    events = _record(app)
    app.apply_fitted("right", "phong", {"shininess": 42.0}, {"kd": [0.3, 0.2, 0.1]})
    assert app.scene.view("right").model == "phong"
    assert app.scene.view("right").params["shininess"] == 42.0
    assert app.scene.subject.material["kd"] == (0.3, 0.2, 0.1)
    assert events[-1].kind is EventKind.STATUS and "fitted phong" in events[-1].message
