"""vislight check (vislight.cli.check): a failing row's table line and --json entry name the
term, the side that went wrong and the worst input, beside the fields scripts already read."""

from __future__ import annotations

import argparse
import json
import math

import pytest

from vislight.cli.check import add_parser, run

#: The GLSL is wrong in the diffuse term (half of NumPy); NumPy's specular is NaN at n.l = 0.
BROKEN_GLSL = """\
float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 0.5 * max(dot(n, l), 0.0); }
float vl_specular(vec3 n, vec3 l, vec3 v) { return 0.25 * max(dot(n, l), 0.0); }
"""


@pytest.mark.gpu
def test_cli_json_names_term_side_and_worst_input(tmp_path, capsys):
    """A broken plugin-folder model through the command: rows, table and JSON."""
    folder = tmp_path / "plugins"
    folder.mkdir()
    (folder / "broken.py").write_text(
        "import numpy as np\n"
        "from vislight.models import LightingModel\n"
        "from vislight.models.glsl import dot\n\n\n"
        "class Broken(LightingModel):\n"
        "    name = 'broken-cli-test'\n"
        "    terms = ('diffuse', 'specular')\n"
        "    needs = ()\n"
        f"    glsl = '''{BROKEN_GLSL}'''\n\n"
        "    def diffuse(self, n, l, v, p):\n"
        "        return np.maximum(dot(n, l), 0.0)\n\n"
        "    def specular(self, n, l, v, p):\n"
        "        c = dot(n, l)\n"
        "        with np.errstate(invalid='ignore', divide='ignore'):\n"
        "            return 0.25 * np.maximum(c, 0.0) * (c / c)\n\n"
        "    def exact_diffuse(self, n, l, v, p):\n"
        "        return np.maximum(dot(n, l), 0.0)\n"
    )
    out = tmp_path / "rows.json"
    argv = ["check", "--plugins", str(folder), "--model", "broken-cli-test", "--kind", "direction"]
    parser = argparse.ArgumentParser()
    add_parser(parser.add_subparsers())
    assert run(parser.parse_args([*argv, "--json", str(out)])) == 1
    printed = capsys.readouterr().out
    assert "specular: NumPy non-finite or negative" in printed
    doc = json.loads(out.read_text())
    rows = {r["case"]: r for r in doc["rows"]}
    old = {"model", "kind", "case", "worst_value", "worst_diff", "diff_ratio", "jump"}
    old |= {"bad_values", "samples", "ok", "note"}
    assert old <= set(rows["normal-incidence"])  # the fields scripts read are still there
    assert rows["light-behind-surface"]["ok"] and rows["light-behind-surface"]["side"] == ""
    for r in (r for r in rows.values() if not r["ok"]):
        assert (r["term"], r["side"]) == ("specular", "numpy"), r["case"]
        assert {"n", "l", "v", "params", "gpu", "numpy", "exact"} <= set(r["worst"])
        # NaN is null in JSON (JSON has no NaN): the NumPy side gave NaN, the GPU a number
        assert r["worst"]["numpy"] is None and math.isfinite(r["worst"]["gpu"])
        failures = {f["term"]: f for f in r["failures"]}
        assert failures["specular"]["side"] == "numpy"
        d = failures["diffuse"]
        # the GPU is off where the exact formula applies; outside its region nothing says which
        assert d["side"] == ("gpu" if d["exact"] is not None else "disagree"), r["case"]
    d = {f["term"]: f for f in rows["normal-incidence"]["failures"]}["diffuse"]
    assert d["gpu"] == pytest.approx(0.5 * d["numpy"], rel=1e-5) and d["exact"] == d["numpy"]
    assert d["n"] == d["l"] == d["v"] == [0.0, 0.0, 1.0] or d["numpy"] == pytest.approx(1.0)
