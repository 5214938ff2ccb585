"""The NumPy contract of a model class and the sanity of its claims, as rows of a check table.

:func:`check_numpy` needs no GPU. For every parameter setting of
:func:`~vislight.analysis.hardcases.parameter_settings` it calls the model's
own NumPy terms (``diffuse``/``specular``, as the base class documents) on
the samples of every direction case and checks that each one

* returns a real-valued array of the broadcast shape of its inputs
  (``(K,)`` for ``(K, 3)`` inputs, ``(A, B)`` for ``(A, B, 3)``);
* broadcasts: one vector ``(3,)`` for ``n``, ``l`` or ``v`` gives the same
  values as that vector repeated;
* leaves its inputs unchanged;
* and that the whole model (:meth:`~vislight.models.base.LightingModel.evaluate`,
  a reused diffuse term included) is finite and non-negative everywhere.

:func:`check_claims` checks the declared
:attr:`~vislight.models.base.LightingModel.claims`: each names a known
property (:data:`CLAIMS`) and applies to at least one parameter setting,
then :func:`vislight.analysis.check.check_physics` measures them.

Both return :class:`~vislight.analysis.check.Row` objects (kinds ``numpy``,
``claims``, ``reciprocity``, ``energy``) for
:func:`~vislight.analysis.check.format_table`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from vislight.analysis.check import Row, check_physics
from vislight.analysis.hardcases import direction_samples, parameter_settings
from vislight.analysis.physics import claim_applies
from vislight.models.base import LightingModel
from vislight.models.glsl import tangent
from vislight.models.guard import plugin_call

__all__ = ["CLAIMS", "check_numpy", "check_claims"]

#: The properties a model may claim (:attr:`~vislight.models.base.LightingModel.claims`).
CLAIMS = ("reciprocal", "energy-conserving")
#: Samples (of the first direction case, canonical frame) used for the broadcasting checks.
BROADCAST_SAMPLES = 64


def _call(model: type[LightingModel], term: str, n, l, v, p) -> np.ndarray:
    """``model().<term>(n, l, v, p)``, with ``t=`` for a model that needs the tangent frame."""
    kw = {}
    if "tangent-frame" in (model.needs or ()):
        shape = np.broadcast_shapes(np.shape(n), np.shape(l), np.shape(v))
        kw["t"] = tangent(np.broadcast_to(n, shape), (0.0, 1.0, 0.0))
    # A plugin's: under its time budget (its own exceptions reported as they are).
    with plugin_call(model, f"{model.__name__}.{term}()", exceptions=False):
        return getattr(model(), term)(n, l, v, p, **kw)


def _term_problems(model, term, n, l, v, p) -> list[str]:
    """What is wrong with ``term``'s return value, shape and broadcasting (empty: nothing)."""
    inputs = [a.copy() for a in (n, l, v)]
    out = _call(model, term, n, l, v, p)
    problems = []
    if any(not np.array_equal(a, b, equal_nan=True) for a, b in zip(inputs, (n, l, v))):
        for a, b in zip((n, l, v), inputs):
            a[...] = b
        return [f"{term} changes its input arrays"]
    out = np.asarray(out)
    if not (np.issubdtype(out.dtype, np.floating) or np.issubdtype(out.dtype, np.integer)):
        problems.append(f"{term} returns dtype {out.dtype} (expected real numbers)")
        return problems
    if out.shape != n.shape[:-1]:
        problems.append(f"{term} returns shape {out.shape} for inputs of shape {n.shape}")
        return problems
    k = min(BROADCAST_SAMPLES, len(n))
    n0, l0, v0 = n[:k], l[:k], v[:k]
    full = np.asarray(_call(model, term, n0, l0, v0, p), dtype=np.float64)
    for i, which in enumerate("nlv"):
        args = [n0, l0, v0]
        args[i] = args[i][0]
        rep = [np.broadcast_to(a, n0.shape) for a in args]
        want = np.asarray(_call(model, term, *rep, p), dtype=np.float64)
        got = np.asarray(_call(model, term, *args, p), dtype=np.float64)
        if got.shape != (k,) or not np.allclose(got, want, rtol=1e-9, atol=1e-12, equal_nan=True):
            problems.append(f"{term} does not broadcast a single {which} of shape (3,)")
    half = k // 2
    batch = [a[: 2 * half].reshape(2, half, 3) for a in (n0, l0, v0)]
    got = np.asarray(_call(model, term, *batch, p), dtype=np.float64)
    if got.shape != (2, half) or not np.allclose(
        got.reshape(-1), full[: 2 * half], rtol=1e-9, atol=1e-12, equal_nan=True
    ):
        problems.append(f"{term} does not take inputs of shape (2, {half}, 3)")
    return problems


def check_numpy(
    model: type[LightingModel],
    settings: Sequence[tuple[str, Mapping[str, Any]]] | None = None,
    cases: Sequence[str] | None = None,
) -> list[Row]:
    """The NumPy contract of one model: a ``numpy`` row per parameter setting.

    Parameters
    ----------
    model : LightingModel subclass
    settings : list of (name, values), optional
        Default: :func:`~vislight.analysis.hardcases.parameter_settings` of the model.
    cases : sequence of str, optional
        Direction case names whose samples are used (default: all).

    Returns
    -------
    list of Row
        ``worst_value``: the largest finite value; ``bad_values``: non-finite or
        negative values of ``D`` and ``S``; ``note``: every problem found (an
        exception a term raised included).
    """
    samples = direction_samples(cases)
    n = np.concatenate([s.n for s in samples.values()])
    l = np.concatenate([s.l for s in samples.values()])
    v = np.concatenate([s.v for s in samples.values()])
    rows = []
    for pname, values in settings or parameter_settings(model):
        row = Row(model.name, "numpy", pname, samples=len(n))
        problems: list[str] = []
        bad_terms: list[str] = []
        try:
            p = model.resolve(values)
            for term in model.terms:
                problems += _term_problems(model, term, n, l, v, p)
            if not problems:
                for term, x in zip(("diffuse", "specular"), model.evaluate(n, l, v, p)):
                    bad = int(np.sum(~np.isfinite(x)) + np.sum(x < 0))
                    if bad:
                        bad_terms.append(term)
                    row.bad_values += bad
                    fin = x[np.isfinite(x)]
                    if fin.size:
                        row.worst_value = max(row.worst_value, float(np.max(np.abs(fin))))
        except Exception as exc:  # noqa: BLE001 - a plugin may raise anything
            problems.append(f"raises {type(exc).__name__}: {exc}")
        if row.bad_values:
            problems.append(f"{' and '.join(bad_terms)}: non-finite or negative values")
        row.ok = not problems
        row.note = "; ".join(problems)
        if problems:  # the NumPy twin alone is checked here
            row.side = "numpy"
            row.term = next((t for t in ("diffuse", "specular") if problems[0].startswith(t)), "")
        rows.append(row)
    return rows


def check_claims(model: type[LightingModel]) -> list[Row]:
    """The model's claims: known, applicable, and true (``reciprocity`` and ``energy`` rows).

    A claim of an unknown property, or one whose parameter condition holds for
    none of the parameter settings (so that it would go unchecked), is a
    failing ``claims`` row; the others are measured by
    :func:`vislight.analysis.check.check_physics`.
    """
    rows = []
    settings = parameter_settings(model)
    for claim, cond in dict(getattr(model, "claims", {}) or {}).items():
        row = Row(model.name, "claims", claim, samples=len(settings))
        if claim not in CLAIMS:
            row.note = f"unknown claim {claim!r} (known: {', '.join(CLAIMS)})"
        elif not isinstance(cond, Mapping):
            row.note = (
                f"the condition of {claim!r} must be a dict of parameter values, got {cond!r}"
            )
        elif not any(claim_applies(model, claim, values) for _, values in settings):
            row.note = f"claimed for {dict(cond)!r}, which none of the parameter settings has"
        row.ok = not row.note
        rows.append(row)
    if not all(r.ok for r in rows):
        return rows
    return rows + check_physics(model)
