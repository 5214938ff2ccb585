"""The views' display in a session: exposure, clipped-pixel marks and the display transform,
read, checked, written."""

from __future__ import annotations

import textwrap

import pytest

from vislight.scene import Scene, SessionError, scene_from_toml, scene_to_toml


def _session(**display) -> str:
    s = Scene().with_views()
    for name, value in display.items():
        setattr(s.views, name, value)
    return scene_to_toml(s)


def test_the_display_round_trips():
    text = _session(exposure=0.125, mark_clipped=True)
    assert "exposure = 0.125" in text and "mark_clipped = true" in text
    s = scene_from_toml(text, sessions=True)
    assert (s.views.exposure, s.views.mark_clipped) == (0.125, True)
    assert scene_to_toml(s) == text
    copy = s.copy()
    assert (copy.views.exposure, copy.views.mark_clipped) == (0.125, True)


def test_a_session_without_it_reads_with_the_default_and_writes_as_before():
    text = _session()
    assert "exposure" not in text and "mark_clipped" not in text  # as written before
    s = scene_from_toml(text, sessions=True)
    assert (s.views.exposure, s.views.mark_clipped) == (1.0, False)
    assert "display" not in text and s.views.display == "srgb"


@pytest.mark.parametrize("name", ["linear", "filmic"])
def test_the_display_transform_round_trips(name):
    text = _session(display=name)
    assert f'display = "{name}"' in text
    s = scene_from_toml(text, sessions=True)
    assert s.views.display == name and s.copy().views.display == name
    assert scene_to_toml(s) == text


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("exposure = 0.0", "views.exposure (line"),
        ("exposure = -2.0", "positive finite number"),
        ('exposure = "bright"', "views.exposure"),
        ("exposure = 1e300", "float32-safe"),
        ("mark_clipped = 1", "views.mark_clipped (line"),
        ('display = "gamma"', "views.display (line"),
        ("display = 2", "srgb, linear, filmic"),
    ],
)
def test_bad_display_values_are_errors_with_their_key_path(line, message):
    text = _session().replace("[views]\n", f"[views]\n{line}\n", 1)
    assert line in text
    with pytest.raises(SessionError) as e:
        scene_from_toml(text, sessions=True)
    assert any(message in m for m in e.value.errors), e.value.errors


def test_an_unknown_views_key_is_still_an_error():
    text = _session().replace("[views]\n", "[views]\nexposur = 2.0\n", 1)
    with pytest.raises(SessionError, match="exposur"):
        scene_from_toml(textwrap.dedent(text), sessions=True)
