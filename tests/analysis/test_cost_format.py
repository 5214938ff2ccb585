"""The study's ns/pixel column never shows a negative time (issue 16), even where the whole
interval of a model's cost over the flat baseline fell under 0 on a loaded machine."""

from __future__ import annotations

import pytest

from vislight.analysis.cost import ModelCost
from vislight.analysis.cost_report import format_ns


def _cost(ci):
    return ModelCost("m", "M", {}, {}, 1.0, max(ci[0], 0.0), None, 0.0, 0.0, None,
                     ns_per_pixel_ci=ci)  # fmt: skip


def test_ns_per_pixel_is_shown_with_its_interval_or_below_noise_never_negative():
    assert format_ns(_cost((1.5, 2.5))) == "1.5 [1.5, 2.5]"
    assert format_ns(_cost((-3.0, 4.0))) == "below noise (< 4.0)"
    assert format_ns(_cost((-1936.4, -12.0))) == "below noise"


def test_the_ratio_to_lambert_is_a_number_wherever_its_interval_excludes_1():
    from vislight.analysis.cost import cost_ratio

    # 71 ms/frame against Lambert's 13 over a 12.9 ms flat baseline: Lambert's own shading
    # cost reaches 0, the model's is far above it (the panel said "below noise")
    ratio, (lo, hi) = cost_ratio(58.1, (57.0, 59.0), 0.1, (-0.2, 0.4))
    assert ratio == pytest.approx(581.0) and lo == pytest.approx(142.5) and hi == float("inf")
    # Lambert's at 0 or below: the lower bound
    ratio, (lo, _) = cost_ratio(58.1, (57.0, 59.0), -0.1, (-0.3, 0.4))
    assert ratio == pytest.approx(142.5) == lo
    # both measurably above 0: the ratio, even where its interval holds 1
    assert cost_ratio(1.0, (0.8, 1.2), 1.0, (0.9, 1.1))[0] == pytest.approx(1.0)
    # within noise of each other and Lambert's of 0: no number
    assert cost_ratio(0.2, (-0.1, 0.5), 0.1, (-0.3, 0.4))[0] is None
