"""Quiet ends: a standard output whose reader went away (``| head -1``: EPIPE) or that is not
open for writing (EBADF) ends no command with a traceback: what is printed after that is
dropped, the command's files are still written, its exit status is what it would have been.
A bad option's type is argparse's error after a one-line usage. Messages that misled say
what is wrong."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from reliability.catalogue import EXE, assert_refused, child_env, snapshot
from reliability.in_process import run_main
from vislight.render.imageio import write_png

pytestmark = pytest.mark.gpu  # some render


def run_with_stdout(argv, ws: Path, tmp: Path, how: str) -> subprocess.CompletedProcess:
    """The console script with its standard output a pipe whose reader is gone (``broken``)
    or a file open only for reading (``read-only``)."""
    if how == "broken":
        r, w = os.pipe()
        os.close(r)  # the reader has gone before the first line: every write is EPIPE
        out = w
    else:
        out = os.open(os.devnull, os.O_RDONLY)
    try:
        proc = subprocess.run(
            [EXE, *argv], stdout=out, stderr=subprocess.PIPE, text=True, cwd=ws,
            env=child_env(tmp), timeout=300,
        )  # fmt: skip
    finally:
        os.close(out)
    return subprocess.CompletedProcess(argv, proc.returncode, "", proc.stderr)


STDOUT_CASES = [
    ("materials-json", ["materials", "--json"]),  # materials --json | head -1
    ("models", ["models"]),
    ("models-json", ["models", "--json"]),
    ("render-frames", ["render", "--size", "8", "--frames", "1", "--out", "a.png"]),
    ("compare", ["compare", "--size", "8", "--out", "pair"]),
    ("scene-info-json", ["scene", "info", "old.toml", "--json"]),
]


@pytest.mark.bad_input
@pytest.mark.parametrize("how", ["broken", "read-only"])
@pytest.mark.parametrize(("id", "argv"), STDOUT_CASES, ids=[c[0] for c in STDOUT_CASES])
def test_a_standard_output_that_is_gone_ends_quietly(id, argv, how, ws, tmp_path):
    proc = run_with_stdout(argv, ws, tmp_path, how)
    assert "Traceback" not in proc.stderr and "Exception ignored" not in proc.stderr, proc.stderr
    assert proc.returncode == 0, proc.stderr
    assert not [l for l in proc.stderr.splitlines() if not l.startswith("wrote ")], proc.stderr
    if id == "render-frames":  # the JSON line could not be printed; the image is written
        assert (ws / "a.png").stat().st_size > 0
    if id == "compare":  # its "wrote" lines go to stdout
        assert sorted(os.listdir(ws / "pair")) == ["comparison.png", "lambert.png",
                                                   "oren-nayar.png"]  # fmt: skip


#: Options of the wrong type: argparse's error line after a one-line usage, exit status 2.
BAD_TYPES = [
    ("render-frames", ["render", "--frames", "abc"], "argument --frames: invalid int value"),
    ("render-samples", ["render", "--samples", "x"], "argument --samples"),
    ("compare-channel", ["compare", "--channel", "x"], "argument --channel: invalid choice"),
    ("cost-spp", ["cost", "--spp", "many"], "argument --spp: invalid int value"),
    ("check-size", ["check", "--size", "1.5"], "argument --size: invalid int value"),
    ("study-workers", ["study", "--materials", "all", "--workers", "x"], "argument --workers"),
    ("plot-theta", ["plot", "--model", "lambert", "--kind", "polar", "--theta-in", "x"],
     "argument --theta-in: invalid float value"),
    ("scene-render-missing-file", ["scene", "render"], "the following arguments are required"),
    ("unknown-option", ["render", "--no-such-option"], "unrecognized arguments"),
]  # fmt: skip


@pytest.mark.bad_input
@pytest.mark.parametrize(("id", "argv", "says"), BAD_TYPES, ids=[c[0] for c in BAD_TYPES])
def test_a_bad_option_type_is_one_usage_line_and_the_error(id, argv, says, ws, tmp_path,
                                                           monkeypatch, capfd):  # fmt: skip
    before = snapshot(ws)
    proc = run_main(argv, ws, tmp_path, monkeypatch, capfd)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    # (an unknown option is the top parser's error: argparse reports those there)
    command = "vislight " + (" ".join(argv[:2]) if argv[0] == "scene" else argv[0])
    command = "vislight" if id == "unknown-option" else command
    assert lines[0] == f"usage: {command} [options] (see {command} --help)", lines
    assert len(lines) == 2 and lines[1].startswith(f"{command}: error: "), lines
    assert says in lines[1], lines
    assert snapshot(ws) == before


def test_help_is_still_argparse_s_full_text(ws, tmp_path, monkeypatch, capfd):
    proc = run_main(["render", "--help"], ws, tmp_path, monkeypatch, capfd)
    assert proc.returncode == 0 and "--light-intensity" in proc.stdout


#: Messages that misled: what each must say, and what it must not.
MISLEADING = [
    ("materials-empty", ["study", "--materials", "", "--workers", "0"],
     ["--materials: no material named"], ["--materials: --materials"]),
    ("scheduler-without-port", ["study", "--materials", "notebook", "--models", "lambert",
     "--scheduler", "foo"], ["--scheduler", "'foo'", "tcp://host:8786"], []),
    ("plot-json-in-proc", ["plot", "--model", "lambert", "--kind", "polar", "--json",
     "/proc/version"], ["--json", "/proc/version", "no file can be created in /proc"], [".tmp"]),
]  # fmt: skip


@pytest.mark.bad_input
@pytest.mark.parametrize(
    ("argv", "says", "not_says"), [pytest.param(*c[1:], id=c[0]) for c in MISLEADING]
)
def test_a_message_says_what_is_wrong(argv, says, not_says, ws, tmp_path, monkeypatch, capfd):
    if "/proc/version" in argv and not os.path.isfile("/proc/version"):
        pytest.skip("no /proc")
    before = snapshot(ws)
    proc = run_main(argv, ws, tmp_path, monkeypatch, capfd)
    line = assert_refused(proc, says, ws, before)
    for s in not_says:
        assert s not in line, line


@pytest.mark.bad_input
@pytest.mark.parametrize("kind", ["fifo", "char-device"])
def test_a_mesh_that_is_not_a_regular_file_is_not_called_missing(kind, ws, tmp_path, cli):
    """``--mesh FIFO`` and ``--mesh /dev/zero`` said "no such file" (neither is opened)."""
    path = Path(os.devnull.replace("null", "zero"))
    if kind == "fifo":
        path = tmp_path / "mesh.obj"
        os.mkfifo(path)
    elif not path.exists():
        pytest.skip("no /dev/zero")
    before = snapshot(ws)
    proc = cli(["render", "--size", "8", "--out", "old.png", "--mesh", str(path)])
    line = assert_refused(proc, [str(path), "not a regular file"], ws, before)
    assert "no such file" not in line


@pytest.mark.bad_input
def test_a_valid_one_pixel_png_is_a_texture(ws, cli):
    """A valid 1 x 1 PNG was refused as "a damaged or truncated image"."""
    write_png(ws / "one.png", np.full((1, 1, 3), 200, np.uint8))
    proc = cli(["render", "--size", "8", "--out", "t.png", "--diffuse-texture", "one.png"])
    assert proc.returncode == 0 and proc.stderr.strip() == "wrote t.png", proc.stderr
    assert (ws / "t.png").stat().st_size > 0
