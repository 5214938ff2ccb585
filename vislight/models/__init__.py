"""Lighting models: the plugin base class, the parameter schema, the registry.

Nothing here imports Qt or VTK. The built-in models are listed in
``pyproject.toml`` under the entry-point group ``vislight.models``, exactly as
a third-party model would be.
"""

from .base import TERMS, LightingModel
from .registry import (
    ENTRY_POINT_GROUP,
    DuplicateModelError,
    PluginError,
    Registry,
    UnknownModelError,
    default_registry,
    get_model,
    register,
)
from .schema import (
    BoolParam,
    ChoiceParam,
    ColorParam,
    FloatParam,
    IntParam,
    Param,
    ParamValueError,
    SchemaError,
)

__all__ = [
    "TERMS",
    "LightingModel",
    "ENTRY_POINT_GROUP",
    "DuplicateModelError",
    "PluginError",
    "Registry",
    "UnknownModelError",
    "default_registry",
    "get_model",
    "register",
    "BoolParam",
    "ChoiceParam",
    "ColorParam",
    "FloatParam",
    "IntParam",
    "Param",
    "ParamValueError",
    "SchemaError",
]
