"""The BRDF plots of the measured model are in colour: its network per channel, not the mean."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.analysis.brdf_albedo import albedo
from vislight.analysis.brdf_plots import Brdf, incident, plane_direction, polar
from vislight.models import measured_data
from vislight.models.measured import Measured

WHITE = {"kd": (1.0, 1.0, 1.0), "ks": (0.5, 0.5, 0.5)}


def test_the_plotted_brdf_is_the_network_per_channel():
    brdf = Brdf.of(Measured, {"material": "gold-metallic-paint"}, WHITE)
    assert brdf.rgb and not brdf.grey
    l = incident(30.0)
    v = plane_direction(np.linspace(-80.0, 80.0, 33))
    f = brdf(np.broadcast_to(l, v.shape), v)
    want = measured_data.brdf(
        measured_data.load().weights_of("gold-metallic-paint"), np.array([0, 0, 1.0]), l, v
    )
    np.testing.assert_allclose(f, want, rtol=1e-9, atol=1e-12)
    # Gold: red above blue at the mirror direction, so the channels are not the mean.
    peak = polar(brdf, 30.0).values
    i = int(np.argmax(peak[:, 0]))
    assert peak[i, 0] > 1.5 * peak[i, 2]
    # The object's kd does not scale it, as it does not scale the picture (uses_material); the
    # model's tint does.
    dark = Brdf.of(Measured, {"material": "gold-metallic-paint"}, {"kd": (0.2, 0.4, 0.8)})
    np.testing.assert_array_equal(dark(np.broadcast_to(l, v.shape), v), f)
    tinted = Brdf.of(Measured, {"material": "gold-metallic-paint", "tint": (0.5, 1, 1)}, WHITE)
    np.testing.assert_allclose(tinted(np.broadcast_to(l, v.shape), v), f * [0.5, 1, 1])


@pytest.mark.parametrize("name", ["white-diffuse-bball", "gold-metallic-paint", "blue-acrylic"])
def test_the_albedo_at_normal_incidence_is_the_material_colour(name):
    """The dock's albedo (randomised QMC over v) at theta_in = 0 is the listed colour's albedo
    (a midpoint rule over l at v = n; the same by reciprocity), per channel."""
    a = albedo(Brdf.of(Measured, {"material": name}, WHITE), [0.0], samples=20000)
    want = np.asarray(measured_data.material(name).albedo)
    tol = 5 * a.stderr[0] + 0.02 * want.max()
    assert np.all(np.abs(a.albedo[0] - want) <= tol), (a.albedo[0], want, a.stderr[0])
    if name == "blue-acrylic":
        assert a.albedo[0, 2] > 1.5 * a.albedo[0, 0]
