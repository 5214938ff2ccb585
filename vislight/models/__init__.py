"""Lighting models: the plugin base class, the parameter schema, the registry.

Nothing here imports Qt or VTK. The built-in models are listed in
``pyproject.toml`` under the entry-point group ``vislight.models``, exactly as
a third-party model would be.

Examples
--------
>>> from vislight.models import get_model
>>> OrenNayar = get_model("oren-nayar")
>>> [p.name for p in OrenNayar.params], OrenNayar.resolve({"sigma": 0.5})
(['sigma'], {'sigma': 0.5})
>>> d, s = OrenNayar.evaluate([0, 0, 1.0], [0, 0.6, 0.8], [0, 0, 1.0], {"sigma": 0.0})
>>> float(d), float(s)  # sigma = 0 is Lambert: D = n.l
(0.8, 0.0)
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
from .sampling import Sampling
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
    "Sampling",
]
