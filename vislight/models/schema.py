"""Typed, immutable parameter declarations for lighting models.

A model declares its parameters as a tuple of :class:`Param`. The same
declaration is the single source of truth for

* the GLSL uniform each parameter becomes (``u_<name>``, declared and
  uploaded by vislight; a snippet never declares its own uniforms),
* validation of values coming from the command line, files or the UI,
* the parameter panel of the desktop app (range, step, unit, tooltip).

Declarations are checked when the model class is defined; the error names the
model and the parameter (see :func:`check_schema`).
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = [
    "PARAM_TYPES",
    "LONG_CHOICES",
    "Param",
    "FloatParam",
    "IntParam",
    "BoolParam",
    "ColorParam",
    "ChoiceParam",
    "SchemaError",
    "ParamValueError",
    "check_schema",
    "resolve_values",
    "parse_value",
    "uniform_name",
    "glsl_uniform_declarations",
    "glsl_choice_constants",
    "choice_constant",
    "DataArray",
    "DATA_TYPES",
    "MAX_DATA_COMPONENTS",
]

#: Parameter types and the GLSL type of the uniform each becomes.
PARAM_TYPES = {
    "float": "float",
    "int": "int",
    "bool": "int",
    "color": "vec3",
    "choice": "int",
}

_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
# A choice: an identifier, or identifier-like words joined by '-' (``alum-bronze``, ``cherry-235``).
_CHOICE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(-[A-Za-z0-9_]+)*$")
#: A choice list longer than this is "long": an error names only the closest choices, the
#: panel's combo box filters as you type, ``vislight models`` counts instead of listing.
LONG_CHOICES = 12
# GLSL keywords and built-in names that cannot be used as identifiers.
_GLSL_RESERVED = frozenset(
    """attribute const uniform varying layout centroid flat smooth noperspective
    break continue do for while switch case default if else in out inout float
    int void bool true false invariant discard return mat2 mat3 mat4 mat2x2 mat2x3
    mat2x4 mat3x2 mat3x3 mat3x4 mat4x2 mat4x3 mat4x4 vec2 vec3 vec4 ivec2 ivec3
    ivec4 bvec2 bvec3 bvec4 uint uvec2 uvec3 uvec4 lowp mediump highp precision
    sampler1D sampler2D sampler3D samplerCube struct common partition active asm
    class union enum typedef template this packed goto inline noinline volatile
    public static extern external interface long short double half fixed unsigned
    superp input output hvec2 hvec3 hvec4 dvec2 dvec3 dvec4 fvec2 fvec3 fvec4
    sampler2DRect filter image sizeof cast namespace using""".split()
)


class SchemaError(TypeError):
    """A parameter declaration is invalid (raised when a model class is defined)."""


class ParamValueError(ValueError):
    """A parameter value is of the wrong type, out of range or unknown."""


def _is_identifier(name: str) -> bool:
    return (
        isinstance(name, str)
        and bool(_IDENT.match(name))
        and name not in _GLSL_RESERVED
        and not name.startswith("gl_")
        and "__" not in name
    )


@dataclass(frozen=True)
class Param:
    """One parameter of a lighting model (or of the shared material).

    Parameters
    ----------
    name : str
        GLSL identifier; the uniform is ``u_<name>``.
    type : str
        One of ``float``, ``int``, ``bool``, ``color``, ``choice``.
    default : Any
        Default value: a number, a bool, an ``(r, g, b)`` tuple or a choice name.
    min, max : float, optional
        Inclusive range for ``float`` and ``int`` (and per channel for ``color``).
    step : float, optional
        Slider step for the UI.
    unit : str
        Unit shown next to the value (``"rad"``, ``""``...).
    description : str
        One line, shown as a tooltip and by ``vislight models``.
    choices : tuple of str
        Allowed values of a ``choice`` parameter; each must be an identifier, or
        identifier-like words joined by ``-`` (``alum-bronze``). In GLSL each becomes
        a constant ``<NAME>_<CHOICE>`` (upper case, ``-`` written ``_``,
        :func:`choice_constant`); two choices may not give the same constant.
    log : bool
        Hint for the UI: map the slider logarithmically (wide ranges such as a
        specular exponent); with ``min = 0`` the map is ``log(1 + x)``.

    Attributes
    ----------
    name, type, default, min, max, step, unit, description, choices, log
        The parameters above, as given (the declaration is immutable).

    Examples
    --------
    >>> p = Param("sigma", "float", 0.3, 0.0, 1.0, unit="rad")
    >>> p.uniform, p.glsl_type
    ('u_sigma', 'float')
    >>> p.problems()
    []
    """

    name: str
    type: str
    default: Any
    min: float | None = None
    max: float | None = None
    step: float | None = None
    unit: str = ""
    description: str = ""
    choices: tuple[str, ...] = ()
    log: bool = False

    # ------------------------------------------------------------------
    @property
    def glsl_type(self) -> str:
        """The GLSL type of its uniform (:data:`PARAM_TYPES`): ``float``, ``int`` or ``vec3``."""
        return PARAM_TYPES[self.type]

    @property
    def uniform(self) -> str:
        """The name of its GLSL uniform, ``u_<name>`` (:func:`uniform_name`)."""
        return uniform_name(self.name)

    def problems(self) -> list[str]:
        """Everything wrong with this declaration.

        Returns
        -------
        list of str
            One line per problem (an invalid name, an unknown type, a default out of range,
            a missing range, bad choices, a bad step or log hint); empty when valid.

        Examples
        --------
        >>> Param("x", "float", 2.0, 0.0, 1.0).problems()
        ['default 2.0 is outside [0.0, 1.0]']
        """
        out: list[str] = []
        if not _is_identifier(self.name):
            out.append(f"name {self.name!r} is not a valid GLSL identifier")
        if self.type not in PARAM_TYPES:
            out.append(f"unknown type {self.type!r} (expected one of {', '.join(PARAM_TYPES)})")
            return out
        try:
            value = _coerce(self, self.default)
        except ParamValueError as exc:
            out.append(f"default {self.default!r}: {exc}")
            return out
        if self.type in ("float", "int", "color"):
            lo, hi = self._range()
            if lo is not None and hi is not None and lo > hi:
                out.append(f"min {lo} is greater than max {hi}")
            for comp in value if self.type == "color" else (value,):
                if lo is not None and comp < lo or hi is not None and comp > hi:
                    out.append(f"default {self.default!r} is outside [{lo}, {hi}]")
                    break
        if self.type in ("float", "int") and (self.min is None or self.max is None):
            out.append("a numeric parameter needs both min and max")
        if self.type == "choice":
            if not self.choices:
                out.append("a choice parameter needs choices")
            for c in self.choices:
                if not (isinstance(c, str) and _CHOICE.match(c)):
                    out.append(f"choice {c!r} is not a valid identifier")
            if len(set(self.choices)) != len(self.choices):
                out.append("choices are not unique")
            elif len({choice_constant(self.name, c) for c in self.choices}) != len(self.choices):
                out.append("two choices give the same GLSL constant ('-' is written '_')")
        if self.step is not None and not (self.step > 0):
            out.append(f"step {self.step!r} must be positive")
        if self.log and (self.type != "float" or (self.min is not None and self.min < 0)):
            out.append("log sliders need a float parameter with min >= 0")
        return out

    def _range(self) -> tuple[float | None, float | None]:
        if self.type == "color":
            return (0.0 if self.min is None else self.min, self.max)
        return self.min, self.max

    def coerce(self, value: Any) -> Any:
        """Validate a value of this parameter and convert it to the type's Python value.

        Parameters
        ----------
        value : Any
            A number (``float``, ``int``), a bool or 0/1 (``bool``), a grey value or
            ``(r, g, b)`` (``color``) or one of :attr:`choices` (``choice``).

        Returns
        -------
        float, int, bool, tuple of 3 float or str
            The value: ``float`` for a float parameter, an ``(r, g, b)`` tuple for a colour.

        Raises
        ------
        ParamValueError
            The value is of the wrong type, not finite, out of range or not a choice.

        Examples
        --------
        >>> ColorParam("tint", 1.0).coerce(0.5)
        (0.5, 0.5, 0.5)
        >>> FloatParam("sigma", 0.3, 0.0, 1.0).coerce(2)
        Traceback (most recent call last):
        ...
        vislight.models.schema.ParamValueError: sigma=2 is above its maximum 1
        """
        v = _coerce(self, value)
        lo, hi = self._range()
        comps = v if self.type == "color" else (v,) if self.type in ("float", "int") else ()
        for c in comps:
            if lo is not None and c < lo:
                raise ParamValueError(f"{self.name}={_fmt(value)} is below its minimum {lo:g}")
            if hi is not None and c > hi:
                raise ParamValueError(f"{self.name}={_fmt(value)} is above its maximum {hi:g}")
        return v

    def glsl_value(self, value: Any) -> Any:
        """The uniform value for a (coerced) parameter value.

        Parameters
        ----------
        value : Any
            A value as :meth:`coerce` returns it.

        Returns
        -------
        Any
            The choice's index for a ``choice``, 0 or 1 for a ``bool``, else ``value``.

        Examples
        --------
        >>> ChoiceParam("form", "law", ("thesis", "law")).glsl_value("law")
        1
        """
        if self.type == "choice":
            return self.choices.index(value)
        if self.type == "bool":
            return int(bool(value))
        return value

    def to_dict(self) -> dict:
        """The declaration as JSON-ready values (``vislight models --json``).

        Returns
        -------
        dict
            ``name``, ``type``, ``default`` (a list for a colour), ``min``, ``max``,
            ``step``, ``unit``, ``description``; ``choices`` and ``log`` where they apply.
        """
        d = {
            "name": self.name,
            "type": self.type,
            "default": list(self.default) if self.type == "color" else self.default,
            "min": self.min,
            "max": self.max,
            "step": self.step,
            "unit": self.unit,
            "description": self.description,
        }
        if self.type == "choice":
            d["choices"] = list(self.choices)
        if self.log:
            d["log"] = True
        return d


def _fmt(value: Any) -> str:
    if isinstance(value, (tuple, list)):
        return ",".join(f"{c:g}" if isinstance(c, (int, float)) else str(c) for c in value)
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def _coerce(p: Param, value: Any) -> Any:
    t = p.type
    if t == "float":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParamValueError(f"{p.name}: expected a number, got {value!r}")
        v = float(value)
        if not math.isfinite(v):
            raise ParamValueError(f"{p.name}: {value!r} is not a finite number")
        return v
    if t == "int":
        if isinstance(value, bool) or not isinstance(value, (int, float)) or int(value) != value:
            raise ParamValueError(f"{p.name}: expected an integer, got {value!r}")
        return int(value)
    if t == "bool":
        if not isinstance(value, (bool, int)) or value not in (0, 1):
            raise ParamValueError(f"{p.name}: expected true or false, got {value!r}")
        return bool(value)
    if t == "color":
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            value = (value, value, value)
        if not isinstance(value, (tuple, list)) or len(value) != 3:
            raise ParamValueError(f"{p.name}: expected a grey value or R,G,B, got {value!r}")
        out = []
        for c in value:
            if isinstance(c, bool) or not isinstance(c, (int, float)) or not math.isfinite(c):
                raise ParamValueError(f"{p.name}: colour component {c!r} is not a finite number")
            out.append(float(c))
        return tuple(out)
    if t == "choice":
        if value not in p.choices:
            if len(p.choices) > LONG_CHOICES:
                close = difflib.get_close_matches(str(value), p.choices, n=5, cutoff=0.4)
                hint = f"closest: {', '.join(close)}" if close else "none is close"
                raise ParamValueError(
                    f"{p.name}: {value!r} is not one of its {len(p.choices)} choices ({hint})"
                )
            raise ParamValueError(f"{p.name}: {value!r} is not one of {', '.join(p.choices)}")
        return value
    raise ParamValueError(f"{p.name}: unknown type {t!r}")


def FloatParam(name, default, min, max, step=None, unit="", description="", log=False) -> Param:
    """A ``float`` parameter (a ``float`` uniform).

    Parameters
    ----------
    name : str
        GLSL identifier; the uniform is ``u_<name>``.
    default, min, max : float
        The default value and the inclusive range (both bounds are required).
    step : float, optional
        Slider step for the UI.
    unit : str
        Unit shown next to the value.
    description : str
        One line, shown as a tooltip and by ``vislight models``.
    log : bool
        Map the UI's slider logarithmically (needs ``min >= 0``).

    Returns
    -------
    Param

    Examples
    --------
    >>> FloatParam("shininess", 32.0, 1.0, 1000.0, log=True).uniform
    'u_shininess'
    """
    return Param(name, "float", default, min, max, step, unit, description, log=log)


def IntParam(name, default, min, max, step=1, unit="", description="") -> Param:
    """An ``int`` parameter (an ``int`` uniform); the arguments as for :func:`FloatParam`.

    Returns
    -------
    Param
    """
    return Param(name, "int", default, min, max, step, unit, description)


def BoolParam(name, default, description="") -> Param:
    """A ``bool`` parameter (an ``int`` uniform, 0 or 1); the arguments as for
    :func:`FloatParam`.

    Returns
    -------
    Param
    """
    return Param(name, "bool", default, description=description)


def ColorParam(name, default, description="", max=None, step=0.01) -> Param:
    """A linear RGB ``color`` parameter (a ``vec3`` uniform), channels >= 0.

    Parameters
    ----------
    name : str
        GLSL identifier; the uniform is ``u_<name>``.
    default : float or (r, g, b)
        The default colour; a number is a grey.
    description : str
        One line, shown as a tooltip and by ``vislight models``.
    max : float, optional
        The largest value of a channel (none by default).
    step : float
        Slider step for the UI.

    Returns
    -------
    Param

    Examples
    --------
    >>> ColorParam("tint", 0.5).default
    (0.5, 0.5, 0.5)
    """
    if isinstance(default, (int, float)) and not isinstance(default, bool):
        default = (float(default),) * 3
    elif isinstance(default, list):
        default = tuple(default)
    return Param(name, "color", default, 0.0, max, step, "", description)


def ChoiceParam(name, default, choices: Sequence[str], description="") -> Param:
    """A ``choice`` parameter (an ``int`` uniform: the index into ``choices``).

    Parameters
    ----------
    name : str
        GLSL identifier; the uniform is ``u_<name>``.
    default : str
        The default choice, one of ``choices``.
    choices : sequence of str
        The options; in GLSL each is the constant ``<NAME>_<CHOICE>``
        (:func:`choice_constant`).
    description : str
        One line, shown as a tooltip and by ``vislight models``.

    Returns
    -------
    Param

    Examples
    --------
    >>> form = ChoiceParam("form", "thesis", ("thesis", "law"))
    >>> print(glsl_choice_constants([form]))
    #define FORM_THESIS 0
    #define FORM_LAW 1
    """
    return Param(name, "choice", default, choices=tuple(choices), description=description)


def uniform_name(param_name: str) -> str:
    """The GLSL uniform holding parameter ``param_name``.

    Parameters
    ----------
    param_name : str
        A parameter's (or data array's) name.

    Returns
    -------
    str
        ``u_<param_name>``.

    Examples
    --------
    >>> uniform_name("sigma")
    'u_sigma'
    """
    return f"u_{param_name}"


def check_schema(owner: str, params: Iterable[Param]) -> tuple[Param, ...]:
    """Validate a whole schema (what a model class's definition does with its ``params``).

    Parameters
    ----------
    owner : str
        The model's name, for the error.
    params : iterable of Param
        The declarations.

    Returns
    -------
    tuple of Param
        ``params`` as a tuple.

    Raises
    ------
    SchemaError
        An entry is not a :class:`Param`, has :meth:`~Param.problems` or repeats a name;
        the message names ``owner`` and the parameter.
    """
    params = tuple(params)
    seen: set[str] = set()
    for p in params:
        if not isinstance(p, Param):
            raise SchemaError(f"model {owner!r}: parameter {p!r} is not a vislight Param")
        probs = p.problems()
        if probs:
            raise SchemaError(f"model {owner!r}: parameter {p.name!r}: {'; '.join(probs)}")
        if p.name in seen:
            raise SchemaError(f"model {owner!r}: parameter {p.name!r} is declared twice")
        seen.add(p.name)
    return params


def resolve_values(
    params: Sequence[Param], values: Mapping[str, Any] | None, owner: str = ""
) -> dict[str, Any]:
    """Defaults overlaid with ``values``, every value validated.

    Parameters
    ----------
    params : sequence of Param
        The schema.
    values : mapping or None
        ``{name: value}`` of some parameters (the others take their defaults).
    owner : str
        The model's name, for the error message.

    Returns
    -------
    dict
        ``{name: value}`` of every parameter, each value :meth:`Param.coerce`'d.

    Raises
    ------
    ParamValueError
        An unknown name (the message lists the known ones) or a bad value.

    Examples
    --------
    >>> schema = (FloatParam("sigma", 0.3, 0.0, 1.0), BoolParam("rough", False))
    >>> resolve_values(schema, {"rough": 1})
    {'sigma': 0.3, 'rough': True}
    """
    by_name = {p.name: p for p in params}
    out = {p.name: p.coerce(p.default) for p in params}
    for key, value in (values or {}).items():
        if key not in by_name:
            known = ", ".join(by_name) or "none"
            where = f" of {owner!r}" if owner else ""
            raise ParamValueError(f"unknown parameter {key!r}{where} (parameters: {known})")
        out[key] = by_name[key].coerce(value)
    return out


def parse_value(p: Param, text: str) -> Any:
    """Parse a command-line value (``0.5``, ``1,0,0``, ``true``, ``thesis``).

    Parameters
    ----------
    p : Param
        The parameter the text is a value of.
    text : str
        The text: a number, ``R,G,B`` or a grey value, ``true``/``false``
        (``1``/``0``, ``yes``/``no``, ``on``/``off``) or a choice's name.

    Returns
    -------
    Any
        The value, not yet range-checked (:meth:`Param.coerce` does that).

    Raises
    ------
    ParamValueError
        The text cannot be read as the parameter's type.

    Examples
    --------
    >>> parse_value(ColorParam("tint", 1.0), "1,0,0")
    (1.0, 0.0, 0.0)
    >>> parse_value(BoolParam("rough", False), "on")
    True
    """
    text = text.strip()
    try:
        if p.type == "float":
            return float(text)
        if p.type == "int":
            f = float(text)
            return int(f) if f.is_integer() else f
        if p.type == "bool":
            low = text.lower()
            if low in ("1", "true", "yes", "on"):
                return True
            if low in ("0", "false", "no", "off"):
                return False
            raise ParamValueError(f"{p.name}: expected true or false, got {text!r}")
        if p.type == "color":
            parts = [float(s) for s in text.split(",")]
            if len(parts) == 1:
                return parts[0]
            if len(parts) == 3:
                return tuple(parts)
            raise ParamValueError(f"{p.name}: expected a grey value or R,G,B, got {text!r}")
        if p.type == "choice":
            return text
    except ValueError as exc:
        if isinstance(exc, ParamValueError):
            raise
        raise ParamValueError(f"{p.name}: cannot read {text!r} as {p.type}") from None
    raise ParamValueError(f"{p.name}: unknown type {p.type!r}")


def choice_constant(param_name: str, choice: str) -> str:
    """The GLSL constant of a choice option: ``FORM_THESIS``, ``MATERIAL_ALUM_BRONZE``.

    Parameters
    ----------
    param_name : str
        The choice parameter's name.
    choice : str
        One of its choices.

    Returns
    -------
    str
        Both upper case, joined by ``_``, a ``-`` written ``_``.

    Examples
    --------
    >>> choice_constant("material", "alum-bronze")
    'MATERIAL_ALUM_BRONZE'
    """
    return f"{param_name.upper()}_{choice.upper().replace('-', '_')}"


def glsl_choice_constants(params: Iterable[Param]) -> str:
    """``#define`` lines for every choice option of ``params``: ``FORM_THESIS`` -> its index.

    Returns
    -------
    str
        One ``#define <CONSTANT> <index>`` line per option (see :func:`ChoiceParam`).
    """
    lines = []
    for p in params:
        if p.type == "choice":
            for i, c in enumerate(p.choices):
                lines.append(f"#define {choice_constant(p.name, c)} {i}")
    return "\n".join(lines)


def glsl_uniform_declarations(params: Iterable[Param]) -> str:
    """The uniform declarations a schema generates, one line per parameter.

    Examples
    --------
    >>> print(glsl_uniform_declarations([FloatParam("sigma", 0.3, 0.0, 1.0)]))
    uniform float u_sigma;
    """
    return "\n".join(f"uniform {p.glsl_type} {p.uniform};" for p in params)


# ----------------------------------------------------------------------
# A model's own data (an extension of the schema: weights, tables)
#: Types of a data array's elements, and their float components (VTK uploads float arrays).
DATA_TYPES = {"float": 1}
#: Most float components all data arrays of one model may hold: uniform arrays share the
#: fragment stage's uniform storage (OpenGL 3.2 guarantees 1024 components in all).
MAX_DATA_COMPONENTS = 768


@dataclass(frozen=True)
class DataArray:
    """A model's own data, uploaded as the uniform array ``u_<name>`` (not a parameter).

    For models whose formula needs more numbers than parameters would hold (the
    weights of a network, a table): vislight declares ``uniform <type> u_<name>[<length>];``
    and uploads the values the model's ``data_values(p)`` gives for the current
    parameter values (:meth:`~vislight.models.base.LightingModel.data_arrays`). A
    change of values is a uniform upload, never a recompile.

    Parameters
    ----------
    name : str
        GLSL identifier; the uniform is ``u_<name>`` (no parameter may have that name).
    type : str
        ``float`` (:data:`DATA_TYPES`); read four at a time with ``vec4(u_x[i], ...)``.
    length : int
        Number of elements, at least 2 (all of a model's arrays together at most
        :data:`MAX_DATA_COMPONENTS` float components).
    description : str
        One line (``vislight models``).

    Attributes
    ----------
    name, type, length, description
        The parameters above, as given.

    Examples
    --------
    >>> a = DataArray("weights", "float", 744)
    >>> a.uniform, a.shape, a.problems()
    ('u_weights', (744,), [])
    """

    name: str
    type: str
    length: int
    description: str = ""

    @property
    def uniform(self) -> str:
        """The name of its GLSL uniform array, ``u_<name>``."""
        return uniform_name(self.name)

    @property
    def components(self) -> int:
        """How many float components it holds (``length`` times the type's; 0 if unknown)."""
        return DATA_TYPES.get(self.type, 0) * int(self.length)

    @property
    def shape(self) -> tuple[int, ...]:
        """The shape of its values: ``(length,)``."""
        return (self.length,)

    def problems(self) -> list[str]:
        """Everything wrong with this declaration.

        Returns
        -------
        list of str
            One line per problem (an invalid name, an unknown type, a length that is not
            an integer >= 2); empty when valid.
        """
        out = []
        if not _is_identifier(self.name):
            out.append(f"name {self.name!r} is not a valid GLSL identifier")
        if self.type not in DATA_TYPES:
            out.append(f"unknown type {self.type!r} (expected one of {', '.join(DATA_TYPES)})")
        if isinstance(self.length, bool) or not isinstance(self.length, int) or self.length < 2:
            out.append(f"length {self.length!r} must be an integer >= 2 (one value: a parameter)")
        return out

    def to_dict(self) -> dict:
        """The declaration as JSON-ready values: ``name``, ``type``, ``length``, ``description``."""
        return {
            "name": self.name,
            "type": self.type,
            "length": self.length,
            "description": self.description,
        }
