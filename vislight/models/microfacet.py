"""The ``microfacet`` model: the microfacet BRDF composed from D, G and F term plugins.

In vislight's units (``S = pi * BRDF * n.l``) the microfacet BRDF
``f = D(h) F(v.h) G(l, v, h) / (4 n.l n.v)`` is::

    S = H(n.l) H(n.v) * pi * D(n.h) * F(v.h) * [G / (4 n.v)]

with ``h = normalize(l + v)``, ``H`` the horizon fade (:func:`vislight.models.glsl.horizon`)
and each factor a term plugin (:mod:`vislight.models.terms`) picked by a choice parameter:
``d`` (the distribution), ``g`` (the masking-shadowing, which a term returns divided by ``4
n.v``, finite at grazing view) and ``f`` (the Fresnel factor), over every registered term
(:mod:`vislight.models.microfacet_terms` and third-party terms of the entry-point group
``vislight.terms``). ``alpha`` is the roughness every ``D`` and ``G`` receives; the terms'
own parameters (``f0`` of Schlick, ``ior`` of the exact dielectric) are the model's too.
Lambert gives the diffuse term.

The three choices are *specialised* (:attr:`~vislight.models.base.LightingModel.variant_params`):
:meth:`MicrofacetModel.specialise` gives the class compiled for one combination, whose GLSL
holds the chosen terms' functions and a few lines calling them, and nothing of the other terms
(no branch, no uniform for ``d``, ``g``, ``f``). A change of term is a new shader variant,
like a change of model; a value (``alpha``, ``f0``) is a uniform.

With ``d = ggx``, ``g = smith-ggx`` and ``f = schlick`` the model is ``cook-torrance``'s
``distribution = ggx`` exactly (the same functions). Every built-in term is symmetric in ``l``
and ``v``: the model is reciprocal for every combination of them (claimed where all three
terms declare ``reciprocal``). Energy: with GGX and Smith's masking for GGX (separable or
height-correlated, ``energy_conserving``) the directional albedo is at most 1 (it is ``F``'s
average at most); other combinations are measured by ``vislight check --physics``, not claimed
(a masking term derived for another distribution can exceed 1: GGX's ``D`` with Smith's
Beckmann masking reflects 1.6 times the light at ``n.v = 0.01``, ``alpha = 0.1``).

:func:`microfacet_model` builds the model class from a :class:`~vislight.models.terms.TermRegistry`;
:data:`Microfacet` is the one registered (entry point ``microfacet``), built from the
process-wide term registry when this module is imported. Its broken term plugins are in its
``plugin_errors``, which the model registry reports.

References
----------
R. L. Cook, K. E. Torrance, "A reflectance model for computer graphics", ACM TOG 1(1), 1982.
B. Walter, S. R. Marschner, H. Li, K. E. Torrance, "Microfacet models for refraction through
rough surfaces", EGSR 2007. B. Burley, "Physically-based shading at Disney", SIGGRAPH 2012
course notes (and the BRDF Explorer, wdas/brdf, whose D, G and F files this model's terms
mirror). E. Heitz, "Understanding the masking-shadowing function in microfacet-based BRDFs",
JCGT 3(2), 2014.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from .base import LightingModel
from .glsl import dot, vl_half
from .guard import plugin_call
from .lambert import Lambert
from .schema import ChoiceParam, FloatParam, Param
from .terms import TERM_KINDS, MicrofacetTerm, TermRegistry, default_term_registry

__all__ = ["MicrofacetModel", "microfacet_model", "Microfacet", "CHOICES", "DEFAULT_TERMS"]

#: The model's choice parameter of each kind of term.
CHOICES = {"D": "d", "G": "g", "F": "f"}
#: The default term of each kind (where registered): cook-torrance's GGX.
DEFAULT_TERMS = {"D": "ggx", "G": "smith-ggx", "F": "schlick"}

#: The glue of a variant: the terms' functions called in the microfacet product.
GLUE = """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  VlHalf hf = vl_half(n, l, v);
  if (hf.w <= 0.0) return 0.0;
  float c = dot(n, hf.h);
  if (c <= 0.0) return 0.0;
  vec3 x = cross(n, hf.h);
  float vh = clamp(dot(v, hf.h), 0.0, 1.0);
  float cl = max(hf.cl, 0.0), cv = max(hf.cv, 0.0);
  float d = @D(c, dot(x, x), u_alpha);
  float g = @G(cl, cv, c, vh, u_alpha);
  float f = @F(vh);
  return hf.w * VL_PI * d * f * g;
}
"""


class MicrofacetModel(LightingModel, abstract=True):
    """The microfacet model over a term registry (the module docstring).

    A concrete class comes from :func:`microfacet_model`; its variants (one per combination of
    terms) from :meth:`specialise`.

    Attributes
    ----------
    term_registry : TermRegistry
        Where the choices' terms come from.
    variant_values : dict
        In a variant: ``{"d": ..., "g": ..., "f": ...}`` of its terms (empty in the model).
    variant_of : type or None
        In a variant: the model it specialises.
    """

    term_registry: ClassVar[TermRegistry]
    variant_values: ClassVar[dict[str, str]] = {}
    variant_of: ClassVar[type | None] = None
    _variants: ClassVar[dict]

    @classmethod
    def terms_of(cls, values: Mapping[str, Any] | None = None) -> dict[str, type[MicrofacetTerm]]:
        """The term of each kind these values choose.

        Parameters
        ----------
        values : mapping, optional
            Parameter values (defaults fill the rest).

        Returns
        -------
        dict
            ``{"D": term class, "G": ..., "F": ...}``.
        """
        p = cls.resolve(values)
        return {k: cls.term_registry.get(k, p[CHOICES[k]]) for k in TERM_KINDS}

    @classmethod
    def specialise(cls, values: Mapping[str, Any] | None = None) -> type[LightingModel]:
        """The variant compiled for the terms ``values`` choose (cached: one class each).

        Parameters
        ----------
        values : mapping, optional
            Parameter values (defaults fill the rest).

        Returns
        -------
        type of LightingModel
            A subclass named like the model, whose GLSL holds only the chosen terms.
        """
        model = cls.variant_of or cls
        terms = model.terms_of(values)
        key = tuple(t.name for t in terms.values())
        if key not in model._variants:
            parts = [(f"{k} term {t.name}", t.glsl) for k, t in terms.items()]
            glue = GLUE
            for k, t in terms.items():
                glue = glue.replace(f"@{k}", t.function())
            code = "".join(text if text.endswith("\n") else text + "\n" for _, text in parts)
            ns = {
                "__module__": model.__module__,
                "__doc__": f"{model.label} compiled for D = {key[0]}, G = {key[1]}, F = {key[2]}.",
                "name": model.name,
                "glsl": code + glue,
                "variant_values": dict(zip(CHOICES.values(), key)),
                "variant_of": model,
                "_term_parts": tuple(parts) + ((model.name, glue),),
            }
            model._variants[key] = type(
                f"{model.__name__}_{'_'.join(key)}".replace("-", "_"), (model,), ns
            )
        return model._variants[key]

    @classmethod
    def inactive_params(cls, values: Mapping[str, Any] | None = None) -> tuple[str, ...]:
        """The term parameters of the terms ``values`` do not choose (``ior`` with Schlick).

        Parameters
        ----------
        values : mapping, optional
            Parameter values (defaults fill the rest).

        Returns
        -------
        tuple of str
        """
        model = cls.variant_of or cls
        used = {p.name for t in model.terms_of(values).values() for p in t.params}
        return tuple(n for n in model.term_registry.params() if n not in used)

    @classmethod
    def glsl_parts(cls) -> list[tuple[str, str]]:
        """The GLSL snippets: Lambert's, then each chosen term's and the glue (one block each,
        so that a compile error names the term and its own line).

        Returns
        -------
        list of (str, str)
        """
        parts = cls.diffuse_model.glsl_parts() if cls.diffuse_model is not None else []
        own = cls.__dict__.get("_term_parts") or cls.specialise()._term_parts
        return parts + list(own)

    def specular(self, n, l, v, p):
        """The microfacet ``S`` in NumPy: the chosen terms' twins in the product of the module
        docstring, 0 where ``n.l``, ``n.v`` or ``n.h`` is ``<= 0``."""
        cl, cv, w, h = vl_half(n, l, v)
        c = dot(n, h)
        x = np.cross(np.broadcast_to(n, h.shape), h)
        vh = np.clip(dot(v, h), 0.0, 1.0)
        a = float(p["alpha"])
        terms = type(self).terms_of(p)
        pos_l, pos_v = np.maximum(cl, 0.0), np.maximum(cv, 0.0)
        with np.errstate(all="ignore"):
            with plugin_call(terms["D"], f"{terms['D'].__name__}.d()"):
                d = terms["D"]().d(c, dot(x, x), a, p)
            with plugin_call(terms["G"], f"{terms['G'].__name__}.g()"):
                g = terms["G"]().g(pos_l, pos_v, c, vh, a, p)
            with plugin_call(terms["F"], f"{terms['F'].__name__}.f()"):
                f = terms["F"]().f(vh, p)
            s = w * np.pi * d * f * g
        return np.where((cl > 0) & (cv > 0) & (c > 0), s, 0.0)


def _choice(kind: str, terms: TermRegistry) -> Param:
    names = terms.names(kind)
    default = DEFAULT_TERMS[kind] if DEFAULT_TERMS[kind] in names else names[0]
    what = {"D": "normal distribution", "G": "masking-shadowing", "F": "Fresnel factor"}[kind]
    return ChoiceParam(
        CHOICES[kind], default, names, description=f"{kind}: the {what} term (vislight.terms)"
    )


def _claims(terms: TermRegistry) -> dict[str, dict[str, Any]]:
    """Reciprocity for the terms that declare it; energy for GGX with Smith's GGX masking."""
    claims: dict[str, dict[str, Any]] = {}
    reciprocal = {
        CHOICES[k]: tuple(t.name for t in terms.terms(k) if t.reciprocal) for k in TERM_KINDS
    }
    if all(reciprocal.values()):
        claims["reciprocal"] = reciprocal
    smith = tuple(
        t.name for t in terms.terms("G") if t.energy_conserving and t.for_distribution == "ggx"
    )
    if smith and "ggx" in terms.names("D"):
        claims["energy-conserving"] = {"d": "ggx", "g": smith}
    return claims


def microfacet_model(terms: TermRegistry, name: str = "microfacet") -> type[MicrofacetModel]:
    """The microfacet model class whose choices are the terms of ``terms``.

    Parameters
    ----------
    terms : TermRegistry
        The terms of the ``d``, ``g`` and ``f`` choices (each kind needs one at least).
    name : str
        The model's name.

    Returns
    -------
    type of MicrofacetModel
        Its ``plugin_errors`` are ``terms.errors``.

    Raises
    ------
    ValueError
        A kind of term has none registered.

    Examples
    --------
    >>> from vislight.models.terms import default_term_registry
    >>> m = microfacet_model(default_term_registry())
    >>> m.resolve()["d"], m.specialise({"d": "beckmann"}).variant_values["d"]
    ('ggx', 'beckmann')
    """
    missing = [k for k in TERM_KINDS if not terms.names(k)]
    if missing:
        raise ValueError(f"microfacet model: no {missing[0]} term is registered")
    own = tuple(p for p, _ in terms.params().values())
    params = (
        *(_choice(k, terms) for k in TERM_KINDS),
        FloatParam(
            "alpha",
            0.3,
            0.02,
            1.0,
            0.005,
            description="roughness alpha of D and G (Mitsuba's alpha; RMS slope for Beckmann)",
        ),
        *own,
    )
    ns = {
        "__module__": __name__,
        "__doc__": MicrofacetModel.__doc__,
        "name": name,
        "label": "Microfacet (D, G, F terms)",
        "order": 85,
        "terms": ("specular",),
        "needs": ("view-vector", "half-vector"),
        "diffuse_model": Lambert,
        "formula": "S = H(n.l) H(n.v) pi D(n.h) F(v.h) G / (4 n.v); D, G, F: term plugins "
        "(choices d, g, f over vislight.terms)",
        "params": params,
        "claims": _claims(terms),
        "variant_params": tuple(CHOICES.values()),
        "plugin_errors": tuple(terms.errors),
        "term_registry": terms,
        "_variants": {},
        "glsl": "",
    }
    # The model itself compiles as its default variant (a caller that does not specialise).
    default = {CHOICES[k]: p.default for k, p in zip(TERM_KINDS, params)}
    chosen = {k: terms.get(k, default[CHOICES[k]]) for k in TERM_KINDS}
    glue = GLUE
    for k, t in chosen.items():
        glue = glue.replace(f"@{k}", t.function())
    ns["glsl"] = "".join(t.glsl for t in chosen.values()) + glue
    return type("Microfacet", (MicrofacetModel,), ns)


#: The registered ``microfacet`` model, its choices the process-wide term registry's terms.
Microfacet = microfacet_model(default_term_registry())
