"""Start the desktop app (``vislight`` with no command)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from qtpy import QtWidgets

from vislight.models import default_registry
from vislight.models.plugins import load_plugins
from vislight.render.meshes import get_mesh
from vislight.scene import Scene, load_scene
from vislight.ui.main_window import QtMainWindow
from vislight.ui.shots import save_view_image, save_window_image

__all__ = ["run_app", "make_window", "NoDisplayError"]


class NoDisplayError(RuntimeError):
    """There is no display to open the window on."""


def has_display() -> bool:
    if sys.platform != "linux":
        return True
    if os.environ.get("QT_QPA_PLATFORM", "").startswith(("offscreen", "minimal", "vnc", "eglfs")):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _application():
    app = QtWidgets.QApplication.instance()
    if app is None:
        app = QtWidgets.QApplication(sys.argv[:1])
        app.setApplicationName("vislight")
        app.setOrganizationName("vislight")
    return app


def make_window(
    left: str | None = None,
    right: str | None = None,
    mesh: str | None = None,
    session: str | None = None,
    plugins: Sequence[str] = (),
    registry=None,
    display: str | None = None,
    **kwargs,
):
    """Create the main window with the command line's choices applied (``display``: the
    views' display transform, else the session's).

    Every choice is validated (models, mesh, session file) before any window
    exists; a bad one raises the user error.
    """
    registry = registry if registry is not None else default_registry()
    plugin_folders = load_plugins(registry, plugins, user=kwargs.pop("user_plugins", True))
    for warning in plugin_folders.warnings:
        print(f"vislight: warning: {warning}", file=sys.stderr)
    scene = (load_scene(session, registry, sessions=True) if session else Scene()).with_views()
    if left:
        scene.subject.model, scene.subject.params = registry.get(left).name, {}
    if right:
        scene.views.right.model, scene.views.right.params = registry.get(right).name, {}
    if display:
        scene.views.display = display
    if mesh:
        get_mesh(mesh)
        scene.subject.mesh = mesh
        scene.camera = {"view": "front", "projection": "perspective"}
    _application()
    win = QtMainWindow(registry, scene=scene, plugin_folders=plugin_folders, **kwargs)
    if session and not win.startup_failed:
        win.model.path = Path(session)
    return win


def settle(app, rounds: int = 8) -> None:
    """Let the window take its size and the views frame themselves (resize events, queued
    renders) before a screenshot."""
    for _ in range(rounds):
        app.processEvents()
        time.sleep(0.02)


def _rerun_under_xvfb(argv: Sequence[str]) -> int:
    cmd = [
        "xvfb-run",
        "-a",
        "-s",
        "-screen 0 1920x1080x24",
        sys.executable,
        "-m",
        "vislight.cli",
        *argv,
    ]
    return subprocess.call(cmd)


def run_app(
    left=None,
    right=None,
    mesh=None,
    session=None,
    screenshot=None,
    plugins=(),
    argv: Sequence[str] | None = None,
    screenshot_views: str | None = None,
    difference: bool = False,
    display: str | None = None,
) -> int:
    """Open the window; with ``screenshot`` (the window) and/or ``screenshot_views`` (each view,
    ``PREFIX-left.png`` and ``PREFIX-right.png``) save PNGs and exit.

    Without a display, a screenshot runs itself under Xvfb when ``xvfb-run`` is installed
    (a 1920 x 1080 screen); otherwise :class:`NoDisplayError` is raised.
    """
    shots = screenshot or screenshot_views
    if not has_display():
        if shots and shutil.which("xvfb-run") and argv is not None:
            return _rerun_under_xvfb(argv)
        hint = (
            " (install xvfb, or run 'make run')"
            if not shutil.which("xvfb-run")
            else " (run it under Xvfb: xvfb-run -a vislight ...)"
        )
        raise NoDisplayError(f"no display to open the window on: DISPLAY is not set{hint}")
    win = make_window(left, right, mesh, session, plugins, display=display)
    app = _application()
    win.show()
    if difference:
        win.action_difference.setChecked(True)
    if not shots:
        return app.exec()
    settle(app)
    if win.startup_failed:  # the window shows it too; a script sees it here
        print(f"vislight: error: {win.last_error}", file=sys.stderr)
    if difference:
        win.refresh_difference()
    if screenshot_views:
        for side in ("left", "right"):
            out = save_view_image(win, side, f"{screenshot_views}-{side}.png")
            print(f"wrote {out}")
    if screenshot:
        out = save_window_image(win, screenshot)
        print(f"wrote {out}")
    failed = win.last_error is not None and win.startup_failed
    win.close()
    return 1 if failed else 0
