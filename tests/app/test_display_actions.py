"""How the views display their pictures (vislight.app.display): exposure and clipped-pixel
marks, a change of the document that changes only what is shown."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from vislight.app import display
from vislight.app.display import DisplayActions
from vislight.app.events import EventKind
from vislight.scene import load_scene
from vislight.scene.document import Scene, Views
from vislight.scene.limits import FLOAT32_SAFE
from vislight.shaders import compose


class _Display(DisplayActions):
    """DisplayActions on a document of its own: ``edit`` applies the change and records it."""

    def __init__(self, scene):
        self.scene = scene
        self.edits: list = []
        self.emitted: list = []

    def edit(self, text, fn, merge=None):
        fn(self.scene)
        self.edits.append((text, merge))
        return ("change", text)

    def emit(self, kind):
        self.emitted.append(kind)


def _scene():
    s = Scene()
    s.views = Views(s.objects[0].name)
    return s


def test_the_display_is_the_documents_saved_and_undone(make_app, tmp_path):
    app = make_app()
    events = []
    app.subscribe(events.append)
    app.set_display(exposure=0.25)
    app.set_display(exposure=0.125)  # a slider: one undo step
    app.set_display(mark_clipped=True)
    assert (app.scene.views.exposure, app.scene.views.mark_clipped) == (0.125, True)
    assert (app.exposure, app.mark_clipped) == (0.125, True)
    for sv in app.views.values():
        assert (sv.exposure, sv.mark_clipped) == (0.125, True)
    kinds = [e.kind for e in events]
    assert kinds == [EventKind.CHANGED, EventKind.DISPLAY] * 3
    assert all(e.change.aspects == {"display"} for e in events if e.kind is EventKind.CHANGED)
    assert app.modified
    path = app.save(tmp_path / "shown.toml")
    other = make_app(load_scene(path, sessions=True))
    assert (other.exposure, other.mark_clipped) == (0.125, True)
    assert (other.views["right"].exposure, other.views["right"].mark_clipped) == (0.125, True)
    app.undo()
    assert (app.exposure, app.mark_clipped) == (0.125, False)
    app.undo()
    assert app.exposure == 1.0 and app.views["left"].exposure == 1.0
    with pytest.raises(ValueError, match="exposure"):
        app.set_display(exposure=0.0)
    with pytest.raises(ValueError, match="exposure"):
        app.set_display(exposure=float("nan"))


def test_without_views_the_display_is_its_default():
    d = _Display(None)
    assert (d.exposure, d.mark_clipped) == (1.0, False)
    d.scene = Scene()  # a scene without views
    assert (d.exposure, d.mark_clipped) == (1.0, False)


def test_an_exposure_is_one_mergeable_change_and_marks_another():
    d = _Display(_scene())
    assert d.set_display(exposure=2) == ("change", "exposure")
    assert d.scene.views.exposure == 2.0 and isinstance(d.scene.views.exposure, float)
    d.set_display(mark_clipped=1)
    assert d.scene.views.mark_clipped is True and d.scene.views.exposure == 2.0
    d.set_display(exposure=0.5, mark_clipped=False)
    assert (d.exposure, d.mark_clipped) == (0.5, False)
    assert d.edits == [
        ("exposure", "display:exposure"),  # consecutive exposures merge into one undo step
        ("clipped-pixel marks", None),
        ("clipped-pixel marks", None),
    ]
    assert d.emitted == [EventKind.DISPLAY] * 3


@pytest.mark.parametrize(
    "bad", [0.0, -1.0, float("inf"), float("nan"), "2", FLOAT32_SAFE * 10, 0.1 / FLOAT32_SAFE]
)
def test_an_exposure_the_gpu_cannot_show_changes_nothing(bad):
    d = _Display(_scene())
    with pytest.raises(ValueError, match="exposure must be a positive number"):
        d.set_display(exposure=bad)
    assert d.edits == [] and d.emitted == [] and d.scene.views.exposure == 1.0


def test_the_extreme_float32_safe_exposures_are_accepted():
    d = _Display(_scene())
    d.set_display(exposure=FLOAT32_SAFE)
    d.set_display(exposure=1 / FLOAT32_SAFE)
    assert d.exposure == 1 / FLOAT32_SAFE


def test_a_view_is_told_the_display_only_when_it_differs():
    calls = []
    view = SimpleNamespace(exposure=1.0, mark_clipped=False, transform="srgb")
    view.set_display = lambda e, m, t: calls.append((e, m, t))
    s = _scene()
    DisplayActions._show_display(view, s)  # the same: nothing
    s.views.exposure, s.views.mark_clipped = 4.0, True
    DisplayActions._show_display(view, s)
    view.exposure = 4.0
    DisplayActions._show_display(view, s)  # the marks differ
    view.mark_clipped = True
    DisplayActions._show_display(view, s)  # the same again: nothing
    s.views.display = "filmic"
    DisplayActions._show_display(view, s)  # the transform differs
    view.transform = "filmic"
    DisplayActions._show_display(view, s)
    DisplayActions._show_display(view, Scene())  # no views: the default display
    assert calls == [
        (4.0, True, "srgb"),
        (4.0, True, "srgb"),
        (4.0, True, "filmic"),
        (1.0, False, "srgb"),
    ]


def test_the_legends_colours_are_the_shaders():
    assert display.BAD_PIXEL_RGB is compose.BAD_PIXEL_RGB
    assert display.CLIPPED_PIXEL_RGB is compose.CLIPPED_PIXEL_RGB
    assert display.BAD_PIXEL_RGB != display.CLIPPED_PIXEL_RGB


def test_the_display_transform_is_a_document_change_shown_in_both_views(make_app, tmp_path):
    app = make_app()
    events = []
    app.subscribe(events.append)
    assert app.display_transform == "srgb"
    assert all(sv.transform == "srgb" for sv in app.views.values())
    app.set_display(exposure=0.5)
    app.set_display(transform="filmic")  # its own undo step, not merged with the exposure
    assert app.scene.views.display == "filmic" and app.exposure == 0.5
    for sv in app.views.values():
        assert sv.transform == "filmic"
        assert all(sh.transform == "filmic" for sh in sv.shaders)
    assert [e.kind for e in events][-2:] == [EventKind.CHANGED, EventKind.DISPLAY]
    assert events[-2].change.aspects == {"display"}
    other = make_app(load_scene(app.save(tmp_path / "filmic.toml"), sessions=True))
    assert other.display_transform == "filmic" and other.views["left"].transform == "filmic"
    app.undo()
    assert app.display_transform == "srgb" and app.views["right"].transform == "srgb"
    assert app.exposure == 0.5
    with pytest.raises(ValueError, match="srgb, linear, filmic"):
        app.set_display(transform="gamma")
    assert app.display_transform == "srgb"
