"""The app's BRDF plots without Qt (vislight.app.brdf): both views' models with their values,
every tab's data, the albedo as a job, a light's incident direction at a surface point."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from vislight.analysis import brdf_plots
from vislight.analysis.brdf_albedo import albedo
from vislight.analysis.brdf_plots import Brdf, polar
from vislight.app import brdf as app_brdf
from vislight.app.brdf import BRDF_TABS, BrdfActions
from vislight.app.events import EventKind
from vislight.models import default_registry
from vislight.scene import Light, Scene
from vislight.scene.document import Views


def _record(app):
    events = []
    app.subscribe(events.append)
    return events


class _Plots(BrdfActions):
    """BrdfActions on a document and lights of its own (no views, no jobs)."""

    def __init__(self, lights=()):
        self.scene = Scene()
        self.scene.views = Views(self.scene.objects[0].name)
        self.models = default_registry()
        self.views = {"left": SimpleNamespace(resolved_lights=lambda: list(lights))}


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


def test_every_tab_is_its_plot_of_each_brdf_given():
    plots = _Plots()
    material = plots.scene.subject.material
    brdfs = [Brdf.of(plots.models.get(name), {}, material) for name in ("lambert", "phong")]
    for tab in BRDF_TABS:
        got = plots.brdf_plot(tab, 40.0, 10.0, samples=200, angles=(0.0, 60.0), brdfs=brdfs)
        assert len(got) == 2, tab
    b = brdfs[1]
    lobe = plots.brdf_plot("lobe", 40.0, 10.0, brdfs=[b])[0]
    np.testing.assert_allclose(lobe.values, brdf_plots.lobe(b, 40.0, 10.0, 24).values)
    grid = plots.brdf_plot("slice", 40.0, 10.0, brdfs=[b])[0]
    want = brdf_plots.slice_grid(b, app_brdf.SLICE_RESOLUTION, 90.0, 10.0)
    np.testing.assert_allclose(grid.values, want.values)
    curve = plots.brdf_plot("theta-h", 40.0, 10.0, brdfs=[b])[0]
    np.testing.assert_allclose(curve.values, brdf_plots.theta_h_curve(b, 40.0, 90.0, 10.0).values)
    a = plots.brdf_plot("albedo", 0.0, 10.0, samples=200, angles=(0.0, 60.0), brdfs=[b])[0]
    want_a = albedo(b, (0.0, 60.0), samples=200, phi_in_deg=10.0)
    np.testing.assert_allclose(a.albedo, want_a.albedo)
    # Without brdfs: the document's two views.
    default = plots.brdf_plot("polar", 30.0)
    assert [c.label for c in default] == [b.label for b in plots.brdfs()]
    with pytest.raises(brdf_plots.BrdfError):
        plots.brdf_plot("polar", 95.0, brdfs=[b])  # the light below the horizon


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


@pytest.mark.parametrize(
    "direction, theta, phi",
    [
        ((-1.0, 0.0, 1.0), 45.0, 0.0),  # from -x: the plots' phi 0
        ((1.0, 0.0, 1.0), 45.0, -180.0),
        ((0.0, 1.0, 1.0), 45.0, -90.0),  # along the tangent (the object's axis, +y)
        ((0.0, 0.0, 1.0), 0.0, None),  # along the normal: any phi
        ((1.0, 0.0, -1.0), 135.0, -180.0),  # below the horizon: theta over 90
    ],
)
def test_the_incident_direction_is_in_the_normals_and_tangents_frame(direction, theta, phi):
    plots = _Plots([Light("directional", direction=direction)])
    got = plots.incident_from_light(0, (0.3, -2.0, 5.0), (0.0, 0.0, 1.0))
    assert got[0] == pytest.approx(theta)
    if phi is not None:
        assert got[1] == pytest.approx(phi)
    assert plots.incident_from_light(1, (0, 0, 0), (0, 0, 1)) is None
    assert plots.incident_from_light(-1, (0, 0, 0), (0, 0, 1)) is None


def test_the_ui_finds_the_plots_names_in_the_app():
    for name in ("CHANNELS", "VIEW_COLOURS", "Brdf", "BrdfError", "channel", "lobe_points",
                 "shown", "slice_levels"):  # fmt: skip
        assert getattr(app_brdf, name) is getattr(brdf_plots, name), name
    assert set(app_brdf.__all__) <= set(dir(app_brdf))
    assert BRDF_TABS == ("polar", "lobe", "slice", "albedo", "theta-h")
