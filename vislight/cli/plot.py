"""``vislight plot``: BRDF plots of a model (and a second one to compare) as JSON and PNG.

``vislight plot --model M [--set K=V ...] --kind polar|albedo|lobe|slice|theta-h
[--theta-in DEG] [--phi-in DEG] [--compare M2 [--compare-set K=V ...]] [--samples N]
--json F.json --out F.png``

The numbers come from :mod:`vislight.analysis.brdf_plots` and
:mod:`vislight.analysis.brdf_albedo`, the pictures from :mod:`vislight.analysis.brdf_figures`
(the first model in the left view's colour, the second in the right view's). The JSON of
each kind (``brdf`` in 1/sr: a number when ``kd`` and ``ks`` are grey, else ``[r, g, b]``):

``polar``
    ``{"kind": "polar", "model", "params", "theta_in_deg", "samples": [{"theta_out_deg",
    "brdf"}]}``: the light at ``l = (-sin ti, 0, cos ti)``, the viewer at ``v = (sin to, 0,
    cos to)``, ``to`` from -90 to 90 in steps of 0.5 degrees (the mirror at ``to = +ti``).
``albedo``
    ``{"kind": "albedo", "model", "params", "samples": [{"theta_in_deg", "albedo",
    "stderr"}]}`` at 0, 5, ..., 85, 89 degrees; ``albedo = integral of f cos to``.
``lobe``
    ``"samples": [{"theta_out_deg", "phi_out_deg", "brdf"}]`` at the vertices of a geodesic
    hemisphere and its ``"triangles"`` (indices into ``samples``), with ``theta_in_deg``.
``slice``
    ``"samples": [{"theta_h_deg", "theta_d_deg", "brdf"}]`` on a 90 x 90 grid of cell
    centres, with ``phi_d_deg`` (90).
``theta-h``
    ``"samples": [{"theta_h_deg", "brdf"}]``, 0 to 90 in steps of 0.5, at ``theta_d_deg``
    (``--theta-in``) and ``phi_d_deg`` (90).

Every kind also has ``material`` (``kd``, ``ks``) and ``phi_in_deg``; with ``--compare``,
``compare`` holds the second model's ``model``, ``params``, ``material`` and ``samples``.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

import numpy as np

from vislight.analysis.brdf_albedo import albedo
from vislight.analysis.brdf_figures import figure, write_figure
from vislight.analysis.brdf_plots import (
    CHANNELS,
    Brdf,
    check_theta_in,
    lobe,
    polar,
    slice_grid,
    theta_h_curve,
)
from vislight.cli.errors import CliError
from vislight.cli.options import add_plugins_option, load_registry
from vislight.cli.outputs import PendingOutputs, json_text, output_file
from vislight.cli.values import split_sets

__all__ = ["KINDS", "add_parser", "run", "plot_document"]

KINDS = ("polar", "albedo", "lobe", "slice", "theta-h")
#: Outgoing directions per incident angle of ``--kind albedo`` (BRDF Explorer's default).
DEFAULT_SAMPLES = 2500
MAX_SAMPLES = 1_000_000
#: The lobe's geodesic hemisphere: 4 x 32^2 = 4,096 triangles.
LOBE_FREQUENCY = 32


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add ``vislight plot`` to the command line's subparsers."""
    p = subparsers.add_parser(
        "plot",
        help="BRDF plots of a model: polar, albedo, 3D lobe, theta_h/theta_d slice, theta_h",
        description="Plot a lighting model's BRDF (its NumPy twin, with the material's kd "
        "and ks) as JSON and PNG, optionally beside a second model's.",
    )
    p.add_argument("--model", required=True, metavar="M", help="lighting model")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="K=V",
        help="a parameter of the model or a material colour kd, ks (repeatable)",
    )
    p.add_argument("--kind", required=True, choices=KINDS, help="which plot")
    p.add_argument(
        "--theta-in",
        type=float,
        default=45.0,
        metavar="DEG",
        help="incident angle in [0, 90) degrees; theta_d for --kind theta-h (default: %(default)s)",
    )
    p.add_argument(
        "--phi-in",
        type=float,
        default=0.0,
        metavar="DEG",
        help="azimuth of the plane of incidence (anisotropic models; default: %(default)s)",
    )
    p.add_argument("--compare", metavar="M2", help="a second model, drawn beside the first")
    p.add_argument(
        "--compare-set",
        action="append",
        default=[],
        metavar="K=V",
        help="a parameter of the second model or its own kd, ks (repeatable; the material "
        "is otherwise the first model's)",
    )
    p.add_argument(
        "--samples",
        type=int,
        metavar="N",
        help=f"--kind albedo: outgoing directions per incident angle (default: "
        f"{DEFAULT_SAMPLES}, at most {MAX_SAMPLES})",
    )
    p.add_argument(
        "--channel",
        default="luminance",
        choices=CHANNELS,
        help="what the PNG shows of the RGB BRDF (default: %(default)s)",
    )
    p.add_argument("--log", action="store_true", help="PNG: plot log10(x + 1)")
    p.add_argument(
        "--times-cos",
        action="store_true",
        help="PNG: plot f cos theta_i (what a view renders / pi)",
    )
    p.add_argument("--json", metavar="F.json", help="write the sampled values as JSON")
    p.add_argument("--out", metavar="F.png", help="write the plot as PNG")
    add_plugins_option(p)
    return p


def _plain(value: Any) -> Any:
    if isinstance(value, (tuple, list, np.ndarray)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _brdf_value(rgb: np.ndarray, grey: bool):
    """A number for a grey material, else ``[r, g, b]`` (floats, JSON-ready)."""
    return float(rgb[0]) if grey else [float(c) for c in rgb]


def _samples(kind: str, result, grey: bool) -> list[dict]:
    if kind == "polar":
        return [
            {"theta_out_deg": float(t), "brdf": _brdf_value(f, grey)}
            for t, f in zip(result.x_deg, result.values)
        ]
    if kind == "theta-h":
        return [
            {"theta_h_deg": float(t), "brdf": _brdf_value(f, grey)}
            for t, f in zip(result.x_deg, result.values)
        ]
    if kind == "albedo":
        return [
            {
                "theta_in_deg": float(t),
                "albedo": _brdf_value(a, grey),
                "stderr": _brdf_value(e, grey),
            }
            for t, a, e in zip(result.theta_in_deg, result.albedo, result.stderr)
        ]
    if kind == "slice":
        return [
            {"theta_h_deg": float(th), "theta_d_deg": float(td), "brdf": _brdf_value(f, grey)}
            for i, td in enumerate(result.theta_d_deg)
            for th, f in zip(result.theta_h_deg, result.values[i])
        ]
    d = result.directions
    theta = np.degrees(np.arccos(np.clip(d[:, 2], -1.0, 1.0)))
    phi = np.degrees(np.arctan2(d[:, 1], d[:, 0])) % 360.0
    return [
        {"theta_out_deg": float(t), "phi_out_deg": float(p), "brdf": _brdf_value(f, grey)}
        for t, p, f in zip(theta, phi, result.values)
    ]


def compute(kind: str, brdf: Brdf, theta_in: float, phi_in: float, samples: int):
    """The result of one plot kind for one BRDF."""
    if kind == "polar":
        return polar(brdf, theta_in, phi_in)
    if kind == "albedo":
        return albedo(brdf, samples=samples, phi_in_deg=phi_in)
    if kind == "lobe":
        return lobe(brdf, theta_in, phi_in, LOBE_FREQUENCY)
    if kind == "slice":
        return slice_grid(brdf, 90, 90.0, phi_in)
    return theta_h_curve(brdf, theta_in, 90.0, phi_in)


def plot_document(kind: str, brdf: Brdf, result, theta_in: float, phi_in: float) -> dict:
    """The JSON document of one BRDF's result (see the module docstring)."""
    doc: dict[str, Any] = {
        "kind": kind,
        "model": brdf.model.name,
        "params": {k: _plain(v) for k, v in brdf.params.items()},
        "material": {"kd": list(brdf.kd), "ks": list(brdf.ks)},
    }
    if kind in ("polar", "lobe"):
        doc["theta_in_deg"] = theta_in
    if kind in ("slice", "theta-h"):
        doc["phi_d_deg"] = 90.0
    if kind == "theta-h":
        doc["theta_d_deg"] = theta_in
    doc["phi_in_deg"] = phi_in
    if kind == "albedo":
        doc["samples_per_angle"] = result.samples
        doc["replicates"] = result.replicates
    doc["samples"] = _samples(kind, result, brdf.grey)
    if kind == "lobe":
        doc["triangles"] = result.triangles.tolist()
    return doc


def run(args: argparse.Namespace) -> int:
    """Run ``vislight plot``; returns the exit status."""
    if not args.json and not args.out:
        raise CliError("plot: give --json F.json, --out F.png or both")
    if args.compare_set and not args.compare:
        raise CliError("--compare-set needs --compare M2")
    if args.samples is not None and args.kind != "albedo":
        raise CliError(f"--samples applies to --kind albedo only (got --kind {args.kind})")
    samples = DEFAULT_SAMPLES if args.samples is None else args.samples
    if not 100 <= samples <= MAX_SAMPLES:
        raise CliError(f"--samples must be between 100 and {MAX_SAMPLES}, got {samples}")
    try:
        theta_in = check_theta_in(args.theta_in)
    except ValueError:
        raise CliError(f"--theta-in must be in [0, 90) degrees, got {args.theta_in:g}") from None
    if not math.isfinite(args.phi_in):
        raise CliError(f"--phi-in must be a finite number of degrees, got {args.phi_in}")
    # Both outputs checked before any work, written both or neither once it is done.
    json_path = output_file(args.json, "--json")
    out_path = output_file(args.out, "--out")
    reg = load_registry(args)
    model = reg.get(args.model)
    params, material = split_sets(model, args.set)
    brdfs = [Brdf.of(model, params, material)]
    if args.compare:
        other = reg.get(args.compare)
        p2, m2 = split_sets(other, args.compare_set)
        brdfs.append(Brdf.of(other, p2, {**material, **m2}))
    results = [compute(args.kind, b, theta_in, args.phi_in, samples) for b in brdfs]
    outputs = PendingOutputs()
    if json_path:
        doc = plot_document(args.kind, brdfs[0], results[0], theta_in, args.phi_in)
        if len(brdfs) == 2:
            second = plot_document(args.kind, brdfs[1], results[1], theta_in, args.phi_in)
            doc["compare"] = {k: second[k] for k in ("model", "params", "material", "samples")}
        big = len(doc["samples"]) > 2000  # lobe, slice: one line
        fmt: dict[str, Any] = {"separators": (",", ":")} if big else {"indent": 1}
        outputs.add(json_path, json_text(doc, "--json", **fmt) + "\n", "--json")
    if out_path:
        fig = figure(args.kind, results, theta_in, args.channel, args.log, args.times_cos)
        outputs.add_call(out_path, lambda p: write_figure(fig, p), "--out")
    outputs.commit()
    return 0
