"""Bad output files: a folder, a read-only folder, a file where a folder should be; atomic
writes (a kill while writing ``--raw`` keeps the good file); ``--raw`` says what it wrote."""

from __future__ import annotations

import os
import signal
import subprocess
import time

import numpy as np
import pytest

from reliability.catalogue import (
    EXE,
    Case,
    check_case,
    child_env,
    params,
    read_only,
    run_cli,
    snapshot,
)
from vislight.files import atomic_write, check_writable

pytestmark = pytest.mark.gpu  # children of these tests may render

R = ["render", "--size", "8"]
CHECK = ["check", "--model", "lambert", "--kind", "light", "--size", "8"]
COST = ["cost", "--models", "lambert", "--size", "8", "--frames", "1"]
STUDY = ["study", "--materials", "notebook", "--models", "lambert", "--size", "8", "--workers", "0"]

#: Outputs named wrongly in the working folder (``folder`` is a folder, ``afile`` a file).
OUTPUT_CASES = [
    Case("render-out-folder", [*R, "--out", "folder"], ["--out", "folder is a folder"]),
    Case("render-raw-folder", [*R, "--raw", "folder"], ["--raw", "folder is a folder"]),
    Case(
        "render-save-scene-folder",
        [*R, "--out", "old.png", "--save-scene", "folder"],
        ["--save-scene", "folder is a folder"],
    ),
    Case(
        "render-out-under-a-file",
        [*R, "--out", "afile/x.png"],
        ["--out", "cannot write afile/x.png", "not a folder"],
    ),
    Case(
        "render-raw-under-a-file",
        [*R, "--raw", "afile/x.npy", "--out", "old.png"],
        ["--raw", "cannot write afile/x.npy"],
    ),
    Case(
        "render-save-scene-under-a-file",
        [*R, "--save-scene", "afile/s.toml", "--out", "old.png"],
        ["--save-scene", "afile/s.toml"],
    ),
    Case(
        "scene-render-out-folder",
        ["scene", "render", "old.toml", "--size", "8", "--out", "folder"],
        ["--out", "folder is a folder"],
    ),
    Case(
        "scene-render-raw-folder",
        ["scene", "render", "old.toml", "--size", "8", "--raw", "folder"],
        ["--raw", "folder is a folder"],
    ),
    Case("compare-out-a-file", ["compare", "--size", "8", "--out", "afile"], ["--out", "afile"]),
    Case("check-json-folder", [*CHECK, "--json", "folder"], ["--json", "folder is a folder"]),
    Case("check-json-under-a-file", [*CHECK, "--json", "afile/r.json"], ["--json", "afile"]),
    Case("cost-json-folder", [*COST, "--json", "folder"], ["--json", "folder is a folder"]),
    Case("cost-plot-folder", [*COST, "--plot", "folder"], ["--plot", "folder is a folder"]),
    Case("study-json-folder", [*STUDY, "--json", "folder"], ["--json", "folder is a folder"]),
    Case("study-plot-folder", [*STUDY, "--plot", "folder"], ["--plot", "folder is a folder"]),
    Case("app-screenshot-folder", ["--screenshot", "folder"], ["--screenshot", "folder"]),
    Case("app-screenshot-under-a-file", ["--screenshot", "afile/w.png"], ["--screenshot"]),
]


@pytest.mark.bad_input
@pytest.mark.parametrize("case", params(OUTPUT_CASES))
def test_bad_output_path(case, ws, cli):
    check_case(case, ws, cli)


#: Outputs into a read-only folder ``ro`` (holding a file from before).
READ_ONLY_CASES = [
    Case("render-out-read-only", [*R, "--out", "ro/x.png"], ["--out", "cannot write ro/x.png"]),
    Case("render-raw-read-only", [*R, "--raw", "ro/x.npy"], ["--raw", "ro/x.npy"]),
    Case(
        "render-raw-over-a-file-in-a-read-only-folder",
        [*R, "--raw", "ro/keep.npy"],
        ["--raw", "ro/keep.npy"],
    ),
    Case(
        "render-save-scene-read-only",
        [*R, "--out", "old.png", "--save-scene", "ro/s.toml"],
        ["--save-scene", "ro/s.toml"],
    ),
    Case("compare-out-read-only", ["compare", "--size", "8", "--out", "ro"], ["--out", "ro"]),
    Case(
        "compare-out-below-read-only",
        ["compare", "--size", "8", "--out", "ro/pair"],
        ["--out", "ro/pair"],
    ),
    Case("check-json-read-only", [*CHECK, "--json", "ro/r.json"], ["--json", "ro/r.json"]),
    Case("cost-json-read-only", [*COST, "--json", "ro/c.json"], ["--json", "ro/c.json"]),
    Case("cost-plot-read-only", [*COST, "--plot", "ro/c.png"], ["--plot", "ro/c.png"]),
    Case("study-json-read-only", [*STUDY, "--json", "ro/s.json"], ["--json", "ro/s.json"]),
    Case("study-plot-read-only", [*STUDY, "--plot", "ro/s.png"], ["--plot", "ro/s.png"]),
    Case("app-screenshot-read-only", ["--screenshot", "ro/w.png"], ["--screenshot", "ro/w.png"]),
]


@pytest.mark.bad_input
@pytest.mark.parametrize("case", params(READ_ONLY_CASES))
def test_output_into_a_read_only_folder(case, ws, cli):
    (ws / "ro").mkdir()
    np.save(ws / "ro" / "keep.npy", np.ones((2, 2, 3), np.float32))
    with read_only(ws / "ro"):
        check_case(case, ws, cli)


def test_raw_says_exactly_what_it_wrote(ws):
    """``--raw x`` writes ``x.npy`` (as NumPy always did) and says so."""
    proc = run_cli([*R, "--raw", "x"], ws)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.strip().splitlines() == ["wrote x.npy"]
    assert np.load(ws / "x.npy").shape == (8, 8, 3)
    assert not [p for p in os.listdir(ws) if p.startswith(".")]


@pytest.mark.bad_input
def test_kill_during_raw_write_keeps_the_good_file(ws, tmp_path):
    """A child writing a 4096x4096 ``--raw`` (200 MB) over a good file, SIGKILLed while it
    writes: the good file is still there and reads; no temporary file is left either."""
    good = ws / "f.npy"
    np.save(good, np.arange(12, dtype=np.float32).reshape(2, 2, 3))
    before = snapshot(ws)
    proc = subprocess.Popen(
        [EXE, "render", "--size", "4096x4096", "--raw", "f.npy"],
        cwd=ws,
        env=child_env(tmp_path),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    fds = f"/proc/{proc.pid}/fd"
    killed_at = None
    try:
        deadline = time.monotonic() + 280
        while killed_at is None and proc.poll() is None and time.monotonic() < deadline:
            for fd in os.listdir(fds) if os.path.isdir(fds) else []:
                try:
                    target = os.readlink(os.path.join(fds, fd))
                    size = os.stat(os.path.join(fds, fd)).st_size
                except OSError:
                    continue
                # the file it writes (the target itself, a temporary or an anonymous one)
                if target.startswith(str(ws)) and size > 0 and not target.endswith("/work"):
                    os.kill(proc.pid, signal.SIGKILL)
                    killed_at = size
                    break
            time.sleep(0.005)
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait()
    assert killed_at is not None, "the child finished or never wrote before it could be killed"
    assert killed_at < 4096 * 4096 * 12, "killed after the write had finished"
    a = np.load(good)
    assert np.array_equal(a, np.arange(12, dtype=np.float32).reshape(2, 2, 3))
    assert snapshot(ws) == before, sorted(set(snapshot(ws)) - set(before))


# ----------------------------------------------------------------------
# vislight.files itself
def test_atomic_write_failure_leaves_the_old_file_and_no_temp(tmp_path):
    path = tmp_path / "a.bin"
    path.write_bytes(b"old")

    def boom(f):
        f.write(b"half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atomic_write(path, boom)
    assert path.read_bytes() == b"old" and os.listdir(tmp_path) == ["a.bin"]
    atomic_write(path, lambda f: np.save(f, np.ones(3)))
    assert np.load(path).tolist() == [1.0, 1.0, 1.0] and os.listdir(tmp_path) == ["a.bin"]
    assert atomic_write(path, "text") == path and path.read_text() == "text"


def test_check_writable_names_the_problem(tmp_path):
    (tmp_path / "f").write_text("")
    with pytest.raises(IsADirectoryError):
        check_writable(tmp_path)
    with pytest.raises(NotADirectoryError):
        check_writable(tmp_path / "f" / "x.png")
    assert check_writable(tmp_path / "new" / "deeper" / "x.png") == tmp_path / "new/deeper/x.png"
    assert not (tmp_path / "new").exists() and os.listdir(tmp_path) == ["f"]
    with read_only(tmp_path / "ro"), pytest.raises(PermissionError):
        check_writable(tmp_path / "ro" / "x.png")
