"""``vislight`` with no command: the desktop app (Qt, imported only when it runs)."""

from __future__ import annotations

import argparse
from pathlib import Path

from vislight.cli.errors import CliError
from vislight.cli.outputs import output_file
from vislight.models.guard import set_timeout
from vislight.scene.document import DISPLAY_TRANSFORMS

__all__ = ["add_options", "run"]


def add_options(parser: argparse.ArgumentParser) -> None:
    """Add the app's options (``--left``, ``--right``, ``--mesh``, ...) to the top-level parser."""
    app = parser.add_argument_group("the desktop app (no COMMAND)")
    app.add_argument("--left", metavar="MODEL", help="model of the left view (default: lambert)")
    app.add_argument(
        "--right", metavar="MODEL", help="model of the right view (default: oren-nayar)"
    )
    app.add_argument(
        "--mesh",
        metavar="NAME|PATH",
        dest="app_mesh",
        help="object to open: a built-in name or a mesh file (default: torus)",
    )
    app.add_argument("--session", metavar="FILE", help="open a saved session (TOML)")
    app.add_argument(
        "--screenshot",
        metavar="FILE.png",
        help="save the window as PNG, at the size it opens with on this screen, and exit "
        "(for scripts and documentation); the views as they show it, through --display",
    )
    app.add_argument(
        "--screenshot-views",
        metavar="PREFIX",
        help="save PREFIX-left.png and PREFIX-right.png, each view exactly as shown on screen at "
        "its on-screen size, and exit (with --screenshot: both)",
    )
    app.add_argument(
        "--display",
        choices=DISPLAY_TRANSFORMS,
        default=None,
        help="the views' display transform (View > Display): srgb (the sRGB curve), linear "
        "(clamped only) or filmic (ACES, then sRGB); default: the session's, else srgb",
    )
    app.add_argument(
        "--difference",
        action="store_true",
        help="start in difference mode (the right view shows |left - right|)",
    )
    app.add_argument(
        "--script",
        metavar="FILE.py",
        help="run a Python file once the window has drawn, with window, app (the AppModel), "
        "wait(seconds), shot(path) and quit() in its namespace; the app exits when it ends "
        "(status 1 and its traceback on an error; with --screenshot: the window as it left it)",
    )
    app.add_argument(
        "--script-args",
        nargs=argparse.REMAINDER,
        default=[],
        metavar="ARG",
        help="the rest of the command line goes to the script's sys.argv (after FILE.py)",
    )


def run(args: argparse.Namespace) -> int:
    """Open the desktop app; returns its exit status."""
    # Checked before the window opens: a bad --screenshot costs no start-up, leaves no file.
    output_file(args.screenshot, "--screenshot")
    _check_script(args)
    from vislight.ui.launch import NoDisplayError, run_app  # Qt: only when the app runs

    set_timeout(args.plugin_timeout)  # --plugin-timeout, before the app imports plugins

    try:
        return run_app(
            args.left,
            args.right,
            args.app_mesh,
            args.session,
            args.screenshot,
            args.plugins,
            argv=args.argv,
            screenshot_views=args.screenshot_views,
            difference=args.difference,
            script=args.script,
            script_args=args.script_args,
            display=args.display,
        )
    except NoDisplayError as exc:
        raise CliError(str(exc)) from None


def _check_script(args: argparse.Namespace) -> None:
    """``--script`` names a readable file; ``--script-args`` come with a ``--script``."""
    if args.script_args and not args.script:
        raise CliError("--script-args: no --script to pass them to")
    if args.script is None:
        return
    path = Path(args.script)
    if not path.is_file():
        raise CliError(f"--script {args.script}: no such file")
    try:
        path.open("rb").close()
    except OSError as exc:
        raise CliError(f"--script {args.script}: cannot be read ({exc.strerror})") from None
