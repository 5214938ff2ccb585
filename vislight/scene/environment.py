"""Environment lighting as a scene element: light from every direction (no Qt, no VTK).

An environment is radiance ``L(w)`` arriving from every direction ``w``: a lat-long
(equirectangular) image file (``.hdr`` or ``.exr``, linear radiance), a constant colour,
or the built-in procedural ``sky``. In a scene file::

    [environment]
    file = "studio.exr"      # or: constant = [1.0, 1.0, 1.0] (or one grey value), or: sky = true
    intensity = 1.0          # multiplies the radiance
    rotate = 0.0             # degrees about the up axis (+y), as Mitsuba's to_world rotate
    background = false       # show the environment behind the objects

On the command line: ``--environment FILE|constant:R[,G,B]|sky``.

Orientation (identical to Mitsuba 3's ``envmap`` emitter with ``to_world`` a rotation of
``rotate`` degrees about +y): for a direction ``d`` towards the environment, in the map's own
frame, the image row is ``v = acos(d.y) / pi`` (row 0 is straight up) and the column
``u = atan2(d.x, -d.z) / (2 pi)`` (mod 1): the image centre looks towards +z, ``u = 0.25`` towards
+x, ``u = 0.75`` towards -x, the left and right edges towards -z. See ``docs/environment.md``.

Units: an environment of radiance ``L`` adds ``(1/pi) * integral of L(w) (kd D + ks S) dw`` over
the hemisphere above the surface, ``D`` and ``S`` the model's terms in vislight's units
(``pi * BRDF * cos``): exactly ``integral of f L cos``. A constant environment of 1 lights a
Lambert surface to ``kd``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

__all__ = [
    "ENVIRONMENT_SOURCES",
    "ENVIRONMENT_SUFFIXES",
    "Environment",
    "EnvironmentSpecError",
    "parse_environment",
]

#: What an environment's radiance comes from.
ENVIRONMENT_SOURCES = ("file", "constant", "sky")
#: The image files an environment reads (lat-long, linear radiance).
ENVIRONMENT_SUFFIXES = (".hdr", ".pic", ".exr")


class EnvironmentSpecError(ValueError):
    """An environment is declared with invalid values."""


def _rgb(value: Any, what: str) -> tuple[float, float, float]:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = (value,) * 3
    try:
        t = tuple(float(c) for c in value)
    except (TypeError, ValueError):
        raise EnvironmentSpecError(f"{what} must be one number or three, got {value!r}") from None
    if len(t) != 3 or not all(math.isfinite(c) and c >= 0 for c in t):
        raise EnvironmentSpecError(f"{what} must be 1 or 3 finite numbers >= 0, got {value!r}")
    return t  # type: ignore[return-value]


@dataclass(frozen=True)
class Environment:
    """Light from every direction (see the module docstring).

    Parameters
    ----------
    source : {"file", "constant", "sky"}
    file : str or None
        The lat-long image (``.hdr``/``.pic`` Radiance RGBE or ``.exr`` OpenEXR) of a ``file``
        environment.
    color : (r, g, b)
        The radiance of a ``constant`` environment.
    intensity : float
        Multiplies the radiance (>= 0).
    rotate : float
        Degrees about the up axis (+y); positive turns the map anticlockwise seen from above,
        as Mitsuba's ``ScalarTransform4f().rotate([0, 1, 0], rotate)``.
    background : bool
        Whether the environment is drawn behind the objects.
    """

    source: str = "constant"
    file: str | None = None
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    rotate: float = 0.0
    background: bool = False

    def __post_init__(self) -> None:
        if self.source not in ENVIRONMENT_SOURCES:
            raise EnvironmentSpecError(
                f"unknown environment {self.source!r} (expected {', '.join(ENVIRONMENT_SOURCES)})"
            )
        if self.source == "file":
            if not isinstance(self.file, str) or not self.file:
                raise EnvironmentSpecError("a file environment needs an image file")
            if Path(self.file).suffix.lower() not in ENVIRONMENT_SUFFIXES:
                raise EnvironmentSpecError(
                    f"environment file {self.file!r}: expected a lat-long "
                    f"{', '.join(ENVIRONMENT_SUFFIXES)} image"
                )
        object.__setattr__(self, "color", _rgb(self.color, "the environment colour"))
        for name in ("intensity", "rotate"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise EnvironmentSpecError(f"environment {name} must be a finite number, got {v!r}")
            object.__setattr__(self, name, float(v))
        if self.intensity < 0:
            raise EnvironmentSpecError(
                f"environment intensity must be >= 0, got {self.intensity!r}"
            )
        if not isinstance(self.background, bool):
            raise EnvironmentSpecError(f"background must be true or false, got {self.background!r}")

    @property
    def is_constant(self) -> bool:
        """Whether the radiance is the same from every direction (a ``constant`` environment)."""
        return self.source == "constant"

    def with_(self, **changes: Any) -> Environment:
        """A copy with some fields changed (validated)."""
        return replace(self, **changes)

    def label(self) -> str:
        """A short description: ``sky``, ``constant 1,1,1``, ``studio.exr``."""
        if self.source == "file":
            return Path(self.file).name
        if self.source == "constant":
            c = self.color
            return "constant " + (
                f"{c[0]:g}" if c[0] == c[1] == c[2] else ",".join(f"{x:g}" for x in c)
            )
        return "sky"

    def spec(self) -> str:
        """The ``--environment`` text of this environment (without intensity and rotation)."""
        if self.source == "file":
            return str(self.file)
        if self.source == "constant":
            return "constant:" + ",".join(f"{c:g}" for c in self.color)
        return "sky"

    def to_dict(self) -> dict[str, Any]:
        """The ``[environment]`` table."""
        out: dict[str, Any] = {}
        if self.source == "file":
            out["file"] = str(self.file)
        elif self.source == "constant":
            out["constant"] = list(self.color)
        else:
            out["sky"] = True
        out.update(intensity=self.intensity, rotate=self.rotate, background=self.background)
        return out

    def key(self) -> dict[str, Any]:
        """What the radiance depends on (the reference's cache key holds it)."""
        d = self.to_dict()
        d.pop("background")
        return d


def parse_environment(text: str, **values: Any) -> Environment:
    """An environment from the command line's ``--environment`` text.

    Parameters
    ----------
    text : str
        ``FILE`` (an existing image), ``constant:R[,G,B]`` (``constant`` alone: 1) or ``sky``.
    **values
        Further fields of :class:`Environment` (``intensity``, ``rotate``, ``background``).

    Returns
    -------
    Environment

    Raises
    ------
    EnvironmentSpecError
        Text of none of those forms, a missing file or a bad value.

    Examples
    --------
    >>> parse_environment("constant:0.5", intensity=2.0).label()
    'constant 0.5'
    >>> parse_environment("sky").spec()
    'sky'
    """
    t = text.strip()
    if t == "sky":
        return Environment("sky", **values)
    if t == "constant" or t.startswith("constant:"):
        rest = t.partition(":")[2].strip() or "1"
        try:
            parts = [float(s) for s in rest.split(",")]
        except ValueError:
            raise EnvironmentSpecError(
                f"expected constant:R[,G,B] with numbers, got {text!r}"
            ) from None
        if len(parts) not in (1, 3):
            raise EnvironmentSpecError(f"expected constant:R or constant:R,G,B, got {text!r}")
        return Environment(
            "constant", color=tuple(parts) if len(parts) == 3 else parts[0], **values
        )
    if not t:
        raise EnvironmentSpecError("expected FILE, constant:R[,G,B] or sky, got an empty string")
    if Path(t).exists() and not Path(t).is_file():
        raise EnvironmentSpecError(f"environment image {t!r} is not a regular file")
    if not Path(t).is_file():
        raise EnvironmentSpecError(
            f"no such environment image {t!r} (expected FILE, constant:R[,G,B] or sky)"
        )
    return Environment("file", file=t, **values)
