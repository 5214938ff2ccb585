"""Model specs (vislight.analysis.model_specs): NAME[:PARAM=VALUE...] read and checked, one line
per bad spec, and the fit keeping a spec's values (vislight.analysis.fit.fit_model's fixed)."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.analysis.fit import BRDFTable, fit_model
from vislight.analysis.model_specs import parse_model_spec, parse_model_specs
from vislight.models import ParamValueError, UnknownModelError, default_registry
from vislight.models.microfacet import Microfacet

REG = default_registry()


def test_a_spec_names_a_model_and_the_values_it_keeps():
    spec = parse_model_spec(" microfacet : d=beckmann : alpha=0.25 ", REG)
    assert spec.name == "microfacet:d=beckmann:alpha=0.25"
    assert spec.model is Microfacet
    assert spec.values == {"d": "beckmann", "alpha": 0.25}
    assert spec.label == "Microfacet (D, G, F terms) (d=beckmann, alpha=0.25)"
    plain = parse_model_spec("lambert", REG)
    assert (plain.name, plain.values, plain.label) == ("lambert", {}, "Lambert")


def test_a_list_of_specs_keeps_its_order_and_each_once():
    specs = parse_model_specs("lambert,microfacet:d=beckmann,,microfacet:d=ggx,lambert", REG)
    assert [s.name for s in specs] == ["lambert", "microfacet:d=beckmann", "microfacet:d=ggx"]


@pytest.mark.parametrize(
    "text, says",
    [
        ("microfacet:d", "'d' is not PARAM=VALUE"),
        ("microfacet:x=1", "'microfacet' has no parameter 'x' (parameters: d, g, f, alpha"),
        ("microfacet:d=phong", "d: 'phong' is not one of ggx, beckmann, blinn-phong"),
        ("microfacet:alpha=7", "alpha=7 is above its maximum 1"),
        ("microfacet:alpha=big", "alpha: cannot read 'big' as float"),
        ("microfacet:d=ggx:d=beckmann", "'d' is given twice"),
        ("oren-nayar:sigma=0.1:sigma=0.2", "'sigma' is given twice"),
    ],
)
def test_a_bad_spec_is_one_line_naming_it(text, says):
    with pytest.raises(ParamValueError) as exc:
        parse_model_spec(text, REG)
    msg = str(exc.value)
    assert msg.startswith(f"model spec {text!r}: ") and says in msg and "\n" not in msg


def test_an_unknown_model_in_a_spec_lists_the_models():
    with pytest.raises(UnknownModelError, match="unknown model 'microfacets'"):
        parse_model_spec("microfacets:d=ggx", REG)


def test_the_fit_keeps_a_specs_values_and_fits_the_rest():
    """Fitted to a Beckmann microfacet table, a spec that keeps d = ggx stays GGX; without it
    the fit finds Beckmann (it tries every combination of the free choices)."""
    rng = np.random.default_rng(1)
    l = rng.normal(size=(400, 3))
    v = rng.normal(size=(400, 3))
    l[:, 2], v[:, 2] = np.abs(l[:, 2]) + 0.1, np.abs(v[:, 2]) + 0.1
    l /= np.linalg.norm(l, axis=1, keepdims=True)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    truth = {"d": "beckmann", "g": "smith-beckmann", "f": "none", "alpha": 0.2}
    d, s = Microfacet.evaluate(np.array([0.0, 0.0, 1.0]), l, v, truth)
    value = (0.2 * d + 0.5 * s) / np.pi  # f cos(theta_l), grey
    table = BRDFTable(wi=v, wo=l, value=np.repeat(value[:, None], 3, axis=1))
    spec = parse_model_spec("microfacet:d=ggx:g=smith-ggx:f=none", REG)
    kept = fit_model(spec.model, table, start=spec.values, fixed=spec.values, grid=4)
    assert {k: kept.params[k] for k in "dgf"} == spec.values
    # F = 1 reads neither f0 nor ior (Microfacet.inactive_params): left at their defaults
    assert (kept.params["f0"], kept.params["ior"]) == (0.04, 1.5)
    free = fit_model(Microfacet, table, start={"f": "none", "g": "smith-beckmann"},
                     fixed=("f", "g"), grid=4)  # fmt: skip
    assert free.params["d"] == "beckmann" and free.params["alpha"] == pytest.approx(0.2, abs=0.02)
