"""Model specs: a model with some parameter values held fixed, ``microfacet:d=beckmann``.

A study compares models; a composed model's variants (the ``microfacet`` model's terms) are
worth comparing one at a time. A *spec* names a model and, after ``:``, values it keeps::

    microfacet:d=beckmann                 the microfacet model with Beckmann's D (G and F fitted)
    microfacet:d=ggx:g=implicit:f=none    one variant, only alpha fitted
    ward:form=normalized                  any model, any choice, number or bool parameter

Each ``PARAM=VALUE`` is read as the parameter's command-line value
(:func:`~vislight.models.schema.parse_value`) and checked against its schema; a colour
cannot be given (its ``R,G,B`` would split a comma-separated list of specs). The fit keeps
the given values (:func:`vislight.analysis.fit.fit_model`'s ``fixed``) and fits the rest;
the spec's text, as written, names its row (``vislight cost --models``, docs/cli.md).

Examples
--------
>>> from vislight.models import default_registry
>>> spec = parse_model_spec("microfacet:d=beckmann", default_registry())
>>> spec.name, spec.model.name, spec.values
('microfacet:d=beckmann', 'microfacet', {'d': 'beckmann'})
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from vislight.models import LightingModel, ParamValueError, Registry
from vislight.models.schema import parse_value

__all__ = ["ModelSpec", "parse_model_spec", "parse_model_specs"]


@dataclass(frozen=True)
class ModelSpec:
    """A model with some parameter values fixed (the module docstring).

    Attributes
    ----------
    name : str
        The spec as written (``microfacet:d=beckmann``); the model's name when nothing is fixed.
    model : type of LightingModel
        The model.
    values : dict
        The fixed values, coerced (``{"d": "beckmann"}``).
    """

    name: str
    model: type[LightingModel]
    values: dict[str, Any] = field(default_factory=dict)

    @property
    def label(self) -> str:
        """The model's label, with the fixed values: ``Microfacet (d=beckmann)``."""
        if not self.values:
            return self.model.label
        return f"{self.model.label} ({', '.join(f'{k}={v}' for k, v in self.values.items())})"


def parse_model_spec(text: str, registry: Registry) -> ModelSpec:
    """Read one spec, ``NAME[:PARAM=VALUE]...``.

    Parameters
    ----------
    text : str
        The spec.
    registry : Registry
        Where the model is looked up.

    Returns
    -------
    ModelSpec

    Raises
    ------
    UnknownModelError
        No such model.
    ParamValueError
        A part that is not ``PARAM=VALUE``, an unknown parameter, a colour, a bad value or a
        parameter given twice: one line naming the spec.
    """
    name, *parts = [s.strip() for s in text.strip().split(":")]
    model = registry.get(name)
    by_name = {p.name: p for p in model.all_params()}
    values: dict[str, Any] = {}
    for part in parts:
        key, sep, value = part.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ParamValueError(f"model spec {text!r}: {part!r} is not PARAM=VALUE")
        if key not in by_name:
            known = ", ".join(by_name) or "none"
            raise ParamValueError(
                f"model spec {text!r}: {name!r} has no parameter {key!r} (parameters: {known})"
            )
        if by_name[key].type == "color":
            raise ParamValueError(
                f"model spec {text!r}: {key!r} is a colour, which a spec cannot fix"
            )
        if key in values:
            raise ParamValueError(f"model spec {text!r}: {key!r} is given twice")
        try:
            values[key] = parse_value(by_name[key], value)
        except ParamValueError as exc:
            raise ParamValueError(f"model spec {text!r}: {exc}") from None
    try:
        resolved = model.resolve(values)
    except ParamValueError as exc:
        raise ParamValueError(f"model spec {text!r}: {exc}") from None
    fixed = [f"{k.strip()}={v.strip()}" for k, _, v in (p.partition("=") for p in parts)]
    return ModelSpec(":".join([name, *fixed]), model, {k: resolved[k] for k in values})


def parse_model_specs(texts: Sequence[str] | str, registry: Registry) -> list[ModelSpec]:
    """Read a list of specs (a comma-separated string or a sequence), each once.

    Parameters
    ----------
    texts : str or sequence of str
        ``"lambert,microfacet:d=beckmann"`` or ``["lambert", "microfacet:d=beckmann"]``.
    registry : Registry
        Where the models are looked up.

    Returns
    -------
    list of ModelSpec
        In order, a spec named twice once.

    Raises
    ------
    UnknownModelError, ParamValueError
        As :func:`parse_model_spec`.
    """
    items = texts.split(",") if isinstance(texts, str) else list(texts)
    out: dict[str, ModelSpec] = {}
    for t in items:
        if t.strip():
            spec = parse_model_spec(t, registry)
            out.setdefault(spec.name, spec)
    return list(out.values())
