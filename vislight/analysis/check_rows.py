"""The rows of ``vislight check`` and ``check_model``: a model x a case, and what went wrong.

A :class:`Row` holds the figures of one line of the table and, when it fails,
what went wrong in it: the model's ``term``, the ``side`` that went wrong
(:data:`SIDES`) and the ``worst`` input, with one entry per failing term in
``failures`` (the fields are defined in docs/hard-cases.md; ``vislight check
--json`` writes them as they are). :func:`format_table` writes the rows as
text, each failing one ending with :func:`describe_failure` of each failure.
The checks that make the rows are :mod:`vislight.analysis.check` and
:mod:`vislight.analysis.contract`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "SIDES",
    "SHADING",
    "PROBLEMS",
    "Row",
    "as_json",
    "describe_failure",
    "format_table",
]

#: The values of :attr:`Row.side`: which side went wrong in a failing row.
SIDES = ("gpu", "numpy", "both", "disagree")
#: :attr:`Row.term` of the rendered rows: the whole shading equation (both terms, every light).
SHADING = "shading"


@dataclass
class Row:
    """One line of the table: a model x a case, and what went wrong if it fails.

    Attributes
    ----------
    model, kind, case : str
        The model's name, the kind of case (``direction``, ``parameter``,
        ``geometry``, ``light``, ``numpy``, ``claims``, ``reciprocity``,
        ``energy``) and the case (a direction case, a parameter setting, a
        scene).
    worst_value : float
        The largest finite value of either side.
    worst_diff : float
        The largest ``|GPU - NumPy|`` (``inf`` where one side is not finite).
    diff_ratio : float
        The largest ``|GPU - NumPy|`` over the allowed difference (<= 1 passes).
    jump : float
        The largest jump on the sweeps (float64 NumPy).
    bad_values : int
        Non-finite or negative values of either side.
    samples : int
        Inputs compared.
    ok : bool
        Whether the row passes.
    note : str
        Where it fails (another case or setting), or the error raised.
    term : str
        The model's term of the worst failure: ``diffuse`` or ``specular``;
        ``shading`` for a rendered row (the whole equation). For a passing
        direction or parameter row, the term closest to failing.
    side : str
        The side of the worst failure, one of :data:`SIDES`; ``""`` when the
        row passes.
    worst : dict or None
        The worst input of that term: ``n``, ``l``, ``v`` (float32 values, as
        both sides got them), ``params`` (the resolved parameter values),
        ``setting`` and ``direction_case``, ``gpu``, ``numpy`` and ``exact``
        (the exact formula, ``None`` where the model has none there),
        ``allowed`` and ``ratio``; a rendered row gives the pixel instead
        (docs/hard-cases.md).
    failures : list of dict
        One entry per failing term and problem: ``term``, ``side``,
        ``problem`` (``non-finite or negative``, ``difference``, ``jump``),
        and the fields of ``worst``.
    """

    model: str
    kind: str
    case: str
    worst_value: float = 0.0
    worst_diff: float = 0.0
    diff_ratio: float = 0.0  # worst diff / allowed diff (<= 1 passes)
    jump: float = 0.0
    bad_values: int = 0  # non-finite or negative
    samples: int = 0
    ok: bool = True
    note: str = ""
    term: str = ""
    side: str = ""
    worst: dict[str, Any] | None = None
    failures: list[dict[str, Any]] = field(default_factory=list)

    def set_failures(self, failures: list[dict[str, Any]]) -> None:
        """Set :attr:`failures`, worst first, and the row's term, side and worst input from the
        worst of them (none: nothing changes)."""
        self.failures = sorted(failures, key=_severity, reverse=True)
        if self.failures:
            top = self.failures[0]
            self.term, self.side = top["term"], top["side"]
            self.worst = {k: v for k, v in top.items() if k not in ("term", "side", "problem")}

    def merge(self, other: Row) -> None:
        """Fold ``other`` (the same case or setting, other inputs) into this row."""
        self.worst_value = max(self.worst_value, other.worst_value)
        self.worst_diff = max(self.worst_diff, other.worst_diff)
        self.diff_ratio = max(self.diff_ratio, other.diff_ratio)
        self.jump = max(self.jump, other.jump)
        self.bad_values += other.bad_values
        self.samples += other.samples
        self.ok = self.ok and other.ok
        if other.note and other.note not in self.note:
            self.note = (self.note + "; " if self.note else "") + other.note
        by_key = {(f["term"], f["problem"]): f for f in self.failures}
        for f in other.failures:
            key = (f["term"], f["problem"])
            if key not in by_key or _severity(f) > _severity(by_key[key]):
                by_key[key] = f
        if by_key:
            self.set_failures(list(by_key.values()))
        elif other.worst is not None and (
            self.worst is None or other.worst["ratio"] > self.worst["ratio"]
        ):
            self.term, self.worst = other.term, other.worst


#: The problems of :attr:`Row.failures`, worst first.
PROBLEMS = ("non-finite or negative", "jump", "difference")


def _severity(f: dict[str, Any]) -> tuple[int, float]:
    """Order of failures: a bad value before a jump before a difference, then by ratio."""
    r = f.get("ratio")
    return (-PROBLEMS.index(f["problem"]), r if r is not None and not math.isnan(r) else math.inf)


def as_json(x: Any) -> Any:
    """``x`` (arrays, NumPy scalars, mappings, tuples) as plain Python floats, ints, bools,
    strings, lists and dicts, for :attr:`Row.worst` and ``--json``."""
    if isinstance(x, np.ndarray):
        return [as_json(y) for y in x.tolist()]
    if isinstance(x, (list, tuple)):
        return [as_json(y) for y in x]
    if isinstance(x, Mapping):
        return {str(k): as_json(y) for k, y in x.items()}
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x)
    return x if isinstance(x, str) or x is None else str(x)


#: How :func:`format_table` says a failure: (problem, side) -> words.
_SAY = {
    ("non-finite or negative", "gpu"): "GPU non-finite or negative",
    ("non-finite or negative", "numpy"): "NumPy non-finite or negative",
    ("non-finite or negative", "both"): "GPU and NumPy non-finite or negative",
    ("difference", "gpu"): "GPU off the exact formula",
    ("difference", "numpy"): "NumPy off the exact formula",
    ("difference", "both"): "GPU and NumPy off the exact formula",
    ("difference", "disagree"): "GPU and NumPy disagree",
    ("jump", "numpy"): "NumPy jumps on a sweep",
}


def _num(x: Any) -> str:
    """A value or vector, short."""
    if x is None:
        return "-"
    if isinstance(x, list):
        return "(" + ", ".join(_num(y) for y in x) + ")"
    return f"{x:.6g}" if isinstance(x, float) else str(x)


def describe_failure(f: Mapping[str, Any]) -> str:
    """One failure of :attr:`Row.failures` in words: term, side, worst input, both values."""
    say = _SAY.get((f["problem"], f["side"]), f"{f['side']}: {f['problem']}")
    where = " ".join(f"{k}={_num(f[k])}" for k in ("pixel", "n", "l", "v") if f.get(k) is not None)
    params = ", ".join(f"{k}={_num(v)}" for k, v in (f.get("params") or {}).items())
    values = f"GPU {_num(f.get('gpu'))}, NumPy {_num(f.get('numpy'))}"
    if f.get("exact") is not None:
        values += f", exact {_num(f['exact'])}"
    setting = f" ({f['setting']}, {f['direction_case']})" if "setting" in f else ""
    return f"{f['term']}: {say}{setting} at {where} [{params}]: {values}"


def format_table(rows: Iterable[Row]) -> str:
    """The rows as a text table; a failing row ends with what went wrong in each term."""
    head = (
        f"{'model':<12} {'kind':<11} {'case':<40} {'worst value':>11} {'|GPU-NumPy|':>11} "
        f"{'/allowed':>8} {'jump':>8}  result"
    )
    lines = [head, "-" * len(head)]
    for r in rows:
        res = "ok" if r.ok else "FAIL"
        if r.bad_values:
            res += f" ({r.bad_values} non-finite or negative)"
        if r.note and not r.ok:
            res += f" [{r.note}]"
        if not r.ok:
            for f in r.failures:
                res += f" | {describe_failure(f)}"
            if not r.failures and r.side:
                res += f" | {r.term or 'model'}: {r.side}"
        lines.append(
            f"{r.model:<12} {r.kind:<11} {r.case[:40]:<40} "
            f"{r.worst_value:>11.4g} {r.worst_diff:>11.3g} "
            f"{r.diff_ratio:>8.3f} {r.jump:>8.3g}  {res}"
        )
    return "\n".join(lines)
