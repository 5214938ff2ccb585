"""A model's own float textures (``LightingModel.textures``): declarations checked when the class
is defined, the arrays checked before they are bound, and on the GPU texel ``(x, y)`` of
``vl_texel_<name>`` is row ``y``, column ``x`` of the array, another array rebinding without
another program."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.models.base import LightingModel
from vislight.models.data_texture import MAX_TEXTURE_SIZE, DataTexture
from vislight.models.schema import ChoiceParam, SchemaError

RNG = np.random.default_rng(0)
TABLES = {
    "wide": RNG.random((30, 200, 3)).astype(np.float32),
    "tall": RNG.random((300, 20, 3)).astype(np.float32),
}


class Tabled(LightingModel):
    """A test model reading one texel of its table: ``D = table[n.y, n.x].g + width``."""

    name = "tabled-test"
    terms = ("diffuse",)
    params = (ChoiceParam("table", "wide", tuple(TABLES)),)
    textures = (DataTexture("tab", "a table"),)
    glsl = (
        "float vl_diffuse(vec3 n, vec3 l, vec3 v) {\n"
        "  return vl_texel_tab(ivec2(int(n.x), int(n.y))).g + float(vl_texsize_tab().x);\n"
        "}\n"
    )

    def texture_values(self, p):
        return {"tab": TABLES[p["table"]]}

    def diffuse(self, n, l, v, p):
        t = TABLES[p["table"]]
        return t[n[..., 1].astype(int), n[..., 0].astype(int), 1] + t.shape[1]


def test_declarations_are_checked_when_the_class_is_defined():
    assert Tabled.all_textures() == (DataTexture("tab", "a table"),)
    assert DataTexture("tab").to_dict()["type"] == "texture"
    with pytest.raises(SchemaError, match="no method 'texture_values'"):

        class NoValues(LightingModel):
            name = "no-values-test"
            terms = ("diffuse",)
            textures = (DataTexture("tab"),)
            glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 0.0; }\n"

            def diffuse(self, n, l, v, p):
                return np.zeros(np.shape(n)[:-1])

    with pytest.raises(SchemaError, match="not a valid GLSL identifier"):

        class BadName(Tabled):
            name = "bad-name-test"
            textures = (DataTexture("gl_x"),)


def test_arrays_are_checked_before_they_are_bound(monkeypatch):
    arrays = Tabled.texture_arrays({"table": "tall"})
    assert list(arrays) == ["u_tab"] and arrays["u_tab"].shape == (300, 20, 3)
    for bad in (
        np.zeros((4, 4)),
        np.full((2, 2, 3), np.nan),
        np.zeros((MAX_TEXTURE_SIZE + 1, 1, 1)),
    ):
        monkeypatch.setitem(TABLES, "wide", bad)
        with pytest.raises(ValueError, match="texture_values gave 'tab'"):
            Tabled.texture_arrays()


@pytest.mark.gpu
def test_texels_on_the_gpu_are_the_arrays_rows_and_columns():
    from vislight.render.gpu_eval import GPUEvaluator

    n = np.array([[3.0, 5.0, 0.0], [199.0, 29.0, 0.0], [0.0, 0.0, 0.0], [17.0, 2.0, 0.0]])
    l = v = np.array([0.0, 0.0, 1.0])
    with GPUEvaluator((8, 8)) as gpu:
        for name in ("wide", "tall", "wide"):
            k = n if name == "wide" else n % [20, 300, 1]
            got, _ = gpu.evaluate(Tabled, k, l, v, {"table": name})
            want = Tabled().diffuse(k, l, v, {"table": name})
            np.testing.assert_allclose(got, want, rtol=1e-6)
