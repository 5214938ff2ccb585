"""The measured materials' data file: the converted weights are the .h5 networks, the
coordinates are the source's, the file is checked on load."""

from __future__ import annotations

import io
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest

from vislight.models import measured_data

ROOT = Path(__file__).resolve().parents[2]
#: ../shared/data/measured of the repository (or of the repository beside this worktree).
DATA = next(
    (
        base / "shared" / "data" / "measured"
        for base in (ROOT.parent, ROOT.parents[1])
        if (base / "shared" / "data" / "measured").is_dir()
    ),
    None,
)


def _h5_networks():
    """``(source, name, weights)`` of every .h5 in the shared archives, read with h5py."""
    h5py = pytest.importorskip("h5py")
    if DATA is None:
        pytest.skip("../shared/data/measured is not here")
    for source, archive in measured_data.ARCHIVES.items():
        with zipfile.ZipFile(DATA / archive) as z:
            for member in sorted(z.namelist()):
                if not member.endswith(".h5") or "/npy/" in member:
                    continue
                with h5py.File(io.BytesIO(z.read(member)), "r") as f:
                    w = {}
                    for i in (1, 2, 3):
                        g = f[f"dense_{i}/dense_{i}"]
                        w[f"w{i}"] = np.asarray(g["kernel:0"])
                        w[f"b{i}"] = np.asarray(g["bias:0"])
                yield source, Path(member).stem, w


def _keras_forward(w, x):
    """The Keras model as its JSON describes it: Dense(relu), Dense(relu), Dense, exp(x) - 1,
    in float32 as Keras computes it."""
    a = np.maximum(x.astype(np.float32) @ w["w1"] + w["b1"], 0)
    a = np.maximum(a @ w["w2"] + w["b2"], 0)
    return np.exp(a @ w["w3"] + w["b3"]) - 1


def test_converted_weights_reproduce_the_h5_networks():
    data = measured_data.load()
    seen = []
    rng = np.random.default_rng(0)
    theta = rng.uniform(0, np.pi / 2, (512, 3))
    x = np.stack(
        [
            np.sin(theta[:, 0]),
            np.zeros(512),
            np.cos(theta[:, 0]),
            np.sin(theta[:, 1]) * np.cos(4 * theta[:, 2]),
            np.sin(theta[:, 1]) * np.sin(4 * theta[:, 2]),
            np.cos(theta[:, 1]),
        ],
        axis=-1,
    )
    for source, name, w in _h5_networks():
        m = measured_data.material(name)
        assert m.source == source
        ours = data.weights_of(name)
        for k in measured_data.WEIGHT_KEYS:
            assert ours[k].dtype == np.float32
            np.testing.assert_array_equal(ours[k], w[k], err_msg=f"{name} {k}")
        keras = np.maximum(_keras_forward(w, x), 0)
        np.testing.assert_allclose(measured_data.network(ours, x), keras, rtol=1e-4, atol=1e-6)
        seen.append(name)
    assert len(seen) == 159 == len(measured_data.materials())
    assert {s: len(measured_data.materials(s)) for s in measured_data.ARCHIVES} == {
        "merl": 100,
        "rgl": 51,
        "nielsen": 8,
    }


def test_the_file_records_its_provenance():
    prov = measured_data.load().provenance
    assert prov["repository"] == "asztr/Neural-BRDF"
    assert prov["commit"] == measured_data.SOURCE_COMMIT
    assert set(prov["archives"]) == set(measured_data.ARCHIVES)
    assert (ROOT / "assets" / "measured" / "LICENSE").read_text().startswith("MIT License")


def test_representative_colour_is_the_albedo_of_the_weights():
    data = measured_data.load()
    for name in ("white-diffuse-bball", "blue-acrylic", "paper_red_rgb"):
        m = measured_data.material(name)
        np.testing.assert_allclose(m.albedo, measured_data.albedo(data.weights_of(name)), rtol=1e-5)
    assert measured_data.material("spectralon_rgb").albedo[0] > 0.9  # a white reference target
    red = measured_data.material("paper_red_rgb").albedo
    assert red[0] > 3 * red[2]
    assert measured_data.material("blue-acrylic").colour.startswith("#")


def _rotate(x, axis, angle):
    """Rodrigues' rotation of vectors ``x`` about ``axis`` by ``angle`` (per row)."""
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    axis = np.broadcast_to(axis, x.shape)
    return x * c + axis * np.sum(axis * x, -1, keepdims=True) * (1 - c) + np.cross(axis, x) * s


def test_inputs_are_the_rusinkiewicz_rotations_of_the_light_direction():
    rng = np.random.default_rng(3)
    l, v = (rng.normal(size=(2000, 3)) for _ in range(2))
    l[:, 2], v[:, 2] = np.abs(l[:, 2]), np.abs(v[:, 2])
    l /= np.linalg.norm(l, axis=1, keepdims=True)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    h = (l + v) / np.linalg.norm(l + v, axis=1, keepdims=True)
    theta_h, phi_h = np.arccos(h[:, 2]), np.arctan2(h[:, 1], h[:, 0])
    d = _rotate(_rotate(l, [0.0, 0.0, 1.0], -phi_h), [0.0, 1.0, 0.0], -theta_h)
    x = measured_data.hd_inputs([0.0, 0.0, 1.0], l, v)
    np.testing.assert_allclose(x[:, 0], np.sin(theta_h), atol=1e-12)
    np.testing.assert_allclose(x[:, 2], np.cos(theta_h), atol=1e-12)
    np.testing.assert_allclose(x[:, 3:], d, atol=1e-12)
    # Any frame: the same inputs for a rotated normal and directions.
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    np.testing.assert_allclose(measured_data.hd_inputs(q[:, 2], l @ q.T, v @ q.T), x, atol=1e-10)
    # Exchanging l and v is phi_d -> phi_d + pi.
    np.testing.assert_allclose(
        measured_data.hd_inputs([0, 0, 1.0], v, l), x * [1, 1, 1, -1, -1, 1], atol=1e-12
    )


def test_symmetrised_brdf_is_reciprocal_and_continuous_through_the_normal():
    w = measured_data.load().weights_of("gold-metallic-paint")
    rng = np.random.default_rng(5)
    l, v = (rng.normal(size=(500, 3)) for _ in range(2))
    l[:, 2], v[:, 2] = np.abs(l[:, 2]), np.abs(v[:, 2])
    l /= np.linalg.norm(l, axis=1, keepdims=True)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    n = [0.0, 0.0, 1.0]
    np.testing.assert_allclose(
        measured_data.brdf(w, n, l, v), measured_data.brdf(w, n, v, l), rtol=1e-12
    )
    # The half vector crossing the normal: v fixed, l through the mirror direction.
    v0 = np.array([0.5, 0.0, np.sqrt(0.75)])

    def through(e):
        l0 = np.stack([-v0[0] + np.array([-e, e]), np.zeros(2), np.full(2, v0[2])], axis=-1)
        return l0 / np.linalg.norm(l0, axis=1, keepdims=True)

    f = measured_data.brdf(w, n, through(1e-9), v0)
    assert np.abs(f[0] - f[1]).max() <= 1e-6 * np.abs(f).max()
    # 3e-6 either side: sin(theta_h) = 1.3e-6, above FRAME_FLOOR, so the frame across h is
    # the one along n - (n.h) h, which flips sign there: the raw network jumps by 2 %, the
    # symmetrised and blended value moves only by its slope.
    l0 = through(3e-6)
    assert (measured_data.hd_inputs(n, l0, v0)[:, 0] > measured_data.FRAME_FLOOR).all()
    f = measured_data.brdf(w, n, l0, v0)
    assert np.abs(f[0] - f[1]).max() <= 1e-5 * np.abs(f).max()
    raw = measured_data.network(w, measured_data.hd_inputs(n, l0, v0))
    assert np.abs(raw[0] - raw[1]).max() > 1e-2 * np.abs(raw).max()  # the raw network jumps there


def test_unknown_material_lists_the_closest_names():
    with pytest.raises(measured_data.UnknownMaterialError) as err:
        measured_data.material("white-difuse-bball")
    msg = str(err.value)
    assert "\n" not in msg
    assert "white-diffuse-bball" in msg and "closest" in msg
    with pytest.raises(ValueError, match="unknown source"):
        measured_data.materials("cornell")


@pytest.mark.parametrize("damage", ["truncated", "tampered", "missing"])
def test_a_damaged_data_file_gets_a_clear_message(tmp_path, monkeypatch, damage):
    (tmp_path / "measured").mkdir()
    target = tmp_path / "measured" / "nbrdf.npz"
    source = measured_data.data_path()
    if damage == "truncated":
        target.write_bytes(source.read_bytes()[:5000])
    elif damage == "tampered":
        with np.load(source) as z:
            arrays = {k: z[k] for k in z.files}
        arrays["w2"][7, 3, 4] += 0.25
        np.savez(target, **arrays)
    else:
        shutil.rmtree(tmp_path / "measured")
    monkeypatch.setenv("VISLIGHT_ASSETS", str(tmp_path))
    measured_data.clear_cache()
    try:
        with pytest.raises(measured_data.MeasuredDataError) as err:
            measured_data.load()
    finally:
        monkeypatch.undo()
        measured_data.clear_cache()
    msg = str(err.value)
    assert str(target) in msg and "\n" not in msg
    assert ("no data file" if damage == "missing" else "is damaged") in msg
    if damage == "tampered":
        assert "SHA-256" in msg


def test_the_former_module_name_still_imports_every_public_name():
    from vislight.models import nbrdf

    assert nbrdf.__all__ == measured_data.__all__
    for name in measured_data.__all__:
        assert getattr(nbrdf, name) is getattr(measured_data, name), name
