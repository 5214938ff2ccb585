"""The modules of vislight.analysis.hardcases, each by itself: direction samples, parameter
settings, scene cases, sweeps and the tolerance, bounded formulations. (The catalogue run on
every built-in model is tests/analysis/test_hardcases.py.)"""

from __future__ import annotations

import numpy as np
import pytest

from vislight.analysis.hardcases.bounded import bounded_error
from vislight.analysis.hardcases.directions import (
    DIRECTION_CASES,
    SWEEP_POINTS,
    Z,
    direction_samples,
    unit,
)
from vislight.analysis.hardcases.parameters import parameter_settings
from vislight.analysis.hardcases.scenes import GEOMETRY_CASES, LIGHT_CASES
from vislight.analysis.hardcases.sweeps import (
    RTOL,
    allowed_difference,
    perturbation_sensitivity,
    sweep_jumps,
)
from vislight.models import BoolParam, ChoiceParam, FloatParam, IntParam, LightingModel
from vislight.models.glsl import dot
from vislight.models.lambert import Lambert


class Step(LightingModel):
    """D jumps from 0 to 1 where n.l crosses 0.02 (a cel shader's threshold)."""

    name = "step-parts-test"
    terms = ("diffuse",)
    needs = ()
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return dot(n, l) > 0.02 ? 1.0 : 0.0; }"

    def diffuse(self, n, l, v, p):
        return np.where(dot(n, l) > 0.02, 1.0, 0.0)


def test_directions_unit_samples_and_sweeps():
    np.testing.assert_allclose(unit([[3.0, 0.0, 4.0]]), [[0.6, 0.0, 0.8]])
    samples = direction_samples(["grazing-light"])
    assert list(samples) == ["grazing-light"]
    s = samples["grazing-light"]
    assert len(s) == len(s.l) == len(s.v) > 0
    assert all(b - a == SWEEP_POINTS for a, b in s.sweeps)
    # each sweep passes through n.l = 0: its cosines change sign
    for a, b in s.sweeps:
        c = dot(s.n[a:b], s.l[a:b])
        assert c.min() <= 0.0 <= c.max()
    assert [c.name for c in DIRECTION_CASES] == list(direction_samples())
    assert np.array_equal(Z, [0.0, 0.0, 1.0])


def test_parameter_settings_from_any_schema():
    class Schema(Lambert):
        name = "schema-parts-test"
        params = (
            FloatParam("g", 0.5, 0.0, 1.0, 0.1),
            IntParam("k", 2, 1, 5),
            BoolParam("on", True),
            ChoiceParam("form", "a", ("a", "b")),
        )

    names = [n for n, _ in parameter_settings(Schema)]
    assert names[:2] == ["defaults", "g=0 (min)"]
    for want in ("g=0.1 (min+step)", "g=0.9 (max-step)", "g=1 (max)", "k=1 (min)", "k=5 (max)"):
        assert want in names
    assert "on=False" in names and "on=True" in names
    assert "form=b" in names  # every setting again with each other choice
    assert len(names) == 2 * len([n for n in names if "form=b" not in n])


def test_scene_cases_build_a_mesh_lights_and_the_pixels_to_compare():
    assert {c.kind for c in GEOMETRY_CASES} == {"geometry"}
    assert {c.kind for c in LIGHT_CASES} == {"light"}
    case = next(c for c in GEOMETRY_CASES if c.name == "inverted-normals")
    mesh, lights, expect = case.build()
    assert len(lights) >= 1
    x, y = np.meshgrid(np.linspace(-0.5, 0.5, 5), np.linspace(-0.5, 0.5, 5))
    mask, n, p = expect(x, y)
    assert mask.shape == x.shape and mask.any()
    np.testing.assert_allclose(np.linalg.norm(n[mask], axis=-1), 1.0)
    assert n[mask][:, 2].max() < 0  # the reference shades with the mesh's normals: inwards


def test_sweep_jumps_find_a_step_and_not_a_steep_slope():
    s = direction_samples(["grazing-light"])["grazing-light"]
    jd, js = sweep_jumps(Step, {}, s)
    assert jd == pytest.approx(1.0) and js == 0.0
    assert sweep_jumps(Lambert, {}, s) == (0.0, 0.0)


def test_the_allowed_difference_and_the_sensitivity():
    ref = np.array([0.0, 1.0, 100.0])
    np.testing.assert_allclose(allowed_difference(ref, np.zeros(3)), 1e-5 + RTOL * ref)
    np.testing.assert_allclose(allowed_difference(ref, np.ones(3)), 1e-5 + RTOL * ref + 4.0)
    n = np.broadcast_to(Z, (3, 3))
    l = unit([[0.0, 1.0, 0.0], [1.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
    sd, ss = perturbation_sensitivity(Lambert, n, l, n, {})
    assert sd[1] > 0 and (sd < 1e-5).all() and not ss.any()  # a few ulps of n.l (0 where n.l = 0)


def test_bounded_error_is_zero_in_the_exact_region_and_refuses_without_a_formula():
    from vislight.models.phong import Phong

    err = bounded_error(Phong, {"shininess": 10.0}, count=2000)
    assert err["max_abs_bulk"] == 0.0 and 0.0 < err["fraction"] < 0.1
    with pytest.raises(ValueError, match="defines no exact formula"):
        bounded_error(Lambert)
