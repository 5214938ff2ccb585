"""``vislight --help`` and the parser import no Qt, VTK/pyvista, Mitsuba or matplotlib."""

from __future__ import annotations

import subprocess
import sys

HEAVY = ("vtkmodules", "vtk", "pyvista", "pyvistaqt", "PySide6", "qtpy", "mitsuba", "matplotlib")

PROBE = f"""
import sys
from vislight.cli import build_parser, main
for argv in (["--help"], ["render", "--help"], ["check", "--help"], ["scene", "info", "--help"]):
    try:
        main(argv)
    except SystemExit:
        pass
heavy = sorted(m for m in sys.modules if m.split(".")[0] in {HEAVY!r})
print("heavy modules:", ",".join(heavy))
"""


def test_help_imports_nothing_heavy():
    proc = subprocess.run(
        [sys.executable, "-c", PROBE], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[-1] == "heavy modules: ", proc.stdout.splitlines()[-1]
