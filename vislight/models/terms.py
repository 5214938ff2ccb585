"""Microfacet term plugins: the ``D``, ``G`` and ``F`` of the composed ``microfacet`` model.

The ``microfacet`` model (:mod:`vislight.models.microfacet`) is the microfacet BRDF
``f = D(h) F(v.h) G(l, v, h) / (4 n.l n.v)`` with each factor a *term plugin* chosen by a
choice parameter (``d``, ``g``, ``f``). A term is one small class, built-in or third-party,
declaring as class attributes

``name``
    Stable identifier, lower-case words joined by ``-`` (``ggx``, ``smith-ggx``): the choice's
    value on the command line and in files.
``label``, ``formula``
    Display name and a one-line summary of the formula (``vislight models``).
``params``
    Its own parameters (:class:`~vislight.models.schema.Param`), beyond the roughness
    ``alpha`` every ``D`` and ``G`` receives; they become parameters of the model (two terms
    may declare the same parameter only with the same declaration: ``f0``, ``ior``).
``glsl``
    The GLSL snippet. It defines one function, named after the term (:meth:`function`:
    ``mf_<kind>_<name>``, ``-`` written ``_``), of the kind's signature (:data:`SIGNATURES`),
    and may define helpers whose names begin with that function's name followed by ``_``.
    Its own parameter ``x`` is the uniform ``u_x``; it declares no uniform and reads no
    other parameter's. The helpers of :data:`vislight.models.glsl.PRELUDE` are in scope.

and the NumPy twin of that function (the method named after the kind, below), float64
arrays in, the same values out. The three kinds:

``D`` (:class:`DistributionTerm`) -- ``float mf_d_<name>(float c, float s2, float a)``
    The distribution of normals ``D(h)`` in 1/sr, normalised (``integral D(h) n.h dh = 1``):
    ``c = n.h``, ``s2 = |n x h|^2`` (``sin^2 theta_h`` without the cancellation of
    ``1 - c^2``), ``a`` the roughness; 0 for ``c <= 0``. Twin: ``d(self, c, s2, a, p)``.
``G`` (:class:`MaskingTerm`) -- ``float mf_g_<name>(float cl, float cv, float c, float vh,
    float a)``
    The masking-shadowing ``G(l, v, h)`` *divided by* ``4 n.v`` (``cl = n.l``, ``cv = n.v``,
    ``c = n.h``, ``vh = v.h``, all ``> 0`` where it is called): the microfacet ``S`` is then
    ``pi D F`` times it, and ``G / (4 n.v)`` stays finite as ``n.v -> 0`` where ``G / (n.l
    n.v)`` would not (a term writes the ratio in closed form). Twin: ``g(self, cl, cv, c,
    vh, a, p)``.
``F`` (:class:`FresnelTerm`) -- ``float mf_f_<name>(float vh)``
    The Fresnel reflectance at ``vh = v.h``, in ``[0, 1]``. Twin: ``f(self, vh, p)``.

``reciprocal`` (default True) says the term is symmetric in ``l`` and ``v`` (every ``D`` and
``F`` is: they see only ``h`` and ``v.h = l.h``); ``energy_conserving`` (``G`` only, default
False) that the masking term is Smith's for the distribution of the same name, so that the
model's directional albedo is at most ``F``'s (see :mod:`vislight.models.microfacet`).

Every declaration is checked when the class is defined (a
:class:`~vislight.models.schema.SchemaError` naming the term). Terms come in through the
entry-point group ``vislight.terms`` (:data:`TERM_ENTRY_POINT_GROUP`), built-in and
third-party alike::

    [project.entry-points."vislight.terms"]
    gtr = "my_terms:GTR"

A term plugin that fails to import or is refused is one
:class:`~vislight.models.registry.PluginError` (kind ``term``) in
:attr:`TermRegistry.errors`, which the model registry reports as it reports a broken model
plugin; the other terms stay choices.

Examples
--------
>>> import numpy as np
>>> class Flat(DistributionTerm):
...     name = "flat-example"
...     glsl = ("float mf_d_flat_example(float c, float s2, float a) {"
...             " return c > 0.0 ? 1.0 / VL_PI : 0.0; }")
...     def d(self, c, s2, a, p):
...         return np.where(c > 0.0, 1.0 / np.pi, 0.0)
>>> Flat.function(), Flat.kind
('mf_d_flat_example', 'D')
"""

from __future__ import annotations

import re
import traceback
from collections.abc import Iterator
from typing import Any, ClassVar

import numpy as np

from .guard import MAX_GLSL_BYTES
from .registry import PluginError, describe_import_failure, plugin_entry_points
from .schema import Param, SchemaError, check_schema

__all__ = [
    "TERM_ENTRY_POINT_GROUP",
    "TERM_KINDS",
    "SIGNATURES",
    "SHARED_PARAMS",
    "MicrofacetTerm",
    "DistributionTerm",
    "MaskingTerm",
    "FresnelTerm",
    "TermRegistry",
    "default_term_registry",
]

#: The entry-point group every term comes in through, built-in or third-party.
TERM_ENTRY_POINT_GROUP = "vislight.terms"
#: The kinds of term, in the order of the model's choices: distribution, masking, Fresnel.
TERM_KINDS = ("D", "G", "F")
#: The GLSL signature of each kind's function (``NAME`` is :meth:`MicrofacetTerm.function`).
SIGNATURES = {
    "D": "float NAME(float c, float s2, float a)",
    "G": "float NAME(float cl, float cv, float c, float vh, float a)",
    "F": "float NAME(float vh)",
}
#: Parameter names a term may not declare: the model's roughness and its three choices.
SHARED_PARAMS = ("alpha", "d", "g", "f")

_NAME = re.compile(r"^[a-z][a-z0-9]*(-[a-z0-9]+)*$")
_COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.DOTALL)
_DEFINED = re.compile(r"\b(?:float|vec[234]|int|bool|void)\s+([A-Za-z_]\w*)\s*\([^;{]*\)\s*\{")
_UNIFORM_READ = re.compile(r"\bu_(\w+)")


def _signature_pattern(kind: str, fn: str) -> re.Pattern:
    args = SIGNATURES[kind].split("(", 1)[1].rstrip(")").split(",")
    body = r"\s*,\s*".join(r"float\s+\w+" for _ in args)
    return re.compile(rf"\bfloat\s+{re.escape(fn)}\s*\(\s*{body}\s*\)")


class MicrofacetTerm:
    """Base class of the ``D``, ``G`` and ``F`` term plugins (the module docstring).

    Subclass :class:`DistributionTerm`, :class:`MaskingTerm` or :class:`FresnelTerm`, not this
    class; ``abstract=True`` skips the checks (a base class of several terms).

    Attributes
    ----------
    kind : str
        ``"D"``, ``"G"`` or ``"F"`` (set by the kind's base class).
    name, label, formula, params, glsl, order, reciprocal, energy_conserving
        The declarations (the module docstring).
    """

    kind: ClassVar[str] = ""
    name: ClassVar[str]
    label: ClassVar[str] = ""
    formula: ClassVar[str] = ""
    params: ClassVar[tuple[Param, ...]] = ()
    glsl: ClassVar[str] = ""
    #: Sort key of the choices (built-ins 10-90; the default choice first).
    order: ClassVar[int] = 1000
    #: Symmetric in ``l`` and ``v`` (the model's reciprocity claim covers it).
    reciprocal: ClassVar[bool] = True
    #: ``G`` only: Smith's masking of the distribution of the same name (energy is conserved).
    energy_conserving: ClassVar[bool] = False
    #: ``G`` only: the ``D`` term this masking function is derived for, or ``""``.
    for_distribution: ClassVar[str] = ""
    _method: ClassVar[str] = ""

    def __init_subclass__(cls, abstract: bool = False, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if abstract:
            return
        name = cls.__dict__.get("name", None)
        who = name if isinstance(name, str) else cls.__qualname__
        if cls.kind not in TERM_KINDS:
            raise SchemaError(
                f"term {who!r}: subclass DistributionTerm, MaskingTerm or FresnelTerm"
            )
        if not isinstance(name, str) or not _NAME.match(name):
            raise SchemaError(
                f"term {who!r}: name must be lower-case words joined by '-' (got {name!r})"
            )
        if not cls.label:
            cls.label = name
        cls.params = check_schema(f"{cls.kind} term {name}", cls.params)
        taken = [p.name for p in cls.params if p.name in SHARED_PARAMS]
        if taken:
            raise SchemaError(
                f"term {name!r}: parameter {taken[0]!r} is the microfacet model's own "
                f"({', '.join(SHARED_PARAMS)} are)"
            )
        _check_term_glsl(cls, name)
        if getattr(cls, cls._method) is getattr(_KIND_BASES[cls.kind], cls._method):
            raise SchemaError(
                f"term {name!r}: no NumPy twin (method {cls._method!r} of a {cls.kind} term)"
            )

    @classmethod
    def function(cls) -> str:
        """The name of the term's GLSL function: ``mf_<kind>_<name>``, ``-`` written ``_``.

        Returns
        -------
        str
        """
        return f"mf_{cls.kind.lower()}_{cls.name.replace('-', '_')}"

    @classmethod
    def describe(cls) -> dict:
        """A JSON-ready description: ``kind``, ``name``, ``label``, ``formula``, ``params``.

        Returns
        -------
        dict
        """
        return {
            "kind": cls.kind,
            "name": cls.name,
            "label": cls.label,
            "formula": cls.formula,
            "params": [p.to_dict() for p in cls.params],
        }


def _check_term_glsl(cls, name: str) -> None:
    """Refuse a snippet that lacks the kind's function, declares a uniform, defines a
    function not named after the term or reads a parameter that is not its own."""
    glsl = cls.glsl
    if not isinstance(glsl, str) or not glsl.strip():
        raise SchemaError(f"term {name!r}: no GLSL snippet (class attribute 'glsl')")
    size = len(glsl.encode("utf-8", "replace"))
    if size > MAX_GLSL_BYTES:
        raise SchemaError(
            f"term {name!r}: its GLSL snippet is {size} bytes; vislight compiles snippets "
            f"of at most {MAX_GLSL_BYTES} bytes"
        )
    code = _COMMENT.sub(" ", glsl)
    fn = cls.function()
    if not _signature_pattern(cls.kind, fn).search(code):
        raise SchemaError(
            f"term {name!r}: the GLSL snippet must define "
            f"'{SIGNATURES[cls.kind].replace('NAME', fn)}'"
        )
    if re.search(r"\buniform\b", code):
        raise SchemaError(
            f"term {name!r}: the GLSL snippet declares a uniform; declare parameters in "
            "'params' instead"
        )
    for other in _DEFINED.findall(code):
        if other != fn and not other.startswith(fn + "_"):
            raise SchemaError(
                f"term {name!r}: the GLSL snippet defines {other!r}; a term's helpers are "
                f"named {fn}_*"
            )
    own = {p.name for p in cls.params}
    for read in _UNIFORM_READ.findall(code):
        if read not in own:
            raise SchemaError(
                f"term {name!r}: the GLSL snippet reads u_{read}, which is not one of its "
                f"parameters ({', '.join(sorted(own)) or 'none'}; the roughness is the "
                "argument a)"
            )


class DistributionTerm(MicrofacetTerm, abstract=True):
    """A ``D`` term: the normal distribution (the module docstring, kind ``D``)."""

    kind = "D"
    _method = "d"

    def d(self, c: np.ndarray, s2: np.ndarray, a: float, p: dict) -> np.ndarray:
        """``D(h)`` in 1/sr, 0 for ``c <= 0``: override in the term.

        Parameters
        ----------
        c : ndarray
            ``n.h``.
        s2 : ndarray
            ``|n x h|^2``, ``sin^2 theta_h``.
        a : float
            The roughness ``alpha``.
        p : dict
            The model's parameter values (the term's own among them).

        Returns
        -------
        ndarray
            The shape of ``c``, float64.
        """
        raise NotImplementedError


class MaskingTerm(MicrofacetTerm, abstract=True):
    """A ``G`` term: masking-shadowing over ``4 n.v`` (the module docstring, kind ``G``)."""

    kind = "G"
    _method = "g"

    def g(
        self, cl: np.ndarray, cv: np.ndarray, c: np.ndarray, vh: np.ndarray, a: float, p: dict
    ) -> np.ndarray:
        """``G(l, v, h) / (4 n.v)``, finite for ``n.v -> 0``: override in the term.

        Parameters
        ----------
        cl, cv, c, vh : ndarray
            ``n.l``, ``n.v``, ``n.h``, ``v.h`` (positive where the model calls it).
        a : float
            The roughness ``alpha``.
        p : dict
            The model's parameter values.

        Returns
        -------
        ndarray
            The broadcast shape of the cosines, float64.
        """
        raise NotImplementedError


class FresnelTerm(MicrofacetTerm, abstract=True):
    """An ``F`` term: the Fresnel reflectance (the module docstring, kind ``F``)."""

    kind = "F"
    _method = "f"

    def f(self, vh: np.ndarray, p: dict) -> np.ndarray:
        """``F(v.h)`` in ``[0, 1]``: override in the term.

        Parameters
        ----------
        vh : ndarray
            ``v.h`` in ``[0, 1]``.
        p : dict
            The model's parameter values (the term's own among them).

        Returns
        -------
        ndarray
            The shape of ``vh``, float64.
        """
        raise NotImplementedError


_KIND_BASES = {"D": DistributionTerm, "G": MaskingTerm, "F": FresnelTerm}


class TermRegistry:
    """Microfacet terms by kind and name, with the source each came from.

    Attributes
    ----------
    errors : list of PluginError
        The term plugins that could not be used (kind ``"term"``).

    Examples
    --------
    >>> reg = TermRegistry().load_entry_points()
    >>> reg.names("D")[:3]
    ['ggx', 'beckmann', 'blinn-phong']
    """

    def __init__(self) -> None:
        self._terms: dict[tuple[str, str], type[MicrofacetTerm]] = {}
        self._sources: dict[tuple[str, str], str] = {}
        self.errors: list = []

    def load_entry_points(self, group: str = TERM_ENTRY_POINT_GROUP) -> TermRegistry:
        """Load every term of an entry-point group (built-ins first); failures go to :attr:`errors`.

        Parameters
        ----------
        group : str
            The entry-point group (:data:`TERM_ENTRY_POINT_GROUP`).

        Returns
        -------
        TermRegistry
            This registry.
        """
        for name, source, loaded in plugin_entry_points(group, "term plugin"):
            if isinstance(loaded, BaseException):
                self.errors.append(PluginError(name, source, _describe(loaded), kind="term"))
                continue
            for t in loaded:
                try:
                    self.register(t, source)
                except (TypeError, ValueError) as exc:
                    self.errors.append(PluginError(name, source, str(exc), kind="term"))
        return self

    def register(self, term: type[MicrofacetTerm], source: str | None = None):
        """Add a term (registering the same class again is a no-op).

        Parameters
        ----------
        term : MicrofacetTerm subclass
            A concrete ``D``, ``G`` or ``F`` term.
        source : str, optional
            Where it comes from (default: ``register() of <module>.<class>``).

        Returns
        -------
        type
            ``term``.

        Raises
        ------
        TypeError
            Not a concrete term class.
        ValueError
            Another term of its kind has its name, or it declares a parameter another term
            declares differently.
        """
        if not (
            isinstance(term, type)
            and issubclass(term, MicrofacetTerm)
            and term.kind in TERM_KINDS
            and "name" in term.__dict__
        ):
            raise TypeError(f"{term!r} is not a microfacet term class (D, G or F)")
        source = source or f"register() of {term.__module__}.{term.__qualname__}"
        key = (term.kind, term.name)
        old = self._terms.get(key)
        if old is not None and old is not term:
            raise ValueError(
                f"{term.kind} term name {term.name!r} is taken: {self._sources[key]} and {source}"
            )
        for p in term.params:
            other = self.params().get(p.name)
            if other is not None and other[0] != p:
                raise ValueError(
                    f"term {term.name!r}: parameter {p.name!r} is declared differently by "
                    f"term {other[1]!r}"
                )
        self._terms[key] = term
        self._sources[key] = source
        return term

    def get(self, kind: str, name: str) -> type[MicrofacetTerm]:
        """The term of ``kind`` called ``name`` (``KeyError`` naming the known ones).

        Parameters
        ----------
        kind : str
            ``"D"``, ``"G"`` or ``"F"``.
        name : str
            The term's name.

        Returns
        -------
        type
        """
        try:
            return self._terms[kind, name]
        except KeyError:
            raise KeyError(
                f"unknown {kind} term {name!r} (available: {', '.join(self.names(kind))})"
            ) from None

    def source(self, kind: str, name: str) -> str:
        """Where the term came from.

        Parameters
        ----------
        kind, name : str
            The term's kind and name.

        Returns
        -------
        str
        """
        return self._sources[kind, name]

    def terms(self, kind: str) -> list[type[MicrofacetTerm]]:
        """The terms of one kind, by ``order`` then name.

        Parameters
        ----------
        kind : str
            ``"D"``, ``"G"`` or ``"F"``.

        Returns
        -------
        list of type
        """
        out = [t for (k, _), t in self._terms.items() if k == kind]
        return sorted(out, key=lambda t: (t.order, t.name))

    def names(self, kind: str) -> list[str]:
        """The names of one kind's terms, in :meth:`terms` order.

        Parameters
        ----------
        kind : str

        Returns
        -------
        list of str
        """
        return [t.name for t in self.terms(kind)]

    def params(self) -> dict[str, tuple[Param, str]]:
        """Every term's own parameters: ``{name: (declaration, first term declaring it)}``.

        Returns
        -------
        dict
        """
        out: dict[str, tuple[Param, str]] = {}
        for kind in TERM_KINDS:
            for t in self.terms(kind):
                for p in t.params:
                    out.setdefault(p.name, (p, t.name))
        return out

    def __iter__(self) -> Iterator[type[MicrofacetTerm]]:
        for kind in TERM_KINDS:
            yield from self.terms(kind)


def _describe(exc: BaseException) -> str:
    last = traceback.extract_tb(exc.__traceback__)[-1:] if exc.__traceback__ else []
    where = f" (at {last[0].filename}:{last[0].lineno})" if last else ""
    return f"{describe_import_failure(exc)}{where}"


_default: TermRegistry | None = None


def default_term_registry() -> TermRegistry:
    """The process-wide term registry, loaded from entry points on first use.

    Returns
    -------
    TermRegistry
        The same registry at every call.
    """
    global _default
    if _default is None:
        _default = TermRegistry().load_entry_points()
    return _default
