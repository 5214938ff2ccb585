"""Open the BRDF dock on its theta_h/theta_d slice tab and save the window as PNG.

Run it in the window (it needs the names ``vislight --script`` gives it)::

    vislight --left phong --right ward --script examples/scripts/brdf_slice.py --script-args x.png

Its one argument is where the picture goes (default ``brdf-slice.png``). The models' names are
read from ``app``, the window's ``AppModel``, whose methods are the user's actions.
"""

# window, app, wait, shot and quit are the names vislight --script gives the script:
# ruff: noqa: F821
import sys

out = sys.argv[1] if len(sys.argv) > 1 else "brdf-slice.png"
window.action_brdf.trigger()  # View > BRDF plots, as a person opens it
wait(1)  # the dock builds its plots
panel = window.brdf_panel
panel.tabs.setCurrentWidget(panel.slice)
wait(2)  # the slice is computed and drawn
print(f"left {app.scene.subject.model}, right {app.scene.views.right.model}")
print(f"wrote {shot(out)}")
quit()
