"""The composed microfacet model (vislight.models.microfacet): check_model over each term once,
cook-torrance's GGX exactly with GGX / Smith-GGX / Schlick (NumPy and GPU), a variant's code
holding only its terms, a term change being a variant and a value a uniform, reciprocity and
energy."""

from __future__ import annotations

import itertools
import re

import numpy as np
import pytest

from vislight.analysis import hardcases as hc
from vislight.analysis.physics import claim_applies, directional_albedo, reciprocity_error
from vislight.models import default_registry
from vislight.models.cook_torrance import CookTorrance
from vislight.models.microfacet import CHOICES, Microfacet
from vislight.models.terms import TERM_KINDS, default_term_registry
from vislight.scene.document import Scene
from vislight.scene.lights import Light
from vislight.shaders.compose import compose
from vislight.shaders.effects import derive

TERMS = default_term_registry()
COMBOS = [dict(zip("dgf", c)) for c in itertools.product(*(TERMS.names(k) for k in TERM_KINDS))]
CT_EQUIVALENT = {"d": "ggx", "g": "smith-ggx", "f": "schlick"}


def samples():
    """Every hard direction case's samples, concatenated (float32-rounded, unit)."""
    s = hc.direction_samples(None)
    n, l, v = (np.concatenate([getattr(x, k) for x in s.values()]) for k in "nlv")
    return tuple(a.astype(np.float32).astype(np.float64) for a in (n, l, v))


def test_registered_with_every_builtin_term_as_a_choice():
    assert default_registry().get("microfacet") is Microfacet
    params = {p.name: p for p in Microfacet.all_params()}
    assert params["d"].choices[:3] == ("ggx", "beckmann", "blinn-phong")
    assert set(params["g"].choices) >= {
        "smith-ggx", "smith-ggx-correlated", "smith-beckmann", "cook-torrance", "kelemen",
        "implicit",
    }  # fmt: skip
    assert set(params["f"].choices) >= {"schlick", "dielectric", "none"}
    assert Microfacet.resolve() == {
        "d": "ggx", "g": "smith-ggx", "f": "schlick", "alpha": 0.3, "f0": 0.04, "ior": 1.5,
    }  # fmt: skip


def test_each_term_once_is_what_check_covers():
    """3 x 6 x 3 = 54 combinations are more than the crossed maximum: the parameter settings
    hold each term once (the others at their defaults), 10 combinations."""
    combos = {
        tuple(v[c] for c in "dgf")
        for _, v in hc.parameter_settings(Microfacet)
        if set(v) >= {"d", "g", "f"}
    }
    assert len(COMBOS) == 54 > hc.parameters.MAX_CROSSED_CHOICES
    assert len(combos) == 1 + 2 + 5 + 2
    for k, choice in CHOICES.items():
        assert {c["dgf".index(choice)] for c in combos} == set(TERMS.names(k))
    everything = hc.parameter_settings(Microfacet, all_combinations=True)
    assert len({tuple(v[c] for c in "dgf") for _, v in everything}) == 54


def _check_settings():
    """Each term once at the defaults, and alpha's extremes (``vislight check microfacet``
    crosses each term with every parameter's extremes)."""
    out = [(name, v) for name, v in hc.parameter_settings(Microfacet) if "(" not in name]
    return out + [(f"alpha={a}", {"alpha": a}) for a in (0.02, 1.0)]


@pytest.mark.gpu
def test_microfacet_passes_check_model(vislight_check_model):
    """Every check a plugin author runs, each term once (vislight check's default)."""
    settings = _check_settings()
    rows = vislight_check_model(Microfacet, settings=settings)
    assert {r.case for r in rows if r.kind == "claims"} == set(Microfacet.claims)
    assert [r.case for r in rows if r.kind == "parameter"] == [n for n, _ in settings]
    assert all(r.ok for r in rows)


def test_ggx_smith_schlick_is_cook_torrance_in_numpy():
    n, l, v = samples()
    for alpha, f0 in [(0.02, 0.0), (0.3, 0.04), (0.7, 0.5), (1.0, 1.0)]:
        _, s = Microfacet.evaluate(n, l, v, dict(CT_EQUIVALENT, alpha=alpha, f0=f0))
        _, want = CookTorrance.evaluate(n, l, v, {"alpha": alpha, "f0": f0})
        assert np.array_equal(s, want), (alpha, f0)


@pytest.mark.gpu
def test_ggx_smith_schlick_is_cook_torrance_on_the_gpu(vislight_gpu):
    n, l, v = samples()
    for alpha, f0 in [(0.05, 0.04), (0.3, 0.9)]:
        values = dict(CT_EQUIVALENT, alpha=alpha, f0=f0)
        d, s = vislight_gpu.evaluate(Microfacet, n, l, v, values)
        d_ct, s_ct = vislight_gpu.evaluate(CookTorrance, n, l, v, {"alpha": alpha, "f0": f0})
        assert np.array_equal(d, d_ct)
        scale = max(float(np.max(s_ct)), 1.0)
        assert np.max(np.abs(s - s_ct)) <= 2e-6 * scale, (alpha, f0)


def _functions(source: str) -> set[str]:
    return set(re.findall(r"\b(mf_[dgf]_\w+)\s*\(", source))


def chosen_sorted(chosen):
    return sorted(chosen, key=lambda t: TERM_KINDS.index(t.kind))


def test_a_variant_holds_only_its_terms_code():
    """For every combination: the composed source defines the three chosen functions and not
    one line of another term's (no branch, no uniform of the choices or of unchosen terms)."""
    light = [Light()]
    for values in COMBOS:
        sh = compose(Microfacet.specialise(values), light)
        src = sh.source()
        chosen = {TERMS.get(k, values[CHOICES[k]]) for k in TERM_KINDS}
        want = {t.function() for t in chosen}
        assert {f for f in _functions(src) if not f.endswith(("_g1c",))} == want, values
        owners = [b.owner for b in sh.blocks]
        assert owners == ["vislight prelude", "lambert", *(f"{t.kind} term {t.name}" for t in
                          chosen_sorted(chosen)), "microfacet", "vislight", "vislight"]  # fmt: skip
        for t in TERMS:
            if t not in chosen:
                assert t.function() + "(" not in src and t.glsl not in src, (values, t.name)
        assert not any(sh.reads(u) for u in ("u_d", "u_g", "u_f"))
        assert sh.reads("u_ior") == (values["f"] == "dielectric")
        assert sh.reads("u_f0") == (values["f"] == "schlick")
        assert "variant:d=" + values["d"] in sh.key.effects


def test_a_term_change_is_a_new_variant_and_a_value_is_not():
    light = [Light()]

    def key(**values):
        return derive(Microfacet.specialise(values), light).key()

    assert key(alpha=0.1) == key(alpha=0.9) == key()
    assert key(d="beckmann") != key()
    assert key(g="kelemen") != key() != key(f="none")
    assert Microfacet.specialise({"d": "beckmann"}) is Microfacet.specialise({"d": "beckmann"})
    assert Microfacet.specialise() is not Microfacet  # the model compiles as its default variant
    assert Microfacet.specialise().glsl == Microfacet.glsl


@pytest.mark.gpu
def test_a_rendered_term_change_recompiles_and_a_value_does_not(vislight_renderer):
    """On a lit sphere through VTK: microfacet's GGX / Smith-GGX / Schlick is cook-torrance's
    picture; Beckmann is another variant (and picture), alpha only a uniform."""

    def show(model, **params):
        light = Light("directional", direction=(0.3, 0.4, 1.0))
        vislight_renderer.load(Scene.single(mesh="sphere", model=model, params=params,
                                            lights=[light], ambient=0.0))  # fmt: skip
        return vislight_renderer.render().linear, vislight_renderer.shader

    ct, _ = show("cook-torrance", alpha=0.2, f0=0.5)
    ggx, shader = show("microfacet", alpha=0.2, f0=0.5)
    assert ct.max() > 0.3 and np.max(np.abs(ggx - ct)) <= 1e-5 * ct.max()
    variants = shader.variant_count
    shader.update(params={"alpha": 0.4, "f0": 0.5})
    assert shader.variant_count == variants  # a value: uniforms
    shader.update(params={"d": "beckmann", "alpha": 0.4, "f0": 0.5})
    assert shader.variant_count == variants + 1  # a term: the Beckmann variant
    assert "variant:d=beckmann" in shader.shader.key.effects
    assert "mf_d_beckmann" in shader.shader.declarations
    assert "mf_d_ggx" not in shader.shader.declarations


@pytest.mark.gpu
def test_every_combination_on_the_gpu_equals_numpy(vislight_gpu):
    """All 54 variants compiled and run on the hard direction cases at the default values."""
    n, l, v = samples()
    for values in COMBOS:
        terms = Microfacet.evaluate(n, l, v, values)
        want = terms[1]
        _, got = vislight_gpu.evaluate(Microfacet, n, l, v, values)
        assert np.all(np.isfinite(got)) and np.all(got >= 0), values
        _, sens = hc.perturbation_sensitivity(Microfacet, n, l, v, values, terms=terms)
        over = np.abs(got - want) - hc.allowed_difference(want, sens)  # vislight check's
        assert float(np.max(over)) <= 0.0, (values, float(np.max(over)))


def test_reciprocal_for_every_combination():
    for values in COMBOS:
        for alpha in (0.05, 0.6):
            err = reciprocity_error(Microfacet, dict(values, alpha=alpha), count=2000)
            assert err < 1e-9, (values, alpha, err)


@pytest.mark.parametrize("g", ["smith-ggx", "smith-ggx-correlated"])
@pytest.mark.parametrize("alpha", [0.05, 0.5, 1.0])
def test_ggx_with_smiths_masking_conserves_energy(g, alpha):
    """With F = 1, the directional albedo of GGX with Smith's GGX masking is at most 1 (the
    separable form loses more than the height-correlated one)."""
    values = {"d": "ggx", "g": g, "f": "none", "alpha": alpha}
    for cv in (1.0, 0.5, 0.1, 0.01):
        _, rho = directional_albedo(Microfacet, values, cv, azimuths=128)
        assert rho <= 1.0 + 1e-3, (cv, rho)
    sep = directional_albedo(Microfacet, dict(values, g="smith-ggx"), 0.5, 128)[1]
    cor = directional_albedo(Microfacet, dict(values, g="smith-ggx-correlated"), 0.5, 128)[1]
    assert sep <= cor + 1e-9


def test_a_masking_term_of_another_distribution_is_not_claimed_for_energy():
    """Why the claim is GGX with Smith's GGX masking only: GGX's D with Smith's Beckmann
    masking reflects more than it receives at grazing view (measured 1.6 at n.v = 0.01)."""
    values = {"d": "ggx", "g": "smith-beckmann", "f": "none", "alpha": 0.1}
    assert not claim_applies(Microfacet, "energy-conserving", values)
    assert claim_applies(Microfacet, "energy-conserving", dict(values, g="smith-ggx"))
    assert directional_albedo(Microfacet, values, 0.01, azimuths=128)[1] > 1.2
