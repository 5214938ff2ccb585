"""vislight.analysis.brdf_figures: the matplotlib figures of the BRDF plots, written as PNG."""

from __future__ import annotations

import pytest

from vislight.analysis.brdf_figures import COLOURS, figure, value_label, write_figure
from vislight.analysis.brdf_plots import Brdf, polar, slice_grid
from vislight.models import default_registry


def test_value_labels_say_what_is_plotted():
    assert value_label("luminance", False, False) == "f (1/sr), luminance"
    assert value_label("red", True, True) == "log\u2081\u2080(f cos \u03b8\u1d62 + 1), red"


def test_polar_figure_draws_each_brdf_in_its_view_colour(tmp_path):
    brdfs = [Brdf.of(default_registry().get(m)) for m in ("lambert", "phong")]
    fig = figure("polar", [polar(b, 45.0) for b in brdfs], theta_in_deg=45.0)
    (ax,) = fig.axes
    assert ax.name == "polar"
    colours = [line.get_color() for line in ax.get_lines()]
    assert COLOURS[0] in colours and COLOURS[1] in colours
    out = write_figure(fig, tmp_path / "polar.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_slice_of_two_brdfs_adds_their_difference():
    brdfs = [Brdf.of(default_registry().get(m)) for m in ("blinn-phong", "ward")]
    fig = figure("slice", [slice_grid(b, resolution=16) for b in brdfs])
    titles = [ax.get_title() for ax in fig.axes]
    assert "Ward (isotropic) \u2212 Blinn-Phong" in titles
    with pytest.raises(ValueError, match="unknown plot kind 'pie'"):
        figure("pie", [])
