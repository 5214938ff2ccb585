"""``vislight materials [--json] [--source merl|rgl|nielsen]``: the measured materials."""

from __future__ import annotations

import argparse
import json

from vislight.cli.errors import CliError
from vislight.models.measured_data import SOURCES, MeasuredDataError, load, materials

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``materials`` command to the CLI's subparsers."""
    p = subparsers.add_parser(
        "materials",
        help="list the measured materials (the measured model's material, merl:/rgl:/nielsen: "
        "references)",
        description="List the 159 measured materials that ship with vislight (neural BRDF "
        "encodings of MERL, RGL and Nielsen measurements, Sztrajman et al. 2021): name, source "
        "and a representative colour (directional albedo seen from the normal, RGB and sRGB hex).",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print a JSON list of {name, source, colour, albedo}",
    )
    p.add_argument("--source", choices=SOURCES, help="only the materials of this source")
    return p


def run(args: argparse.Namespace) -> int:
    """Run ``vislight materials``; returns the exit status."""
    try:
        mats = materials(args.source)
        data = load()
    except MeasuredDataError as exc:
        raise CliError(str(exc)) from None
    if args.json:
        print(json.dumps([m.to_dict() for m in mats], indent=2))
        return 0
    width = max(len(m.name) for m in mats)
    for m in mats:
        rgb = " ".join(f"{c:.3f}" for c in m.albedo)
        print(f"{m.name:<{width}}  {m.source:<7}  {m.colour}  albedo {rgb}")
    prov = data.provenance
    print(
        f"\n{len(mats)} materials; neural BRDFs of {prov.get('repository')} "
        f"({str(prov.get('commit'))[:12]}), {data.path}"
    )
    return 0
