"""What the right view shows, as the app's state (vislight.app.difference.Comparison)."""

from __future__ import annotations

import pytest

from vislight.app.difference import Comparison
from vislight.app.events import EventKind


def test_the_comparison_is_the_apps_and_a_wipe_links_the_cameras(make_app):
    app = make_app()
    events = []
    app.subscribe(lambda e: events.append(e.kind))
    assert app.comparison == Comparison()  # the two views, overlays on
    app.set_linked(False)
    events.clear()
    app.set_comparison(mode="wipe", wipe=0.25)
    assert app.comparison.mode == "wipe" and app.comparison.wipe == 0.25
    assert app.scene.views.linked  # one camera for the two halves
    assert events[-1] == EventKind.COMPARE
    events.clear()
    app.set_comparison(mode="wipe")  # no change: no event
    assert events == []
    views = app.scene.views.copy()
    app.set_comparison(mode="difference", channel="luminance", overlay=False)
    assert app.comparison == Comparison("difference", False, "luminance", "linear", 0.25, 2.0)
    assert app.scene.views == views  # the running app's: not in the document, never saved


@pytest.mark.parametrize(
    "changes",
    [{"mode": "split"}, {"channel": "alpha"}, {"scale": "sqrt"}, {"wipe": 1.5}, {"wipe": "0.5"},
     {"flicker_hz": 0.0}, {"flicker_hz": 100.0}],
)  # fmt: skip
def test_a_bad_comparison_is_refused_and_nothing_changes(make_app, changes):
    app = make_app()
    with pytest.raises(ValueError):
        app.set_comparison(**changes)
    assert app.comparison == Comparison()
