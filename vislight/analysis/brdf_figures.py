"""Matplotlib figures of the BRDF plots (``vislight plot`` and the README picture).

Each ``draw_*`` function draws one kind into a given axes, one entry per BRDF, in the
colours given (:data:`vislight.analysis.brdf_plots.VIEW_COLOURS`, the app's views'
colours); :func:`figure` makes a one-plot figure and :func:`write_figure` writes it as a
PNG atomically (:func:`vislight.files.atomic_write`). Matplotlib is imported only when a
figure is made, with the Agg back end (no display needed).
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from vislight.analysis.brdf_albedo import Albedo
from vislight.analysis.brdf_plots import (
    VIEW_COLOURS,
    Curve,
    Lobe,
    Slice,
    channel,
    lobe_points,
    shown,
    slice_levels,
)
from vislight.files import atomic_write

__all__ = [
    "COLOURS",
    "value_label",
    "draw_polar",
    "draw_albedo",
    "draw_theta_h",
    "draw_slice",
    "draw_lobe",
    "figure",
    "write_figure",
]

#: The colours of the first and second BRDF drawn (left and right view).
COLOURS = (VIEW_COLOURS["left"], VIEW_COLOURS["right"])


def value_label(which: str, log: bool, times_cos: bool) -> str:
    """The axis label of what is plotted."""
    x = "f cos \u03b8\u1d62" if times_cos else "f"
    x = f"log\u2081\u2080({x} + 1)" if log else f"{x} (1/sr)"
    return f"{x}, {which}"


def _labelled(curves) -> list[str]:
    return [getattr(c, "label", "") or f"BRDF {i + 1}" for i, c in enumerate(curves)]


def draw_polar(ax, curves: Sequence[Curve], theta_in_deg: float, which="luminance",
               log=False, times_cos=False, colours=COLOURS) -> None:  # fmt: skip
    """The polar plot in the plane of incidence on a matplotlib polar ``ax``: ``theta_o``
    clockwise from the normal (up), the light's side on the left, its direction and the
    mirror direction as grey lines."""
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)
    ax.set_thetamin(-90)
    ax.set_thetamax(90)
    top = 0.0
    for c, colour, name in zip(curves, colours, _labelled(curves)):
        r = shown(c.values, which, log, c.cos_in if times_cos else None)
        ax.plot(np.radians(c.x_deg), r, color=colour, lw=1.6, label=name)
        top = max(top, float(np.max(r)))
    top = top * 1.08 or 1.0
    t = math.radians(theta_in_deg)
    ax.plot([-t, -t], [0, top], color="0.45", lw=1.0)
    ax.annotate("light", (-t, top), color="0.35", fontsize=8, ha="center")
    ax.plot([t, t], [0, top], color="0.6", lw=0.8, ls="--")
    ax.set_ylim(0, top)
    from matplotlib.ticker import MaxNLocator

    ax.yaxis.set_major_locator(MaxNLocator(3))
    ax.tick_params(axis="y", labelsize=7)
    ax.set_title(f"polar, \u03b8\u1d62 = {theta_in_deg:g}\u00b0", fontsize=10)
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, -0.12), fontsize=8, frameon=False,
              ncol=2)  # fmt: skip


def draw_albedo(ax, results: Sequence[Albedo], which="luminance", colours=COLOURS) -> None:
    """Albedo against the incident angle with 2-standard-error bars; 1 dotted."""
    for a, colour, name in zip(results, colours, _labelled(results)):
        y = channel(a.albedo, which)
        e = channel(a.stderr, which)  # for luminance an upper bound (the errors' weighted sum)
        ax.errorbar(a.theta_in_deg, y, yerr=2 * e, color=colour, marker="o", ms=3, lw=1.4,
                    capsize=2, label=name)  # fmt: skip
    ax.axhline(1.0, color="0.6", lw=0.8, ls=":")
    ax.set_xlim(0, 90)
    ax.set_xlabel("\u03b8\u1d62 (degrees)")
    ax.set_ylabel(f"albedo \u222b f cos \u03b8\u2092 d\u03c9, {which}")
    ax.set_title("albedo (bars: 2 standard errors)", fontsize=10)
    ax.legend(fontsize=8, frameon=False)


def draw_theta_h(ax, curves: Sequence[Curve], theta_d_deg: float, which="luminance",
                 log=False, times_cos=False, colours=COLOURS) -> None:  # fmt: skip
    """The BRDF against ``theta_h`` at fixed ``theta_d`` (``phi_d = 90``)."""
    for c, colour, name in zip(curves, colours, _labelled(curves)):
        ax.plot(c.x_deg, shown(c.values, which, log, c.cos_in if times_cos else None),
                color=colour, lw=1.6, label=name)  # fmt: skip
    ax.set_xlim(0, 90)
    ax.set_xlabel("\u03b8\u2095 (degrees)")
    ax.set_ylabel(value_label(which, log, times_cos))
    ax.set_title(
        f"\u03b8\u2095 at \u03b8d = {theta_d_deg:g}\u00b0, \u03c6d = 90\u00b0", fontsize=10
    )
    ax.legend(fontsize=8, frameon=False)


def draw_slice(ax, sl: Slice, which="luminance", log=False, times_cos=False, title=None,
               cmap="magma", vmin=None, vmax=None, values=None):  # fmt: skip
    """The theta_h/theta_d image slice (``values`` overrides what is shown, e.g. a
    difference); returns the image for a colour bar."""
    x = (
        values
        if values is not None
        else shown(sl.values, which, log, sl.cos_in if times_cos else None)
    )
    im = ax.imshow(x, origin="lower", extent=(0, 90, 0, 90), cmap=cmap, vmin=vmin, vmax=vmax,
                   aspect="equal", interpolation="nearest")  # fmt: skip
    ax.set_xlabel("\u03b8\u2095 (degrees)")
    ax.set_ylabel("\u03b8d (degrees)")
    ax.set_title(title or sl.label, fontsize=10)
    return im


def draw_lobe(ax, lobes: Sequence[Lobe], which="luminance", log=False, times_cos=False,
              colours=COLOURS) -> None:  # fmt: skip
    """The 3D lobes on a matplotlib 3D ``ax``: each geodesic hemisphere's vertices moved
    outward by the shown value, as a translucent surface; the light's direction grey."""
    top = 1e-12
    for lb, colour, name in zip(lobes, colours, _labelled(lobes)):
        p = lobe_points(lb, which, log, times_cos)
        ax.plot_trisurf(p[:, 0], p[:, 1], p[:, 2], triangles=lb.triangles, color=colour,
                        alpha=0.45, linewidth=0.1, edgecolor=colour, label=name)  # fmt: skip
        top = max(top, float(np.max(np.abs(p))))
    if lobes:
        l = lobes[0].l * top
        ax.plot([0, l[0]], [0, l[1]], [0, l[2]], color="0.3", lw=1.5)
    ax.set_xlim(-top, top)
    ax.set_ylim(-top, top)
    ax.set_zlim(0, top)
    ax.set_box_aspect((2, 2, 1))
    ax.view_init(elev=18, azim=-90)
    ax.set_title(f"3D lobe, \u03b8\u1d62 = {lobes[0].theta_in_deg:g}\u00b0" if lobes else "3D lobe",
                 fontsize=10)  # fmt: skip
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_zticks([])


def figure(kind: str, results: Sequence, theta_in_deg: float = 45.0, which="luminance",
           log=False, times_cos=False, size=None):  # fmt: skip
    """A one-plot figure of ``kind`` (``polar``, ``albedo``, ``lobe``, ``slice``, ``theta-h``)
    for ``results`` (one per BRDF; the slice of two BRDFs adds their difference)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    if size is None:
        size = (11.0, 3.8) if kind == "slice" and len(results) == 2 else (6.4, 4.4)
    fig = Figure(figsize=size, dpi=110, layout="constrained")
    if kind == "polar":
        draw_polar(
            fig.add_subplot(projection="polar"), results, theta_in_deg, which, log, times_cos
        )
    elif kind == "albedo":
        draw_albedo(fig.add_subplot(), results, which)
    elif kind == "theta-h":
        draw_theta_h(fig.add_subplot(), results, theta_in_deg, which, log, times_cos)
    elif kind == "lobe":
        draw_lobe(fig.add_subplot(projection="3d"), results, which, log, times_cos)
    elif kind == "slice":
        _slices(fig, results, which, log, times_cos)
    else:
        raise ValueError(f"unknown plot kind {kind!r}")
    return fig


def _slices(fig, results: Sequence[Slice], which, log, times_cos) -> None:
    """One image per BRDF on a shared scale (up to the 95th percentile: grazing peaks would
    hide the rest), and the difference of two."""
    shown_ = [shown(s.values, which, log, s.cos_in if times_cos else None) for s in results]
    top, lim = slice_levels(shown_)
    axes = np.atleast_1d(fig.subplots(1, len(results) + (len(results) == 2)))
    im = None
    for ax, s, x in zip(axes, results, shown_):
        im = draw_slice(ax, s, title=s.label, values=x, vmin=0, vmax=top)
    label = value_label(which, log, times_cos) + " (to the 95th percentile)"
    fig.colorbar(im, ax=list(axes[: len(results)]), shrink=0.8, label=label)
    if len(results) == 2:
        diff = shown_[1] - shown_[0]
        title = f"{results[1].label} \u2212 {results[0].label}"
        im = draw_slice(axes[2], results[0], values=diff, cmap="RdBu_r", vmin=-lim, vmax=lim,
                        title=title)  # fmt: skip
        fig.colorbar(im, ax=axes[2], shrink=0.8)
    phi_d = results[0].phi_d_deg
    fig.suptitle(f"\u03b8\u2095/\u03b8d slice, \u03c6d = {phi_d:g}\u00b0", fontsize=10)


def write_figure(fig, path: str | Path) -> Path:
    """Write ``fig`` as a PNG, atomically."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return atomic_write(path, buf.getvalue())
