"""``vislight --script FILE.py``: a Python file run in the real window (under Xvfb)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
from qtpy import QtGui

from vislight.ui import scripting

ROOT = Path(__file__).resolve().parents[2]
EXE = os.path.join(os.path.dirname(sys.executable), "vislight")


def vislight(tmp_path, *args, timeout=240, display=True, unset=()):
    """Run ``vislight ARGS`` (under ``xvfb-run`` with ``display``) as a fresh user, without the
    environment variables ``unset``."""
    plugins = tmp_path / "plugins"  # empty: the scripts beside it are not plugin files
    plugins.mkdir(exist_ok=True)
    env = dict(os.environ, HOME=str(tmp_path), XDG_CONFIG_HOME=str(tmp_path),
               XDG_STATE_HOME=str(tmp_path), VISLIGHT_PLUGINS=str(plugins))  # fmt: skip
    for name in unset:
        env.pop(name, None)
    cmd = ["xvfb-run", "-a", "-s", "-screen 0 1366x768x24", EXE] if display else [EXE]
    return subprocess.run([*cmd, *args], capture_output=True, text=True, timeout=timeout, env=env)


def write(tmp_path, name, text) -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def red_share(png: Path) -> float:
    """The share of the picture's pixels that are pure red (sampled every 4 pixels)."""
    img = QtGui.QImage(str(png)).convertToFormat(QtGui.QImage.Format_RGB888)
    assert not img.isNull(), png
    w, h = img.width(), img.height()
    arr = np.frombuffer(img.constBits(), np.uint8, img.bytesPerLine() * h)
    arr = arr.reshape(h, img.bytesPerLine())[:, : 3 * w].reshape(h, w, 3)[::4, ::4].astype(int)
    return float(((arr[..., 0] > 240) & (arr[..., 1] < 15) & (arr[..., 2] < 15)).mean())


def test_a_script_changes_the_model_waits_shoots_and_quits(tmp_path):
    out = tmp_path / "red.png"
    script = write(tmp_path, "red.py", """
        import json, sys
        json.dump(sys.argv, open(sys.argv[1] + ".argv.json", "w"))
        app.set_background((1.0, 0.0, 0.0))
        wait(0.5)
        shot(sys.argv[1])
        assert window.model is app
        quit()
        raise RuntimeError("not reached: quit() ends the script")
    """)  # fmt: skip
    proc = vislight(tmp_path, "--script", str(script), "--script-args", str(out), "--left", "-1")
    assert proc.returncode == 0, proc.stderr[-3000:]
    # Everything after --script-args is the script's, options and negative numbers included.
    argv = json.loads(Path(f"{out}.argv.json").read_text())
    assert argv == [str(script), str(out), "--left", "-1"]
    # Both views' backgrounds are red: the change shows in the grab.
    assert red_share(out) > 0.2, red_share(out)


def test_a_script_that_raises_exits_1_with_its_traceback(tmp_path):
    out = tmp_path / "never.png"
    script = write(tmp_path, "bad.py", """
        wait(0.1)
        def inner():
            return 1 / 0
        inner()
    """)  # fmt: skip
    proc = vislight(tmp_path, "--script", str(script), "--screenshot", str(out))
    assert proc.returncode == 1, proc.stderr[-3000:]
    err = proc.stderr
    assert "Traceback (most recent call last):" in err
    assert f'File "{script}", line 5, in <module>' in err
    assert f'File "{script}", line 4, in inner' in err
    assert err.rstrip().endswith("ZeroDivisionError: division by zero")
    assert "scripting.py" not in err  # the script's frames only
    assert not out.exists()  # no screenshot of a failed script


def test_a_script_ending_without_quit_closes_the_app_and_screenshot_shows_its_end(tmp_path):
    out = tmp_path / "after.png"
    script = write(tmp_path, "end.py", """
        app.set_background((1.0, 0.0, 0.0))
    """)  # fmt: skip
    proc = vislight(tmp_path, "--script", str(script), "--screenshot", str(out))
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert red_share(out) > 0.2  # --screenshot: the window as the script left it


def test_without_a_display_a_script_runs_under_xvfb(tmp_path):
    out = tmp_path / "argv.json"
    script = write(tmp_path, "argv.py", """
        import json, sys
        json.dump(sys.argv[1:] + [bool(window.isVisible())], open(sys.argv[1], "w"))
    """)  # fmt: skip
    proc = vislight(tmp_path, "--script", str(script), "--script-args", str(out), display=False,
                    unset=("DISPLAY", "WAYLAND_DISPLAY", "QT_QPA_PLATFORM"))  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert json.loads(out.read_text()) == [str(out), True]


def test_quit_and_sys_exit_give_their_status(tmp_path):
    script = write(tmp_path, "three.py", """
        import sys
        try:
            quit(int(sys.argv[1]))
        except Exception:
            pass  # quit() is not an Exception: a script's except does not swallow it
        sys.exit(9)
    """)  # fmt: skip
    proc = vislight(tmp_path, "--script", str(script), "--script-args", "3")
    assert proc.returncode == 3, proc.stderr[-3000:]


def test_a_script_that_cannot_run_costs_no_window(tmp_path):
    missing = vislight(tmp_path, "--script", str(tmp_path / "nowhere.py"), display=False)
    assert missing.returncode == 1
    assert (
        missing.stderr.strip()
        == f"vislight: error: --script {tmp_path / 'nowhere.py'}: no such file"
    )
    bad = write(tmp_path, "syntax.py", "x = (1,\n")
    syntax = vislight(tmp_path, "--script", str(bad), display=False)  # no display needed
    assert syntax.returncode == 1
    assert "SyntaxError" in syntax.stderr and str(bad) in syntax.stderr
    orphan = vislight(tmp_path, "--script-args", "x", display=False)
    assert orphan.returncode == 1
    assert "no --script" in orphan.stderr


def test_the_example_script_opens_the_brdf_dock_on_the_slice_tab(make_main_window, tmp_path):
    """examples/scripts/brdf_slice.py, run in a window as ``--script`` runs it."""
    win = make_main_window()
    path = ROOT / "examples" / "scripts" / "brdf_slice.py"
    out = tmp_path / "slice.png"
    status = scripting.run_script(win, scripting.load_script(path), path, [str(out)])
    assert status == 0
    assert win.brdf_dock.isVisible()
    assert win.brdf_panel.tabs.currentWidget() is win.brdf_panel.slice
    img = QtGui.QImage(str(out))
    assert not img.isNull() and img.width() >= win.width()  # the whole window
    assert sys.argv[0] != str(path)  # restored after the script


def test_the_docs_show_the_example_as_it_is():
    """docs/cli.md's listing of examples/scripts/brdf_slice.py is the file's code."""
    doc = (ROOT / "docs" / "cli.md").read_text()
    after = doc[doc.index("examples/scripts/brdf_slice.py") :]
    listing = after[after.index("```python\n") + len("```python\n") :]
    listing = listing[: listing.index("```")]
    assert listing.strip() and listing in (ROOT / "examples/scripts/brdf_slice.py").read_text()
