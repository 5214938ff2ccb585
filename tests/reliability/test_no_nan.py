"""No NaN into a report: a compared object that covers no pixel (collinear, zero-area, tiny),
a scene without light, a NumPy twin that returns NaN are refused before the work or reported
in one line; a report's JSON never holds NaN (``null`` with the reason where a value is truly
undefined; the writer refuses NaN); study cache entries of the wrong shape are fitted again
with one warning."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from reliability.catalogue import Case, assert_refused, check_case, params, scene, snapshot
from reliability.in_process import run_main, without_progress
from vislight.analysis.fit import ImageTable, fit_model
from vislight.cli.errors import CliError
from vislight.cli.outputs import json_text
from vislight.models import LightingModel, default_registry
from vislight.models.lambert import Lambert

pytestmark = pytest.mark.gpu  # these render

COST = [
    "cost",
    "--models",
    "lambert",
    "--size",
    "16",
    "--frames",
    "1",
    "--no-compile-times",
    "--reference-budget",
    "0",
]
COST_OUT = ["--json", "old.json", "--plot", "old.png"]
STUDY = ["study", "--materials", "notebook", "--models", "lambert", "--size", "16"]
STUDY += ["--workers", "0", "--frames", "0"]
NO_PIXEL = "covers no pixel of the 16x16 image"
NO_LIGHT = "has no light on the compared object"

MESHES = {
    "collinear.obj": "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n",
    "zero-area.obj": "v 0 0 0\nv 1 1 1\nv 2 2 2\nf 1 2 3\nf 1 3 2\n",
    # two tiny triangles far apart: framed together, each smaller than a pixel
    "tiny.obj": "v 0 0 0\nv 1e-4 0 0\nv 0 1e-4 0\nv 9 9 0\nv 9.0001 9 0\nv 9 9.0001 0\n"
    "f 1 2 3\nf 4 5 6\n",
}
UNLIT = scene("[scene]\nambient = 0.0\n")  # no [[lights]]

CASES = [
    *(Case(f"cost-{name}", [*COST, "--mesh", name, *COST_OUT], [NO_PIXEL], {name: text})
      for name, text in MESHES.items()),
    *(Case(f"cost-image-fit-{name}", [*COST, "--mesh", name, "--reference", "merl:gold-paint",
      "--fit", "image", *COST_OUT], [NO_PIXEL], {name: text}) for name, text in MESHES.items()),
    Case("cost-unlit-scene", [*COST, "--scene", "unlit.toml", *COST_OUT], [NO_LIGHT],
         {"unlit.toml": UNLIT}),
]  # fmt: skip

STUDY_CASES = [
    *(Case(f"study-{name}", [*STUDY, "--mesh", name, "--json", "old.json"], [NO_PIXEL],
      {name: text}) for name, text in MESHES.items()),
    Case("study-image-fit-collinear", [*STUDY, "--fit", "image", "--mesh", "collinear.obj",
         "--json", "old.json"], [NO_PIXEL], {"collinear.obj": MESHES["collinear.obj"]}),
    Case("study-unlit-scene", [*STUDY, "--scene", "unlit.toml", "--json", "old.json"],
         [NO_LIGHT], {"unlit.toml": UNLIT}),
]  # fmt: skip


@pytest.fixture
def old_json(ws):
    (ws / "old.json").write_text('{"from": "before"}\n')


@pytest.mark.bad_input
@pytest.mark.parametrize("case", params(CASES))
def test_cost_refuses_what_has_no_error_to_measure(case, ws, old_json, cli):
    """``cost --mesh zeroarea.obj --json old.json --plot old.png`` wrote ``"rel_rmse": NaN``
    into old.json and then failed on matplotlib's NaN axis limits (the image fit: a
    ZeroDivisionError); now one line before the reference is rendered, old.* as they were."""
    check_case(case, ws, lambda argv: without_progress(cli(argv)))


@pytest.mark.bad_input
@pytest.mark.parametrize("case", params(STUDY_CASES))
def test_study_refuses_what_has_no_error_to_measure(case, ws, old_json, tmp_path, monkeypatch,
                                                    capfd):  # fmt: skip
    check_case(case, ws, lambda argv: without_progress(
        run_main(argv, ws, tmp_path, monkeypatch, capfd)))  # fmt: skip


def test_an_image_fit_to_no_pixel_is_a_value_error_not_a_zero_division():
    empty = np.zeros((0, 3))
    table = ImageTable(empty, empty, empty, [], empty)
    with pytest.raises(ValueError, match="no samples"):
        fit_model(Lambert, table)


def test_the_json_writer_refuses_nan():
    assert json_text({"a": 1.0, "b": None}, "--json") == '{"a": 1.0, "b": null}'
    for bad in (math.nan, math.inf, [1.0, -math.inf]):
        with pytest.raises(CliError, match="--json: the report holds a NaN or infinite number"):
            json_text({"x": bad}, "--json")


# ----------------------------------------------------------------------
# A NumPy twin that returns NaN
class NanTwin(LightingModel):
    """Lambert's GLSL, a NumPy twin that returns NaN."""

    name = "nan-twin"
    terms = ("diffuse",)
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return max(dot(n, l), 0.0); }"

    def diffuse(self, n, l, v, p):
        return np.full(np.shape(n)[:-1], np.nan)


@pytest.fixture
def nan_twin():
    reg = default_registry()
    reg.register(NanTwin)
    try:
        yield NanTwin
    finally:
        reg.unregister(NanTwin.name)


def strict_json(text: str):
    """JSON as any other reader takes it: NaN and Infinity are errors."""

    def refuse(token):
        raise AssertionError(f"{token} in the JSON")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.bad_input
def test_cost_states_an_undefined_error_as_null_with_its_reason(nan_twin, ws, tmp_path,
                                                                monkeypatch, capfd):  # fmt: skip
    """``cost`` with a twin returning NaN wrote ``"brdf_l2": NaN`` (not JSON), exit 0, no word."""
    argv = [*COST[:2], "lambert,nan-twin", *COST[3:], "--json", "r.json"]
    proc = without_progress(run_main(argv, ws, tmp_path, monkeypatch, capfd))
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.strip().splitlines() == [
        "vislight: warning: nan-twin (brdf fit): brdf_l2 is undefined: the model's NumPy twin "
        "returns NaN or infinity (null in --json)"
    ]
    rows = {m["name"]: m for m in strict_json((ws / "r.json").read_text())["models"]}
    assert rows["nan-twin"]["brdf_l2"] is None
    assert rows["nan-twin"]["undefined"] == {
        "brdf_l2": "the model's NumPy twin returns NaN or infinity"
    }
    assert rows["lambert"]["brdf_l2"] > 0 and "undefined" not in rows["lambert"]


@pytest.mark.bad_input
def test_study_refuses_a_twin_that_returns_nan(nan_twin, ws, old_json, tmp_path, monkeypatch,
                                               capfd):  # fmt: skip
    """A NaN reaches neither the report nor the cache (a cached NaN shortened a median)."""
    before = snapshot(ws)
    argv = [*STUDY[:4], "nan-twin", *STUDY[5:], "--json", "old.json"]
    proc = without_progress(run_main(argv, ws, tmp_path, monkeypatch, capfd))
    assert_refused(proc, ["model 'nan-twin' fitted to notebook", "brdf_l2 is nan"], ws, before)
    assert not list((tmp_path / "cache").rglob("*.json")), "a NaN result was cached"


# ----------------------------------------------------------------------
# Study cache entries of the wrong shape
BAD_ENTRIES = {
    "a-list": ("[]", "a JSON list, not an object"),
    "an-empty-object": ("{}", "no model name"),
    "a-string": ('"x"', "a JSON str, not an object"),
    "nan": (None, "brdf_l2 is nan"),
    "a-string-error": (None, "rel_rmse is str, not a number"),
    "truncated": (None, "not JSON"),
}


@pytest.mark.bad_input
@pytest.mark.parametrize("bad", list(BAD_ENTRIES))
def test_a_study_cache_entry_of_the_wrong_shape_is_fitted_again(bad, ws, tmp_path, monkeypatch,
                                                                capfd):  # fmt: skip
    """``[]``, ``{}``, a string: tracebacks; a NaN: a shorter median without a word."""
    argv = [*STUDY, "--json", "s.json"]
    first = without_progress(run_main(argv, ws, tmp_path, monkeypatch, capfd))
    assert first.returncode == 0, first.stderr
    report = strict_json((ws / "s.json").read_text())
    (entry,) = (tmp_path / "cache").rglob("*.json")
    good = entry.read_text()
    text, says = BAD_ENTRIES[bad]
    if bad == "nan":
        text = good.replace(str(json.loads(good)["brdf_l2"]), "NaN")
    elif bad == "a-string-error":
        text = json.dumps({**json.loads(good), "rel_rmse": "0.1"})
    elif bad == "truncated":
        text = good[: len(good) // 2]
    entry.write_text(text)
    proc = without_progress(run_main(argv, ws, tmp_path, monkeypatch, capfd))
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stdout + proc.stderr
    (line,) = proc.stderr.strip().splitlines()
    assert line.startswith(f"vislight: warning: study cache entry {entry}: {says}"), line
    assert line.endswith("; fitted again"), line
    assert "1 fits (0 from the cache)" in proc.stdout
    assert json.loads(entry.read_text()) == json.loads(good), "the entry is rewritten"
    assert strict_json((ws / "s.json").read_text())["summary"] == report["summary"]
