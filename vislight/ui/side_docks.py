"""Where the BRDF plots and the cost panel open: tabs beside the scene panel.

A dock below the views took their height: on a 1366 x 768 screen the BRDF dock left each view
200 px and its polar plot 150 px, the cost panel showed only its table's header (issue 23).
Beside the scene panel they take the height of the window and leave the views theirs, at
every screen size alike. Opening one (its menu action, as a person does) shows its tab in
front and widens the dock area to :data:`PANEL_WIDTH` -- at most :data:`MOST_OF_WINDOW` of
the window, the views keep the rest; going back to the scene tab keeps that width. Each can
still be dragged out to float or to another side, and the layout is saved as every dock's is
(:func:`vislight.ui.menus.save_settings`).
"""

from __future__ import annotations

from qtpy import QtCore

__all__ = ["PANEL_WIDTH", "MOST_OF_WINDOW", "arrange", "bring_forward"]

#: The dock area's width while the BRDF plots or the cost panel is shown in it: the 3D lobe
#: and the polar plot at least 250 px, the cost plot at least 300 px tall at its aspect.
PANEL_WIDTH = 480
#: The most of the window's width the dock area takes when one of them opens.
MOST_OF_WINDOW = 0.42


def arrange(win) -> None:
    """Put ``win``'s cost and BRDF docks in tabs beside its scene dock, hidden, the scene in
    front; opening either brings it forward (:func:`bring_forward`)."""
    for dock in (win.cost_dock, win.brdf_dock):
        win.tabifyDockWidget(win.scene_dock, dock)
        dock.hide()
        # (triggered after the action has shown the dock: the panel is built as it comes forward)
        dock.toggleViewAction().triggered.connect(lambda on, d=dock: on and bring_forward(win, d))
    win.scene_dock.raise_()


def bring_forward(win, dock) -> None:
    """Show ``dock``'s tab in front and give its area :data:`PANEL_WIDTH` (at most
    :data:`MOST_OF_WINDOW` of the window; never narrower than it is)."""
    if dock.isHidden():
        return
    dock.raise_()
    if dock.isFloating():
        return
    want = min(PANEL_WIDTH, int(MOST_OF_WINDOW * win.width()))
    if dock.width() < want:
        win.resizeDocks([dock], [want], QtCore.Qt.Horizontal)
