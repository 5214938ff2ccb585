"""The lighting-model plugin base class.

A lighting model is a class (one per model, built-in or third-party) that
declares, as class attributes:

``name``
    Stable identifier used on the command line and in files (``oren-nayar``).
``label``
    Human-readable name.
``terms``
    The terms the class implements itself: ``("diffuse",)``,
    ``("specular",)`` or both.
``diffuse_model``
    For a specular-only model, the model class that supplies its diffuse
    term (the thesis's Phong, Blinn-Phong and Ward reuse :class:`Lambert`).
    Its GLSL, NumPy code and parameters are reused, never copied.
``params``
    The parameter schema, a tuple of :class:`~vislight.models.schema.Param`.
``glsl``
    The GLSL snippet. It defines ``float vl_diffuse(vec3 n, vec3 l, vec3 v)``
    and/or ``float vl_specular(vec3 n, vec3 l, vec3 v)`` for its terms. All
    vectors are unit length, in view coordinates: ``n`` the surface normal,
    ``l`` towards the light, ``v`` towards the viewer. Parameter ``x`` is
    the uniform ``u_x`` (declared by vislight); a choice option ``form =
    thesis`` is the constant ``FORM_THESIS``. The helpers of
    :data:`vislight.models.glsl.PRELUDE` (``vl_pow``, ``VL_PI``...) are in scope.
    Name private helper functions after the model to keep snippets composable.

and implements the same formula in NumPy: ``diffuse(self, n, l, v, p)``
and/or ``specular(self, n, l, v, p)`` with ``n, l, v`` float64 arrays of
shape ``(..., 3)`` (unit vectors) and ``p`` a dict of parameter values,
returning an array of shape ``(...)``.

The shading equation shared by all models (the thesis's structure) is::

    colour = tex_d * (ka * Ia + sum_i Id_i * kd * D) + tex_s * sum_i Is_i * ks * S

with ``D = vl_diffuse`` and ``S = vl_specular``. Both terms are in the
thesis's units: ``D`` of a Lambertian surface is ``max(n.l, 0)`` (no
``1/pi``), i.e. ``D`` and ``S`` are ``pi * BRDF * cos(theta_l)``.

Every class attribute is checked when the class is defined; a bad declaration
raises :class:`~vislight.models.schema.SchemaError` naming the model. That
includes what the GLSL reads (comments are ignored): a snippet that declares
a ``uniform``, reads ``vl_t`` or ``vl_b`` without ``"tangent-frame"`` in
``needs``, or whose ``vl_diffuse``/``vl_specular`` reads its view-vector
parameter (the third one, directly or by passing it to a helper) while its
``needs`` declares neither ``"view-vector"`` nor ``"half-vector"``, is refused.

Extensions: colour terms and data arrays
----------------------------------------
Two optional class attributes serve models whose BRDF is data (measured
materials, :mod:`vislight.models.measured`); models that do not set them are
unaffected.

``rgb_terms``
    Terms whose value differs per colour channel, e.g. ``("diffuse",)``. For each,
    the GLSL also defines ``vec3 vl_<term>_rgb(vec3 n, vec3 l, vec3 v)`` and the
    class ``<term>_rgb(self, n, l, v, p)`` returning ``(..., 3)``. The shading glue
    and :func:`vislight.shaders.equation.shade` use the colour (the light colour and
    ``kd``/``ks`` multiply it channel by channel, :meth:`LightingModel.evaluate_rgb`);
    the float ``vl_<term>`` and ``<term>`` stay required and are the mean of the three
    channels: what the scalar analyses (hard cases, physics, fits of ``evaluate``) see.
``data``
    A tuple of :class:`~vislight.models.schema.DataArray`: the model's own uniform
    arrays ``u_<name>`` (declared by vislight, as parameters are), whose values
    the method ``data_values(self, p)`` returns for parameter values ``p``
    (``{name: float32 array of the array's shape}``, :meth:`LightingModel.data_arrays`).
``textures``
    A tuple of :class:`~vislight.models.data_texture.DataTexture`: the model's own float tables,
    bound as 2D textures (too large for uniform arrays: a MERL table), whose values the
    method ``texture_values(self, p)`` returns (``{name: float32 (H, W, C)}``,
    :meth:`LightingModel.texture_arrays`); the GLSL reads them with
    ``vl_texel_<name>(ivec2)`` and ``vl_texsize_<name>()``.

What of the material a model uses
---------------------------------
``uses_material``
    The factors of the shading equation that apply to the model: some of ``"ka"``, ``"kd"``,
    ``"ks"``, ``"diffuse-texture"``, ``"specular-map"`` (default all). One left out is 1, not
    compiled (``"ka"``: no ambient term); the measured model uses none
    (:mod:`vislight.models.material_use`).

Specialised choices
-------------------
``variant_params``
    Choice parameters that select *code* rather than a branch: a composed model (the
    ``microfacet`` model's ``d``, ``g`` and ``f`` terms, :mod:`vislight.models.microfacet`)
    compiles only the chosen code. The classmethod ``specialise(values)`` returns the class
    compiled for the values (the base class: the model itself); these parameters have no
    uniform, and a change of one is a new shader variant (as a change of model), never a
    uniform upload. The NumPy twin reads them from ``p`` like any parameter.

Optional: a sampling routine
----------------------------
``sampling``
    A :class:`~vislight.models.sampling.Sampling` (GLSL ``vl_sample``/``vl_sample_pdf``, the
    term it follows, its share of the BRDF samples) and the NumPy twins ``sample(self, n, v,
    xi, p)`` and ``sample_pdf(self, n, v, l, p)``: directions drawn from two uniform numbers
    and their density, as Mitsuba's BSDF ``sample``/``pdf``. The environment's Monte Carlo
    combines them with its own samples by multiple importance sampling
    (:mod:`vislight.models.sampling` says what they must be; ``docs/plugins.md`` shows one).
    Models without keep cosine-weighted BRDF samples.

Optional hooks: exact formulas
------------------------------
A term that vislight evaluates in a *bounded formulation* (a textbook formula
that is infinite, undefined or discontinuous somewhere, made finite and
continuous near those configurations, as the built-in models document) may
also give the textbook formula, so that
:func:`vislight.analysis.hardcases.bounded_error` can measure how far the
two are apart:

``exact_diffuse(self, n, l, v, p)`` / ``exact_specular(self, n, l, v, p)``
    The exact formula of the term, same arguments and shape as ``diffuse`` /
    ``specular`` (``t=`` included, for a model that needs the tangent frame);
    it may be ``inf`` or ``NaN`` at singular configurations (those are left
    out of the comparison). Define only the hooks of the model's own terms.
``exact_region(self, n, l, v, p)``
    A boolean array: where the bounded terms are documented to equal the
    exact ones. Default: ``n.l >= 0.01`` and ``n.v >= 0.01`` (the width
    :data:`~vislight.models.glsl.HORIZON` of the horizon fade).

:meth:`LightingModel.exact_terms` lists the terms that have an exact formula
and :meth:`LightingModel.evaluate_exact` evaluates them (the reused diffuse
model's included). A model without hooks has nothing to compare, and
``bounded_error`` says so.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from .data_texture import MAX_TEXTURE_SIZE, DataTexture
from .glsl import HORIZON, dot, tangent
from .guard import MAX_GLSL_BYTES, plugin_call
from .material_use import MATERIAL_INPUTS, check_uses_material
from .sampling import Sampling, check_sampling
from .schema import (
    MAX_DATA_COMPONENTS,
    DataArray,
    Param,
    SchemaError,
    check_schema,
    resolve_values,
)

__all__ = ["LightingModel", "TERMS", "NEEDS"]

#: The terms of the shading equation a model may implement: ``D`` and ``S``.
TERMS = ("diffuse", "specular")
#: What a model's GLSL may need from the shading glue (:attr:`LightingModel.needs`).
NEEDS = ("view-vector", "half-vector", "tangent-frame")
_NAME = re.compile(r"^[a-z][a-z0-9]*(-[a-z0-9]+)*$")
_FUNC = {
    t: re.compile(rf"\bfloat\s+vl_{t}\s*\(\s*vec3\s+\w+\s*,\s*vec3\s+\w+\s*,\s*vec3\s+\w+\s*\)")
    for t in TERMS
}
_UNIFORM = re.compile(r"\buniform\b")
_COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.DOTALL)
_TERM_HEAD = re.compile(
    r"\bfloat\s+vl_(diffuse|specular)\s*\(\s*vec3\s+\w+\s*,\s*vec3\s+\w+\s*,"
    r"\s*vec3\s+(\w+)\s*\)\s*\{"
)
_TANGENT_FRAME = re.compile(r"\b(vl_t|vl_b)\b")
_RGB_FUNC = {
    t: re.compile(rf"\bvec3\s+vl_{t}_rgb\s*\(\s*vec3\s+\w+\s*,\s*vec3\s+\w+\s*,\s*vec3\s+\w+\s*\)")
    for t in TERMS
}
_EXACT = {t: f"exact_{t}" for t in TERMS}


def _strip_comments(glsl: str) -> str:
    """``glsl`` with its ``//`` and ``/* */`` comments replaced by a space."""
    return _COMMENT.sub(" ", glsl)


def _term_bodies(code: str) -> list[tuple[str, str, str]]:
    """``(term, view parameter name, body)`` of each ``vl_diffuse``/``vl_specular`` in ``code``."""
    out = []
    for m in _TERM_HEAD.finditer(code):
        depth, i = 1, m.end()
        while i < len(code) and depth:
            depth += {"{": 1, "}": -1}.get(code[i], 0)
            i += 1
        out.append((m.group(1), m.group(2), code[m.end() : i - 1]))
    return out


def _check_glsl_needs(name: str, glsl: str, needs: tuple[str, ...] | None) -> None:
    """Refuse GLSL that reads what its ``needs`` does not declare (see the module docstring)."""
    code = _strip_comments(glsl)
    if _UNIFORM.search(code):
        raise SchemaError(
            f"model {name!r}: the GLSL snippet declares a uniform; "
            "declare parameters in 'params' instead"
        )
    declared = ("view-vector",) if needs is None else needs
    frame = _TANGENT_FRAME.search(code)
    if frame and "tangent-frame" not in declared:
        raise SchemaError(
            f"model {name!r}: the GLSL snippet reads {frame.group(1)} but needs does not "
            f"declare 'tangent-frame' (needs = {needs!r})"
        )
    if "view-vector" in declared or "half-vector" in declared:
        return
    for term, v, body in _term_bodies(code):
        if re.search(rf"\b{re.escape(v)}\b", body):
            raise SchemaError(
                f"model {name!r}: vl_{term} reads its view vector {v!r} but needs = {needs!r} "
                "declares neither 'view-vector' nor 'half-vector'"
            )


def _check_extensions(cls, name: str) -> None:
    """Refuse bad ``rgb_terms`` and ``data`` declarations (see "Extensions")."""
    rgb = cls.__dict__.get("rgb_terms", ())
    if isinstance(rgb, str) or not all(t in cls.terms for t in rgb):
        raise SchemaError(
            f"model {name!r}: rgb_terms must be a tuple of its own terms {cls.terms!r}, got {rgb!r}"
        )
    cls.rgb_terms = tuple(rgb)
    for t in cls.rgb_terms:
        if not _RGB_FUNC[t].search(_strip_comments(cls.glsl)):
            raise SchemaError(
                f"model {name!r}: {t!r} is in rgb_terms, so the GLSL snippet must define "
                f"'vec3 vl_{t}_rgb(vec3 n, vec3 l, vec3 v)'"
            )
        if getattr(cls, f"{t}_rgb", None) is None:
            raise SchemaError(
                f"model {name!r}: {t!r} is in rgb_terms but has no NumPy method '{t}_rgb'"
            )
    data = cls.__dict__.get("data", ())
    if isinstance(data, DataArray):
        data = (data,)
    data = tuple(data)
    params = {p.name for p in cls.all_params()}
    seen: set[str] = set()
    for a in data:
        if not isinstance(a, DataArray):
            raise SchemaError(f"model {name!r}: data entry {a!r} is not a vislight DataArray")
        probs = a.problems()
        if probs:
            raise SchemaError(f"model {name!r}: data array {a.name!r}: {'; '.join(probs)}")
        if a.name in params or a.name in seen:
            raise SchemaError(
                f"model {name!r}: data array {a.name!r} has the name of a parameter or of "
                "another data array"
            )
        seen.add(a.name)
    total = sum(a.components for a in data)
    if total > MAX_DATA_COMPONENTS:
        raise SchemaError(
            f"model {name!r}: its data arrays hold {total} float components, more than "
            f"{MAX_DATA_COMPONENTS}"
        )
    if data and cls.data_values is LightingModel.data_values:
        raise SchemaError(f"model {name!r}: declares data arrays but no method 'data_values'")
    cls.data = data
    textures = tuple(cls.__dict__.get("textures", ()))
    for t in textures:
        if not isinstance(t, DataTexture):
            raise SchemaError(f"model {name!r}: textures entry {t!r} is not a vislight DataTexture")
        probs = t.problems()
        if probs or t.name in params or t.name in seen:
            why = "; ".join(probs) or "the name of a parameter, data array or other texture"
            raise SchemaError(f"model {name!r}: texture {t.name!r}: {why}")
        seen.add(t.name)
    if textures and cls.texture_values is LightingModel.texture_values:
        raise SchemaError(f"model {name!r}: declares textures but no method 'texture_values'")
    cls.textures = textures


def _frame_kw(m: type[LightingModel], n, shape, t) -> dict:
    """The ``t=`` keyword of model ``m``'s NumPy methods (only if it needs the tangent frame)."""
    if "tangent-frame" not in (m.needs or ()):
        return {}
    return {
        "t": tangent(np.broadcast_to(n, shape + (3,)), (0.0, 1.0, 0.0))
        if t is None
        else np.asarray(t, dtype=np.float64)
    }


class LightingModel:
    """Base class of every lighting model, built-in or third-party.

    A subclass declares the class attributes below and implements its terms in NumPy
    (:meth:`diffuse`, :meth:`specular`); the declarations are checked when the class is
    defined (the module docstring says what each must be). ``class M(LightingModel,
    abstract=True)`` skips the checks, for a base class of several models.

    Attributes
    ----------
    name, label, terms, diffuse_model, params, glsl
        The declarations (the module docstring): identifier, display name, own terms
        (from :data:`TERMS`), the model reused for ``D``, the schema and the GLSL snippet.
    formula, order, claims, needs, rgb_terms, data, uses_material
        Optional declarations, each documented where it is declared below.

    Examples
    --------
    A diffuse model in a few lines (``p`` holds the parameter values by name):

    >>> import numpy as np
    >>> from vislight.models import FloatParam, LightingModel
    >>> from vislight.models.glsl import dot
    >>> class Wrapped(LightingModel):
    ...     name = "wrapped-example"
    ...     terms, needs = ("diffuse",), ()
    ...     params = (FloatParam("wrap", 0.5, 0.0, 1.0),)
    ...     glsl = ("float vl_diffuse(vec3 n, vec3 l, vec3 v) {"
    ...             " return max((dot(n, l) + u_wrap) / (1.0 + u_wrap), 0.0); }")
    ...     def diffuse(self, n, l, v, p):
    ...         return np.maximum((dot(n, l) + p["wrap"]) / (1.0 + p["wrap"]), 0.0)
    >>> d, s = Wrapped.evaluate([0, 0, 1.0], [0, 0.6, 0.8], [0, 0, 1.0], {"wrap": 1})
    >>> float(d), float(s)
    (0.9, 0.0)
    """

    name: ClassVar[str]
    label: ClassVar[str] = ""
    terms: ClassVar[tuple[str, ...]] = ()
    diffuse_model: ClassVar[type[LightingModel] | None] = None
    params: ClassVar[tuple[Param, ...]] = ()
    glsl: ClassVar[str] = ""
    #: One-line summary of the formula, shown by ``vislight models``.
    formula: ClassVar[str] = ""
    #: Sort key for listings (the built-ins use 10-70, the thesis order).
    order: ClassVar[int] = 1000
    #: Physical properties the model claims, each with the parameter values it
    #: needs (``{}``: always): ``"reciprocal"`` (Helmholtz reciprocity of the
    #: BRDF ``(D + S) / (pi n.l)``) and ``"energy-conserving"`` (directional
    #: albedo of each term <= 1). Checked by the tests and ``vislight check
    #: --physics`` (:mod:`vislight.analysis.physics`). Example: ``{"reciprocal": {"form": "law"}}``.
    claims: ClassVar[dict[str, dict[str, Any]]] = {}
    #: Inputs the model's own GLSL needs from the shading glue, from
    #: :data:`NEEDS`: ``"view-vector"`` (``v`` is used; without it ``v`` is the
    #: constant ``(0, 0, 1)`` and its computation is not compiled) and
    #: ``"half-vector"`` (the snippet forms ``h = normalize(l + v)``; implies
    #: the view vector) and ``"tangent-frame"`` (the snippet reads the globals
    #: ``vl_t``, the mesh's texture tangent or without one the unit tangent along the
    #: object's y axis (``vl_tangent``, :mod:`vislight.render.meshes`), and ``vl_b =
    #: +-cross(n, t)``; the NumPy methods get it as keyword ``t``). ``None`` (the default,
    #: for models that do not say) is taken as ``("view-vector",)``. A model reusing a
    #: ``diffuse_model`` declares the needs of its own term; those of the diffuse model
    #: are added by :mod:`vislight.shaders.effects`.
    needs: ClassVar[tuple[str, ...] | None] = None
    #: Terms of the class's own whose value is a colour (see "Extensions" in the module
    #: docstring): ``vec3 vl_<term>_rgb`` in the GLSL, ``<term>_rgb`` in NumPy.
    rgb_terms: ClassVar[tuple[str, ...]] = ()
    #: The model's own uniform arrays (:class:`~vislight.models.schema.DataArray`), their
    #: values from ``data_values(self, p)`` (see "Extensions" in the module docstring).
    data: ClassVar[tuple[DataArray, ...]] = ()
    #: The model's own float textures (:class:`~vislight.models.data_texture.DataTexture`), their
    #: values from ``texture_values(self, p)`` (see "Extensions" in the module docstring).
    textures: ClassVar[tuple[DataTexture, ...]] = ()
    #: What of the object's material applies (the module docstring); ``()``: a measured BRDF.
    uses_material: ClassVar[tuple[str, ...]] = MATERIAL_INPUTS
    #: Choice parameters whose value selects the compiled code ("Specialised choices" in the
    #: module docstring): no uniform, a new shader variant per value (:meth:`specialise`).
    variant_params: ClassVar[tuple[str, ...]] = ()
    #: Broken plugins of the model's own (a composed model's term plugins), as
    #: :class:`~vislight.models.registry.PluginError`; the registry reports them.
    plugin_errors: ClassVar[tuple] = ()
    #: Optional BRDF importance sampling (:class:`~vislight.models.sampling.Sampling`, with the
    #: NumPy methods ``sample`` and ``sample_pdf``): what the environment's Monte Carlo draws
    #: its BRDF samples from (see "Optional: a sampling routine" in the module docstring).
    sampling: ClassVar[Sampling | None] = None

    def __init_subclass__(cls, abstract: bool = False, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if abstract:
            return
        name = cls.__dict__.get("name", None)
        who = name if isinstance(name, str) else cls.__qualname__
        if not isinstance(name, str) or not _NAME.match(name):
            raise SchemaError(
                f"model {who!r}: name must be lower-case words joined by '-' (got {name!r})"
            )
        if not cls.label:
            cls.label = name
        terms = tuple(cls.terms)
        if not terms or any(t not in TERMS for t in terms) or len(set(terms)) != len(terms):
            raise SchemaError(
                f"model {name!r}: terms must be a non-empty subset of {TERMS}, got {terms!r}"
            )
        cls.terms = terms
        dm = cls.diffuse_model
        if dm is not None:
            if not (
                isinstance(dm, type) and issubclass(dm, LightingModel) and "diffuse" in dm.terms
            ):
                raise SchemaError(
                    f"model {name!r}: diffuse_model must be a model class with a diffuse term"
                )
            if "diffuse" in terms:
                raise SchemaError(
                    f"model {name!r}: implements 'diffuse' itself and names a diffuse_model"
                )
        cls.params = check_schema(name, cls.params)
        needs = cls.__dict__.get("needs", None)
        if needs is not None:
            if isinstance(needs, str) or not all(isinstance(x, str) and x in NEEDS for x in needs):
                raise SchemaError(
                    f"model {name!r}: needs must be a tuple of {NEEDS}, got {needs!r}"
                )
            cls.needs = tuple(needs)
        reused = dm.all_params() if dm is not None else ()
        clash = {p.name for p in reused} & {p.name for p in cls.params}
        if clash:
            raise SchemaError(
                f"model {name!r}: parameter {sorted(clash)[0]!r} is also declared by its "
                f"diffuse model {dm.name!r}"
            )
        if not isinstance(cls.glsl, str) or not cls.glsl.strip():
            raise SchemaError(f"model {name!r}: no GLSL snippet (class attribute 'glsl')")
        if len(cls.glsl.encode("utf-8", "replace")) > MAX_GLSL_BYTES:  # a 1 MB one crashed
            raise SchemaError(
                f"model {name!r}: its GLSL snippet is {len(cls.glsl.encode('utf-8', 'replace'))} "
                f"bytes; vislight compiles snippets of at most {MAX_GLSL_BYTES} bytes"
            )
        _check_glsl_needs(name, cls.glsl, cls.needs)
        for t in terms:
            if not _FUNC[t].search(cls.glsl):
                raise SchemaError(
                    f"model {name!r}: the GLSL snippet must define "
                    f"'float vl_{t}(vec3 n, vec3 l, vec3 v)'"
                )
            if getattr(cls, t) is getattr(LightingModel, t):
                raise SchemaError(
                    f"model {name!r}: no NumPy implementation of its {t} term (method '{t}')"
                )
        _check_extensions(cls, name)
        choices = {p.name for p in cls.all_params() if p.type == "choice"}
        if isinstance(cls.variant_params, str) or not set(cls.variant_params) <= choices:
            raise SchemaError(
                f"model {name!r}: variant_params must name choice parameters, got "
                f"{cls.variant_params!r}"
            )
        cls.variant_params = tuple(cls.variant_params)
        check_sampling(cls, name)
        cls.uses_material = check_uses_material(name, cls.uses_material)
        for t in TERMS:
            if t not in terms and _EXACT[t] in cls.__dict__:
                raise SchemaError(
                    f"model {name!r}: defines {_EXACT[t]} but {t!r} is not among its terms"
                )

    # ------------------------------------------------------------------
    # Introspection
    @classmethod
    def all_params(cls) -> tuple[Param, ...]:
        """Parameters of the whole model: the reused diffuse model's, then its own.

        Returns
        -------
        tuple of Param
        """
        reused = cls.diffuse_model.all_params() if cls.diffuse_model is not None else ()
        return tuple(reused) + tuple(cls.params)

    @classmethod
    def supplied_terms(cls) -> tuple[str, ...]:
        """Every term the model renders, reused ones included.

        Returns
        -------
        tuple of str
            In the order of :data:`TERMS`.

        Examples
        --------
        >>> from vislight.models.phong import Phong
        >>> Phong.terms, Phong.supplied_terms()
        (('specular',), ('diffuse', 'specular'))
        """
        out = list(cls.terms)
        if cls.diffuse_model is not None:
            out.insert(0, "diffuse")
        return tuple(t for t in TERMS if t in out)

    @classmethod
    def glsl_parts(cls) -> list[tuple[str, str]]:
        """The GLSL snippets of the whole model.

        Returns
        -------
        list of (str, str)
            ``(owner name, snippet)`` in composition order (the reused diffuse model's first).
        """
        parts = cls.diffuse_model.glsl_parts() if cls.diffuse_model is not None else []
        return parts + [(cls.name, cls.glsl)]

    @classmethod
    def specialise(cls, values: Mapping[str, Any] | None = None) -> type[LightingModel]:
        """The class whose GLSL is compiled for these parameter values.

        Parameters
        ----------
        values : mapping, optional
            Parameter values (defaults fill the rest).

        Returns
        -------
        type of LightingModel
            ``cls`` itself, unless the model has :attr:`variant_params`: then the class of the
            variant their values select (same name, parameters and NumPy twin; only the
            chosen code in its GLSL), the same class for the same values.
        """
        return cls

    @classmethod
    def inactive_params(cls, values: Mapping[str, Any] | None = None) -> tuple[str, ...]:
        """The parameters that have no effect at these values (an unchosen term's).

        Parameters
        ----------
        values : mapping, optional
            Parameter values (defaults fill the rest).

        Returns
        -------
        tuple of str
            Names a fit leaves at their value and the hard cases do not vary there (the base
            class: none; the microfacet model: the unchosen terms' own parameters).
        """
        return ()

    @classmethod
    def resolve(cls, values: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """All parameter values: defaults overlaid with ``values``, validated.

        Parameters
        ----------
        values : mapping, optional
            ``{name: value}`` of some of :meth:`all_params`.

        Returns
        -------
        dict
            ``{name: value}`` of every parameter; what the NumPy methods get as ``p``.

        Raises
        ------
        ParamValueError
            An unknown parameter or a bad value (:func:`~vislight.models.schema.resolve_values`).

        Examples
        --------
        >>> from vislight.models.phong import Phong
        >>> Phong.resolve({"shininess": 8})
        {'shininess': 8.0}
        """
        return resolve_values(cls.all_params(), values, owner=cls.name)

    @classmethod
    def describe(cls) -> dict:
        """A JSON-ready description (``vislight models --json``).

        Returns
        -------
        dict
            ``name``, ``label``, ``terms`` (supplied), ``diffuse_from`` (the model giving
            ``D``, or ``None``), ``formula`` and ``params`` (:meth:`Param.to_dict
            <vislight.models.schema.Param.to_dict>` of each).
        """
        return {
            "name": cls.name,
            "label": cls.label,
            "terms": list(cls.supplied_terms()),
            "diffuse_from": cls.diffuse_model.name
            if cls.diffuse_model
            else (cls.name if "diffuse" in cls.terms else None),
            "formula": cls.formula,
            "params": [p.to_dict() for p in cls.all_params()],
        }

    # ------------------------------------------------------------------
    # NumPy reference
    def diffuse(
        self, n: np.ndarray, l: np.ndarray, v: np.ndarray, p: Mapping[str, Any]
    ) -> np.ndarray:
        """The diffuse term ``D`` in NumPy: override in a model whose terms include it.

        ``D`` is in the units of the shading equation, ``pi * BRDF * cos(theta_l)``
        (Lambert's is ``max(n.l, 0)``).

        Parameters
        ----------
        n, l, v : ndarray (..., 3)
            float64 unit vectors: the normal, towards the light, towards the viewer
            (broadcastable against each other).
        p : mapping
            The parameter values by name, resolved (:meth:`resolve`).
        t : ndarray (..., 3), keyword
            The unit tangent: passed only to a model that needs ``"tangent-frame"``.

        Returns
        -------
        ndarray (...)
            The term's value, float64.
        """
        raise NotImplementedError

    def specular(
        self, n: np.ndarray, l: np.ndarray, v: np.ndarray, p: Mapping[str, Any]
    ) -> np.ndarray:
        """The specular term ``S`` in NumPy: override in a model whose terms include it.

        Same parameters, units and result as :meth:`diffuse`.
        """
        raise NotImplementedError

    @classmethod
    def evaluate(
        cls, n, l, v, values: Mapping[str, Any] | None = None, t=None
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(D, S)`` of the whole model in float64, zeros for a missing term.

        Parameters
        ----------
        n, l, v : array_like (..., 3)
            Unit vectors (normal, towards the light, towards the viewer), broadcast together.
        values : mapping, optional
            Parameter values (defaults fill the rest, :meth:`resolve`).
        t : array_like (..., 3), optional
            The unit tangent, for models that need ``"tangent-frame"`` (default: along the
            y axis of ``n``'s frame, :func:`vislight.models.glsl.tangent`).

        Returns
        -------
        D, S : ndarray (...)
            float64; a colour term (:attr:`rgb_terms`) gives its mean over the channels.

        Raises
        ------
        ParamValueError
            A bad parameter value.

        Examples
        --------
        >>> from vislight.models.lambert import Lambert
        >>> d, s = Lambert.evaluate([0, 0, 1.0], [0, 0.6, 0.8], [0, 0, 1.0])
        >>> float(d), float(s)
        (0.8, 0.0)
        """
        n, l, v = (np.asarray(a, dtype=np.float64) for a in (n, l, v))
        shape = np.broadcast_shapes(n.shape, l.shape, v.shape)[:-1]
        p = cls.resolve(values)

        frames: list[dict] = []

        def kw(m) -> dict:
            if "tangent-frame" not in (m.needs or ()):
                return {}
            if not frames:  # the frame once per call (a copy for the second term)
                frames.append(_frame_kw(m, n, shape, t))
                return frames[0]
            return {"t": frames[0]["t"].copy()}

        dm = cls if "diffuse" in cls.terms else cls.diffuse_model
        with plugin_call(cls, f"{cls.__name__}.evaluate()"):  # the twin under its budget
            d = dm().diffuse(n, l, v, p, **kw(dm)) if dm is not None else np.zeros(shape)
            s = (
                cls().specular(n, l, v, p, **kw(cls))
                if "specular" in cls.terms
                else np.zeros(shape)
            )
        return np.broadcast_to(d, shape).astype(np.float64), np.broadcast_to(s, shape).astype(
            np.float64
        )

    @classmethod
    def has_rgb_terms(cls) -> bool:
        """Whether a term of the model, or of its :attr:`diffuse_model`, is a colour term.

        Returns
        -------
        bool
        """
        dm = cls.diffuse_model
        return bool(cls.rgb_terms or (dm is not None and dm.rgb_terms))

    @classmethod
    def evaluate_rgb(
        cls, n, l, v, values: Mapping[str, Any] | None = None, t=None
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(D, S)`` per colour channel: what the renderers compute.

        A term in its owner's :attr:`rgb_terms` comes from ``<term>_rgb``, any other is the
        same in every channel (:meth:`evaluate`'s value).

        Parameters
        ----------
        n, l, v, values, t
            As for :meth:`evaluate`.

        Returns
        -------
        D, S : ndarray (..., 3)
            float64.
        """
        n, l, v = (np.asarray(a, dtype=np.float64) for a in (n, l, v))
        shape = np.broadcast_shapes(n.shape, l.shape, v.shape)[:-1]
        p = cls.resolve(values)
        if not cls.has_rgb_terms():
            d, s = cls.evaluate(n, l, v, p, t=t)
            return (
                np.repeat(d[..., None], 3, axis=-1),
                np.repeat(s[..., None], 3, axis=-1),
            )
        out = []
        for term in TERMS:
            owner = cls if term in cls.terms else cls.diffuse_model
            if owner is None or term not in cls.supplied_terms():
                out.append(np.zeros(shape + (3,)))
                continue
            kw = _frame_kw(owner, n, shape, t)
            if term in owner.rgb_terms:
                with plugin_call(owner, f"{owner.__name__}.{term}_rgb()"):
                    value = getattr(owner(), f"{term}_rgb")(n, l, v, p, **kw)
                out.append(np.broadcast_to(value, shape + (3,)).astype(np.float64))
            else:
                with plugin_call(owner, f"{owner.__name__}.{term}()"):
                    value = getattr(owner(), term)(n, l, v, p, **kw)
                out.append(
                    np.repeat(np.broadcast_to(value, shape)[..., None], 3, axis=-1).astype(
                        np.float64
                    )
                )
        return out[0], out[1]

    # ------------------------------------------------------------------
    # Extension: the model's own data arrays (see "Extensions" in the module docstring)
    def data_values(self, p: Mapping[str, Any]) -> dict[str, np.ndarray]:
        """The values of the model's :attr:`data` arrays: override in a model that declares data.

        Parameters
        ----------
        p : mapping
            The parameter values by name, resolved.

        Returns
        -------
        dict
            ``{data array name: array of the DataArray's shape}`` (the base class: ``{}``).
        """
        return {}

    def texture_values(self, p: Mapping[str, Any]) -> dict[str, np.ndarray]:
        """The values of the model's :attr:`textures`: override in a model that declares any.

        Parameters
        ----------
        p : mapping
            The parameter values by name, resolved.

        Returns
        -------
        dict
            ``{texture name: float32 array (H, W, C)}``, ``C`` 1 to 4 (the base class: ``{}``).
        """
        return {}

    @classmethod
    def texture_arrays(cls, values: Mapping[str, Any] | None = None) -> dict[str, np.ndarray]:
        """The arrays to bind for every texture of the model (its own and the reused diffuse
        model's), checked.

        Parameters
        ----------
        values : mapping, optional
            Parameter values (defaults fill the rest).

        Returns
        -------
        dict
            ``{sampler name: float32 (H, W, C) array}``.

        Raises
        ------
        ValueError
            ``texture_values`` gave an array missing, of another rank, too large or not finite.
        """
        p = cls.resolve(values)
        out: dict[str, np.ndarray] = {}
        owners = (cls.diffuse_model, cls) if cls.diffuse_model is not None else (cls,)
        for owner in owners:
            if not owner.textures:
                continue
            got = owner().texture_values(p)
            for t in owner.textures:
                arr = got.get(t.name)
                arr = None if arr is None else np.asarray(arr, dtype=np.float32)
                ok = arr is not None and arr.ndim == 3 and 1 <= arr.shape[2] <= 4
                ok = ok and max(arr.shape[:2]) <= MAX_TEXTURE_SIZE and min(arr.shape[:2]) >= 1
                if not ok or not np.all(np.isfinite(arr)):
                    raise ValueError(
                        f"model {owner.name!r}: texture_values gave {t.name!r} as "
                        f"{None if arr is None else arr.shape}, expected finite float values "
                        f"(H, W, 1 to 4), at most {MAX_TEXTURE_SIZE} a side"
                    )
                out[t.uniform] = arr
        return out

    @classmethod
    def all_textures(cls) -> tuple[DataTexture, ...]:
        """The textures of the whole model: the reused diffuse model's, then its own."""
        reused = cls.diffuse_model.all_textures() if cls.diffuse_model is not None else ()
        return tuple(reused) + tuple(cls.textures)

    @classmethod
    def all_data(cls) -> tuple[tuple[type[LightingModel], DataArray], ...]:
        """The data arrays of the whole model: the reused diffuse model's, then its own.

        Returns
        -------
        tuple of (type, DataArray)
            ``(owner model class, declaration)`` pairs.
        """
        reused = cls.diffuse_model.all_data() if cls.diffuse_model is not None else ()
        return tuple(reused) + tuple((cls, a) for a in cls.data)

    @classmethod
    def data_arrays(
        cls, values: Mapping[str, Any] | None = None, owners=None
    ) -> dict[str, np.ndarray]:
        """The values to upload for every data array, checked against the declared shapes.

        Parameters
        ----------
        values : mapping, optional
            Parameter values (defaults fill the rest).
        owners : collection of type, optional
            Only the arrays of these model classes (default: all, :meth:`all_data`).

        Returns
        -------
        dict
            ``{uniform name: float32 array}``.

        Raises
        ------
        ValueError
            ``data_values`` gave an array missing, of another shape or not finite.
        """
        p = cls.resolve(values)
        out: dict[str, np.ndarray] = {}
        by_owner: dict[type, dict] = {}
        for owner, a in cls.all_data():
            if owners is not None and owner not in owners:
                continue
            if owner not in by_owner:
                by_owner[owner] = owner().data_values(p)
            got = by_owner[owner].get(a.name)
            arr = np.asarray(got, dtype=np.float32) if got is not None else None
            if arr is None or arr.shape != a.shape or not np.all(np.isfinite(arr)):
                raise ValueError(
                    f"model {owner.name!r}: data_values gave {a.name!r} as "
                    f"{None if arr is None else arr.shape}, expected finite values of shape "
                    f"{a.shape}"
                )
            out[a.uniform] = arr
        return out

    # ------------------------------------------------------------------
    # Optional hooks: the exact formulas of bounded terms (see the module docstring)
    def exact_diffuse(
        self, n: np.ndarray, l: np.ndarray, v: np.ndarray, p: Mapping[str, Any]
    ) -> np.ndarray:
        """The textbook formula of ``D`` that :meth:`diffuse` bounds (optional hook).

        Parameters
        ----------
        n, l, v : ndarray (..., 3)
            Unit vectors, float64, as for :meth:`diffuse`.
        p : mapping
            Parameter values (resolved).

        Returns
        -------
        ndarray (...)
            The exact value; ``inf`` or ``NaN`` where the formula is singular.
        """
        raise NotImplementedError

    def exact_specular(
        self, n: np.ndarray, l: np.ndarray, v: np.ndarray, p: Mapping[str, Any]
    ) -> np.ndarray:
        """The textbook formula of ``S`` that :meth:`specular` bounds (optional hook).

        Same parameters and result as :meth:`exact_diffuse`.
        """
        raise NotImplementedError

    def exact_region(
        self, n: np.ndarray, l: np.ndarray, v: np.ndarray, p: Mapping[str, Any]
    ) -> np.ndarray:
        """Where the bounded terms are documented to equal the exact ones (optional hook).

        Parameters
        ----------
        n, l, v : ndarray (..., 3)
            Unit vectors, float64.
        p : mapping
            Parameter values (resolved).

        Returns
        -------
        ndarray of bool (...)
            The default is ``n.l >= 0.01`` and ``n.v >= 0.01``
            (:data:`~vislight.models.glsl.HORIZON`, the width of the horizon fade).
        """
        return (dot(n, l) >= HORIZON) & (dot(n, v) >= HORIZON)

    @classmethod
    def exact_terms(cls) -> tuple[str, ...]:
        """The supplied terms whose model defines its exact formula.

        The model is this one, or the reused ``diffuse_model`` for ``D``; the formulas
        are :meth:`exact_diffuse` and :meth:`exact_specular`.

        Returns
        -------
        tuple of str
        """
        out = []
        for term in cls.supplied_terms():
            owner = cls if term in cls.terms else cls.diffuse_model
            if getattr(owner, _EXACT[term]) is not getattr(LightingModel, _EXACT[term]):
                out.append(term)
        return tuple(out)

    @classmethod
    def evaluate_exact(
        cls, n, l, v, values: Mapping[str, Any] | None = None, t=None
    ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """The exact formulas of :meth:`exact_terms`, float64, with the regions where they
        equal the bounded terms.

        Parameters
        ----------
        n, l, v : array_like (..., 3)
            Unit vectors, broadcast together.
        values : mapping, optional
            Parameter values (defaults fill the rest).
        t : array_like (..., 3), optional
            The unit tangent, as for :meth:`evaluate`.

        Returns
        -------
        dict
            ``term -> (exact value, exact_region)``, arrays of shape ``(...)``;
            empty for a model without exact formulas.
        """
        n, l, v = (np.asarray(a, dtype=np.float64) for a in (n, l, v))
        shape = np.broadcast_shapes(n.shape, l.shape, v.shape)[:-1]
        p = cls.resolve(values)
        out = {}
        for term in cls.exact_terms():
            owner = cls if term in cls.terms else cls.diffuse_model
            with plugin_call(owner, f"{owner.__name__}.{_EXACT[term]}()"):
                model, kw = owner(), _frame_kw(owner, n, shape, t)
                with np.errstate(all="ignore"):
                    value = getattr(model, _EXACT[term])(n, l, v, p, **kw)
                region = model.exact_region(n, l, v, p)
            out[term] = (
                np.broadcast_to(value, shape).astype(np.float64),
                np.broadcast_to(region, shape).astype(bool),
            )
        return out
