"""Parameter cases: every parameter of a model at its extremes, generated from its schema."""

from __future__ import annotations

from typing import Any

from vislight.models.base import LightingModel

__all__ = ["parameter_settings", "MAX_CROSSED_CHOICES"]


def _numeric_values(p) -> list[tuple[str, Any]]:
    lo, hi = p.min, p.max
    if p.type == "int":
        step = max(1, int(p.step or 1))
        vals = [
            ("min", int(lo)),
            ("min+step", int(lo) + step),
            ("max-step", int(hi) - step),
            ("max", int(hi)),
        ]
    else:
        step = float(p.step) if p.step else (hi - lo) * 1e-3
        if p.log and lo > 0:
            near_lo, near_hi = lo * (hi / lo) ** 1e-3, hi / (hi / lo) ** 1e-3
        else:
            near_lo, near_hi = lo + step, hi - step
        vals = [
            ("min", float(lo)),
            ("min+step", near_lo),
            ("max-step", near_hi),
            ("max", float(hi)),
        ]
    out, seen = [], set()
    for label, x in vals:
        if lo <= x <= hi and x not in seen:
            seen.add(x)
            out.append((label, x))
    return out


#: Combinations of choice values crossed with the other parameters' extremes, at most: a
#: model whose choices make more (the microfacet model's 3 x 6 x 3 terms) has each choice
#: value once, the other choices at their defaults (``all_combinations`` crosses them all).
MAX_CROSSED_CHOICES = 16


def _choice_combinations(choices, all_combinations: bool) -> list[dict[str, Any]]:
    """Every combination of the choices' values, or (more than :data:`MAX_CROSSED_CHOICES` of
    them, and not ``all_combinations``) the defaults and each value once."""
    total = 1
    for p in choices:
        total *= len(p.choices)
    if all_combinations or total <= MAX_CROSSED_CHOICES:
        combos: list[dict[str, Any]] = [{}]
        for p in choices:
            combos = [dict(c, **{p.name: ch}) for c in combos for ch in p.choices]
        return combos
    defaults = {p.name: p.default for p in choices}
    out = [dict(defaults)]
    for p in choices:
        out += [dict(defaults, **{p.name: ch}) for ch in p.choices if ch != p.default]
    return out


def parameter_settings(
    model: type[LightingModel], all_combinations: bool = False
) -> list[tuple[str, dict[str, Any]]]:
    """Named parameter settings covering every parameter's extremes, from the schema.

    The defaults; each ``float``/``int`` parameter at its minimum, maximum and
    one slider step inside them (the others at their defaults); each ``bool``
    both ways; each ``color`` at 0 and at its maximum (100 when unbounded).
    Every combination of ``choice`` values (they switch formulas) is crossed
    with all of these; where the choices make more than :data:`MAX_CROSSED_CHOICES`
    combinations, each choice value once (the other choices at their defaults), unless
    ``all_combinations``. A parameter that has no effect under a combination
    (:meth:`~vislight.models.base.LightingModel.inactive_params`: an unchosen term's) is not
    varied there.
    """
    params = model.all_params()
    single: list[tuple[str, dict[str, Any]]] = [("defaults", {})]
    for p in params:
        if p.type in ("float", "int"):
            for label, x in _numeric_values(p):
                single.append((f"{p.name}={x:g} ({label})", {p.name: x}))
        elif p.type == "bool":
            single += [(f"{p.name}={b}", {p.name: b}) for b in (False, True)]
        elif p.type == "color":
            hi = p.max if p.max is not None else 100.0
            single += [
                (f"{p.name}=0", {p.name: (0.0, 0.0, 0.0)}),
                (f"{p.name}={hi:g}", {p.name: (hi, hi, hi)}),
            ]
    choices = [p for p in params if p.type == "choice"]
    combos = _choice_combinations(choices, all_combinations)
    out = []
    for combo in combos:
        tag = ", ".join(
            f"{k}={v}"
            for k, v in combo.items()
            if v != next(p.default for p in choices if p.name == k)
        )
        inactive = set(model.inactive_params(combo))  # an unchosen term's: no effect here
        for label, values in single:
            if set(values) & inactive:
                continue
            merged = dict(values, **combo)
            name = label if not tag else (tag if label == "defaults" else f"{tag}, {label}")
            out.append((name, merged))
    return out
