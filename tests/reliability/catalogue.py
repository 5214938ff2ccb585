"""What the bad-input catalogue shares: its cases, the files a user has around, the checks.

Every case of the catalogue is a test marked ``bad_input`` (registered in this folder's
``conftest.py``), so the catalogue counts itself::

    .venv/bin/python -m pytest tests/reliability -m bad_input -q

A refused input (:func:`assert_refused`) must end with exit status 1 and one line,
``vislight: error: ...``, naming the file or option and the problem; no traceback; the
folder it ran in exactly as before (no partial file, no temporary file, every file that was
there unchanged: the previous state kept). Inputs that are handled rather than refused (a
broken plugin, NaN pixels) are checked by :func:`assert_warned`.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import sys
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from vislight.render.imageio import write_png

EXE = os.path.join(os.path.dirname(sys.executable), "vislight")

SCENE_HEAD = '[vislight]\nformat = "scene"\nversion = 1\n'
SPHERE = '[[objects]]\nmesh = "sphere"\n'
#: A good scene file (what ``old.toml`` holds).
GOOD_SCENE = SCENE_HEAD + SPHERE

TRIANGLE = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


def scene(body: str = "", objects: str = SPHERE) -> str:
    """A scene file: the header, ``objects`` and ``body``."""
    return SCENE_HEAD + objects + body


@dataclass
class Case:
    """One bad input: the command line, what its one line must say, the files it needs.

    ``files`` maps a name in the working folder to its content (str, bytes, or a callable
    ``f(path)`` that makes it).
    """

    id: str
    argv: Sequence[str]
    says: Sequence[str] = ()
    files: dict[str, str | bytes | Callable[[Path], None]] = field(default_factory=dict)
    rc: int = 1

    def param(self):
        return pytest.param(self, id=self.id)


def params(cases: Sequence[Case]) -> list:
    ids = [c.id for c in cases]
    assert len(ids) == len(set(ids)), "case ids must be unique"
    return [c.param() for c in cases]


#: ``$VISLIGHT_CATALOGUE_CODE``: a checkout whose vislight the children run (and every case
#: runs as a child), to see which cases another version handles; unset: this one's.
OTHER_CODE = os.environ.get("VISLIGHT_CATALOGUE_CODE")


def child_env(tmp: Path, **extra: str) -> dict[str, str]:
    """The environment of a ``vislight`` child: no per-user plugins, caches under ``tmp``."""
    env = dict(os.environ)
    if OTHER_CODE:
        more = [p for p in extra.pop("PYTHONPATH", "").split(os.pathsep) if p]
        env["PYTHONPATH"] = os.pathsep.join([OTHER_CODE, *more])
    env.update(
        VISLIGHT_PLUGINS=str(tmp / "no-user-plugins"),
        VISLIGHT_CACHE=str(tmp / "cache"),
        VISLIGHT_AUTOSAVE=str(tmp / "autosave"),
        XDG_CONFIG_HOME=str(tmp / "config"),
        XDG_DATA_HOME=str(tmp / "data"),  # the user's materials folder (MERL tables)
    )
    env.update(extra)
    return env


def run_cli(argv: Sequence[str], cwd: Path, env: dict[str, str] | None = None, timeout=300):
    """The installed console script in ``cwd``, as a user runs it."""
    return subprocess.run(
        [EXE, *map(str, argv)],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=cwd,
        env=env if env is not None else child_env(cwd.parent),
    )


# ----------------------------------------------------------------------
# The working folder
def make_workspace(root: Path) -> Path:
    """A folder with what a user has around: good outputs from before (``old.png``,
    ``old.npy``, ``old.toml``), a folder, a plain file, good and bad meshes and images."""
    ws = root / "work"
    ws.mkdir()
    write_png(ws / "old.png", np.full((4, 4, 3), 200, np.uint8))
    np.save(ws / "old.npy", np.arange(12, dtype=np.float32).reshape(2, 2, 3))
    (ws / "old.toml").write_text(GOOD_SCENE)
    (ws / "folder").mkdir()
    (ws / "afile").write_text("not a folder\n")
    (ws / "mesh.obj").write_text(TRIANGLE)
    write_png(ws / "good.png", np.full((8, 8, 3), 128, np.uint8))
    return ws


def write_files(ws: Path, files: dict) -> None:
    for name, content in files.items():
        path = ws / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if callable(content):
            content(path)
        elif isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content, encoding="utf-8")


def snapshot(folder: Path) -> dict[str, bytes | None]:
    """Every file (its bytes) and folder (None) under ``folder``, hidden ones included."""
    out: dict[str, bytes | None] = {}
    for dirpath, dirnames, filenames in os.walk(folder):
        for d in dirnames:
            out[os.path.relpath(os.path.join(dirpath, d), folder) + "/"] = None
        for f in filenames:
            p = os.path.join(dirpath, f)
            rel = os.path.relpath(p, folder)
            out[rel] = b"<large>" if os.path.getsize(p) > 64 << 20 else Path(p).read_bytes()
    return out


@contextlib.contextmanager
def read_only(folder: Path) -> Iterator[Path]:
    """``folder`` made unwritable, also for root (``chattr +i`` where mode bits do not bind);
    skips the test where neither works."""
    folder.mkdir(exist_ok=True)
    os.chmod(folder, 0o555)
    immutable = False
    probe = folder / ".probe"
    try:
        try:
            probe.write_text("")
            probe.unlink()
            writable = True
        except OSError:
            writable = False
        if writable and shutil.which("chattr"):
            immutable = subprocess.run(["chattr", "+i", str(folder)]).returncode == 0
            writable = not immutable
        if writable:
            pytest.skip("cannot make a folder read-only here")
        yield folder
    finally:
        if immutable:
            subprocess.run(["chattr", "-i", str(folder)])
        os.chmod(folder, 0o755)


# ----------------------------------------------------------------------
# The checks
def assert_refused(proc, says: Sequence[str], ws: Path, before: dict, rc: int = 1) -> str:
    """Exit status ``rc``, one ``vislight: error:`` line saying each of ``says``, no
    traceback, ``ws`` exactly as ``before``. Returns the line."""
    everything = proc.stdout + proc.stderr
    assert "Traceback" not in everything, everything[-3000:]
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == rc, (proc.returncode, everything[-3000:])
    assert len(lines) == 1, proc.stderr[-3000:]
    line = lines[0]
    assert line.startswith("vislight: error: "), line
    assert len(line) < 3000, f"a {len(line)}-character message"
    for s in says:
        assert s in line, (s, line)
    after = snapshot(ws)
    assert sorted(after) == sorted(before), (
        f"files added: {sorted(set(after) - set(before))}, "
        f"removed: {sorted(set(before) - set(after))}"
    )
    changed = [k for k in before if before[k] != after[k]]
    assert not changed, f"changed: {changed}"
    return line


def assert_warned(proc, says: Sequence[str], rc: int = 0) -> str:
    """Exit status ``rc``, no traceback, a ``vislight: warning:`` line saying each of ``says``
    (every other line on stderr a warning, ``wrote ...`` or an error line). Returns it."""
    everything = proc.stdout + proc.stderr
    assert "Traceback" not in everything, everything[-3000:]
    assert proc.returncode == rc, (proc.returncode, everything[-3000:])
    lines = proc.stderr.strip().splitlines()
    for line in lines:
        assert line.startswith(("vislight: warning: ", "vislight: error: ", "wrote ")), line
    hits = [l for l in lines if l.startswith("vislight: warning: ") and all(s in l for s in says)]
    assert hits, (says, proc.stderr[-3000:])
    return hits[0]


#: Commands a case may run inside the test process (``vislight.cli.main``, the console
#: script's own function): no plugins (they would stay registered), not the app (Qt).
IN_PROCESS = ("models", "render", "compare", "check", "cost", "scene", "plot", "study", "materials")


def in_process(argv: Sequence[str]) -> bool:
    return not OTHER_CODE and bool(argv) and argv[0] in IN_PROCESS and "--plugins" not in argv


def check_case(case: Case, ws: Path, cli: Callable) -> str:
    """Run a refused ``case`` in ``ws`` through ``cli`` (the ``cli`` fixture) and check it
    (:func:`assert_refused`)."""
    write_files(ws, case.files)
    before = snapshot(ws)
    proc = cli(case.argv)
    return assert_refused(proc, case.says, ws, before, case.rc)
