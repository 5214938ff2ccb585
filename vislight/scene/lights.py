"""Light sources: point, directional and spot (thesis ch. 2), Qt- and VTK-free."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

__all__ = ["LIGHT_KINDS", "Light", "LightError"]

#: The kinds of light.
LIGHT_KINDS = ("point", "directional", "spot")
#: Direction (from the scene centre) of an automatically placed light.
AUTO_POSITION = np.array([-0.5, 0.6, 0.65])
#: Directions of the automatic positions of the first, second, ... light: the first is
#: :data:`AUTO_POSITION` (above, left, in front), the next ones around the scene, all in front
#: of it (+z, where the front camera looks from), so that each new light is somewhere else.
AUTO_DIRECTIONS = (
    AUTO_POSITION,
    np.array([0.65, 0.45, 0.6]),
    np.array([0.1, -0.65, 0.75]),
    np.array([-0.75, -0.3, 0.6]),
    np.array([0.55, -0.35, 0.75]),
    np.array([0.0, 0.9, 0.45]),
)


class LightError(ValueError):
    """A light is declared with invalid values."""


def _vec3(name: str, value: Sequence[float]) -> tuple[float, float, float]:
    try:
        t = tuple(float(c) for c in value)
    except (TypeError, ValueError):
        raise LightError(f"light {name} must be three numbers, got {value!r}") from None
    if len(t) != 3 or not all(math.isfinite(c) for c in t):
        raise LightError(f"light {name} must be three finite numbers, got {value!r}")
    return t  # type: ignore[return-value]


@dataclass(frozen=True)
class Light:
    """A light source, in world coordinates.

    Parameters
    ----------
    kind : {"point", "directional", "spot"}
    position : (x, y, z) or None
        Position of a point or spot light. ``None`` places it automatically,
        above, left of and in front of the scene at three times its radius
        (:meth:`resolved`).
    direction : (x, y, z) or None
        From the surface towards the light. For a directional light it is the
        light's direction; for a spot light the spot shines along
        ``-direction``. ``None`` (spot only) aims the spot at the scene centre.
    color : (r, g, b)
        Linear colour of the light (its diffuse colour ``Id``).
    intensity : float
        Multiplies the colour: ``Id = color * intensity``.
    specular_color : (r, g, b) or None
        The specular colour ``Is`` before intensity (``None``: same as ``color``).
    cutoff : float
        Spot cut-off half-angle in degrees, 0 to 90.
    exponent : float
        Spot angular fall-off: ``cos(angle)^exponent`` inside the cone.
    attenuation : (constant, linear, quadratic)
        Distance attenuation ``1 / (c + l d + q d^2)`` of point and spot
        lights; ``(1, 0, 0)`` (the default) is none, as in the thesis.
    casts_shadows : bool
        Whether the light casts shadows (rendered where one object can shade
        another).

    Raises
    ------
    LightError
        An unknown kind, a directional light without a direction, a value that is not
        finite, a negative colour, intensity or exponent, a cut-off outside [0, 90],
        all-zero attenuation.

    Examples
    --------
    >>> spot = Light("spot", position=(0, 3, 0), cutoff=20, intensity=2.0)
    >>> spot.diffuse_rgb
    array([2., 2., 2.])
    >>> Light("spot", cutoff=120)
    Traceback (most recent call last):
    ...
    vislight.scene.lights.LightError: spot cut-off must be between 0 and 90 degrees, got 120.0
    """

    kind: str = "directional"
    position: tuple[float, float, float] | None = None
    direction: tuple[float, float, float] | None = (-0.5, 0.6, 0.65)
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    specular_color: tuple[float, float, float] | None = None
    cutoff: float = 30.0
    exponent: float = 1.0
    attenuation: tuple[float, float, float] = field(default=(1.0, 0.0, 0.0))
    casts_shadows: bool = False

    def __post_init__(self) -> None:
        if self.kind not in LIGHT_KINDS:
            raise LightError(
                f"unknown light kind {self.kind!r} (expected point, directional or spot)"
            )
        if self.position is not None:
            object.__setattr__(self, "position", _vec3("position", self.position))
        if self.direction is not None:
            object.__setattr__(self, "direction", _vec3("direction", self.direction))
        elif self.kind == "directional":
            raise LightError("a directional light needs a direction")
        object.__setattr__(self, "color", _vec3("colour", self.color))
        if self.specular_color is not None:
            object.__setattr__(
                self, "specular_color", _vec3("specular colour", self.specular_color)
            )
        if min(self.color) < 0 or (self.specular_color and min(self.specular_color) < 0):
            raise LightError("light colours must not be negative")
        for name in ("intensity", "cutoff", "exponent"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise LightError(f"light {name} must be a number, got {value!r}")
            object.__setattr__(self, name, float(value))
        if not (math.isfinite(self.intensity) and self.intensity >= 0):
            raise LightError(
                f"light intensity must be a finite number >= 0, got {self.intensity!r}"
            )
        if not (0.0 <= self.cutoff <= 90.0):
            raise LightError(f"spot cut-off must be between 0 and 90 degrees, got {self.cutoff!r}")
        if not (math.isfinite(self.exponent) and self.exponent >= 0):
            raise LightError(f"spot exponent must be >= 0, got {self.exponent!r}")
        att = _vec3("attenuation", self.attenuation)
        if min(att) < 0 or sum(att) <= 0:
            raise LightError(
                f"attenuation must be non-negative and not all zero, got {self.attenuation!r}"
            )
        object.__setattr__(self, "attenuation", att)
        if not isinstance(self.casts_shadows, bool):
            raise LightError(f"casts_shadows must be true or false, got {self.casts_shadows!r}")

    # ------------------------------------------------------------------
    @property
    def attenuated(self) -> bool:
        """Whether distance attenuation applies (not for directional lights)."""
        return self.kind != "directional" and self.attenuation != (1.0, 0.0, 0.0)

    @property
    def positional(self) -> bool:
        """Whether the light has a position (point and spot lights)."""
        return self.kind in ("point", "spot")

    @property
    def cos_cutoff(self) -> float:
        """Cosine of the spot cut-off; a point lies in the cone where ``cos(angle) >= cos_cutoff``.

        A zero cut-off is a cone of no solid angle: it lights nothing, so the
        value is 2, which no cosine reaches (``cos 0 = 1`` would light only
        the points whose float rounding happens to give exactly 1).
        """
        return float(math.cos(math.radians(self.cutoff))) if self.cutoff > 0 else 2.0

    @property
    def diffuse_rgb(self) -> np.ndarray:
        """The diffuse colour ``Id = color * intensity``, an array (3,)."""
        return np.asarray(self.color) * self.intensity

    @property
    def specular_rgb(self) -> np.ndarray:
        """The specular colour ``Is = (specular_color or color) * intensity``, an array (3,)."""
        return np.asarray(self.specular_color or self.color) * self.intensity

    def resolved(
        self, centre: Sequence[float] = (0.0, 0.0, 0.0), radius: float = 1.0, index: int = 0
    ) -> Light:
        """This light with an automatic position and spot direction filled in.

        Parameters
        ----------
        centre : (x, y, z)
            The scene's centre.
        radius : float
            The scene's radius.
        index : int
            The light's index in the scene: a light without a position is placed at three
            radii from the centre along ``AUTO_DIRECTIONS[index]`` (cycling).

        Returns
        -------
        Light
            This light if it has a position and a direction; a spot without a direction is
            aimed at the centre.

        Examples
        --------
        >>> [round(c, 2) for c in Light("point").resolved().position]
        [-1.48, 1.77, 1.92]
        """
        light = self
        if light.position is None:
            d = AUTO_DIRECTIONS[index % len(AUTO_DIRECTIONS)]
            offset = d / np.linalg.norm(d) * 3.0 * radius
            light = replace(light, position=tuple(float(c) for c in np.asarray(centre) + offset))
        if light.direction is None:
            d = np.asarray(light.position) - np.asarray(centre, dtype=float)
            light = replace(light, direction=tuple(float(c) for c in d))
        return light

    def unit_direction(self) -> np.ndarray:
        """The unit 'towards the light' direction; a zero-length one gives ``(0, 0, 1)``."""
        d = np.asarray(
            self.direction if self.direction is not None else (0.0, 0.0, 1.0), dtype=float
        )
        n = float(np.linalg.norm(d))
        return d / n if n > 0 and np.isfinite(n) else np.array([0.0, 0.0, 1.0])

    def with_(self, **changes) -> Light:
        """A copy with some fields changed (validated as a new light).

        Parameters
        ----------
        **changes
            Field values by name.

        Returns
        -------
        Light

        Examples
        --------
        >>> Light("point").with_(intensity=0.5).intensity
        0.5
        """
        return replace(self, **changes)

    def to_dict(self) -> dict:
        """The light's geometry and colour (what a reference render's cache key holds; the
        shadow flag is the scene's business, written by the scene file)."""
        return {
            "kind": self.kind,
            "position": None if self.position is None else list(self.position),
            "direction": None if self.direction is None else list(self.direction),
            "color": list(self.color),
            "intensity": self.intensity,
            "specular_color": None if self.specular_color is None else list(self.specular_color),
            "cutoff": self.cutoff,
            "exponent": self.exponent,
            "attenuation": list(self.attenuation),
        }
