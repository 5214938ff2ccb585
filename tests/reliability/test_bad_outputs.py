"""Bad output files: a folder, a read-only folder, a file where a folder should be; atomic
writes (a kill while writing ``--raw`` keeps the good file); ``--raw`` says what it wrote."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import stat
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from reliability.catalogue import (
    EXE,
    Case,
    assert_refused,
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
COST = ["cost", "--models", "lambert", "--size", "8", "--frames", "1", "--reference-budget", "0"]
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
    Case(
        "plot-json-read-only",
        ["plot", "--model", "lambert", "--kind", "polar", "--json", "ro/p.json"],
        ["--json", "cannot write ro/p.json"],
    ),
    Case(
        "plot-out-over-a-file-in-a-read-only-folder",
        ["plot", "--model", "lambert", "--kind", "polar", "--out", "ro/keep.npy"],
        ["--out", "cannot write ro/keep.npy"],
    ),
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


# ----------------------------------------------------------------------
# Outputs that respect what they replace: devices, FIFOs, sockets refused; symlinks followed
PLOT = ["plot", "--model", "lambert", "--kind", "polar"]
SCENE_RENDER = ["scene", "render", "old.toml", "--size", "8"]

#: Each command's output options: ``(id, argv before the path, the option)``.
OUTPUT_OPTIONS = [
    ("render-out", [*R], "--out"),
    ("render-raw", [*R], "--raw"),
    ("render-save-scene", [*R, "--out", "new.png"], "--save-scene"),
    ("scene-render-out", SCENE_RENDER, "--out"),
    ("compare-difference-out", ["compare", "--difference", "--size", "8"], "--out"),
    ("check-json", CHECK, "--json"),
    ("cost-json", COST, "--json"),
    ("cost-plot", COST, "--plot"),
    ("study-json", STUDY, "--json"),
    ("study-plot", STUDY, "--plot"),
    ("plot-json", PLOT, "--json"),
    ("plot-out", PLOT, "--out"),
    ("app-screenshot", [], "--screenshot"),
]


def _special(kind: str, folder: Path) -> tuple[Path, Callable[[os.stat_result], bool], str]:
    """A ``kind`` of file that is not a regular file, outside the working folder (named
    ``.npy``: ``--raw`` adds the suffix to a name without it)."""
    folder.mkdir(exist_ok=True)
    if kind == "fifo":
        path = folder / "fifo.npy"
        os.mkfifo(path)
        return path, lambda st: stat.S_ISFIFO(st.st_mode), "is a FIFO, not a regular file"
    if kind == "socket":
        path = folder / "sock.npy"
        sock = socket.socket(socket.AF_UNIX)
        sock.bind(str(path))
        sock.close()  # the socket file stays
        return path, lambda st: stat.S_ISSOCK(st.st_mode), "is a socket, not a regular file"
    if kind == "link-to-fifo":
        os.mkfifo(folder / "fifo.npy")
        (folder / "link.npy").symlink_to(folder / "fifo.npy")
        return folder / "link.npy", lambda st: stat.S_ISFIFO(st.st_mode), "is a FIFO"
    # the machine's /dev/null, only looked at: the command must refuse before writing
    return (
        Path(os.devnull),
        lambda st: stat.S_ISCHR(st.st_mode),
        "is a character device, not a regular file",
    )


#: Every output option with each kind of file that is not a regular one (not ``--raw`` with
#: ``/dev/null``: it would name ``/dev/null.npy``).
SPECIAL_CASES = [
    pytest.param(argv, option, kind, id=f"{id}-{kind}")
    for id, argv, option in OUTPUT_OPTIONS
    for kind in ("fifo", "socket", "link-to-fifo", "char-device")
    if not (option == "--raw" and kind == "char-device")
]


@pytest.mark.bad_input
@pytest.mark.parametrize(("argv", "option", "kind"), SPECIAL_CASES)
def test_an_output_that_is_not_a_regular_file_is_refused(argv, option, kind, ws, tmp_path, cli):
    """A FIFO, a socket, a symlink to a FIFO or a character device (``/dev/null``, not written:
    refused before any work) named as any output: one line naming the option and what the
    file is, the working folder as before, the file still what it was (as root, renaming over
    ``/dev/null`` used to replace it; a FIFO blocked or was replaced)."""
    if kind == "char-device" and (
        option == "--raw" or not stat.S_ISCHR(os.stat(os.devnull).st_mode)
    ):
        pytest.skip("--raw would name /dev/null.npy; or no character device at os.devnull")
    path, still, says = _special(kind, tmp_path / "special")
    before = snapshot(ws)
    proc = cli([*argv, option, str(path)])
    assert_refused(proc, [option, str(path), says], ws, before)
    assert still(os.stat(path)), f"{path} was replaced"
    if kind == "link-to-fifo":
        assert path.is_symlink()


LOOP_OPTIONS = [o for o in OUTPUT_OPTIONS if o[0] in ("render-out", "cost-json", "plot-out")]


@pytest.mark.bad_input
@pytest.mark.parametrize(("id", "argv", "option"), LOOP_OPTIONS, ids=[o[0] for o in LOOP_OPTIONS])
def test_a_symlink_loop_as_output_is_one_line(id, argv, option, ws, cli):
    (ws / "loop").symlink_to("loop")
    before = snapshot_links(ws)
    proc = cli([*argv, option, "loop"])
    everything = proc.stdout + proc.stderr
    assert "Traceback" not in everything and proc.returncode == 1, everything[-3000:]
    assert proc.stderr.strip().splitlines() == [
        f"vislight: error: {option}: cannot write loop: Too many levels of symbolic links"
    ]
    assert snapshot_links(ws) == before


def snapshot_links(folder: Path) -> dict[str, object]:
    """:func:`snapshot` with each symlink as its target (a loop cannot be read)."""
    out: dict[str, object] = {}
    for p in sorted(folder.rglob("*")):
        rel = str(p.relative_to(folder))
        if p.is_symlink():
            out[rel] = ("link", os.readlink(p))
        elif p.is_dir():
            out[rel + "/"] = None
        else:
            out[rel] = p.read_bytes()
    return out


def test_a_symlinked_output_is_written_through_to_its_target(ws, cli):
    """``--out link.png`` where link.png -> real/target.png: the target gets the new image
    (renamed in its own folder), the link stays a link; a dangling link creates its target;
    ``wrote`` names the path given."""
    (ws / "real").mkdir()
    target = ws / "real" / "target.png"
    target.write_bytes((ws / "old.png").read_bytes())
    os.chmod(target, 0o640)
    (ws / "link.png").symlink_to("real/target.png")
    (ws / "dangling.npy").symlink_to("real/new.npy")
    proc = cli([*R, "--out", "link.png", "--raw", "dangling.npy"])
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.strip().splitlines() == ["wrote link.png", "wrote dangling.npy"]
    assert (ws / "link.png").is_symlink() and os.readlink(ws / "link.png") == "real/target.png"
    assert (ws / "dangling.npy").is_symlink()
    assert Image.open(target).size == (8, 8)
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o640, "the replaced file's mode is kept"
    assert np.load(ws / "real" / "new.npy").shape == (8, 8, 3)
    assert sorted(os.listdir(ws / "real")) == ["new.npy", "target.png"]  # no temporary file


IMMUTABLE_OPTIONS = [
    o for o in OUTPUT_OPTIONS if o[0] in ("render-out", "check-json", "cost-plot", "plot-json")
]


@pytest.mark.bad_input
@pytest.mark.parametrize(
    ("id", "argv", "option"), IMMUTABLE_OPTIONS, ids=[o[0] for o in IMMUTABLE_OPTIONS]
)
def test_an_immutable_output_file_is_refused_before_any_work(id, argv, option, ws, cli):
    """``chattr +i old.png``: no rename replaces it, also for root; it was found only after
    the work (a traceback for ``plot``)."""
    path = ws / "old.png"
    if shutil.which("chattr") is None or subprocess.run(["chattr", "+i", str(path)]).returncode:
        pytest.skip("cannot make a file immutable here")
    try:
        before = snapshot(ws)
        proc = cli([*argv, option, "old.png"])
        assert_refused(proc, [option, "old.png", "immutable"], ws, before)
    finally:
        subprocess.run(["chattr", "-i", str(path)])
