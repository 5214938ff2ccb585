"""``vislight materials [--json] [--source S] [--add FILE.binary [--name N] | --remove N]``:
the measured materials, and the user's own MERL tables."""

from __future__ import annotations

import argparse
import json
import sys

from vislight.cli.errors import CliError
from vislight.models import user_materials
from vislight.models.measured_data import SOURCES, MeasuredDataError, load, materials
from vislight.models.merl_table import MerlTableError

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``materials`` command to the CLI's subparsers."""
    p = subparsers.add_parser(
        "materials",
        help="list the measured materials (the measured model's material, merl:/rgl:/nielsen:/"
        "user: references); add or remove your own MERL tables",
        description="List the 159 measured materials that ship with vislight (neural BRDF "
        "encodings of MERL, RGL and Nielsen measurements, Sztrajman et al. 2021) and your own "
        "raw MERL tables (source user): name, source and a representative colour (directional "
        "albedo seen from the normal, RGB and sRGB hex). --add copies a MERL .binary table "
        "into your materials folder ($XDG_DATA_HOME/vislight/materials, else "
        "~/.local/share/vislight/materials); --remove deletes one.",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print a JSON list of {name, source, colour, albedo}",
    )
    p.add_argument("--source", choices=SOURCES, help="only the materials of this source")
    p.add_argument(
        "--add",
        metavar="FILE",
        help="validate a raw MERL table (.binary) and copy it into your materials folder",
    )
    p.add_argument(
        "--name", help="the added material's name (default: the file's name, lower-cased)"
    )
    p.add_argument("--remove", metavar="NAME", help="delete your material NAME")
    return p


def _shipped() -> tuple[str, ...]:
    try:
        return tuple(m.name for m in load().materials)
    except MeasuredDataError:
        return ()


def _add_or_remove(args: argparse.Namespace) -> int:
    if args.add is not None and args.remove is not None:
        raise CliError("--add and --remove: one at a time")
    try:
        if args.add is not None:
            dest = user_materials.add(args.add, args.name, _shipped())
            print(f"added user material {dest.stem!r}: {dest} (measured model, user:{dest.stem})")
        else:
            if args.name is not None:
                raise CliError("--name goes with --add")
            dest = user_materials.remove(args.remove)
            print(f"removed user material {args.remove!r} ({dest})")
    except (MerlTableError, user_materials.UserMaterialError) as exc:
        raise CliError(str(exc)) from None
    return 0


def run(args: argparse.Namespace) -> int:
    """Run ``vislight materials``; returns the exit status."""
    if args.add is not None or args.remove is not None:
        return _add_or_remove(args)
    if args.name is not None:
        raise CliError("--name goes with --add")
    try:
        mats = materials(args.source)
        data = load()
    except MeasuredDataError as exc:
        raise CliError(str(exc)) from None
    for line in user_materials.problems():
        print(f"vislight: warning: {line}", file=sys.stderr)
    if args.json:
        print(json.dumps([m.to_dict() for m in mats], indent=2))
        return 0
    width = max((len(m.name) for m in mats), default=4)
    for m in mats:
        rgb = " ".join(f"{c:.3f}" for c in m.albedo)
        print(f"{m.name:<{width}}  {m.source:<7}  {m.colour}  albedo {rgb}")
    prov = data.provenance
    users = sum(m.source == "user" for m in mats)
    print(
        f"\n{len(mats)} materials; neural BRDFs of {prov.get('repository')} "
        f"({str(prov.get('commit'))[:12]}), {data.path}"
    )
    if users:
        print(f"{users} user materials (MERL tables) in {user_materials.folder()}")
    return 0
