"""A raw MERL table as a reference: ``merl-binary:PATH`` and ``user:NAME`` resolve to the
table (one line for a bad file), and where integration is needed Mitsuba's BSDF plugin
evaluates the same lookup: with the direct integrator it reproduces the exact reference."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.models.merl_table import MerlTableError
from vislight.reference.presets import check_reference, is_measured, measured_reference


def test_table_references_resolve(merl_table_file, user_merl, tmp_path):
    ref = f"merl-binary:{merl_table_file}"
    assert is_measured(ref) and is_measured(f"user:{user_merl}")
    m = measured_reference(ref)
    assert (m.source, m.path) == ("merl-binary", merl_table_file)
    u = measured_reference(f"user:{user_merl}")
    assert u.source == "user" and u.path.read_bytes() == merl_table_file.read_bytes()
    bad = tmp_path / "bad.binary"
    bad.write_bytes(b"\0" * 40)
    with pytest.raises(MerlTableError, match="bad.binary"):
        check_reference(f"merl-binary:{bad}")
    with pytest.raises(ValueError, match="unknown measured material 'nope'"):
        check_reference("user:nope")


def test_mitsuba_with_the_table_plugin_agrees_with_the_exact_reference(merl_table_file):
    pytest.importorskip("mitsuba")
    from vislight.analysis.cost import study_scene
    from vislight.analysis.fit import object_mask
    from vislight.reference import render_reference, spec_from_scene
    from vislight.reference.exact import exact_reference
    from vislight.render.offscreen import OffscreenRenderer
    from vislight.scene.document import Scene

    ref = f"merl-binary:{merl_table_file}"
    scene = study_scene(Scene.single(mesh="sphere", model="lambert"))
    spec = spec_from_scene(scene, (32, 32), ref, max_spp=16, min_spp=16, brdf_samples=16)
    mitsuba = render_reference(spec, use_cache=False)
    assert mitsuba.variant == "scalar_rgb" and mitsuba.spp == 16
    with OffscreenRenderer((32, 32)) as r:
        r.load(scene)
        exact, _ = exact_reference(r, measured_reference(ref), brdf_samples=16)
    mask = object_mask(exact.coverage > 0, mitsuba.coverage)
    a, b = mitsuba.image[mask], exact.image[mask]
    assert mask.sum() > 300
    assert np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(np.mean(b**2)) < 0.05
    np.testing.assert_allclose(mitsuba.brdf["value"], exact.brdf["value"][:16], rtol=1e-12)
