"""Image metrics of two linear images (vislight.app.difference.image_metrics), against NumPy by
hand on small known images: a mask, a non-finite pixel, identical images, an empty region."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from vislight.analysis.fit import rel_rmse
from vislight.app.difference import PSNR_PEAK, difference_metrics, image_metrics

# Two 2 x 3 images; right - left is 0.1 per value at (0, 0), 0.2 at (0, 1), ... known by hand.
LEFT = np.array(
    [
        [[0.5, 0.5, 0.5], [0.2, 0.4, 0.6], [0.0, 0.0, 0.0]],
        [[1.0, 0.0, 0.5], [0.3, 0.3, 0.3], [0.0, 0.0, 0.0]],
    ],
    np.float32,
)
DELTA = np.array(
    [
        [[0.1, 0.1, 0.1], [0.2, -0.2, 0.0], [0.0, 0.0, 0.0]],
        [[-0.5, 0.25, 0.0], [0.0, 0.0, 0.4], [0.05, 0.0, 0.0]],
    ],
    np.float32,
)
RIGHT = LEFT + DELTA
# The object: the left two columns (the right column is background, 0 in the left image).
MASK = np.array([[True, True, False], [True, True, False]])


def by_hand(left, right, mask):
    """The metrics computed here again, from the definitions, over the masked values."""
    a = left[mask].astype(np.float64).ravel()
    b = right[mask].astype(np.float64).ravel()
    d = b - a
    mse = np.sum(d * d) / d.size
    return {
        "mae": np.sum(np.abs(d)) / d.size,
        "rmse": np.sqrt(mse),
        "rel_rmse": np.sqrt(mse) / np.sqrt(np.sum(a * a) / a.size),
        "max": np.max(np.abs(d)),
        "psnr": 10 * np.log10(1.0 / mse),
    }


@pytest.mark.parametrize("mask", [None, MASK], ids=["image", "object"])
def test_the_metrics_are_those_computed_by_hand(mask):
    m = image_metrics(LEFT, RIGHT, mask)
    region = np.ones((2, 3), bool) if mask is None else mask
    want = by_hand(LEFT, RIGHT, region)
    assert (m.pixels, m.compared, m.non_finite) == (region.sum(), region.sum(), 0)
    for name, value in want.items():
        assert getattr(m, name) == pytest.approx(value, rel=1e-6), name
    assert m.undefined == {}
    assert PSNR_PEAK == 1.0


def test_the_object_and_the_image_differ_where_the_background_does():
    m = difference_metrics(LEFT, RIGHT, MASK)
    # The background pixel (1, 2) differs by 0.05 in red: in the image, not in the object.
    assert m["object"].pixels == 4 and m["image"].pixels == 6
    assert m["object"].mae == pytest.approx(by_hand(LEFT, RIGHT, MASK)["mae"], rel=1e-6)
    assert m["image"].mae == pytest.approx(np.abs(DELTA).mean(), rel=1e-6)
    assert m["image"].mae != pytest.approx(m["object"].mae)


def test_relative_rmse_is_the_cost_studys():
    m = image_metrics(LEFT, RIGHT, MASK)
    assert m.rel_rmse == rel_rmse(RIGHT, LEFT, MASK)  # the same code, not a second formula


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("side", ["left", "right"])
def test_a_non_finite_pixel_is_counted_and_left_out(bad, side):
    left, right = LEFT.copy(), RIGHT.copy()
    (left if side == "left" else right)[0, 1, 2] = bad  # one channel of one object pixel
    m = image_metrics(left, right, MASK)
    assert (m.pixels, m.compared, m.non_finite) == (4, 3, 1)
    rest = MASK.copy()
    rest[0, 1] = False
    for name, value in by_hand(LEFT, RIGHT, rest).items():
        assert getattr(m, name) == pytest.approx(value, rel=1e-6), name
        assert math.isfinite(getattr(m, name))
    whole = image_metrics(left, right)
    assert (whole.pixels, whole.compared, whole.non_finite) == (6, 5, 1)


def test_identical_images_have_no_error_and_psnr_none_with_its_reason():
    m = image_metrics(LEFT, LEFT.copy(), MASK)
    assert (m.mae, m.rmse, m.rel_rmse, m.max) == (0.0, 0.0, 0.0, 0.0)
    assert m.psnr is None
    assert "identical" in m.undefined["psnr"] and "infinite" in m.undefined["psnr"]
    assert set(m.undefined) == {"psnr"}
    doc = m.to_json()
    assert doc["psnr"] is None and doc["undefined"] == {"psnr": m.undefined["psnr"]}
    json.dumps(doc, allow_nan=False)  # strict JSON: no NaN, no Infinity


def test_an_empty_region_gives_none_for_every_metric():
    m = image_metrics(LEFT, RIGHT, np.zeros((2, 3), bool))
    assert (m.pixels, m.compared, m.non_finite) == (0, 0, 0)
    for name in ("mae", "rmse", "rel_rmse", "max", "psnr"):
        assert getattr(m, name) is None
        assert m.undefined[name] == "no pixel in the region"
    json.dumps(m.to_json(), allow_nan=False)


def test_a_region_without_a_finite_pixel_gives_none_for_every_metric():
    left = LEFT.copy()
    left[MASK] = np.nan
    m = image_metrics(left, RIGHT, MASK)
    assert (m.pixels, m.compared, m.non_finite) == (4, 0, 4)
    assert all(getattr(m, n) is None for n in ("mae", "rmse", "rel_rmse", "max", "psnr"))
    assert set(m.undefined.values()) == {"no pixel finite in both images"}


def test_a_black_reference_has_no_relative_rmse():
    left = np.zeros_like(LEFT)
    m = image_metrics(left, RIGHT, MASK)
    assert m.rel_rmse is None and "left image is 0" in m.undefined["rel_rmse"]
    assert m.rmse == pytest.approx(np.sqrt(np.mean(RIGHT[MASK].astype(np.float64) ** 2)))
    json.dumps(m.to_json(), allow_nan=False)


def test_images_of_two_shapes_or_a_wrong_mask_are_refused():
    with pytest.raises(ValueError, match="one shape"):
        image_metrics(LEFT, RIGHT[:, :2])
    with pytest.raises(ValueError, match="mask"):
        image_metrics(LEFT, RIGHT, MASK[:, :2])


def test_the_difference_renderer_gives_the_metrics_of_its_renders_over_the_object():
    from vtkmodules.vtkRenderingCore import vtkCamera

    from vislight.app.difference import DifferenceRenderer
    from vislight.render.camera import apply_camera, camera_for
    from vislight.scene.document import Scene

    scene = Scene.single(mesh="sphere", model="lambert").with_views(right="phong")
    camera = vtkCamera()
    apply_camera(camera, camera_for("front", "perspective", (0, 0, 0), 1.0))
    d = DifferenceRenderer()
    try:
        with pytest.raises(RuntimeError, match="update"):
            d.metrics()
        d.update(scene, camera, (48, 40))
        left, right = d.images["left"], d.images["right"]
        assert d.coverage.shape == (40, 48) and 0.1 < d.coverage.mean() < 0.9
        assert not (left[~d.coverage].any() or right[~d.coverage].any())  # background 0
        m = d.metrics()
        assert m["object"].pixels == int(d.coverage.sum()) and m["image"].pixels == 48 * 40
        for region, mask in (("object", d.coverage), ("image", np.ones((40, 48), bool))):
            for name, value in by_hand(left, right, mask).items():
                assert getattr(m[region], name) == pytest.approx(value, rel=1e-6)
    finally:
        d.close()
