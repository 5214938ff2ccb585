"""vislight.reference.presets: the named Mitsuba materials and the measured references."""

from __future__ import annotations

import pytest

from vislight.models.measured_data import UnknownMaterialError
from vislight.reference.presets import (
    PRESETS,
    check_reference,
    is_measured,
    list_presets,
    measured_reference,
)


def test_presets_in_listing_order_with_a_description_each():
    names = [p.name for p in list_presets()]
    assert names[0] == "diffuse" and names == list(PRESETS)
    assert {"roughplastic-ggx-0.2", "roughconductor-ggx-0.2", "principled"} <= set(names)
    assert all(p.description for p in list_presets())


def test_bsdf_dict_puts_kd_where_each_plugin_takes_it():
    kd = (0.1, 0.2, 0.3)
    rgb = {"type": "rgb", "value": [0.1, 0.2, 0.3]}
    assert PRESETS["diffuse"].bsdf_dict(kd) == {"type": "diffuse", "reflectance": rgb}
    plastic = PRESETS["roughplastic-beckmann-0.3"].bsdf_dict(kd)
    assert plastic == {
        "type": "roughplastic",
        "diffuse_reflectance": rgb,
        "distribution": "beckmann",
        "alpha": 0.3,
    }
    assert PRESETS["principled-metal"].bsdf_dict(kd)["base_color"] == rgb
    metal = PRESETS["roughconductor-ggx-0.2"].bsdf_dict(kd)
    assert "reflectance" not in metal and metal["material"] == "Al"  # a conductor has no kd


def test_measured_references_by_source_and_name():
    assert is_measured("merl:alum-bronze") and not is_measured("diffuse")
    assert not is_measured("other:alum-bronze") and not is_measured("merl")
    assert measured_reference("merl:alum-bronze").name == "alum-bronze"
    with pytest.raises(UnknownMaterialError, match="is a rgl material, not merl"):
        measured_reference("merl:acrylic_felt_green_rgb")
    with pytest.raises(ValueError, match="unknown reference"):
        measured_reference("mitsuba:plastic")


def test_check_reference_accepts_presets_and_measured_names_only():
    check_reference("diffuse")
    check_reference("rgl:acrylic_felt_green_rgb")
    with pytest.raises(ValueError, match="unknown reference preset 'plastic'"):
        check_reference("plastic")
    with pytest.raises(ValueError):
        check_reference("merl:no-such-material")
