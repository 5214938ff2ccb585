"""What the benchmarks share: medians with bootstrap 95 % intervals, paired ratios, the device.

Every benchmark times its configurations interleaved (round ``k`` of every
configuration in the same pass), so two configurations compare round by round:
:func:`paired_ratio` is the median of the per-round ratios with its interval,
and a ratio whose interval holds 1 is inside the noise (:func:`verdict`).
"""

from __future__ import annotations

import math
import re
import subprocess

import numpy as np

from vislight.analysis.cost import median_interval

__all__ = ["median_ci", "paired_ratio", "verdict", "fmt_ci", "mesa_version", "icosphere"]


def median_ci(samples) -> dict:
    """``{"median", "ci"}`` of ``samples`` (bootstrap 95 % interval of the median)."""
    x = np.asarray(samples, dtype=float)
    lo, hi = median_interval(x)
    return {"median": float(np.median(x)), "ci": [lo, hi]}


def paired_ratio(a, b) -> dict:
    """The median over rounds of ``a[k] / b[k]`` with its 95 % interval."""
    r = np.asarray(a, dtype=float) / np.asarray(b, dtype=float)
    return median_ci(r)


def verdict(ratio: dict, goal: float) -> str:
    """``meets`` (the whole interval at or under ``goal``), ``likely`` (the median under it),
    ``over``; ``noise`` where the interval holds 1 and the median is over the goal."""
    lo, hi = ratio["ci"]
    if hi <= goal:
        return "meets"
    if ratio["median"] <= goal:
        return "likely"
    return "noise" if lo <= 1.0 else "over"


def fmt_ci(d: dict, digits: int = 2, unit: str = "") -> str:
    lo, hi = d["ci"]
    f = f"{{:.{digits}f}}"
    return f"{f.format(d['median'])}{unit} [{f.format(lo)}, {f.format(hi)}]"


def mesa_version(window=None) -> str:
    """The OpenGL renderer and version strings (Mesa and LLVM on llvmpipe)."""
    caps = ""
    if window is not None:
        caps = window.ReportCapabilities() or ""
    else:
        try:
            caps = subprocess.run(
                ["glxinfo", "-B"], capture_output=True, text=True, timeout=20
            ).stdout
        except (OSError, subprocess.SubprocessError):
            caps = ""
    renderer = re.search(r"renderer string:\s*(.+)", caps)
    version = re.search(r"OpenGL version string:\s*(.+)", caps)
    parts = [m.group(1).strip() for m in (renderer, version) if m]
    return "; ".join(parts) if parts else "unknown"


def icosphere(nsub: int):
    """A unit icosphere of ``20 * 4**nsub`` triangles with exact normals (no texture
    coordinates are used: nothing samples them)."""
    import pyvista as pv

    from vislight.render.meshes import from_arrays

    s = pv.Icosphere(radius=1.0, nsub=nsub)
    pts = np.asarray(s.points, dtype=np.float64)
    faces = s.regular_faces
    n = pts / np.linalg.norm(pts, axis=1, keepdims=True)
    assert len(faces) == 20 * 4**nsub and math.isclose(np.linalg.norm(pts[0]), 1.0, rel_tol=1e-5)
    return from_arrays(pts, faces, n, np.zeros((len(pts), 2)))
