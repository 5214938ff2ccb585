"""Start the desktop app (``vislight`` with no command)."""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Sequence

__all__ = ["run_app", "make_window"]


def _application():
    from qtpy import QtWidgets

    app = QtWidgets.QApplication.instance()
    if app is None:
        app = QtWidgets.QApplication(sys.argv[:1])
        app.setApplicationName("vislight")
        app.setOrganizationName("vislight")
    return app


def make_window(left: str | None = None, right: str | None = None, mesh: str | None = None,
                session: str | None = None, plugins: Sequence[str] = (), **kwargs):
    """Create the main window with the command line's choices applied.

    Raises the user error (unknown model, unreadable mesh or session) before
    showing anything.
    """
    from ..models import default_registry
    from ..session import Session
    from .qt_main_window import QtMainWindow

    _application()
    registry = kwargs.pop("registry", None) or default_registry()
    s = Session.load(session, registry) if session else Session()
    win = QtMainWindow(registry, plugin_dirs=plugins, **kwargs)
    if left:
        s.left.model = registry.get(left).name
        s.left.params = {}
    if right:
        s.right.model = registry.get(right).name
        s.right.params = {}
    if mesh:
        s.mesh = mesh
        s.camera = None
    try:
        win.apply_session(s)
    except Exception:
        win.close()
        raise
    if session:
        win.session_path = Path(session)
    return win


def run_app(left=None, right=None, mesh=None, session=None, screenshot=None, plugins=()) -> int:
    """Open the window; with ``screenshot``, save the window as PNG and exit."""
    app = _application()
    win = make_window(left, right, mesh, session, plugins)
    if screenshot:
        win.resize(1500, 860)
    win.show()
    if screenshot:
        for _ in range(5):
            app.processEvents()
        win.set_view(win.left.preset) if not (session and win.session.camera) else win._render_now_all()
        app.processEvents()
        out = win.save_window_image(screenshot)
        print(f"wrote {out}")
        win.close()
        return 0
    return app.exec()
