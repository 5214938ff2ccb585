"""vislight.scene.legacy: the first session format (version 1, ``[scene]`` and ``[views]``) read
into a scene, every problem with the key path of that format and its line."""

from __future__ import annotations

import textwrap
import tomllib

import pytest

from vislight.models import default_registry
from vislight.scene import SessionError, scene_from_toml, scene_to_toml
from vislight.scene.legacy import SESSION_VERSION, read_legacy_session


def test_read_legacy_session_directly():
    text = textwrap.dedent("""\
        [vislight]
        format = "session"
        version = 1

        [scene]
        mesh = "sphere"
        ambient = [0.3, 0.3, 0.3]

        [scene.material]
        kd = [0.5, 0.25, 1.0]

        [views.left]
        model = "lambert"
        [views.right]
        model = "oren-nayar"
        [views.right.params]
        sigma = 0.3
        """)
    s = read_legacy_session(text, tomllib.loads(text), default_registry(), None, "old.toml")
    assert SESSION_VERSION == 1
    assert s.subject.mesh == "sphere" and s.subject.model == "lambert"
    assert tuple(s.subject.material["kd"]) == (0.5, 0.25, 1.0) and s.ambient == (0.3, 0.3, 0.3)
    assert s.view("right").model == "oren-nayar" and s.view("right").params == {"sigma": 0.3}


def test_first_session_format_still_reads():
    legacy = textwrap.dedent("""\
        # vislight session
        [vislight]
        format = "session"
        version = 1

        [scene]
        mesh = "cube"
        ambient = [0.2, 0.2, 0.2]

        [[scene.lights]]
        kind = "directional"
        direction = [0.0, 1.0, 0.0]

        [views.left]
        model = "phong"
        [views.left.params]
        shininess = 12.0
        [views.right]
        model = "ward"
        """)
    s = scene_from_toml(legacy, sessions=True)
    assert (s.subject.mesh, s.subject.model, s.subject.params, s.view("right").model) == (
        "cube",
        "phong",
        {"shininess": 12.0},
        "ward",
    )
    assert s.lights[0].kind == "directional" and len(s.objects) == 1
    again = scene_from_toml(scene_to_toml(s), sessions=True)  # saved again: as a scene file
    assert again == s
    assert 'format = "scene"' in scene_to_toml(s)


def test_every_error_with_key_path_and_line():
    text = textwrap.dedent("""\
        [vislight]
        version = 1

        [scene]
        mesh = "torus"
        ambient = [0.1, "x", 0.1]
        colour = 3

        [[scene.lights]]
        kind = "laser"

        [[scene.lights]]
        kind = "spot"
        cutoff = 120

        [views.left]
        model = "nope"

        [views.right]
        model = "oren-nayar"

        [views.right.params]
        sigma = 4.0
        gloss = 1
        """)
    with pytest.raises(SessionError) as info:
        scene_from_toml(text, source="bad.toml", sessions=True)
    errors = info.value.errors
    expected = [
        "scene.colour (line 7): unknown key",
        "scene.ambient (line 6): expected 3 finite numbers",
        "scene.lights.0.kind (line 10): expected one of point, directional, spot, got 'laser'",
        "scene.lights.1 (line 12): spot cut-off must be between 0 and 90 degrees",
        "views.left.model (line 17): unknown model 'nope'",
        "views.right.params.sigma (line 23): sigma=4 is above its maximum 1.5708",
        "views.right.params.gloss (line 24): model 'oren-nayar' has no parameter 'gloss'",
    ]
    for e in expected:
        assert any(err.startswith(e) for err in errors), (e, errors)
    assert len(errors) == len(expected)
    assert str(info.value).startswith("invalid session bad.toml: ")
