"""Continuity on the sweeps, and the GPU/NumPy tolerance."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from vislight.analysis.hardcases.directions import Samples
from vislight.models.base import LightingModel

__all__ = [
    "BISECTIONS",
    "SUSPECTS",
    "sweep_jumps",
    "sweep_jumps_of_cases",
    "perturbation_sensitivity",
    "RTOL",
    "allowed_difference",
]

# Continuity
#: Bisection steps :func:`sweep_jumps` takes on each suspect interval (down to ~1e-15 rad).
BISECTIONS = 40
#: Suspect intervals per sweep: the largest steps between neighbouring samples.
SUSPECTS = 4


def _midpoint(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    m = a + b
    return m / np.linalg.norm(m, axis=-1, keepdims=True)


def sweep_jumps(
    model: type[LightingModel],
    values: Mapping[str, Any] | None,
    samples: Samples,
    terms: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[float, float]:
    """The largest jump of ``D`` and of ``S`` along the sweeps of ``samples`` (0 where continuous).

    On each sweep the :data:`SUSPECTS` largest steps between neighbouring
    samples are bisected :data:`BISECTIONS` times in float64 (the midpoint of
    two directions is their normalised sum), keeping the half with the larger
    step. A continuous function's step shrinks with the interval, however
    steep it is (Ward's alpha = 1e-4 highlight is 1e-4 rad wide); a jump's
    does not. A step that keeps more than half of its size down to ~1e-15 rad
    (and is above 1e-6 of the values' size) is reported as a jump of that
    size. Functions with an infinite slope of Hölder exponent below ~0.025
    (``x^0.01``, visually a jump) count as jumps too.

    Returns
    -------
    (float, float)
        The largest jump of ``D`` and of ``S``.
    """
    return sweep_jumps_of_cases(model, values, [samples], None if terms is None else [terms])[0]


def _suspects(samples: Samples, f: np.ndarray) -> np.ndarray:
    """Indices ``i`` of the suspect steps ``f[i] -> f[i + 1]`` on the sweeps of ``samples``."""
    idx = []
    for a, b in samples.sweeps:
        steps = np.abs(np.diff(f[a:b]))
        top = np.argsort(steps)[-SUSPECTS:]
        idx.extend(a + top[steps[top] > 0])
    return np.asarray(idx, dtype=np.intp)


def sweep_jumps_of_cases(
    model: type[LightingModel],
    values: Mapping[str, Any] | None,
    samples: Sequence[Samples],
    terms: Sequence[tuple[np.ndarray, np.ndarray]] | None = None,
) -> list[tuple[float, float]]:
    """:func:`sweep_jumps` of several sample sets under one parameter setting, bisected together.

    The same numbers as ``[sweep_jumps(model, values, s, t) for s, t in zip(samples, terms)]``:
    every suspect step of every set and of both terms is bisected in one batch, so that the
    model is evaluated :data:`BISECTIONS` times in all, not ``2 x`` :data:`BISECTIONS` times
    per set.

    Parameters
    ----------
    model : LightingModel subclass
    values : mapping or None
        The parameter setting.
    samples : sequence of Samples
        The sample sets (direction cases) whose sweeps are searched.
    terms : sequence of (D, S), optional
        The model's values on each set's samples (default: evaluated here).

    Returns
    -------
    list of (float, float)
        The largest jump of ``D`` and of ``S`` of each set.
    """
    p = model.resolve(values)
    if terms is None:
        terms = [model.evaluate(s.n, s.l, s.v, p) for s in samples]
    A: list[list[np.ndarray]] = [[], [], []]
    B: list[list[np.ndarray]] = [[], [], []]
    fa, fb, which, group, floors = [], [], [], [], []
    for k, (s, ds) in enumerate(zip(samples, terms)):
        for w, f in enumerate(ds):
            i = _suspects(s, f)
            for x, lo, hi in zip((s.n, s.l, s.v), A, B):
                lo.append(x[i])
                hi.append(x[i + 1])
            fa.append(f[i])
            fb.append(f[i + 1])
            which.append(np.full(len(i), w))
            group.append(np.full(len(i), 2 * k + w))
            floors.append(1e-6 * max(1.0, float(np.max(np.abs(f)))) if f.size else 1e-6)
    out = np.zeros(2 * len(samples))
    if not sum(len(x) for x in fa):
        return [(float(out[2 * k]), float(out[2 * k + 1])) for k in range(len(samples))]
    A = [np.concatenate(x) for x in A]
    B = [np.concatenate(x) for x in B]
    fa, fb = np.concatenate(fa), np.concatenate(fb)
    which, group = np.concatenate(which), np.concatenate(group)
    initial = np.abs(fb - fa)
    for _ in range(BISECTIONS):
        M = [_midpoint(x, y) for x, y in zip(A, B)]
        dm, sm = model.evaluate(*M, p)
        fm = np.where(which == 0, dm, sm)
        left = np.abs(fm - fa) >= np.abs(fb - fm)
        for k in range(3):
            B[k] = np.where(left[:, None], M[k], B[k])
            A[k] = np.where(left[:, None], A[k], M[k])
        fb = np.where(left, fm, fb)
        fa = np.where(left, fa, fm)
    left_over = np.abs(fb - fa)
    floor = np.asarray(floors)[group]
    jump = np.where((left_over > 0.5 * initial) & (left_over > floor), left_over, 0.0)
    np.maximum.at(out, group, jump)
    return [(float(out[2 * k]), float(out[2 * k + 1])) for k in range(len(samples))]


# ----------------------------------------------------------------------
# GPU vs NumPy tolerance
def perturbation_sensitivity(
    model: type[LightingModel],
    n,
    l,
    v,
    values,
    reps: int = 2,
    rel: float = 2.0**-21,
    seed: int = 0,
    terms: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """How much ``(D, S)`` move when the inputs move by a few float32 ulps.

    Each component of ``n``, ``l``, ``v`` is multiplied by ``1 +- rel``
    (random signs, ``rel`` = 4 float32 ulps), ``reps`` times; returns the
    largest change of ``D`` and of ``S``. Where a formula is steep (a highlight
    of shininess 10 000, Ward's alpha = 1e-4) float32 rounding inside the GPU
    moves the result by about this much. ``terms``: the model's ``(D, S)`` at
    ``n, l, v`` where the caller has them already (default: evaluated here).
    """
    rng = np.random.default_rng(seed)
    d0, s0 = terms if terms is not None else model.evaluate(n, l, v, values)
    sd, ss = np.zeros_like(d0), np.zeros_like(s0)
    for _ in range(reps):
        pert = [a * (1.0 + rel * rng.choice([-1.0, 1.0], size=a.shape)) for a in (n, l, v)]
        d, s = model.evaluate(*pert, values)
        sd = np.maximum(sd, np.abs(d - d0))
        ss = np.maximum(ss, np.abs(s - s0))
    return sd, ss


#: Relative GPU/NumPy tolerance. GLSL's exp2/log2 are only required to be good to 3 ulp and
#: llvmpipe's polynomial ones differ from NumPy by up to ~2e-4 relative; pow(x, 1e4) near x = 1
#: amplifies its log2 error to ~3e-3 (Phong at shininess 10 000).
RTOL = 4e-3


def allowed_difference(reference: np.ndarray, sensitivity: np.ndarray) -> np.ndarray:
    """The GPU/NumPy difference allowed at each sample: ``1e-5 + RTOL |ref| + 4 sensitivity``.

    ``sensitivity`` is :func:`perturbation_sensitivity`: the change float32
    rounding of the inputs alone can make.
    """
    return 1e-5 + RTOL * np.abs(reference) + 4.0 * sensitivity
