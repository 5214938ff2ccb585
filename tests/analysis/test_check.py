"""vislight.analysis.check: a failing row names the term, the side that went wrong and the worst
input, in the rows, the table and ``vislight check --json``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.analysis.check import (
    SIDES,
    Row,
    check_directions,
    check_physics,
    describe_failure,
    format_table,
)
from vislight.models import LightingModel, default_registry
from vislight.models.glsl import dot

#: Lambert in both terms on the GPU, but its diffuse GLSL is half the NumPy twin, and the NumPy
#: specular is NaN where n.l = 0 (0/0) while its GLSL is fine.
BROKEN_GLSL = """\
float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 0.5 * max(dot(n, l), 0.0); }
float vl_specular(vec3 n, vec3 l, vec3 v) { return 0.25 * max(dot(n, l), 0.0); }
"""


class BrokenTwice(LightingModel):
    """GLSL wrong in the diffuse term, NumPy NaN at grazing light in the specular one; the
    exact formula of the diffuse term (Lambert) says which side is off."""

    name = "broken-twice-test"
    terms = ("diffuse", "specular")
    needs = ()
    glsl = BROKEN_GLSL

    def diffuse(self, n, l, v, p):
        return np.maximum(dot(n, l), 0.0)

    def specular(self, n, l, v, p):
        c = dot(n, l)
        with np.errstate(invalid="ignore", divide="ignore"):
            return 0.25 * np.maximum(c, 0.0) * (c / c)

    def exact_diffuse(self, n, l, v, p):
        return np.maximum(dot(n, l), 0.0)


class BrokenNoExact(BrokenTwice):
    """The same, without an exact formula: nothing says which side of the diffuse term is off."""

    name = "broken-no-exact-test"
    exact_diffuse = LightingModel.exact_diffuse


CASES = ["grazing-light", "normal-incidence"]


@pytest.fixture(scope="module")
def gpu():
    from vislight.render.gpu_eval import GPUEvaluator

    with GPUEvaluator((64, 64)) as g:
        yield g


def _failures(row: Row) -> dict[str, dict]:
    return {f["term"]: f for f in row.failures}


def test_a_failing_row_names_term_side_and_worst_input(gpu):
    by_case, by_param = check_directions(BrokenTwice, gpu, [("defaults", {})], CASES)
    rows = {r.case: r for r in by_case}
    # normal incidence: the diffuse GLSL is half of NumPy, and NumPy agrees with the exact
    # formula: the GPU is off, worst where D = 1
    r = rows["normal-incidence"]
    assert not r.ok and set(_failures(r)) == {"diffuse", "specular"}
    f = _failures(r)["diffuse"]
    assert f["problem"] == "difference" and f["side"] == "gpu"
    assert f["numpy"] == pytest.approx(1.0, abs=1e-6) and f["exact"] == pytest.approx(f["numpy"])
    assert f["gpu"] == pytest.approx(0.5 * f["numpy"], rel=1e-5)
    n, l = np.array(f["n"]), np.array(f["l"])
    assert dot(n, l) == pytest.approx(f["numpy"])  # the worst input gives the values there
    assert f["params"] == {} and f["setting"] == "defaults"
    assert f["ratio"] == pytest.approx(r.diff_ratio)
    # NumPy's specular is NaN at n.l = 0 exactly, its GLSL finite: the row's worst (a bad value
    # before a difference) is the specular term, on the NumPy side, at an input with n.l = 0
    for r in rows.values():
        assert (r.term, r.side) == ("specular", "numpy")
        f = _failures(r)["specular"]
        assert f["problem"] == "non-finite or negative" and np.isnan(f["numpy"])
        assert np.isfinite(f["gpu"]) and dot(np.array(f["n"]), np.array(f["l"])) == 0.0
        assert r.worst["n"] == f["n"] and r.worst["numpy"] is f["numpy"]
        assert _failures(r)["diffuse"]["side"] == "gpu"
    # the parameter row (every case) keeps the worst failure of each term
    (p,) = by_param
    assert {(t, x["side"]) for t, x in _failures(p).items()} == {
        ("diffuse", "gpu"),
        ("specular", "numpy"),
    }
    assert (p.term, p.side) == ("specular", "numpy")
    assert p.worst["direction_case"] in CASES


def test_without_an_exact_formula_the_sides_disagree(gpu):
    (r,), _ = check_directions(BrokenNoExact, gpu, [("defaults", {})], ["normal-incidence"])
    f = _failures(r)["diffuse"]
    assert f["side"] == "disagree" and f["exact"] is None
    assert r.side in SIDES


def test_a_passing_row_names_the_input_closest_to_failing(gpu):
    lam = default_registry().get("lambert")
    (r,), _ = check_directions(lam, gpu, [("defaults", {})], ["normal-incidence"])
    assert r.ok and r.side == "" and not r.failures
    assert r.term == "diffuse" and r.worst["ratio"] == pytest.approx(r.diff_ratio)
    assert r.worst["ratio"] <= 1.0


def test_the_table_says_what_went_wrong(gpu):
    by_case, _ = check_directions(BrokenTwice, gpu, [("defaults", {})], CASES)
    table = format_table(by_case)
    (line,) = [x for x in table.splitlines() if " normal-incidence " in x]
    assert (
        "FAIL" in line and "diffuse: GPU off the exact formula (defaults, normal-incidence)" in line
    )
    assert "GPU 0.5, NumPy 1, exact 1" in line and "n=(" in line and " v=(" in line
    assert "specular: NumPy non-finite or negative" in line and "NumPy nan" in line
    assert line.split()[1:3] == [
        "direction",
        "normal-incidence",
    ]  # the columns stay where they were


def test_describe_failure_of_a_jump():
    f = {
        "term": "diffuse",
        "side": "numpy",
        "problem": "jump",
        "setting": "k=0 (min)",
        "direction_case": "grazing-view",
        "n": [0.0, 0.0, 1.0],
        "l": [0.0, 0.0, 1.0],
        "v": [1.0, 0.0, 0.0],
        "params": {"k": 0.0},
        "gpu": 1.0,
        "numpy": 0.0,
        "exact": None,
    }
    assert describe_failure(f) == (
        "diffuse: NumPy jumps on a sweep (k=0 (min), grazing-view) at n=(0, 0, 1) l=(0, 0, 1) "
        "v=(1, 0, 0) [k=0]: GPU 1, NumPy 0"
    )


def test_physics_rows_blame_the_numpy_twin():
    class Doubled(LightingModel):
        name = "doubled-lambert-test"
        terms = ("diffuse",)
        needs = ()
        claims = {"energy-conserving": {}}
        glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 2.0 * max(dot(n, l), 0.0); }"

        def diffuse(self, n, l, v, p):
            return 2.0 * np.maximum(dot(n, l), 0.0)

    (row,) = check_physics(Doubled)
    assert row.kind == "energy" and not row.ok and row.side == "numpy"
    assert row.worst_value == pytest.approx(2.0, rel=1e-2)


def test_rows_merge_keep_the_worst_failure_of_each_term():
    from vislight.analysis.check_rows import PROBLEMS, as_json

    def failure(term, problem, ratio, side="gpu"):
        return {"term": term, "side": side, "problem": problem, "ratio": ratio, "n": [0, 0, 1]}

    a = Row("m", "parameter", "defaults", ok=False)
    a.set_failures([failure("diffuse", "difference", 3.0)])
    b = Row("m", "parameter", "defaults", ok=False)
    b.set_failures(
        [failure("diffuse", "difference", 7.0), failure("specular", PROBLEMS[0], 1.0, "numpy")]
    )
    a.merge(b)
    by = {(f["term"], f["problem"]): f["ratio"] for f in a.failures}
    assert by == {("diffuse", "difference"): 7.0, ("specular", "non-finite or negative"): 1.0}
    # a bad value counts before a larger difference
    assert (a.term, a.side) == ("specular", "numpy") and a.worst == {"ratio": 1.0, "n": [0, 0, 1]}
    assert as_json({"v": np.float32(0.5), "t": (1, np.int64(2)), "ok": np.bool_(True)}) == {
        "v": 0.5,
        "t": [1, 2],
        "ok": True,
    }


class NaNOnGPU(LightingModel):
    """Lambert in NumPy; its GLSL is 0/0 (NaN) everywhere."""

    name = "nan-on-gpu-test"
    terms = ("diffuse",)
    needs = ()
    glsl = (
        "float vl_diffuse(vec3 n, vec3 l, vec3 v) {\n"
        "  float z = dot(n, l) - dot(n, l);\n"
        "  return z / z;\n"
        "}\n"
    )

    def diffuse(self, n, l, v, p):
        return np.maximum(dot(n, l), 0.0)


def test_a_rendered_row_names_the_gpu_and_the_pixel(vislight_scene_renderer):
    from vislight.analysis.check import SHADING, check_scenes
    from vislight.testing.kit import registered

    with registered(vislight_scene_renderer.registry, NaNOnGPU):
        (row,) = check_scenes(NaNOnGPU, vislight_scene_renderer, cases=["directional-zero-length"])
    assert not row.ok and (row.term, row.side) == (SHADING, "gpu")
    (f,) = row.failures
    assert f["problem"] == "non-finite or negative" and len(f["pixel"]) == 2
    assert any(math.isnan(c) for c in f["gpu"]) and all(math.isfinite(c) for c in f["numpy"])
    assert np.linalg.norm(f["n"]) == pytest.approx(1.0) and f["v"] == [0.0, 0.0, 1.0]
    assert "shading: GPU non-finite or negative at pixel=(" in format_table([row])
