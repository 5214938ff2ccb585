"""The irradiance map (:meth:`vislight.render.environment_map.EnvironmentMap.irradiance`,
computed as a convolution over azimuth by FFT) is the direct sum over every cell of its
quadrature: ``(1/pi) sum L(w) max(n.w, 0) sin(theta) dtheta dphi``, normal by normal."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.render.environment_map import (
    IRRADIANCE_ROWS,
    EnvironmentMap,
    directions,
)


def direct_sum(m: EnvironmentMap, normals: np.ndarray) -> np.ndarray:
    """The quadrature summed cell by cell for ``normals`` (N, 3): no symmetry used."""
    d, lw = m.irradiance_quadrature()
    cos = np.maximum(normals @ d.reshape(-1, 3).T, 0.0)
    return cos @ lw.reshape(-1, 3)


@pytest.mark.parametrize("shape", [(256, 512), (48, 96)])  # box-filtered first; read as it is
def test_the_irradiance_map_is_the_direct_sum_at_every_normal_checked(shape):
    rng = np.random.default_rng(7)
    radiance = rng.random((*shape, 3)).astype(np.float32) ** 4 * 5.0  # bright spots, no symmetry
    radiance[: shape[0] // 8, : shape[1] // 5] += 40.0  # a sun off every axis
    m = EnvironmentMap(radiance, "random")
    irr = m.irradiance()
    rows = IRRADIANCE_ROWS
    assert irr.shape == (rows, 2 * rows, 3) and irr.dtype == np.float32
    # the poles, the first and last columns and random normals of the grid
    picks = [(0, 0), (rows - 1, 2 * rows - 1), (rows // 2, 0), (rows // 2, 2 * rows - 1)]
    picks += [tuple(p) for p in rng.integers(0, [rows, 2 * rows], size=(300, 2))]
    j, i = np.array(picks).T
    nu = (i + 0.5) / (2 * rows)
    nv = j / (rows - 1)
    want = direct_sum(m, directions(nu, nv))
    got = irr[j, i]
    assert np.abs(got - want).max() <= 1e-6 * np.abs(want).max(), np.abs(got - want).max()
    assert m.irradiance() is irr  # computed once per map
