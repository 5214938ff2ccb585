"""Errors net of a Monte Carlo reference's own noise.

A reference pixel ``r = mu + n`` is the converged value ``mu`` plus noise ``n`` of variance
``v`` (the reference's per-pixel variance of its mean, :attr:`ReferenceResult.variance`,
estimated from its chunks). For an image ``a`` the expected squared error is
``E[(a - r)^2] = (a - mu)^2 + v``: the reference's noise adds ``v`` to every squared error, so a
model that is exact shows the reference's noise as its error. The net figure subtracts it::

    rel_rmse_net = sqrt(max(mean((a - r)^2 - v), 0) / mean(r^2 - v))

over the object's interior pixels and all channels. Its interval (95 %) is that of the mean of
``d = (a - r)^2 - v`` under the reference's noise alone (pixels independent; the three channels
of a pixel taken as fully correlated): per value ``Var d = 4 e^2 v + 2 v^2 (1 + 1/(k - 1))``
(Gaussian noise; ``e^2 = max(d, 0)``; ``v`` estimated from ``k`` chunks), its ends clipped at 0
before the square root. An exact reference (no variance) gives the plain error and a
zero-width interval.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["NetError", "net_error", "reference_noise", "Z95"]

#: The two-sided 95 % normal quantile.
Z95 = 1.959963984540054


@dataclass(frozen=True)
class NetError:
    """An image's error against a Monte Carlo reference, and net of the reference's noise.

    Attributes
    ----------
    rel_rmse : float
        ``rms(a - r) / rms(r)`` (:func:`vislight.analysis.fit.rel_rmse`).
    noise : float
        The reference's estimated relative noise over the same pixels, ``sqrt(mean v) / rms(r)``.
    net : float
        The error net of the noise (see the module docstring), never below 0.
    net_ci : (float, float)
        Its 95 % interval.
    """

    rel_rmse: float
    noise: float
    net: float
    net_ci: tuple[float, float]


def _pixels(x, mask) -> np.ndarray:
    a = np.asarray(x, np.float64)
    return a[mask].reshape(-1, a.shape[-1] if a.ndim == 3 else 1)


def reference_noise(reference: np.ndarray, variance: np.ndarray | None, mask) -> float:
    """The reference's relative noise ``sqrt(mean v) / rms(r)`` over ``mask`` (0 when exact)."""
    b = _pixels(reference, mask)
    if variance is None or b.size == 0:
        return 0.0
    v = _pixels(variance, mask)
    den = math.sqrt(float(np.mean(b * b)))
    return math.sqrt(float(np.mean(v))) / den if den > 0 else float("nan")


def net_error(
    image: np.ndarray,
    reference: np.ndarray,
    variance: np.ndarray | None,
    mask: np.ndarray,
    chunks: int = 0,
) -> NetError:
    """``image``'s error against ``reference`` (of per-pixel variance ``variance`` from
    ``chunks`` chunks; None: exact) over ``mask``, gross and net of the reference's noise.

    Parameters
    ----------
    image, reference : ndarray (H, W, 3)
    variance : ndarray (H, W, 3) or None
    mask : ndarray (H, W) bool
    chunks : int
        How many chunks the variance was estimated from (its own uncertainty; 0: ignored).

    Returns
    -------
    NetError
        NaN figures where the reference is black on the mask or the image is not finite there.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(1)
    >>> mu = np.full((64, 64, 3), 0.5)
    >>> v = np.full_like(mu, 0.05**2)
    >>> ref = mu + rng.normal(0.0, 0.05, (64, 64, 1))  # the channels of a pixel share the noise
    >>> e = net_error(mu, ref, v, np.ones((64, 64), bool), chunks=16)
    >>> round(e.rel_rmse, 2), round(e.noise, 2), e.net_ci[0]
    (0.1, 0.1, 0.0)
    """
    a, b = _pixels(image, mask), _pixels(reference, mask)
    nan = float("nan")
    if b.size == 0 or not np.isfinite(a).all():
        return NetError(nan, nan, nan, (nan, nan))
    sq = (a - b) ** 2
    den2_gross = float(np.mean(b * b))
    if den2_gross <= 0:
        return NetError(nan, nan, nan, (nan, nan))
    gross = math.sqrt(float(np.mean(sq)) / den2_gross)
    if variance is None:
        return NetError(gross, 0.0, gross, (gross, gross))
    v = _pixels(variance, mask)
    d = sq - v
    den2 = float(np.mean(b * b - v))
    den2 = den2 if den2 > 0 else den2_gross
    mse = float(np.mean(d))
    extra = 1.0 + (1.0 / (chunks - 1) if chunks > 1 else 0.0)
    var_d = 4.0 * np.maximum(d, 0.0) * v + 2.0 * v * v * extra
    pixel_sd = np.sqrt(var_d).sum(axis=1)  # the channels of a pixel: fully correlated
    se = math.sqrt(float(np.sum(pixel_sd**2))) / d.size
    lo, hi = mse - Z95 * se, mse + Z95 * se
    noise = math.sqrt(float(np.mean(v)) / den2_gross)
    return NetError(
        gross,
        noise,
        math.sqrt(max(mse, 0.0) / den2),
        (math.sqrt(max(lo, 0.0) / den2), math.sqrt(max(hi, 0.0) / den2)),
    )
