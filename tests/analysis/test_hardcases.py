"""The hard-case catalogue in NumPy: every built-in model x every case, physics, bounded forms.

The GPU side of the same catalogue is in test_gpu_hardcases.py and, for each built-in model,
through check_model in tests/models/test_<model>.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from vislight.analysis import hardcases as hc
from vislight.analysis import physics
from vislight.models import (
    BoolParam,
    ChoiceParam,
    ColorParam,
    FloatParam,
    IntParam,
    LightingModel,
    SchemaError,
    default_registry,
)
from vislight.models.glsl import HORIZON, dot, horizon, reflect, vl_pow
from vislight.models.lambert import Lambert
from vislight.scene.lights import Light
from vislight.shaders.equation import light_vectors, shade

BUILTINS = [
    "lambert",
    "wrap",
    "oren-nayar",
    "minnaert",
    "phong",
    "blinn-phong",
    "ward",
    "cook-torrance",
    "blinn-phong-normalized",
    "ward-duer",
    "lafortune",
    "ashikhmin-shirley",
    "he",
    "ggx-anisotropic",
    "ward-anisotropic",
    "disney",
]
CASE_NAMES = [c.name for c in hc.DIRECTION_CASES]


def get(name):
    return default_registry().get(name)


@pytest.fixture(scope="module")
def samples():
    return hc.direction_samples()


def test_builtins_are_all_covered():
    """Every built-in model is in BUILTINS, except the measured model: its 159 materials' hard
    cases are in tests/models/test_measured.py (five of them; ``vislight check --model
    measured`` runs all), and the microfacet model: its terms' in
    tests/models/test_microfacet.py (each once, and all 54 combinations on the GPU)."""
    assert sorted(
        m.name for m in default_registry() if m.__module__.startswith("vislight.")
    ) == sorted([*BUILTINS, "measured", "microfacet"])


def test_catalogue_names_the_issue_cases():
    assert set(CASE_NAMES) == {
        "grazing-light",
        "grazing-view",
        "light-behind-viewer",
        "light-behind-surface",
        "normal-incidence",
        "light-equals-view",
        "back-faces",
    }
    assert {c.name for c in hc.GEOMETRY_CASES} == {
        "zero-normals",
        "nan-normals",
        "zero-area-triangles",
        "sliver-triangles",
        "duplicated-vertices",
        "far-from-origin",
        "tiny-mesh",
        "no-normals",
        "inverted-normals",
    }
    assert {
        "point-light-on-surface",
        "spot-zero-cutoff",
        "directional-zero-length",
        "intensity-zero",
        "intensity-large",
    } <= {c.name for c in hc.LIGHT_CASES}
    for c in hc.DIRECTION_CASES + hc.GEOMETRY_CASES + hc.LIGHT_CASES:
        assert len(c.explanation) > 20, c.name


def test_direction_samples_hit_the_singular_configurations(samples):
    s = samples["grazing-light"]
    nl = dot(s.n, s.l)
    for target in (0.0, 1e-7, -1e-7):
        assert np.min(np.abs(nl - target)) < 1e-12
    s = samples["light-behind-viewer"]
    assert np.min(np.linalg.norm(s.l + s.v, axis=1)) == 0.0
    s = samples["normal-incidence"]
    assert np.any(
        (np.linalg.norm(s.l - s.n, axis=1) < 1e-12) & (np.linalg.norm(s.v - s.n, axis=1) < 1e-12)
    )
    assert np.min(dot(samples["back-faces"].n, samples["back-faces"].v)) < -0.9
    for name, s in samples.items():
        for a in (s.n, s.l, s.v):
            assert np.allclose(np.linalg.norm(a, axis=1), 1.0)
        for a, b in s.sweeps:
            assert b - a == hc.SWEEP_POINTS
        if name not in ("light-behind-surface", "back-faces"):
            assert len(s.sweeps) >= 4


def test_parameter_settings_reach_every_extreme():
    for name in BUILTINS:
        m = get(name)
        settings = [v for _, v in hc.parameter_settings(m)]
        for p in m.all_params():
            if p.type == "float":
                got = {s.get(p.name) for s in settings}
                assert {p.min, p.max} <= got, (name, p.name)
                assert any(x is not None and p.min < x < p.min + 1.01 * (p.step or 1) for x in got)
            if p.type == "choice":
                assert {s.get(p.name, p.default) for s in settings} == set(p.choices)
    # Every numeric extreme is combined with every formula (Ward: alpha = 1e-4 in both forms).
    ward = [v for _, v in hc.parameter_settings(get("ward"))]
    assert {"alpha": 1e-4, "form": "normalized"} in ward and {
        "alpha": 1e-4,
        "form": "thesis",
    } in ward


def test_parameter_settings_for_a_third_party_schema():
    class Odd(LightingModel):
        name = "odd-test-model"
        terms = ("diffuse",)
        params = (
            IntParam("bands", 3, 1, 16),
            BoolParam("flip", False),
            ColorParam("tint", 0.5),
            ChoiceParam("mode", "a", ("a", "b")),
            FloatParam("g", 1.0, 1e-3, 1e3, log=True),
        )
        glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 1.0; }"

        def diffuse(self, n, l, v, p):
            return np.ones(np.shape(n)[:-1])

    settings = [v for _, v in hc.parameter_settings(Odd)]

    def has(**kv):
        return any(all(s.get(k) == x for k, x in kv.items()) for s in settings)

    assert has(bands=1) and has(bands=16) and has(bands=2) and has(bands=15)
    assert has(flip=True) and has(tint=(0.0, 0.0, 0.0)) and has(tint=(100.0, 100.0, 100.0))
    assert has(g=1e-3, mode="b") and has(g=1e3, mode="a")
    assert len(settings) == 2 * (1 + 4 + 2 + 2 + 4)
    for values in settings:
        Odd.resolve(values)  # every setting is valid


@pytest.fixture(scope="module")
def numpy_hard_cases(samples):
    """What test_numpy_finite_non_negative_continuous asserts, per model, computed once for all
    of its cases: ``[name][case]`` is a list of ``(label, [(finite, non-negative)] x 4, jD,
    jS)`` per parameter setting (D and S on float64 and on float32-rounded inputs). Each setting
    evaluates the model once on every case's samples together and bisects every case's sweeps
    together (:func:`vislight.analysis.hardcases.sweep_jumps_of_cases`: the same numbers as
    :func:`~vislight.analysis.hardcases.sweep_jumps` case by case)."""
    names = list(samples)
    stops = np.cumsum([0] + [len(samples[c]) for c in names])
    sl = [slice(a, b) for a, b in zip(stops[:-1], stops[1:])]
    n, l, v = (np.concatenate([getattr(samples[c], x) for c in names]) for x in "nlv")
    f32 = [a.astype(np.float32).astype(np.float64) for a in (n, l, v)]
    out = {}

    def of(name):
        if name in out:
            return out[name]
        m = get(name)
        by_case = {c: [] for c in names}
        for label, values in hc.parameter_settings(m):
            d64, s64 = m.evaluate(n, l, v, values)
            d32, s32 = m.evaluate(*f32, values)
            jumps = hc.sweep_jumps_of_cases(
                m, values, [samples[c] for c in names], [(d64[k], s64[k]) for k in sl]
            )
            for c, k, (jd, js) in zip(names, sl, jumps):
                flags = [
                    (bool(np.isfinite(t[k]).all()), bool((t[k] >= 0).all()))
                    for t in (d64, s64, d32, s32)
                ]
                by_case[c].append((label, flags, jd, js))
        out[name] = by_case
        return by_case

    return of


@pytest.mark.parametrize("name", BUILTINS)
@pytest.mark.parametrize("case", CASE_NAMES)
def test_numpy_finite_non_negative_continuous(numpy_hard_cases, name, case):
    """Every parameter setting: finite, >= 0, no jump on any sweep (float64 and float32 inputs)."""
    for label, flags, jd, js in numpy_hard_cases(name)[case]:
        for finite, non_negative in flags:
            assert finite, (label, case)
            assert non_negative, (label, case)
        assert jd == 0.0 and js == 0.0, f"{name} {label}: jump D {jd:.3g}, S {js:.3g} in {case}"


# ----------------------------------------------------------------------
# The checks catch what they are meant to catch: the pre-hardening forms fail them.
class CutOffPhong(LightingModel):
    """Phong with the hard n.l > 0 cut-off vislight used before the hardening."""

    name = "cut-off-phong-test"
    terms = ("specular",)
    params = (FloatParam("shininess", 32.0, 0.0, 10000.0),)
    glsl = "float vl_specular(vec3 n, vec3 l, vec3 v) { return 0.0; }"

    def specular(self, n, l, v, p):
        s = vl_pow(np.maximum(dot(v, reflect(-l, n)), 0.0), p["shininess"])
        return np.where(dot(n, l) > 0.0, s, 0.0)


class NaiveBlinn(LightingModel):
    name = "naive-blinn-test"
    terms = ("specular",)
    glsl = "float vl_specular(vec3 n, vec3 l, vec3 v) { return 0.0; }"

    def specular(self, n, l, v, p):
        with np.errstate(all="ignore"):
            h = (l + v) / np.linalg.norm(l + v, axis=-1, keepdims=True)
        return np.maximum(dot(n, h), 0.0) ** 32


class RawMinnaert(LightingModel):
    name = "raw-minnaert-test"
    terms = ("diffuse",)
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 0.0; }"

    def diffuse(self, n, l, v, p):
        return vl_pow(np.maximum(dot(n, l), 0.0), 0.01) * np.maximum(dot(n, v), 1e-4) ** -0.99


def test_the_checks_reject_the_unguarded_forms(samples):
    jd, js = hc.sweep_jumps(CutOffPhong, {"shininess": 1.0}, samples["grazing-light"])
    assert js > 0.3  # the terminator jump of (-v.l)^s
    d, s = NaiveBlinn.evaluate(
        samples["light-behind-viewer"].n,
        samples["light-behind-viewer"].l,
        samples["light-behind-viewer"].v,
    )
    assert not np.isfinite(s).all()  # h = normalize(0) where l = -v
    jd, _ = hc.sweep_jumps(RawMinnaert, {}, samples["grazing-light"])
    assert jd > 0.5  # (n.l)^0.01 is a jump at any visible scale


def test_phong_goes_to_zero_smoothly_at_the_terminator():
    n = np.array([0.0, 0.0, 1.0])
    v = np.array([-1.0, 0.0, 0.0])  # opposite the light: v.r -> 1 at the terminator
    eps = np.array([0.0, 1e-7, 1e-4, 1e-3, 5e-3, 2 * HORIZON])
    l = np.stack([np.sqrt(1 - eps**2), np.zeros_like(eps), eps], axis=-1)
    s = get("phong").evaluate(n, l, v, {"shininess": 8.0})[1]
    assert s[0] == 0.0 and s[-1] == pytest.approx(np.maximum(dot(v, reflect(-l[-1], n)), 0) ** 8)
    assert np.all(np.diff(s) > 0)
    assert np.all(s[1:4] <= 3 * (eps[1:4] / HORIZON) ** 2)  # the smoothstep's quadratic start


def test_blinn_phong_at_l_equals_minus_v_is_its_limit():
    n = np.array([0.0, 0.0, 1.0])
    rng = np.random.default_rng(2)
    v = rng.normal(size=(2000, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    for eps in (0.0, 1e-9, 1e-5, 1e-3):
        l = -v + eps * rng.normal(size=v.shape)
        l /= np.linalg.norm(l, axis=1, keepdims=True)
        for name in ("blinn-phong", "ward"):
            for form in ({}, {"form": "normalized"}) if name == "ward" else ({},):
                s = get(name).evaluate(
                    n, l, v, {**form, **({"shininess": 0.0} if name != "ward" else {})}
                )[1]
                bound = horizon(np.linalg.norm(l + v, axis=1) / 2)
                scale = 10 / (4 * 0.2**2) if form else 1.0
                assert np.all(s <= scale * bound + 1e-15), (name, eps)


def test_minnaert_k1_is_lambert_away_from_the_horizons():
    rng = np.random.default_rng(4)
    l = rng.normal(size=(3000, 3))
    v = rng.normal(size=(3000, 3))
    l, v = (a / np.linalg.norm(a, axis=1, keepdims=True) for a in (l, v))
    n = np.array([0.0, 0.0, 1.0])
    d = get("minnaert").evaluate(n, l, v, {"k": 1.0})[0]
    far = (l[:, 2] >= HORIZON) & (v[:, 2] >= HORIZON)
    assert np.allclose(d[far], l[far, 2])
    seen = v[:, 2] >= HORIZON  # only the terminator band differs, by at most its width
    assert np.all(np.abs(d[seen] - np.maximum(l[seen, 2], 0)) <= HORIZON)


#: The built-in models with a bounded formulation: each gives its exact formula (exact_* hooks).
BOUNDED = [
    "oren-nayar",
    "minnaert",
    "phong",
    "blinn-phong",
    "ward",
    "cook-torrance",
    "blinn-phong-normalized",
    "ward-duer",
    "lafortune",
    "ashikhmin-shirley",
    "he",
    "ggx-anisotropic",
    "ward-anisotropic",
    "disney",
]


def test_bounded_models_give_their_exact_formulas():
    assert [name for name in BUILTINS if get(name).exact_terms()] == BOUNDED
    assert get("oren-nayar").exact_terms() == ("diffuse",)
    assert get("cook-torrance").exact_terms() == ("specular",)
    assert get("lambert").exact_terms() == () and get("wrap").exact_terms() == ()


@pytest.mark.parametrize("name", BOUNDED)
def test_bounded_formulations_against_the_exact_ones(name):
    """Equal where n.l, n.v >= 0.01; different on under 3 % of the direction pairs."""
    m = get(name)
    for label, values in hc.parameter_settings(m):
        if (
            name == "minnaert"
            and m.resolve(values)["form"] == "thesis"
            and m.resolve(values)["k"] > 1
        ):
            continue  # the exact thesis form is infinite at v = n; see the model docstring
        e = hc.bounded_error(m, values, count=20000)
        # He's twin evaluates erfc by the Numerical Recipes fit (relative error < 1.2e-7, as its
        # GLSL must), its exact formula by math.erfc: they agree to the fit's precision.
        bulk = 1e-6 if name == "he" else 1e-9
        assert e["max_abs_bulk"] <= bulk * max(1.0, e["max_abs"]), (label, e)
        if m.resolve(values).get("shininess", 1.0) < 1.0:
            # shininess 0: the exact 0^0 = 1 lights the back half of the lobe, the bounded form
            # does not
            assert e["fraction"] < 0.5, (label, e)
        else:
            assert e["fraction"] < 0.03, (label, e)


@pytest.mark.parametrize("name", ["cook-torrance", "blinn-phong-normalized"])
def test_bounded_error_of_the_energy_normalised_models(name):
    """Their fades are the only difference: none inside the region, on 0.5-2 % of the pairs."""
    m = get(name)
    for values in ({}, {"distribution": "beckmann"} if name == "cook-torrance" else {}):
        e = hc.bounded_error(m, values, count=50000)
        assert e["max_abs_bulk"] <= 1e-12 * e["max_abs"], e
        assert 0.003 < e["fraction"] < 0.025, e
        assert e["max_abs"] > 0.1  # the fade itself, near the horizons


class BoostTest(LightingModel):
    """A third-party model bounding ``n.l / n.v`` by dividing by ``max(n.v, 0.1)``."""

    name = "grazing-boost-test"
    terms = ("diffuse",)
    glsl = """\
float vl_diffuse(vec3 n, vec3 l, vec3 v) { return max(dot(n, l), 0.0) / max(dot(n, v), 0.1); }
"""

    def diffuse(self, n, l, v, p):
        return np.maximum(dot(n, l), 0.0) / np.maximum(dot(n, v), 0.1)

    def exact_diffuse(self, n, l, v, p):
        return np.maximum(dot(n, l), 0.0) / dot(n, v)  # infinite at n.v = 0

    def exact_region(self, n, l, v, p):
        return dot(n, v) >= 0.1


def test_bounded_error_of_a_third_party_model():
    assert BoostTest.exact_terms() == ("diffuse",)
    e = hc.bounded_error(BoostTest, count=50000)
    assert e["max_abs_bulk"] == 0.0
    # different wherever n.v < 0.1: a tenth of the solid angle of v
    assert e["fraction"] == pytest.approx(0.1, abs=0.01)
    assert e["max_abs"] > 1e4  # up to 1/1e-6 on the grazing grid

    class DefaultRegion(BoostTest):
        name = "grazing-boost-default-region-test"
        exact_region = LightingModel.exact_region

    # the default region (n.l, n.v >= 0.01) is not where this model equals its exact formula
    assert hc.bounded_error(DefaultRegion, count=50000)["max_abs_bulk"] > 1.0


def test_bounded_error_says_when_a_model_has_no_exact_formula():
    with pytest.raises(ValueError, match="model 'lambert' defines no exact formula"):
        hc.bounded_error(Lambert)
    with pytest.raises(ValueError, match="exact_diffuse and/or exact_specular"):
        hc.bounded_error(NaiveBlinn)


def test_a_reused_diffuse_models_exact_formula_counts():
    from vislight.models.phong import SHININESS

    class RoughPhong(LightingModel):
        name = "rough-phong-test"
        terms = ("specular",)
        diffuse_model = get("oren-nayar")
        params = (SHININESS,)
        glsl = get("phong").glsl

        def specular(self, n, l, v, p):
            return get("phong")().specular(n, l, v, p)

    assert RoughPhong.exact_terms() == ("diffuse",)
    n, l, v = hc.Z, np.array([0.6, 0.0, 0.8]), np.array([0.0, 0.0, 1.0])
    (exact, region) = RoughPhong.evaluate_exact(n, l, v)["diffuse"]
    assert exact.shape == () and bool(region)
    assert exact == pytest.approx(get("oren-nayar").evaluate(n, l, v)[0])


def test_exact_hook_of_a_term_the_model_lacks_fails():
    with pytest.raises(SchemaError, match="defines exact_specular but 'specular' is not among"):

        class Odd(LightingModel):
            name = "odd-exact-test"
            terms = ("diffuse",)
            glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 1.0; }"

            def diffuse(self, n, l, v, p):
                return np.ones(np.shape(n)[:-1])

            def exact_specular(self, n, l, v, p):
                return np.ones(np.shape(n)[:-1])


# ----------------------------------------------------------------------
# Physics
@pytest.mark.parametrize("name", BUILTINS)
def test_reciprocity_where_claimed(name):
    m = get(name)
    claimed = 0
    for label, values in hc.parameter_settings(m):
        err = physics.reciprocity_error(m, values, count=4000)
        if physics.claim_applies(m, "reciprocal", values):
            claimed += 1
            assert err <= 1e-9, (label, err)
    if name in ("lambert", "oren-nayar", "minnaert", "ward"):
        assert claimed > 0


def test_reciprocity_check_detects_non_reciprocal_models():
    for name, values in (
        ("phong", {}),
        ("blinn-phong", {}),
        ("wrap", {"wrap": 0.5}),
        ("ward", {"form": "thesis"}),
        ("minnaert", {"form": "thesis"}),
    ):
        assert physics.reciprocity_error(get(name), values, count=4000) > 0.01, name


def test_albedo_quadrature_matches_closed_forms():
    for cv in (1.0, 0.3, 0.01):
        rd, rs = physics.directional_albedo(Lambert, {}, cv)
        assert rd == pytest.approx(1.0, abs=1e-4) and rs == 0.0
    # Wrap-around: (1/pi) * 2 pi * int_{-f}^{1} (mu + f) / (1 + f) dmu = 1 + f
    for f in (0.25, 0.5, 1.0):
        rd, _ = physics.directional_albedo(get("wrap"), {"wrap": f}, 0.5)
        assert rd == pytest.approx(1.0 + f, abs=2e-3)
    # Minnaert's law at n.v = 1: (1/pi) * 2 pi * int mu^k dmu = 2 / (k + 1) (the fade takes < 1e-3)
    for k in (0.5, 0.8, 1.5):
        rd, _ = physics.directional_albedo(get("minnaert"), {"k": k}, 1.0)
        assert rd == pytest.approx(2.0 / (k + 1.0), abs=2e-3)
    # Phong with shininess s at n.v = 1: the lobe about n, (1/pi) * 2 pi / (s + 1) = 2 / (s + 1)
    for s in (1.0, 32.0, 1000.0):
        _, rs = physics.directional_albedo(get("phong"), {"shininess": s}, 1.0)
        assert rs == pytest.approx(2.0 / (s + 1.0), rel=2e-3, abs=1e-5)


@pytest.mark.parametrize("name", BUILTINS)
def test_energy_conserved_where_claimed(name):
    m = get(name)
    for label, values in hc.parameter_settings(m):
        if not physics.claim_applies(m, "energy-conserving", values):
            continue
        for cv in physics.VIEW_COSINES:
            rd, rs = physics.directional_albedo(m, values, cv)
            assert rd <= 1 + physics.ENERGY_TOLERANCE and rs <= 1 + physics.ENERGY_TOLERANCE, (
                label,
                cv,
                rd,
                rs,
            )


def test_energy_report_lists_the_thesis_violations():
    rows = physics.energy_report([get("wrap"), get("phong"), get("lambert")], cos_views=(1.0, 0.3))
    by = {(r.model, r.setting): r for r in rows}
    assert by[("wrap", "defaults")].violation == pytest.approx(0.5, abs=2e-3)
    assert by[("phong", "shininess=0 (min)")].violation > 0.9
    assert by[("lambert", "defaults")].violation < 1e-4 and by[("lambert", "defaults")].claimed
    text = physics.format_energy_report(rows)
    assert "exceeds 1 by 0.5" in text and "(claimed)" in text


# ----------------------------------------------------------------------
# The shared glue in NumPy
def test_light_glue_cases():
    n = np.array([[0.0, 0.0, 1.0]])
    p = np.array([[0.3, 0.2, 0.0]])
    l, att = light_vectors(Light("point", position=(0.3, 0.2, 0.0)), p, n)
    assert np.allclose(l, n) and att[0] == 1.0  # on the surface: the normal, documented
    l, att = light_vectors(
        Light("point", position=(0.3, 0.2, 0.0), attenuation=(0.0, 0.0, 1.0)), p, n
    )
    assert np.isfinite(att).all() and att[0] > 0
    spot = Light("spot", position=(0.3, 0.2, 2.0), direction=(0.0, 0.0, 1.0), cutoff=0.0)
    assert spot.cos_cutoff > 1.0
    _, att = light_vectors(spot, p, n)  # straight down the (empty) cone's axis
    assert att[0] == 0.0
    assert np.allclose(Light("directional", direction=(0.0, 0.0, 0.0)).unit_direction(), [0, 0, 1])


def test_shade_with_bad_normals_uses_the_fallback():
    n = np.array([[0.0, 0.0, 0.0], [np.nan, 0.0, 1.0], [0.0, 0.0, 2.0]])
    v = np.broadcast_to([0.0, 0.0, 1.0], n.shape)
    for name in BUILTINS:
        out = shade(
            get(name), n, np.zeros_like(v), v, [Light("directional", direction=(0.3, 0.4, 0.87))]
        )
        assert np.isfinite(out).all() and (out >= 0).all()
        assert np.allclose(out[0], out[1]) and np.allclose(out[0], out[2])
