"""``vislight --script FILE.py``: a Python file run in the open window, as ParaView's
``--script`` and Blender's ``--python`` run theirs.

The script runs once the window has drawn, on the GUI thread, with these names besides
Python's own:

``window``
    The main window (:class:`~vislight.ui.main_window.QtMainWindow`): its menus' actions,
    docks and panels, found as a person finds them (by their text).
``app``
    The window's :class:`~vislight.app.state.AppModel`: every user action is one of its
    methods (``app.set_model("left", "phong")``, ``app.set_background((1, 0, 0))``, ...).
``wait(seconds)``
    Let the window work for ``seconds`` (the event loop runs: views redraw, environments
    accumulate, jobs report).
``shot(path)``
    Save the window as shown, as PNG (the grab of ``--screenshot``); returns the path.
``quit(status=0)``
    End the script and the app with exit status ``status``.

``sys.argv`` is ``[FILE] + --script-args`` while it runs, and the script's folder is first on
``sys.path``. The script ending (or calling ``quit()``) closes the window: the app's exit
status is 0, or ``quit``'s. An exception in the script prints its traceback on stderr and
exits with status 1; ``sys.exit(n)`` exits with ``n`` as Python does.
"""

from __future__ import annotations

import sys
import traceback
from collections.abc import Sequence
from pathlib import Path
from types import CodeType

from qtpy import QtCore

from vislight.ui.shots import save_window_image

__all__ = ["ScriptQuit", "load_script", "run_script", "script_namespace"]


class ScriptQuit(BaseException):
    """Raised by the script's ``quit()``: the script ends here, with ``status``.

    A ``BaseException``, as ``SystemExit`` is, so that a script's ``except Exception``
    does not swallow it.
    """

    def __init__(self, status: int = 0) -> None:
        super().__init__(status)
        self.status = status


def load_script(path: str | Path) -> CodeType:
    """Read and compile the script (before the window opens: a bad file costs no start-up).

    Raises
    ------
    OSError
        The file cannot be read.
    SyntaxError
        It is not valid Python.
    """
    path = Path(path)
    source = path.read_bytes()
    return compile(source, str(path), "exec", dont_inherit=True)


def wait(seconds: float) -> None:
    """Run the event loop for ``seconds`` (at least one turn of it)."""
    loop = QtCore.QEventLoop()
    QtCore.QTimer.singleShot(max(0, round(float(seconds) * 1000)), loop.quit)
    loop.exec()


def script_namespace(win, path: str | Path) -> dict:
    """The script's globals: ``window``, ``app``, ``wait``, ``shot``, ``quit``."""

    def shot(out: str | Path) -> Path:
        """Save the window as shown (the grab of ``--screenshot``) as PNG; the path."""
        return save_window_image(win, out)

    def quit(status: int = 0) -> None:  # the script's quit(), not the builtin
        """End the script, and with it the app, with exit status ``status``."""
        raise ScriptQuit(int(status))

    return {
        "__name__": "__main__",
        "__file__": str(path),
        "__builtins__": __builtins__,
        "window": win,
        "app": win.model,
        "wait": wait,
        "shot": shot,
        "quit": quit,
    }


def _exit_status(exc: SystemExit) -> int:
    """The status ``sys.exit(code)`` gives in Python: None 0, an int itself, else printed, 1."""
    if exc.code is None:
        return 0
    if isinstance(exc.code, int):
        return exc.code
    print(exc.code, file=sys.stderr)
    return 1


def run_script(win, code: CodeType, path: str | Path, args: Sequence[str] = ()) -> int:
    """Run the compiled script in ``win``; its exit status (the window is left to the caller).

    An exception is printed on stderr with the script's own frames (none of vislight's
    above them) and gives status 1.
    """
    saved_argv, saved_path = sys.argv, list(sys.path)
    sys.argv = [str(path), *args]
    sys.path.insert(0, str(Path(path).resolve().parent))
    try:
        exec(code, script_namespace(win, path))
    except ScriptQuit as exc:
        return exc.status
    except SystemExit as exc:
        return _exit_status(exc)
    except BaseException as exc:  # any error of the script is reported
        tb = exc.__traceback__.tb_next if exc.__traceback__ is not None else None
        traceback.print_exception(type(exc), exc, tb, file=sys.stderr)
        return 1
    finally:
        sys.argv, sys.path[:] = saved_argv, saved_path
    return 0
