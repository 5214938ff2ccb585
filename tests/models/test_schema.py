"""The parameter schema: bad declarations fail at class definition, naming model and parameter."""

from __future__ import annotations

import math

import pytest

from vislight.models import (
    BoolParam,
    ChoiceParam,
    ColorParam,
    FloatParam,
    IntParam,
    LightingModel,
    Param,
    ParamValueError,
    SchemaError,
    default_registry,
)
from vislight.models.schema import glsl_choice_constants, glsl_uniform_declarations, parse_value
from vislight.scene.material import MATERIAL_PARAMS, resolve_material

GLSL = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return max(dot(n, l), 0.0); }"


def define(params=(), name="test-model", glsl=GLSL, **extra):
    attrs = {
        "name": name,
        "terms": ("diffuse",),
        "params": tuple(params),
        "glsl": glsl,
        "diffuse": lambda self, n, l, v, p: n[..., 0] * 0,
    }
    attrs.update(extra)
    return type("TestModel", (LightingModel,), attrs)


@pytest.mark.parametrize(
    "param,fragment",
    [
        (FloatParam("x", 2.0, 0.0, 1.0), "outside [0.0, 1.0]"),
        (FloatParam("x", -0.5, 0.0, 1.0), "outside"),
        (FloatParam("2x", 0.5, 0.0, 1.0), "not a valid GLSL identifier"),
        (FloatParam("my-param", 0.5, 0.0, 1.0), "not a valid GLSL identifier"),
        (FloatParam("float", 0.5, 0.0, 1.0), "not a valid GLSL identifier"),
        (FloatParam("gl_x", 0.5, 0.0, 1.0), "not a valid GLSL identifier"),
        (Param("x", "vec5", 1.0), "unknown type 'vec5'"),
        (FloatParam("x", 0.5, 1.0, 0.0), "outside"),
        (FloatParam("x", math.nan, 0.0, 1.0), "not a finite number"),
        (IntParam("n", 1.5, 0, 3), "expected an integer"),
        (ChoiceParam("form", "c", ("a", "b")), "not one of a, b"),
        (ChoiceParam("form", "a", ("a", "a b")), "not a valid identifier"),
        (ColorParam("tint", (1.0, 0.5)), "expected a grey value or R,G,B"),
        (ColorParam("tint", (1.0, -0.5, 0.0)), "outside"),
        (BoolParam("flag", "yes"), "expected true or false"),
        (FloatParam("x", 0.5, 0.0, 1.0, step=-1), "step"),
        (Param("x", "float", 0.5), "needs both min and max"),
    ],
)
def test_bad_declaration_fails_at_class_definition(param, fragment):
    with pytest.raises(SchemaError) as info:
        define([param])
    msg = str(info.value)
    assert "model 'test-model'" in msg
    assert f"parameter {param.name!r}" in msg
    assert fragment in msg


def test_duplicate_parameter_names_fail():
    with pytest.raises(SchemaError, match=r"model 'test-model': parameter 'x' is declared twice"):
        define([FloatParam("x", 0.5, 0, 1), FloatParam("x", 0.2, 0, 1)])


def test_clash_with_reused_diffuse_model_fails():
    base = define([FloatParam("x", 0.5, 0, 1)], name="base-model")
    with pytest.raises(SchemaError, match="also declared by its diffuse model 'base-model'"):
        type(
            "Spec",
            (LightingModel,),
            {
                "name": "spec-model",
                "terms": ("specular",),
                "diffuse_model": base,
                "params": (FloatParam("x", 0.5, 0, 1),),
                "glsl": "float vl_specular(vec3 n, vec3 l, vec3 v) { return 0.0; }",
                "specular": lambda self, n, l, v, p: n[..., 0] * 0,
            },
        )


@pytest.mark.parametrize(
    "kw,fragment",
    [
        ({"name": "Bad Name"}, "name must be lower-case"),
        ({"terms": ("glossy",)}, "terms must be"),
        ({"glsl": ""}, "no GLSL snippet"),
        ({"glsl": "uniform float u_x;\n" + GLSL}, "declares a uniform"),
        ({"glsl": "float diffuse(vec3 n) { return 1.0; }"}, "must define 'float vl_diffuse"),
        ({"diffuse": LightingModel.diffuse}, "no NumPy implementation"),
    ],
)
def test_bad_model_declaration_fails(kw, fragment):
    with pytest.raises(SchemaError, match=fragment):
        define(**kw)


def test_every_builtin_default_is_valid():
    models = default_registry().models()
    assert len(models) >= 7
    for m in models:
        for p in m.all_params():
            assert p.problems() == [], (m.name, p.name)
        values = m.resolve()
        assert set(values) == {p.name for p in m.all_params()}
    for p in MATERIAL_PARAMS:
        assert p.problems() == []
    assert resolve_material()["kd"] == (0.8, 0.8, 0.8)


def test_params_are_immutable():
    p = FloatParam("x", 0.5, 0.0, 1.0)
    with pytest.raises(AttributeError):
        p.default = 0.7  # type: ignore[misc]


def test_values_are_validated():
    on = default_registry().get("oren-nayar")
    assert on.resolve({"sigma": 0.3})["sigma"] == 0.3
    with pytest.raises(ParamValueError, match=r"sigma=2 is above its maximum 1.5708"):
        on.resolve({"sigma": 2})
    with pytest.raises(ParamValueError, match=r"unknown parameter 'rough' of 'oren-nayar'"):
        on.resolve({"rough": 0.1})
    with pytest.raises(ParamValueError, match="not one of law, thesis"):
        default_registry().get("minnaert").resolve({"form": "other"})
    assert resolve_material({"kd": 0.5})["kd"] == (0.5, 0.5, 0.5)


def test_parse_value():
    assert parse_value(ColorParam("c", 1.0), "0.2") == 0.2
    assert parse_value(ColorParam("c", 1.0), "1,0.5,0") == (1.0, 0.5, 0.0)
    assert parse_value(BoolParam("b", False), "on") is True
    assert parse_value(FloatParam("x", 0, -1, 1), "-0.25") == -0.25
    with pytest.raises(ParamValueError, match="cannot read 'abc' as float"):
        parse_value(FloatParam("x", 0, -1, 1), "abc")


def test_schema_generates_uniforms_and_choice_constants():
    ward = default_registry().get("ward")
    decl = glsl_uniform_declarations(ward.all_params())
    assert decl.splitlines() == ["uniform float u_alpha;", "uniform int u_form;"]
    assert glsl_choice_constants(ward.all_params()).splitlines() == [
        "#define FORM_THESIS 0",
        "#define FORM_NORMALIZED 1",
    ]
    p = ward.params[1]
    assert p.glsl_value("normalized") == 1


# ----------------------------------------------------------------------
# What the GLSL reads is what `needs` declares (checked at class definition, comments ignored)
FRAME_GLSL = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return max(dot(vl_t, l), 0.0); }"


@pytest.mark.parametrize(
    "glsl,needs",
    [
        (FRAME_GLSL, None),
        (FRAME_GLSL, ("view-vector",)),
        (FRAME_GLSL.replace("vl_t", "vl_b"), ("view-vector", "half-vector")),
        (
            "vec3 tf_axis() { return vl_t; }\n"
            "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return dot(tf_axis(), l); }",
            (),
        ),
    ],
)
def test_tangent_frame_read_without_declaring_it_fails(glsl, needs):
    with pytest.raises(
        SchemaError, match=r"model 'test-model': .* reads vl_[tb] .*'tangent-frame'"
    ):
        define(glsl=glsl, needs=needs)


@pytest.mark.parametrize(
    "glsl,needs",
    [
        ("float vl_diffuse(vec3 n, vec3 l, vec3 v) { return max(dot(n, v), 0.0); }", ()),
        # through a helper, and under another name for the third parameter
        (
            "float vl_diffuse(vec3 n, vec3 l, vec3 eye) {\n"
            "  VlHalf f = vl_half(n, l, eye);\n  return f.w;\n}",
            (),
        ),
        (
            "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return dot(n, normalize(l + v)); }",
            ("tangent-frame",),
        ),
    ],
)
def test_view_vector_read_with_needs_without_it_fails(glsl, needs):
    with pytest.raises(
        SchemaError,
        match=r"model 'test-model': vl_diffuse reads its view vector '(v|eye)' but needs = "
        r".* declares neither 'view-vector' nor 'half-vector'",
    ):
        define(glsl=glsl, needs=needs)


def test_specular_view_vector_read_is_checked_too():
    with pytest.raises(SchemaError, match="vl_specular reads its view vector 'v'"):
        define(
            name="test-model",
            terms=("specular",),
            needs=(),
            glsl="float vl_specular(vec3 n, vec3 l, vec3 v) { return dot(reflect(-l, n), v); }",
            specular=lambda self, n, l, v, p: n[..., 0] * 0,
        )


@pytest.mark.parametrize(
    "glsl,needs",
    [
        (GLSL, ()),  # v only in the signature
        ("float vl_diffuse(vec3 n, vec3 l, vec3 v) { return max(dot(n, v), 0.0); }", None),
        (
            "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return max(dot(n, v), 0.0); }",
            ("half-vector",),
        ),
        (FRAME_GLSL, ("tangent-frame",)),
        (
            "// uses v and vl_t only in a comment: uniform\n"
            "float vl_diffuse(vec3 n, vec3 l, vec3 v) {\n"
            "  /* max(dot(n, v), 0.0) * dot(vl_t, l); uniform float u_x; */\n"
            "  float vv = 1.0, v2 = vv;  // v\n  return max(dot(n, l), 0.0) * v2;\n}",
            (),
        ),
        # a helper that takes a `v` of its own is not the view vector
        (
            "float quant(float v) { return floor(v * 4.0) / 4.0; }\n"
            "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return quant(max(dot(n, l), 0.0)); }",
            (),
        ),
    ],
)
def test_glsl_matching_its_needs_defines_cleanly(glsl, needs):
    define(glsl=glsl, needs=needs)


@pytest.mark.parametrize(
    "glsl",
    [
        "float vl_k = 1.0; uniform float u_x;\n" + GLSL,
        GLSL + "\n  uniform vec3 u_tint;",
        "/* a comment */ uniform float u_x;\n" + GLSL,
    ],
)
def test_uniform_anywhere_outside_comments_fails(glsl):
    with pytest.raises(
        SchemaError, match="model 'test-model': the GLSL snippet declares a uniform"
    ):
        define(glsl=glsl)


def test_every_builtin_declares_what_its_glsl_reads():
    """Redefining each built-in (a subclass inherits its GLSL and needs) runs every check again."""
    models = [m for m in default_registry() if m.__module__.startswith("vislight.")]
    # sixteen analytic (Ngan's, Disney's, the anisotropic ones), the composed microfacet
    # and measured
    assert len(models) == 18 and default_registry().errors == []
    for m in models:
        type(m.__name__, (m,), {"name": f"{m.name}-again"})
    assert [m.name for m in models if m.needs == ()] == ["lambert", "wrap"]
