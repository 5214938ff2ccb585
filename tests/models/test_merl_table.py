"""Raw MERL tables: the file layout, the MERL lookup evaluating a table written from an analytic
model back to that model, the GPU atlas, and bad files refused in one line each."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import merl_analytic

from vislight.models import merl_table as mt
from vislight.models.measured_data import hd_inputs, table_brdf


def _directions(rng, k, min_z=0.15):
    x = rng.normal(size=(k, 3))
    x[:, 2] = np.abs(x[:, 2]) + min_z
    return x / np.linalg.norm(x, axis=1, keepdims=True)


@pytest.fixture(scope="module")
def table(merl_table_file):
    return mt.read_table(merl_table_file)


def test_the_file_is_little_endian_dims_then_three_channels_of_float64(merl_table_file):
    raw = merl_table_file.read_bytes()
    assert len(raw) == mt.FILE_BYTES == 12 + 3 * 90 * 90 * 180 * 8
    assert tuple(np.frombuffer(raw[:12], "<i4")) == (90, 90, 180)
    th, td, pd = mt.bin_centres()
    rng = np.random.default_rng(0)
    for _ in range(20):
        ih, i_d, ip, c = (int(rng.integers(n)) for n in (90, 90, 180, 3))
        offset = 12 + 8 * (c * 90 * 90 * 180 + ip + 180 * (i_d + 90 * ih))
        stored = np.frombuffer(raw[offset : offset + 8], "<f8")[0]
        want = merl_analytic(th[ih], td[i_d], pd[ip])[c] / mt.SCALE[c]
        assert stored == pytest.approx(want, rel=1e-12)


def test_the_bins_follow_the_merl_lookup():
    half = 0.5 * math.pi
    # theta_h's square-root mapping: a bin i starts at (i / 90)^2 pi/2
    ih, _, _ = mt.indices(
        np.array([0.0, (1.5 / 90) ** 2 * half, (10.5 / 90) ** 2 * half, half]), 0, 0
    )
    assert ih.tolist() == [0, 1, 10, 89]
    _, i_d, _ = mt.indices(0, np.array([0.0, 0.5 / 90 * half, 45.5 / 90 * half, half]), 0)
    assert i_d.tolist() == [0, 0, 45, 89]
    # phi_d folded by reciprocity: phi_d and phi_d + pi are one bin
    phi = np.array([0.1, 1.0, 3.0])
    assert mt.indices(0, 0, phi)[2].tolist() == mt.indices(0, 0, phi - math.pi)[2].tolist()
    assert mt.indices(0, 0, np.array([math.pi - 1e-9, math.pi]))[2].tolist() == [179, 179]


def test_a_table_of_an_analytic_model_evaluates_back_to_it(table):
    rng = np.random.default_rng(1)
    k = 20000
    n = np.array([0.0, 0.0, 1.0])
    l, v = _directions(rng, k), _directions(rng, k)
    got = table_brdf(table, n, l, v)
    theta_h, theta_d, phi_d = mt.angles(hd_inputs(n, l, v))
    np.testing.assert_array_equal(got, mt.lookup(table, theta_h, theta_d, phi_d))
    # exactly the model at the centre of the bin the directions fall in (float32 storage)
    ih, i_d, ip = mt.indices(theta_h, theta_d, phi_d)
    th, td, pd = mt.bin_centres()
    np.testing.assert_allclose(got, merl_analytic(th[ih], td[i_d], pd[ip]), rtol=2e-7)
    # and the model itself within the table's quantisation
    exact = merl_analytic(theta_h, theta_d, phi_d)
    rel = np.abs(got - exact) / exact
    assert np.median(rel) < 0.01 and np.percentile(rel, 99) < 0.1, (np.median(rel), rel.max())
    # the Lambert term alone is constant: where the lobe has died out the table is kd / pi
    far = theta_h > 0.9
    np.testing.assert_allclose(got[far], np.broadcast_to(exact[far], got[far].shape), rtol=1e-3)


def test_the_lookup_is_reciprocal_and_zero_below_the_horizon(table):
    rng = np.random.default_rng(2)
    n = np.array([0.0, 0.0, 1.0])
    l, v = _directions(rng, 2000), _directions(rng, 2000)
    np.testing.assert_array_equal(table_brdf(table, n, l, v), table_brdf(table, n, v, l))
    below = l * np.array([1.0, 1.0, -1.0])
    assert not table_brdf(table, n, below, v).any()


def test_negative_values_are_missing_read_as_zero(tmp_path):
    rgb = np.full((90, 90, 180, 3), 0.1)
    rgb[:, 80:, :, :] = -1.0  # grazing theta_d not measured
    t = mt.read_table(mt.write_table(tmp_path / "holes.binary", rgb))
    assert t.missing == 3 * 90 * 10 * 180
    assert np.all(t.rgb[:, 80:] == 0.0) and np.allclose(t.rgb[:, :80], 0.1, rtol=1e-6)


def test_the_atlas_holds_each_bin_at_its_texel(table):
    a = mt.atlas(table)
    assert a.shape == mt.ATLAS_SHAPE == (810, 1800, 3) and a.dtype == np.float32
    for ih, i_d, ip in ((0, 0, 0), (9, 89, 179), (10, 3, 4), (89, 45, 100)):
        x, y = ip + 180 * (ih % 10), i_d + 90 * (ih // 10)
        np.testing.assert_array_equal(a[y, x], table.rgb[ih, i_d, ip])


def _header(dims) -> bytes:
    return np.asarray(dims, "<i4").tobytes()


@pytest.mark.parametrize(
    "name, content, says",
    [
        ("empty.binary", b"", "too short for the header"),
        ("dims.binary", _header((90, 90, 360)) + b"\0" * 64, "dimensions (90, 90, 360)"),
        ("short.binary", _header((90, 90, 180)) + b"\0" * 800, "truncated or padded"),
    ],
)
def test_bad_files_are_refused_in_one_line(tmp_path, name, content, says):
    p = tmp_path / name
    p.write_bytes(content)
    with pytest.raises(mt.MerlTableError) as err:
        mt.read_table(p)
    msg = str(err.value)
    assert "\n" not in msg and says in msg and name in msg


def test_nan_values_and_unreadable_files_are_refused(tmp_path):
    rgb = np.full((90, 90, 180, 3), 0.1)
    rgb[3, 4, 5, 1] = np.nan
    rgb[7, 4, 5, 2] = np.inf
    p = mt.write_table(tmp_path / "nan.binary", rgb)
    with pytest.raises(mt.MerlTableError, match="2 values are NaN or infinite"):
        mt.read_table(p)
    with pytest.raises(mt.MerlTableError, match="cannot be read"):
        mt.read_table(tmp_path)  # a folder
    with pytest.raises(mt.MerlTableError, match="cannot be read"):
        mt.read_table(tmp_path / "nowhere.binary")


def test_writes_are_atomic(tmp_path):
    with pytest.raises(ValueError):
        mt.write_table(tmp_path / "x.binary", np.zeros((90, 90, 3)))
    assert list(tmp_path.iterdir()) == []
