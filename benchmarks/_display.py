"""What the benchmarks that open Qt windows share: a display, Xvfb's where there is none."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

#: Set in the child that runs under Xvfb, so that it does not start Xvfb again.
CHILD = "VISLIGHT_BENCH_UNDER_XVFB"


def rerun_under_xvfb(screen: str = "1920x1200x24") -> int | None:
    """Without a display, run this script again under ``xvfb-run`` and return its exit status;
    with one (or in that child), None: go on here."""
    if os.environ.get("DISPLAY") or os.environ.get(CHILD):
        return None
    xvfb = shutil.which("xvfb-run")
    if xvfb is None:
        print("no display and no xvfb-run", file=sys.stderr)
        return 1
    cmd = [xvfb, "-a", "-s", f"-screen 0 {screen}", sys.executable, *sys.argv]
    return subprocess.call(cmd, env=dict(os.environ, **{CHILD: "1"}))
