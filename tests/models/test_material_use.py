"""vislight.models.material_use: which factors of the material a model declares it uses."""

from __future__ import annotations

import pytest

from vislight.models import SchemaError
from vislight.models.lambert import Lambert
from vislight.models.material_use import (
    MATERIAL_INPUTS,
    check_uses_material,
    material_factors,
    material_note,
)
from vislight.models.measured import Measured


def test_a_declaration_is_put_in_the_equations_order():
    assert check_uses_material("x", ["specular-map", "kd", "ka"]) == ("ka", "kd", "specular-map")
    assert check_uses_material("x", ()) == ()
    assert check_uses_material("x", MATERIAL_INPUTS) == MATERIAL_INPUTS


@pytest.mark.parametrize(
    ("value", "says"),
    [("kd", "must be a tuple"), (("kd", 3), "must be a tuple"), (("kd", "albedo"), "'albedo'")],
)
def test_a_bad_declaration_names_the_model_and_the_entry(value, says):
    with pytest.raises(SchemaError, match=says) as err:
        check_uses_material("brushed", value)
    assert "'brushed'" in str(err.value)


def test_factors_left_out_are_one_and_ambient_is_dropped_without_ka():
    material = {"ka": 0.2, "kd": (0.1, 0.2, 0.3), "ks": 0.5}
    assert material_factors(MATERIAL_INPUTS, material, 0.7, "td", "ts") == (
        0.2, 0.7, (0.1, 0.2, 0.3), 0.5, "td", "ts",
    )  # fmt: skip
    assert material_factors(("kd",), material, 0.7, "td", "ts") == (
        0.0, 0.0, (0.1, 0.2, 0.3), 1.0, 1.0, 1.0,
    )  # fmt: skip
    # a model without the ambient factor still gets its textures
    assert material_factors(("diffuse-texture",), material, 0.7, "td", "ts")[4] == "td"


def test_the_panels_note_says_what_does_not_apply():
    assert material_note(Lambert) == ""
    note = material_note(Measured)
    assert "kd, ks, diffuse texture and specular map do not scale it" in note
    assert "no ambient light" in note

    class KdOnly:
        uses_material = ("ka", "kd")

    assert material_note(KdOnly) == (
        "Renders as its data: the object's ks, diffuse texture and specular map do not scale it."
    )

    class NoSpecularMap:
        uses_material = ("ka", "kd", "ks", "diffuse-texture")

    assert material_note(NoSpecularMap) == (
        "Renders as its data: the object's specular map does not scale it."
    )
