"""vislight.shaders.environment: the environment's variants, uniforms and GLSL blocks."""

from __future__ import annotations

import numpy as np

from vislight.models import default_registry
from vislight.models.lambert import Lambert
from vislight.scene.transform import rotation
from vislight.shaders.environment import (
    ENV_SAMPLERS,
    IRRADIANCE_SAMPLER,
    compose_parts,
    environment_block,
    environment_mode,
    environment_uniforms,
    environment_values,
    lambertian_only,
    mode_of,
    view_to_map_rows,
)


def test_the_irradiance_map_only_for_lamberts_term_alone():
    phong = default_registry().get("phong")
    assert lambertian_only(Lambert, specular=True)  # Lambert has no specular term
    assert lambertian_only(phong, specular=False)  # Phong's diffuse term is Lambert's
    assert not lambertian_only(phong, specular=True)
    assert not lambertian_only(default_registry().get("oren-nayar"), specular=False)
    assert environment_mode(Lambert, True) == "irradiance"
    assert environment_mode(phong, True) == "monte-carlo"


def test_variants_uniforms_and_samplers():
    names = [n for n, _ in environment_uniforms("irradiance")]
    assert names == ["vl_env_x", "vl_env_y", "vl_env_z", "vl_env_intensity"]
    assert {"vl_env_first", "vl_env_count"} <= {n for n, _ in environment_uniforms("monte-carlo")}
    assert ("vl_env_on", "int") in environment_uniforms("all")
    assert mode_of(["lights", "environment:irradiance"]) == "irradiance"
    assert mode_of(["lights"]) is None
    assert environment_values(None, 2.0)["vl_env_on"] == 0
    assert environment_values("irradiance", 2.0)["vl_env_on"] == 2
    dec, impl, uniforms, samplers = compose_parts(["environment:monte-carlo"], False, True)
    assert samplers == list(ENV_SAMPLERS) and impl and "vl_specular" in impl[0]
    dec, impl, uniforms, samplers = compose_parts(["environment:irradiance"], True, False)
    assert samplers == [*ENV_SAMPLERS, IRRADIANCE_SAMPLER]  # the uber-shader holds both
    assert compose_parts(["lights"], True, True)[1:] == ([], [], [])


def test_blocks_name_the_terms_they_integrate():
    dec, impl = environment_block("monte-carlo", has_s=False)
    assert "vl_diffuse" in impl and "vl_specular" not in impl
    dec, impl = environment_block("monte-carlo", True, ("vl_diffuse_rgb", "vl_specular"))
    assert "vl_diffuse_rgb" in impl and "vl_specular" in impl


def test_view_to_map_rows_undo_the_camera_and_the_rotation():
    view = rotation(0, 30.0)  # world -> view
    rows = view_to_map_rows(view, 90.0)
    m = np.array([rows["vl_env_x"], rows["vl_env_y"], rows["vl_env_z"]])
    # a direction in view space, back to world, then into the map rotated 90 degrees about +y
    d_view = view @ [0.0, 0.0, 1.0]
    np.testing.assert_allclose(m @ d_view, rotation(1, 90.0).T @ [0, 0, 1], atol=1e-12)
