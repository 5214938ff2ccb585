"""The study's ns/pixel column never shows a negative time (issue 16), even where the whole
interval of a model's cost over the flat baseline fell under 0 on a loaded machine."""

from __future__ import annotations

from vislight.analysis.cost import ModelCost
from vislight.analysis.cost_report import format_ns


def _cost(ci):
    return ModelCost("m", "M", {}, {}, 1.0, max(ci[0], 0.0), None, 0.0, 0.0, None,
                     ns_per_pixel_ci=ci)  # fmt: skip


def test_ns_per_pixel_is_shown_with_its_interval_or_below_noise_never_negative():
    assert format_ns(_cost((1.5, 2.5))) == "1.5 [1.5, 2.5]"
    assert format_ns(_cost((-3.0, 4.0))) == "below noise (< 4.0)"
    assert format_ns(_cost((-1936.4, -12.0))) == "below noise"
