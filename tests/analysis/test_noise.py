"""Errors net of a Monte Carlo reference's noise (vislight.analysis.noise), on images whose
truth is known: an exact model shows the noise as its error and 0 net of it; a biased one its
bias; an exact reference its plain error."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.analysis.noise import net_error, reference_noise

MASK = np.ones((48, 48), bool)


def _reference(sigma, seed, chunks=16):
    """A reference of a grey object (0.5) and its estimated variance from ``chunks`` chunks."""
    rng = np.random.default_rng(seed)
    draws = 0.5 + rng.normal(0.0, sigma * np.sqrt(chunks), (chunks, 48, 48, 1))
    draws = np.repeat(draws, 3, axis=-1)  # the channels of a pixel share their samples
    return draws.mean(axis=0), draws.var(axis=0, ddof=1) / chunks


@pytest.mark.parametrize("seed", range(5))
def test_an_exact_model_is_off_by_the_noise_and_zero_net_of_it(seed):
    ref, var = _reference(0.02, seed)
    truth = np.full_like(ref, 0.5)
    e = net_error(truth, ref, var, MASK, chunks=16)
    assert e.noise == pytest.approx(0.04, rel=0.1)
    assert e.rel_rmse == pytest.approx(e.noise, rel=0.1)
    assert e.net_ci[0] == 0.0 and e.net <= e.net_ci[1] < 0.5 * e.noise


@pytest.mark.parametrize("bias", [0.01, 0.03])
def test_a_biased_model_is_off_by_its_bias_net_of_the_noise(bias):
    hits = 0
    for seed in range(10):
        ref, var = _reference(0.02, seed)
        e = net_error(np.full_like(ref, 0.5 + bias), ref, var, MASK, chunks=16)
        true = bias / 0.5
        assert e.rel_rmse > true  # the gross error has the noise on top
        hits += e.net_ci[0] <= true <= e.net_ci[1]
    assert hits >= 8  # a 95 % interval


def test_an_exact_reference_gives_the_plain_error_and_no_noise():
    ref = np.full((48, 48, 3), 0.5)
    e = net_error(ref * 1.1, ref, None, MASK)
    assert e.noise == 0.0 and e.rel_rmse == pytest.approx(0.1)
    assert e.net == e.rel_rmse and e.net_ci == (e.rel_rmse, e.rel_rmse)
    assert reference_noise(ref, None, MASK) == 0.0


def test_undefined_errors_are_nan_not_a_crash():
    ref, var = _reference(0.02, 0)
    bad = np.full_like(ref, np.nan)
    assert np.isnan(net_error(bad, ref, var, MASK).net)
    assert np.isnan(net_error(ref, np.zeros_like(ref), var, MASK).rel_rmse)
