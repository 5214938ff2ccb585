"""A failing command changes no file: each command x each way its writing can fail (a full
disk at one of its outputs, a plot that cannot be drawn, an output refused before the work)
leaves every file as it was, its other outputs included; ``wrote`` only for what was
written. And :func:`vislight.files.all_or_none` itself."""

from __future__ import annotations

import errno
import os
from pathlib import Path

import pytest

from reliability.catalogue import assert_refused, snapshot
from reliability.in_process import run_main, without_progress
from vislight import files
from vislight.files import all_or_none, atomic_write

pytestmark = pytest.mark.gpu  # these render

R = ["render", "--size", "8"]
COST = [
    "cost",
    "--models",
    "lambert",
    "--size",
    "8",
    "--frames",
    "1",
    "--no-compile-times",
    "--reference-budget",
    "0",
]
STUDY = ["study", "--materials", "notebook", "--models", "lambert", "--size", "8"]
STUDY += ["--workers", "0", "--frames", "1"]
PLOT = ["plot", "--model", "lambert", "--kind", "polar"]
DIFF = ["compare", "--difference", "--size", "8"]

#: ``(id, argv, the output whose write fails, the option named)``: the disk is full when that
#: file is written; every other output of the command must stay as it was (old.* hold good
#: files from before) or not appear.
FULL_DISK = [
    ("render-out-then-save-scene", [*R, "--out", "old.png", "--save-scene", "s.toml"], "s.toml",
     "--save-scene"),
    ("render-out-then-raw", [*R, "--out", "a.png", "--raw", "old.npy"], "old.npy", "--raw"),
    ("render-raw-then-save-scene", [*R, "--raw", "r.npy", "--save-scene", "old.toml"],
     "old.toml", "--save-scene"),
    ("scene-render", ["scene", "render", "old.toml", "--size", "8", "--out", "old.png", "--raw",
     "b.npy"], "b.npy", "--raw"),
    ("compare-third-image", ["compare", "--size", "8", "--out", "pair"], "comparison.png",
     "--out"),
    ("compare-into-a-folder-with-files", ["compare", "--size", "8", "--out", "."],
     "comparison.png", "--out"),
    ("compare-difference", [*DIFF, "--out", "old.png", "--raw", "d.npy"], "old.png", "--out"),
    ("check-json", ["check", "--model", "lambert", "--kind", "light", "--size", "8", "--json",
     "c.json"], "c.json", "--json"),
    ("cost-json-then-plot", [*COST, "--json", "old.json", "--plot", "c.png"], "c.png",
     "--plot"),
    ("cost-json", [*COST, "--json", "old.json", "--plot", "c.png"], "old.json", "--json"),
    ("study-json-then-plot", [*STUDY, "--json", "old.json", "--plot", "s.png"], "s.png",
     "--plot"),
    ("plot-json-then-out", [*PLOT, "--json", "old.json", "--out", "p.png"], "p.png", "--out"),
    ("plot-json", [*PLOT, "--json", "old.json", "--out", "old.png"], "old.json", "--json"),
]  # fmt: skip


@pytest.fixture
def inproc(ws, tmp_path, monkeypatch, capfd):
    """``inproc(argv)``: vislight in ``ws`` in this process, the progress bar left out."""
    return lambda argv: without_progress(run_main(argv, ws, tmp_path, monkeypatch, capfd))


def full_disk_at(monkeypatch, name: str) -> None:
    """Writing a file called ``name`` fails as on a full disk (ENOSPC), after the others."""
    stage = files.stage_write

    def stage_write(path, data, encoding="utf-8"):
        if Path(path).name == name:
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        return stage(path, data, encoding)

    monkeypatch.setattr(files, "stage_write", stage_write)


@pytest.fixture
def old_files(ws):
    """Good outputs from before in the working folder: old.json (and make_workspace's
    old.png, old.npy, old.toml), left.png of a compare from before."""
    (ws / "old.json").write_text('{"from": "before"}\n')
    (ws / "lambert.png").write_bytes((ws / "old.png").read_bytes())


@pytest.mark.bad_input
@pytest.mark.parametrize(
    ("argv", "name", "option"), [pytest.param(*c[1:], id=c[0]) for c in FULL_DISK]
)
def test_a_full_disk_at_one_output_writes_none(argv, name, option, ws, old_files, inproc,
                                               monkeypatch):  # fmt: skip
    before = snapshot(ws)
    full_disk_at(monkeypatch, name)
    proc = inproc(argv)
    line = assert_refused(proc, [option, name, "No space left on device"], ws, before)
    assert "wrote" not in proc.stdout + proc.stderr, line


def _unplottable(*args, **kw):
    raise ValueError("Axis limits cannot be NaN or Inf")


@pytest.mark.bad_input
@pytest.mark.parametrize(
    ("argv", "writer"),
    [
        pytest.param([*COST, "--json", "old.json", "--plot", "old.png"],
                     "vislight.cli.cost.write_plot", id="cost"),
        pytest.param([*STUDY, "--json", "old.json", "--plot", "old.png"],
                     "vislight.cli.study.write_study_plot", id="study"),
        pytest.param([*PLOT, "--json", "old.json", "--out", "old.png"],
                     "vislight.cli.plot.figure", id="plot"),
    ],
)  # fmt: skip
def test_a_plot_that_cannot_be_drawn_leaves_the_json_as_it_was(argv, writer, ws, old_files,
                                                               inproc, monkeypatch):  # fmt: skip
    """``cost --json old.json --plot old.png`` where matplotlib refuses the plot: old.json
    used to be rewritten first (with NaN), then the plot failed with a traceback."""
    before = snapshot(ws)
    monkeypatch.setattr(writer, _unplottable)
    proc = inproc(argv)
    assert_refused(proc, ["Axis limits cannot be NaN or Inf"], ws, before)


@pytest.mark.bad_input
@pytest.mark.parametrize(
    "argv",
    [
        pytest.param([*PLOT, "--json", "old.json", "--out", "folder"], id="plot-out-folder"),
        pytest.param([*PLOT, "--out", "old.png", "--json", "folder"], id="plot-json-folder"),
        pytest.param([*PLOT, "--json", "old.json", "--out", "afile/p.png"], id="plot-under-file"),
        pytest.param(["compare", "--size", "8", "--out", ".", "--right", "phong"],
                     id="compare-right-image-is-a-folder"),
    ],
)  # fmt: skip
def test_every_output_is_checked_before_any_work(argv, ws, old_files, inproc):
    """``plot --json old.json --out FOLDER`` rewrote old.json, then failed with a traceback;
    ``compare`` checks each of its three images (here ``phong.png``, a folder) and used to
    write ``lambert.png`` first."""
    if "phong" in argv:
        (ws / "phong.png").mkdir()
    before = snapshot(ws)
    proc = inproc(argv)
    assert_refused(proc, ["is a folder" if "afile" not in argv[-1] else "not a folder"], ws,
                   before)  # fmt: skip


def test_a_command_that_succeeds_writes_every_output_and_says_so(ws, inproc):
    proc = inproc([*R, "--out", "a.png", "--raw", "b", "--save-scene", "new/s.toml"])
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.splitlines() == ["wrote a.png", "wrote b.npy", "wrote new/s.toml"]
    assert all((ws / p).is_file() for p in ("a.png", "b.npy", "new/s.toml"))


# ----------------------------------------------------------------------
# vislight.files.all_or_none
def test_all_or_none_renames_at_the_end_or_not_at_all(tmp_path):
    a, b = tmp_path / "a.txt", tmp_path / "sub" / "deeper" / "b.txt"
    a.write_text("old a")
    with pytest.raises(OSError, match="No space"):
        with all_or_none() as staged:
            atomic_write(a, "new a")
            atomic_write(b, "new b")
            assert a.read_text() == "old a" and not b.exists(), "renamed before the end"
            assert len(staged) == 2
            raise OSError(errno.ENOSPC, "No space left on device")
    assert a.read_text() == "old a"
    assert sorted(os.listdir(tmp_path)) == ["a.txt"], "a temporary file or a folder is left"
    with all_or_none():
        atomic_write(a, "new a")
        atomic_write(b, "new b")
    assert a.read_text() == "new a" and b.read_text() == "new b"
    assert sorted(os.listdir(tmp_path)) == ["a.txt", "sub"]
    assert atomic_write(a, "now") == a and a.read_text() == "now"  # outside: at once
