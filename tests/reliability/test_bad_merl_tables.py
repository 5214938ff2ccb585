"""MERL tables that are not: ``vislight materials --add`` and ``--reference merl-binary:PATH``
refuse a truncated file, a wrong header, NaN values and an unreadable file in one line each,
and the user's materials folder is left as it was (no partial copy, no temporary file)."""

from __future__ import annotations

import numpy as np
import pytest

from reliability.catalogue import Case, check_case, params
from vislight.models import merl_table

HEADER = np.asarray((90, 90, 180), "<i4").tobytes()


def _nan_table(path):
    rgb = np.full((90, 90, 180, 3), 0.05)
    rgb[10, 20, 30, 0] = np.nan
    merl_table.write_table(path, rgb)


def _folder(path):
    path.mkdir()


ADD = ["materials", "--add"]
COST = ["cost", "--models", "lambert", "--size", "8", "--frames", "1", "--reference"]

CASES = [
    Case("merl-truncated", [*ADD, "cut.binary"], ["cut.binary", "truncated"],
         {"cut.binary": HEADER + b"\0" * 4096}),
    Case("merl-wrong-dimensions", [*ADD, "dims.binary", "--name", "dims"],
         ["dims.binary", "dimensions (90, 90, 360)"],
         {"dims.binary": np.asarray((90, 90, 360), "<i4").tobytes() + b"\0" * 64}),
    Case("merl-no-header", [*ADD, "tiny.binary"], ["tiny.binary", "too short"],
         {"tiny.binary": b"MERL"}),
    Case("merl-nan", [*ADD, "nan.binary"], ["nan.binary", "1 values are NaN or infinite"],
         {"nan.binary": _nan_table}),
    Case("merl-unreadable", [*ADD, "dir.binary"], ["dir.binary", "cannot be read"],
         {"dir.binary": _folder}),
    Case("merl-missing", [*ADD, "nowhere.binary"], ["nowhere.binary", "cannot be read"]),
    Case("merl-bad-name", [*ADD, "cut.binary", "--name", "Bad Name"], ["'Bad Name'", "lower-case"],
         {"cut.binary": HEADER}),
    Case("merl-remove-unknown", ["materials", "--remove", "nothing"], ["no user material"]),
    Case("study-no-user-materials", ["study", "--materials", "user", "--models", "lambert"],
         ["--materials user: none", "vislight materials --add"]),
    Case("merl-binary-reference-truncated", [*COST, "merl-binary:cut.binary"],
         ["--reference", "cut.binary", "truncated"], {"cut.binary": HEADER + b"\0" * 4096}),
]  # fmt: skip


@pytest.mark.bad_input
@pytest.mark.parametrize("case", params(CASES))
def test_bad_merl_table(case, ws, cli, tmp_path):
    check_case(case, ws, cli)
    data = tmp_path / "data"
    left = sorted(p.name for p in data.rglob("*")) if data.exists() else []
    assert not [n for n in left if n.endswith(".binary") or n.endswith(".tmp")], left
