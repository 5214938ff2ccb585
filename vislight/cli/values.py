"""Reading the command line's values: numbers, colours, image sizes, ``--set`` and
negative numbers after an option.

Each function raises :class:`~vislight.cli.errors.CliError` naming the option whose value
it cannot read.
"""

from __future__ import annotations

import argparse
import os
import re
from collections.abc import Sequence
from typing import Any

from vislight.cli.errors import CliError
from vislight.models.schema import parse_value
from vislight.scene.limits import MAX_IMAGE_SIDE
from vislight.scene.material import MATERIAL_PARAMS

__all__ = ["floats", "colour", "size", "positive_int", "split_sets", "join_negative_values"]


def floats(text: str, n: int, what: str) -> tuple[float, ...]:
    """``n`` comma-separated numbers; ``what`` (the option) names them in the error."""
    try:
        parts = tuple(float(s) for s in text.split(","))
    except ValueError:
        raise CliError(f"{what}: expected {n} comma-separated numbers, got {text!r}") from None
    if len(parts) != n:
        raise CliError(f"{what}: expected {n} comma-separated numbers, got {text!r}")
    return parts


def colour(text: str, what: str) -> tuple[float, float, float]:
    """A colour: one grey value or ``R,G,B``."""
    parts = text.split(",")
    if len(parts) == 1:
        (g,) = floats(text, 1, what)
        return (g, g, g)
    return floats(text, 3, what)  # type: ignore[return-value]


def size(text: str) -> tuple[int, int]:
    """``--size W`` or ``WxH`` in pixels, each 1..8192
    (:data:`~vislight.scene.limits.MAX_IMAGE_SIDE`)."""
    m = re.fullmatch(r"(\d+)(?:[xX](\d+))?", text.strip())
    if not m:
        raise CliError(f"--size: expected W or WxH in pixels, got {text!r}")
    w = int(m.group(1))
    h = int(m.group(2) or w)
    if not (1 <= w <= MAX_IMAGE_SIDE and 1 <= h <= MAX_IMAGE_SIDE):
        raise CliError(f"--size: {w}x{h} is outside 1..{MAX_IMAGE_SIDE} pixels")
    return w, h


#: Monte Carlo environment samples per pixel (``--samples`` of render, compare, scene render,
#: cost): 65536 frames of one sample each take minutes at 8 x 8 pixels already.
MAX_SAMPLES = 1 << 16
#: Timed frames (``--frames`` of render, scene render, cost, study).
MAX_FRAMES = 10_000
#: Samples per pixel of a Mitsuba reference (``cost --spp``).
MAX_SPP = 1 << 16
#: Direction pairs of a study's BRDF tables (``study --brdf-samples``: about 220 bytes each;
#: 100 million were killed by the kernel at 22 GB).
MAX_BRDF_SAMPLES = 1 << 20


def max_workers() -> int:
    """The most ``study --workers`` without ``--scheduler``: the processors this process may
    use (at least 2, the default)."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return max(cores or 1, 2)


def positive_int(value: int | None, option: str, most: int | None = None) -> int | None:
    """``value`` of an integer option that must be at least 1 (and at most ``most``)."""
    if value is None:
        return None
    if value < 1:
        raise CliError(f"{option} must be at least 1, got {value}")
    if most is not None and value > most:
        raise CliError(f"{option} must be at most {most}, got {value}")
    return value


def split_sets(model, sets: Sequence[str]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``--set NAME=VALUE`` into model parameters and material colours."""
    mparams = {p.name: p for p in model.all_params()}
    matparams = {p.name: p for p in MATERIAL_PARAMS}
    params: dict[str, Any] = {}
    material: dict[str, Any] = {}
    for item in sets:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise CliError(f"--set: expected PARAM=VALUE, got {item!r}")
        if name in mparams:
            params[name] = parse_value(mparams[name], value)
        elif name in matparams:
            material[name] = parse_value(matparams[name], value)
        else:
            known = ", ".join(list(mparams) + list(matparams))
            raise CliError(
                f"--set: model {model.name!r} has no parameter {name!r} (parameters: {known})"
            )
    return params, material


def join_negative_values(argv: Sequence[str], parser: argparse.ArgumentParser) -> list[str]:
    """Let ``--light-dir -0.6,0.1,0.55`` work: argparse would take the value for an option.

    What follows an option that takes the rest of the line (``--script-args``) is left as it is.
    """
    takes_value = set()
    takes_rest = set()
    for action in parser._actions:  # noqa: SLF001 - argparse offers no public API for this
        if action.option_strings and action.nargs == argparse.REMAINDER:
            takes_rest.update(action.option_strings)
        elif action.option_strings and action.nargs != 0:
            takes_value.update(action.option_strings)
    for sub in parser._subparsers._group_actions if parser._subparsers else []:  # noqa: SLF001
        for p in sub.choices.values():
            for action in p._actions:  # noqa: SLF001
                if action.option_strings and action.nargs != 0:
                    takes_value.update(action.option_strings)
    out: list[str] = []
    i = 0
    argv = list(argv)
    while i < len(argv):
        tok = argv[i]
        if tok in takes_rest:
            return out + argv[i:]
        if tok in takes_value and i + 1 < len(argv) and re.match(r"^-(\d|\.\d)", argv[i + 1]):
            out.append(f"{tok}={argv[i + 1]}")
            i += 2
            continue
        out.append(tok)
        i += 1
    return out
