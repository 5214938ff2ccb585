"""The microfacet term plugins (vislight.models.terms, vislight.models.microfacet_terms): each
term's NumPy twin against its GLSL on the GPU, the published values (D normalised, F at normal
and grazing incidence, G within [0, 1]), the declarations refused, the entry-point group (a
third-party term is a choice, a broken one is one line and skipped)."""

from __future__ import annotations

import json
import math
from importlib import metadata

import numpy as np
import pytest

from vislight.models import Registry, SchemaError
from vislight.models.microfacet import Microfacet, microfacet_model
from vislight.models.microfacet_terms import BUILTIN_TERMS, Dielectric, Schlick
from vislight.models.terms import (
    TERM_ENTRY_POINT_GROUP,
    DistributionTerm,
    FresnelTerm,
    MaskingTerm,
    TermRegistry,
    default_term_registry,
)

TERMS = default_term_registry()
ALPHAS = (0.02, 0.1, 0.3, 0.7, 1.0)


def _inputs(kind: str) -> tuple[np.ndarray, np.ndarray]:
    """``(x, y)`` float32 vectors holding a term's scalar arguments (x: 3, y: 2 more), over a
    grid of cosines (grazing and 0 included) and the alphas."""
    cos = np.concatenate([[0.0, 1e-4, 0.01], np.linspace(0.02, 1.0, 24)])
    rows = []
    for a in ALPHAS:
        if kind == "D":
            rows += [(c, 1.0 - c * c, a, 0.0, 0.0) for c in np.concatenate([[-0.2], cos])]
        elif kind == "G":
            for cl in cos[::3]:
                for cv in cos[::3]:
                    # a consistent n.h and v.h: l, v in a plane with h their half vector
                    vh = math.sqrt(max((1.0 + cl * cv - math.sqrt((1 - cl**2) * (1 - cv**2)))
                                       / 2.0, 1e-8))  # fmt: skip
                    c = min((cl + cv) / (2.0 * vh), 1.0)
                    rows.append((cl, cv, c, vh, a))
        else:
            rows += [(c, 0.0, 0.0, 0.0, 0.0) for c in cos]
            break
    arr = np.asarray(rows, dtype=np.float32).astype(np.float64)
    x = arr[:, :3]
    y = np.concatenate([arr[:, 3:], np.zeros((len(arr), 1))], axis=1)
    return x, y


def _numpy(term, x, y, p):
    if term.kind == "D":
        return term().d(x[:, 0], x[:, 1], x[:, 2], p)
    if term.kind == "G":
        return term().g(x[:, 0], x[:, 1], x[:, 2], y[:, 0], y[:, 1], p)
    return term().f(x[:, 0], p)


def _glsl(term) -> str:
    args = {"D": "n.x, n.y, n.z", "G": "n.x, n.y, n.z, l.x, l.y", "F": "n.x"}[term.kind]
    return f"{term.function()}({args})"


@pytest.mark.gpu
@pytest.mark.parametrize("term", list(BUILTIN_TERMS), ids=lambda t: f"{t.kind}-{t.name}")
def test_each_terms_twin_equals_its_glsl(vislight_gpu, term):
    """The term's own function on the GPU (in the variant that compiles it) against its NumPy
    twin, on the same float32 inputs."""
    x, y = _inputs(term.kind)
    values = {"d": "ggx", "g": "smith-ggx", "f": "schlick"}
    values[{"D": "d", "G": "g", "F": "f"}[term.kind]] = term.name
    for extra in ({"f0": 0.04, "ior": 1.5}, {"f0": 0.9, "ior": 3.3}):
        p = Microfacet.resolve(dict(values, **extra))
        want = _numpy(term, x, y, p)
        got = vislight_gpu.run(Microfacet, x, y, np.zeros_like(x), p, [_glsl(term)])[:, 0]
        assert np.all(np.isfinite(got)) and np.all(got >= 0)
        err = np.abs(got - want) / np.maximum(np.abs(want), 1.0)
        assert float(np.max(err)) < 2e-4, (term.name, extra, float(np.max(err)))


@pytest.mark.parametrize("term", [t for t in BUILTIN_TERMS if t.kind == "D"], ids=lambda t: t.name)
@pytest.mark.parametrize("alpha", [0.1, 0.5, 1.0])
def test_each_distribution_is_normalised(term, alpha):
    """integral of D(h) n.h over the hemisphere = 1 (Gauss-Legendre in theta_h)."""
    x, w = np.polynomial.legendre.leggauss(400)
    theta = (x + 1.0) * math.pi / 4.0  # [0, pi / 2]
    c = np.cos(theta)
    d = term().d(c, np.sin(theta) ** 2, alpha, {})
    total = float(np.sum(d * c * np.sin(theta) * w) * (math.pi / 4.0) * 2.0 * math.pi)
    assert total == pytest.approx(1.0, abs=2e-3)


def test_fresnel_at_normal_and_grazing_incidence():
    for eta in (1.33, 1.5, 2.4):
        p = {"ior": eta}
        assert float(Dielectric().f(np.array(1.0), p)) == pytest.approx(
            ((eta - 1) / (eta + 1)) ** 2, rel=1e-12
        )
        assert float(Dielectric().f(np.array(0.0), p)) == pytest.approx(1.0, rel=1e-12)
    # Schlick's approximation of index 1.5: within 0.04 of the exact curve (0.036 at v.h = 0.09)
    c = np.linspace(0.0, 1.0, 101)
    assert np.max(np.abs(Schlick().f(c, {"f0": 0.04}) - Dielectric().f(c, {"ior": 1.5}))) < 0.04
    assert np.all(Dielectric().f(c, {"ior": 1.0}) == 0.0)  # no interface, no reflection


@pytest.mark.parametrize("term", [t for t in BUILTIN_TERMS if t.kind == "G"], ids=lambda t: t.name)
def test_each_masking_term_is_symmetric_and_bounded(term):
    """G = 4 n.v g(l, v) is symmetric in l and v and (but Kelemen's approximation) at most 1."""
    x, y = _inputs("G")
    cl, cv, c, vh, a = x[:, 0], x[:, 1], x[:, 2], y[:, 0], y[:, 1]
    keep = (cl > 0.02) & (cv > 0.02)
    g = 4.0 * cv * term().g(cl, cv, c, vh, a, {})
    g_swapped = 4.0 * cl * term().g(cv, cl, c, vh, a, {})
    assert np.allclose(g[keep], g_swapped[keep], rtol=1e-12)
    if term.name != "kelemen":
        assert np.all(g[keep] <= 1.0 + 1e-12)
    assert np.all(np.isfinite(term().g(cl, cv, c, vh, a, {})))


def _term(kind_base, name, glsl, **extra):
    ns = {"name": name, "glsl": glsl, **extra}
    method = {DistributionTerm: "d", MaskingTerm: "g", FresnelTerm: "f"}[kind_base]
    ns.setdefault(method, lambda self, *a: np.zeros(np.shape(a[0])))
    return type("T", (kind_base,), ns)


@pytest.mark.parametrize(
    "glsl, says",
    [
        ("float mf_d_bad(float c) { return 1.0; }",
         "must define 'float mf_d_bad(float c, float s2"),
        ("uniform float u_x; float mf_d_bad(float c, float s2, float a) { return u_x; }",
         "declares a uniform"),
        ("float helper(float c) { return c; }\nfloat mf_d_bad(float c, float s2, float a) "
         "{ return helper(c); }", "defines 'helper'; a term's helpers are named mf_d_bad_*"),
        ("float mf_d_bad(float c, float s2, float a) { return u_alpha; }", "reads u_alpha"),
    ],
)  # fmt: skip
def test_a_bad_term_declaration_is_refused_naming_it(glsl, says):
    with pytest.raises(SchemaError, match="term 'bad'") as exc:
        _term(DistributionTerm, "bad", glsl)
    assert says in str(exc.value)


def test_a_term_may_not_redeclare_the_models_parameters():
    from vislight.models import FloatParam

    with pytest.raises(SchemaError, match="'alpha' is the microfacet model's own"):
        _term(FresnelTerm, "bad", "float mf_f_bad(float vh) { return 1.0; }",
              params=(FloatParam("alpha", 0.5, 0.0, 1.0),))  # fmt: skip


GTR = """
import numpy as np
from vislight.models import FloatParam
from vislight.models.terms import DistributionTerm

class GTR1(DistributionTerm):
    name = "gtr1"
    formula = "D = (a^2 - 1) / (pi log(a^2) (1 + (a^2 - 1) c^2))"
    params = (FloatParam("gtr_floor", 0.0, 0.0, 1.0),)
    glsl = '''float mf_d_gtr1(float c, float s2, float a) {
  if (c <= 0.0) return 0.0;
  float a2 = min(max(a * a, 1e-4), 0.9999);
  return (a2 - 1.0) / (VL_PI * log(a2) * (1.0 + (a2 - 1.0) * c * c)) + u_gtr_floor;
}'''
    def d(self, c, s2, a, p):
        a2 = min(max(a * a, 1e-4), 0.9999)
        d = (a2 - 1.0) / (np.pi * np.log(a2) * (1.0 + (a2 - 1.0) * c * c)) + p["gtr_floor"]
        return np.where(c > 0, d, 0.0)

class Impostor(GTR1):
    name = "ggx"
    glsl = GTR1.glsl.replace("mf_d_gtr1", "mf_d_ggx")
"""


def _fake_entry_points(monkeypatch, tmp_path, files, eps):
    """``metadata.entry_points`` with ``eps`` (``[(name, value)]``) added to the terms group,
    their modules in ``files`` on ``sys.path`` (a test-installed distribution, in process)."""
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    monkeypatch.syspath_prepend(str(tmp_path))
    real = metadata.entry_points
    extra = [metadata.EntryPoint(n, v, TERM_ENTRY_POINT_GROUP) for n, v in eps]

    def entry_points(**kw):
        found = list(real(**kw))
        return found + extra if kw.get("group") == TERM_ENTRY_POINT_GROUP else found

    monkeypatch.setattr(metadata, "entry_points", entry_points)


def test_a_third_party_term_is_a_choice_of_the_model(monkeypatch, tmp_path):
    _fake_entry_points(monkeypatch, tmp_path, {"my_terms.py": GTR}, [("gtr1", "my_terms:GTR1")])
    terms = TermRegistry().load_entry_points()
    assert terms.errors == []
    model = microfacet_model(terms)
    params = {p.name: p for p in model.all_params()}
    assert "gtr1" in params["d"].choices and params["d"].default == "ggx"
    assert "gtr_floor" in params  # its own parameter is the model's
    variant = model.specialise({"d": "gtr1"})
    assert "mf_d_gtr1" in variant.glsl and "mf_d_ggx" not in variant.glsl
    n, l = np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.6, 0.8])
    _, s = model.evaluate(n, l, n, {"d": "gtr1", "alpha": 0.5})
    assert float(s) > 0


def test_a_broken_term_plugin_is_one_error_and_is_skipped(monkeypatch, tmp_path):
    files = {"bad_terms.py": "x = 1 / 0\n", "my_terms.py": GTR}
    eps = [("broken", "bad_terms:Broken"), ("gtr1", "my_terms:GTR1"), ("ggx", "my_terms:Impostor")]
    _fake_entry_points(monkeypatch, tmp_path, files, eps)
    terms = TermRegistry().load_entry_points()
    lines = [str(e) for e in terms.errors]
    assert len(lines) == 2
    assert lines[0].startswith("term plugin 'broken' (entry point broken = bad_terms:Broken")
    assert "ZeroDivisionError: division by zero" in lines[0] and "\n" not in lines[0]
    assert "term plugin 'ggx'" in lines[1] and "is taken" in lines[1]
    assert terms.names("D") == ["ggx", "beckmann", "blinn-phong", "gtr1"]
    model = microfacet_model(terms)
    assert model.plugin_errors == tuple(terms.errors)
    # the model registry reports them as it reports a broken model plugin
    monkeypatch.setattr(Microfacet, "plugin_errors", model.plugin_errors)
    reg = Registry().load_entry_points()
    assert [str(e) for e in reg.errors] == lines
    assert "microfacet" in reg


def test_an_installed_term_package_is_a_choice_and_a_broken_one_a_warning(tmp_path):
    """A test-installed distribution (dist-info on PYTHONPATH) with two terms in the group:
    ``vislight models --json`` lists the good one among ``d``'s choices and warns of the broken
    one in one line; everything else works (a child process: the real entry points)."""
    from reliability.catalogue import assert_warned, child_env, run_cli, write_files

    site = tmp_path / "site"
    write_files(
        site,
        {
            "my_terms.py": GTR,
            "broken_terms.py": "raise SystemExit(5)\n",
            "my_terms-0.1.dist-info/METADATA": "Metadata-Version: 2.1\nName: my-terms\n"
            "Version: 0.1\n",
            "my_terms-0.1.dist-info/entry_points.txt": "[vislight.terms]\n"
            "gtr1 = my_terms:GTR1\nbroken = broken_terms:Broken\n",
        },
    )
    ws = tmp_path / "ws"
    ws.mkdir()
    proc = run_cli(["models", "--json"], ws, child_env(tmp_path, PYTHONPATH=str(site)))
    line = assert_warned(proc, ["term plugin 'broken'", "entry point broken", "sys.exit(5)"])
    assert "my-terms 0.1" in line and len(proc.stderr.strip().splitlines()) == 1
    models = {m["name"]: m for m in json.loads(proc.stdout)}
    d = next(p for p in models["microfacet"]["params"] if p["name"] == "d")
    assert d["choices"] == ["ggx", "beckmann", "blinn-phong", "gtr1"]
    assert "gtr_floor" in [p["name"] for p in models["microfacet"]["params"]]
    assert "lambert" in models and "cook-torrance" in models


@pytest.mark.gpu
def test_a_terms_glsl_error_names_the_term_and_its_own_line(vislight_gpu):
    from vislight.render.shading import ShaderCompileError

    bad = _term(
        DistributionTerm,
        "typo",
        "float mf_d_typo(float c, float s2, float a) {\n  float x = 1.0;\n  return x +* c;\n}",
    )
    terms = TermRegistry().load_entry_points()
    terms.register(bad)
    model = microfacet_model(terms)
    n = np.array([0.0, 0.0, 1.0])
    with pytest.raises(ShaderCompileError) as exc:
        vislight_gpu.evaluate(model, n, n, n, {"d": "typo"})
    assert "D term typo line 3" in str(exc.value)
    d, s = vislight_gpu.evaluate(model, n, n, n, {"d": "ggx"})  # the other variants compile
    assert float(s) > 0
