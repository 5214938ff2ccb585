"""Raw MERL tables from the command line: ``vislight materials --add/--remove`` as a user runs
it (a child process, the materials folder under ``XDG_DATA_HOME``), the table then a choice of
the measured model; ``vislight cost --reference merl-binary:PATH`` and ``user:N``, and
``vislight study --materials user`` fitted to it."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from helpers import MERL_KD

from vislight.cli import main

EXE = os.path.join(os.path.dirname(sys.executable), "vislight")


def _vislight(*argv, data):
    env = {**os.environ, "XDG_DATA_HOME": str(data)}
    return subprocess.run([EXE, *map(str, argv)], capture_output=True, text=True, env=env)


def test_add_list_choose_remove_as_a_user_runs_it(tmp_path, merl_table_file):
    data = tmp_path / "data"
    added = _vislight("materials", "--add", merl_table_file, "--name", "lobe", data=data)
    assert added.returncode == 0, added.stderr
    copy = data / "vislight" / "materials" / "lobe.binary"
    assert f"added user material 'lobe': {copy}" in added.stdout
    listed = _vislight("materials", "--source", "user", "--json", data=data)
    (m,) = json.loads(listed.stdout)
    assert (m["name"], m["source"]) == ("lobe", "user") and m["colour"].startswith("#")
    models = json.loads(_vislight("models", "--json", data=data).stdout)
    (measured,) = [x for x in models if x["name"] == "measured"]
    assert measured["params"][0]["choices"][-1] == "lobe"
    again = _vislight("materials", "--add", merl_table_file, "--name", "lobe", data=data)
    assert again.returncode == 1 and again.stderr.count("\n") == 1
    assert "remove it first" in again.stderr
    removed = _vislight("materials", "--remove", "lobe", data=data)
    assert removed.returncode == 0 and "removed user material 'lobe'" in removed.stdout
    assert list(copy.parent.iterdir()) == []
    models = json.loads(_vislight("models", "--json", data=data).stdout)
    (measured,) = [x for x in models if x["name"] == "measured"]
    assert "lobe" not in measured["params"][0]["choices"]


def _kd(row) -> np.ndarray:
    return np.asarray(row["params"]["kd"], dtype=float)


@pytest.mark.parametrize("how", ["merl-binary", "user"])
def test_cost_with_a_table_reference_is_exact(how, tmp_path, merl_table_file, user_merl):
    ref = f"merl-binary:{merl_table_file}" if how == "merl-binary" else f"user:{user_merl}"
    out = tmp_path / "cost.json"
    argv = ["cost", "--models", "lambert", "--size", "24", "--frames", "1", "--mesh", "sphere"]
    argv += ["--no-compile-times", "--reference", ref, "--json", str(out)]
    assert main(argv) == 0
    doc = json.loads(out.read_text())
    assert doc["reference"]["preset"] == ref and doc["reference"]["variant"] == "exact"
    rows = {r["fit"]: r for r in doc["models"]}
    for fit in ("brdf", "image"):  # Lambert fitted to the table: the colour of the table's kd
        kd = _kd(rows[fit])
        assert kd[0] > kd[1] > kd[2] and kd[2] / kd[0] < 0.5, (fit, kd)
    assert 0.0 < rows["image"]["rel_rmse"] < 1.0


def test_study_of_the_user_materials(tmp_path, user_merl, capsys):
    out = tmp_path / "study.json"
    argv = ["study", "--materials", "user", "--models", "lambert", "--workers", "0"]
    argv += ["--size", "24", "--frames", "1", "--brdf-samples", "256", "--no-cache"]
    argv += ["--json", str(out)]
    assert main(argv) == 0
    doc = json.loads(out.read_text())
    (m,) = doc["materials"]
    assert (m["name"], m["source"]) == (user_merl, "user")
    (row,) = m["models"]
    kd = np.asarray(row["params"]["kd"], dtype=float)
    np.testing.assert_allclose(kd / kd[0], MERL_KD / MERL_KD[0], atol=0.15)
