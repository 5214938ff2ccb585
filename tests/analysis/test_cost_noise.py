"""Issue 25, item 2: errors against a Monte Carlo reference net of its noise, the reference
refined within a time budget, and the noise floor in the Pareto plot (vislight cost).

Lambert is exact against Mitsuba's ``diffuse`` under the sky (the alignment is exact), so at
low samples per pixel its whole error is the reference's noise: ``rel_rmse`` is about that
noise and ``rel_rmse_net`` about 0, its interval containing 0. 32x32 pixels keep it cheap.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

pytest.importorskip("mitsuba")

from vislight.cli import main  # noqa: E402

pytestmark = pytest.mark.gpu

ARGV = ["cost", "--mesh", "sphere", "--environment", "sky", "--reference", "diffuse"]
ARGV += ["--models", "lambert", "--size", "32", "--spp", "8", "--frames", "1"]
ARGV += ["--no-compile-times"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cost-noise")
    mp = pytest.MonkeyPatch()
    mp.setenv("VISLIGHT_CACHE", str(tmp / "cache"))
    try:
        argv = [*ARGV, "--reference-budget", "6", "--cost", "ops"]
        argv += ["--json", str(tmp / "c.json"), "--plot", str(tmp / "ops.png")]
        assert main(argv) == 0
        doc = json.loads((tmp / "c.json").read_text())
    finally:
        mp.undo()
    return doc, tmp


def test_an_exact_model_is_off_by_the_references_noise_and_zero_net_of_it(run):
    doc, _ = run
    (lam,) = doc["models"]
    assert {"rel_rmse", "reference_noise", "rel_rmse_net", "rel_rmse_net_ci"} <= set(lam)
    noise = lam["reference_noise"]
    assert noise == pytest.approx(doc["reference"]["noise"])
    assert 0.01 < noise < 0.2  # a few dozen samples per pixel of the sky
    assert lam["rel_rmse"] == pytest.approx(noise, rel=0.25)
    lo, hi = lam["rel_rmse_net_ci"]
    assert lo == 0.0 <= lam["rel_rmse_net"] <= hi < noise
    assert lam["rel_rmse_net"] < 0.3 * noise
    assert lam["ops"] is None or list(lam["ops"]) == [
        "arithmetic", "transcendental", "texture", "control", "weighted"
    ]  # fmt: skip


def test_the_reference_is_refined_until_its_budget_and_says_so(run, capsys):
    doc, _ = run
    ref = doc["reference"]
    # Lambert's error net of the noise is about 0: the noise never falls below a quarter of it
    assert ref["ended_by"] == "budget"
    assert ref["spp"] > 8 and [h["spp"] for h in ref["history"]][-1] == ref["spp"]
    errs = [h["estimated_error"] for h in ref["history"]]
    assert errs[-1] < errs[0]


def test_the_plot_by_instruction_count_draws_the_noise_floor(run):
    _, tmp = run
    rgb = np.asarray(Image.open(tmp / "ops.png").convert("RGB")).astype(int)
    red = (
        (abs(rgb[..., 0] - 214) < 40) & (abs(rgb[..., 1] - 39) < 40) & (abs(rgb[..., 2] - 40) < 40)
    )
    spans = [np.ptp(np.flatnonzero(row)) if row.any() else 0 for row in red]
    # the floor: a dotted red line across the axes (no other red on the ops axis but its legend)
    assert max(spans) > 0.5 * rgb.shape[1]


def test_the_table_says_what_ended_the_reference_and_shows_the_net_error(
    tmp_path, monkeypatch, capsys
):
    monkeypatch.setenv("VISLIGHT_CACHE", str(tmp_path))
    assert main([*ARGV, "--reference-budget", "0"]) == 0
    out = capsys.readouterr().out
    assert "sampling ended: it reached its samples-per-pixel cap" in out
    assert "net of ref noise [95 %]" in out and "reference noise over the object" in out
    assert main([*ARGV, "--reference-budget", "-1"]) == 1
    assert "--reference-budget must be" in capsys.readouterr().err
