"""vislight.reference.child: the Mitsuba side's choices that need no render (the BSDF of a
preset, when Mitsuba's own integrator is used); the renders themselves are in
tests/analysis/test_cost.py."""

from __future__ import annotations

from vislight.reference.child import bsdf_dict, uses_builtin_integrator
from vislight.reference.presets import PRESETS


def test_bsdf_of_a_preset_is_its_load_dict():
    settings = {"preset": "roughplastic-ggx-0.05", "kd": [0.5, 0.4, 0.3]}
    assert bsdf_dict(None, settings) == PRESETS["roughplastic-ggx-0.05"].bsdf_dict((0.5, 0.4, 0.3))


def test_mitsubas_integrator_only_for_shadowed_directional_lights_without_environment():
    sun = {"kind": "directional"}
    point = {"kind": "point"}
    assert uses_builtin_integrator({"shadows": True, "lights": [sun, sun]})
    assert not uses_builtin_integrator({"shadows": False, "lights": [sun]})
    assert not uses_builtin_integrator({"shadows": True, "lights": [sun, point]})
    env = {"shadows": True, "lights": [sun], "environment": {"intensity": 1.0}}
    assert not uses_builtin_integrator(env)
    assert uses_builtin_integrator({**env, "environment": None})
