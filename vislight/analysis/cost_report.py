"""The cost study's outputs: its table, each model's shading cost with its interval, the plot."""

from __future__ import annotations

import io
import math
import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from vislight.analysis.cost import ModelCost, StudyResult
from vislight.files import atomic_write

__all__ = [
    "format_table",
    "format_ns",
    "format_net",
    "format_ops",
    "ended_by_line",
    "pareto_front",
    "write_plot",
    "COSTS",
]

#: The plot's x-axes: ms per frame, or the weighted instruction count.
COSTS = ("time", "ops")
#: What ended the reference's sampling, in words (:attr:`ReferenceResult.ended_by`).
ENDED_BY = {
    "noise": "its noise fell below a quarter of the smallest model error",
    "budget": "the time budget (--reference-budget) was spent",
    "target": "its estimated error reached --target-error",
    "spp": "it reached its samples-per-pixel cap (--spp; no refinement)",
    "exact": "it is exact (no noise)",
}


def _fmt_params(m: ModelCost) -> str:
    parts = []
    for k, v in m.params.items():
        parts.append(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}")
    for k, v in m.material.items():
        parts.append(
            f"{k}={np.mean(v):.3g}"
            if np.ptp(v) < 1e-3
            else f"{k}=" + ",".join(f"{c:.3g}" for c in v)
        )
    return " ".join(parts)


def format_ns(m: ModelCost) -> str:
    """A model's shading cost per pixel with its 95 % interval, or "below noise"."""
    lo, hi = m.ns_per_pixel_ci
    if m.below_noise:  # the interval's top can be under 0 too: no negative time is shown
        return f"below noise (< {hi:.1f})" if hi > 0 else "below noise"
    return f"{m.ns_per_pixel:.1f} [{lo:.1f}, {hi:.1f}]"


def format_net(m: ModelCost) -> str:
    """A model's error net of the reference's noise with its 95 % interval."""
    lo, hi = m.rel_rmse_net_ci
    if not math.isfinite(m.rel_rmse_net):
        return "-"
    if lo == hi:
        return f"{m.rel_rmse_net:.2%}"
    return f"{m.rel_rmse_net:.2%} [{lo:.2%}, {hi:.2%}]"


def format_ops(ops: dict | None) -> str:
    """The weighted instruction count (FMA equivalents), or "-" without the tools."""
    return "-" if not ops else f"{ops['weighted']:.0f}"


def ended_by_line(result: StudyResult) -> str:
    """The line saying the reference's noise and what ended its sampling."""
    ref = result.reference
    why = ENDED_BY.get(ref.ended_by, ref.ended_by)
    return (
        f"reference noise over the object {result.reference_noise():.2%} at {ref.spp} spp; "
        f"sampling ended: {why}"
    )


def format_table(result: StudyResult) -> str:
    """The study as a text table (the rows of ``vislight cost``)."""
    ref = result.reference
    sampling = (
        f"{ref.spp} spp, estimated error {ref.estimated_error:.2%}"
        if ref.variant != "exact"
        else "no sampling"
    )
    lines = [
        f"device: {result.device}",
        f"reference: {result.preset}, {ref.integrator}, {ref.variant}, {sampling}"
        f"{' (cached)' if ref.cached else f', {ref.seconds:.1f} s'}",
        ended_by_line(result),
        f"{result.size[0]}x{result.size[1]}, {result.shaded_pixels} shaded pixels, flat baseline "
        f"{result.baseline_ms:.2f} ms/frame",
        "",
    ]
    head = (
        "model",
        "fitted parameters",
        "ms/frame",
        "ns/pixel [95 %]",
        "x Lambert",
        "ops",
        "image err",
        "net of ref noise [95 %]",
        "BRDF err",
    )
    both = any(m.fit != "brdf" for m in result.models)
    rows = [head]
    for m in result.models:
        rows.append(
            (
                f"{m.name} ({m.fit} fit)" if both else m.name,
                _fmt_params(m),
                f"{m.ms_per_frame:.2f}",
                format_ns(m),
                "-" if m.ratio_to_lambert is None else f"{m.ratio_to_lambert:.2f}",
                format_ops(m.ops),
                f"{m.rel_rmse:.2%}",
                format_net(m),
                f"{m.brdf_l2:.4f}",
            )
        )
    widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
    for j, r in enumerate(rows):
        lines.append(
            "  ".join(
                c.ljust(w) if i < 2 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths))
            )
        )
        if j == 0:
            lines.append("  ".join("-" * w for w in widths))
    if result.environment is not None:
        lines += _environment_lines(result)
    return "\n".join(lines)


def _environment_lines(result: StudyResult) -> list[str]:
    """The environment, each Monte Carlo model's samples-per-pixel rows and the reference's own
    convergence (only in a study with an environment)."""
    env = result.environment
    lines = [
        "",
        f"environment: {env['label']}, intensity {env['intensity']:g}, rotated "
        f"{env['rotate']:g} degrees; Monte Carlo models at {env['samples']} samples per pixel",
    ]
    if result.samples:
        lines.append("samples per pixel (one frame of that many):")
        lines.append(
            f"  {'model':<24} {'spp':>5} {'ms/frame':>10} {'image err':>10} {'net err':>10}"
        )
        for row in result.samples:
            net = row.get("rel_rmse_net")
            lines.append(
                f"  {row['model']:<24} {row['spp']:>5} {row['ms_per_frame']:>10.2f} "
                f"{row['rel_rmse']:>10.2%} {'-' if net is None else f'{net:.2%}':>10}"
            )
    history = result.reference.history
    if history:
        lines.append(
            "reference convergence: "
            + ", ".join(
                f"{h['spp']} spp {h['estimated_error']:.2%} {h['seconds']:.1f} s" for h in history
            )
        )
    return lines


def pareto_front(points: Sequence[tuple[float, float]]) -> list[int]:
    """Indices of the points no other point beats in both time and error, by increasing time."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def write_plot(result: StudyResult | dict, path: str | Path, cost: str = "time") -> Path:
    """The Pareto plot: ms/frame (``cost="ops"``: the weighted instruction count) against
    relative RMSE, log axes, one labelled point per model, the reference's own error against its
    render time (spp doubling; on the time axis only), its noise floor and the Pareto front.

    ``result`` is a :class:`StudyResult` or its JSON report (:meth:`StudyResult.to_json`). On
    the ops axis a model without counts (the tools missing) is left out; with none at all the
    plot is by time.
    """
    if cost not in COSTS:
        raise ValueError(f"unknown cost {cost!r} (costs: {', '.join(COSTS)})")
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    doc = result.to_json() if isinstance(result, StudyResult) else result
    models = doc["models"]
    ref = doc["reference"]
    if cost == "ops":
        models = [m for m in models if m.get("ops")]
        if not models:  # no counts (the tools are missing): by time
            cost, models = "time", doc["models"]
    fig = Figure(figsize=(8, 5.5), dpi=110)
    ax = fig.add_subplot(1, 1, 1)
    pts = [(_cost_of(m, cost), max(m["rel_rmse"] or 0.0, 1e-6)) for m in models]
    _plot_models(ax, models, pts, with_ci=cost == "time")
    label_ys = _label_models(ax, models, pts)
    _plot_front(ax, pts)
    hy = _plot_reference(ax, ref) if cost == "time" else []
    hy += _plot_noise_floor(ax, ref)
    ax.set_xscale("log")
    ax.set_yscale("log")
    tops = [p[1] for p in pts] + label_ys + hy
    if tops:
        ax.set_ylim(top=max(tops) * 2.5)  # room for the label column below the title
        ax.set_ylim(bottom=min([p[1] for p in pts] + hy) / 2.0)  # points and floor off the edge
    ax.set_xlabel(
        "time per frame [ms]"
        if cost == "time"
        else "weighted instructions of the fragment shader [FMA equivalents]"
    )
    ax.set_ylabel("relative RMSE vs converged reference")
    size = doc.get("size", ["?", "?"])
    ax.set_title(
        f"What accuracy costs: {size[0]}x{size[1]}, reference {ref['preset']}, on {doc['device']}",
        fontsize=9,
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    with warnings.catch_warnings():
        warnings.simplefilter(
            "ignore", UserWarning
        )  # labels far outside a tiny plot: keep the figure as it is
        fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return atomic_write(path, buf.getvalue())


def _cost_of(m: dict, cost: str) -> float:
    """A model's x: its ms per frame or its weighted instruction count."""
    return m["ms_per_frame"] if cost == "time" else max(float(m["ops"]["weighted"]), 1.0)


def _plot_noise_floor(ax, ref: dict) -> list[float]:
    """The reference's noise over the object as a horizontal line (none when exact)."""
    noise = ref.get("noise")
    if not noise:
        return []
    ax.axhline(
        noise,
        color="tab:red",
        ls=":",
        lw=1.2,
        zorder=1,
        label=f"reference noise floor ({noise:.2%}, {ref.get('spp', '?')} spp)",
    )
    return [noise]


def _plot_models(
    ax, models: list[dict], pts: list[tuple[float, float]], with_ci: bool = True
) -> None:
    """One point per model at ``pts`` (cost, error), with its time's 95 % interval."""
    ax.scatter(
        [p[0] for p in pts],
        [p[1] for p in pts],
        color="tab:blue",
        zorder=3,
        label="local models (fitted)",
    )
    ci = [m.get("ms_per_frame_ci") for m in models]
    if with_ci and all(c for c in ci):  # the 95 % interval of each time
        ax.errorbar(
            [p[0] for p in pts],
            [p[1] for p in pts],
            xerr=[[max(p[0] - c[0], 0.0) for p, c in zip(pts, ci)],
                  [max(c[1] - p[0], 0.0) for p, c in zip(pts, ci)]],
            fmt="none", ecolor="tab:blue", elinewidth=1, capsize=2, alpha=0.7, zorder=3,
        )  # fmt: skip


def _label_models(ax, models: list[dict], pts: list[tuple[float, float]]) -> list[float]:
    """Each model's name in a column to the right of the points; the labels' heights."""
    # Spread in log(error) so that close points stay readable.
    order = sorted(range(len(pts)), key=lambda i: pts[i][1])
    ys, last = {}, None
    for i in order:
        y = pts[i][1] if last is None else max(pts[i][1], last * 1.22)
        ys[i] = last = y
    shift = (math.log(last) - math.log(pts[order[-1]][1])) / 2 if order else 0.0
    xmax = max(p[0] for p in pts) if pts else 1.0
    for i in order:
        ax.annotate(
            models[i]["name"],
            pts[i],
            xytext=(xmax * 2.2, ys[i] * math.exp(-shift)),
            fontsize=8,
            va="center",
            arrowprops={"arrowstyle": "-", "color": "0.6", "lw": 0.6},
        )
    return [ys[i] * math.exp(-shift) for i in order]


def _plot_front(ax, pts: list[tuple[float, float]]) -> None:
    """The Pareto front of ``pts`` as a staircase."""
    front = pareto_front(pts)
    if front:
        fx = [pts[i][0] for i in front]
        fy = [pts[i][1] for i in front]
        sx, sy = [fx[0]], [fy[0]]
        for x, y in zip(fx[1:], fy[1:]):
            sx += [x, x]
            sy += [sy[-1], y]
        ax.plot(sx, sy, color="tab:green", lw=1.5, ls="--", zorder=2, label="Pareto front")


def _plot_reference(ax, ref: dict) -> list[float]:
    """The reference's estimated error against its render time, one point per spp doubling;
    the points' errors (none for a reference without history)."""
    hist = [h for h in ref.get("history", []) if h["estimated_error"] > 0 and h["seconds"] > 0]
    if not hist:
        return []
    hx = [h["seconds"] * 1000.0 for h in hist]
    hy = [h["estimated_error"] for h in hist]
    ax.plot(
        hx,
        hy,
        "o-",
        color="tab:red",
        ms=4,
        zorder=3,
        label=f"reference ({ref['preset']}, {ref.get('variant', 'mitsuba')}): "
        "estimated error vs render time",
    )
    for h, x, y in zip(hist, hx, hy):
        ax.annotate(
            f"{h['spp']} spp",
            (x, y),
            textcoords="offset points",
            xytext=(4, -10),
            fontsize=7,
            color="tab:red",
        )
    return hy
