"""The app's cost study and fitted values without Qt (vislight.app.cost; the BRDF plots are
tests/app/test_brdf.py's)."""

from __future__ import annotations

import threading

import pytest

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


def test_fitted_values_go_into_a_view_and_the_material(make_app):
    app = make_app()
    events = _record(app)
    app.apply_fitted("right", "phong", {"shininess": 42.0}, {"kd": [0.3, 0.2, 0.1]})
    assert app.scene.view("right").model == "phong"
    assert app.scene.view("right").params["shininess"] == 42.0
    assert app.scene.subject.material["kd"] == (0.3, 0.2, 0.1)
    assert events[-1].kind is EventKind.STATUS and "fitted phong" in events[-1].message
