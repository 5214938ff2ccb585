"""The display transform: a linear colour to what a screen or a PNG shows, in GLSL and NumPy.

A view, and a PNG written by the command line, shows a linear image through one of

``srgb`` (the default)
    The IEC 61966-2-1 (sRGB) encoding of the colour clamped to [0, 1]: the piecewise curve,
    ``12.92 c`` up to 0.0031308 and ``1.055 c^(1/2.4) - 0.055`` above, not a 2.2 gamma. Linear
    0.18 (a mid-grey) is 0.4614, 118 of 255.
``linear``
    The colour clamped to [0, 1], as is (the thesis's pictures): 0.18 is 46 of 255.
``filmic``
    The ACES filmic tone curve as fitted by Krzysztof Narkowicz ("ACES Filmic Tone Mapping
    Curve", knarkowicz.wordpress.com, 2016-01-06): ``x (2.51 x + 0.03) / (x (2.43 x + 0.59) +
    0.14)`` per channel, clamped to [0, 1], a fit of ACES's RRT + ODT (Rec. 709, its 2.4 gamma
    removed) to linear values "pre-exposed" so that 1 maps to about 0.8, then sRGB-encoded as
    above. It rolls highlights off instead of clipping them (1 in, 0.80 before encoding; about
    7.24 and over is white) and maps 0 to 0; it is monotonic (the derivative's numerator is
    ``1.408 x^2 + 0.7028 x + 0.0042 > 0``).

Exposure applies before the transform, and what is measured never goes through it: probe
values, difference images and metrics, clipped counts (over 1 after exposure, before the
transform), ``--raw`` files and the studies all read the linear float image. The GLSL is part
of the views' display stage (:data:`vislight.shaders.compose.DISPLAY_STAGE`);
:func:`display_encode` is its NumPy twin, used for the command line's PNG files
(:func:`vislight.render.imageio.to_uint8`).
"""

from __future__ import annotations

import numpy as np

from vislight.scene.document import DEFAULT_DISPLAY, DISPLAY_TRANSFORMS

__all__ = [
    "DEFAULT_DISPLAY",
    "DISPLAY_TRANSFORMS",
    "DISPLAY_TITLES",
    "TRANSFORM_GLSL",
    "aces_narkowicz",
    "display_code",
    "display_encode",
    "srgb_encode",
]

#: How a view's header and the menus name each transform.
DISPLAY_TITLES = {"srgb": "sRGB", "linear": "linear", "filmic": "filmic (ACES)"}


def display_code(name: str) -> int:
    """The display stage's uniform value of a transform (its index in
    :data:`DISPLAY_TRANSFORMS`, the document's names: 0 sRGB, 1 linear, 2 filmic); a
    ``ValueError`` naming the choices for any other name."""
    try:
        return DISPLAY_TRANSFORMS.index(name)
    except ValueError:
        raise ValueError(
            f"unknown display transform {name!r}: expected one of {', '.join(DISPLAY_TRANSFORMS)}"
        ) from None


def srgb_encode(linear: np.ndarray) -> np.ndarray:
    """The IEC 61966-2-1 encoding of linear values clamped to [0, 1] (float32, computed in
    float64: 1 encodes to 1 exactly)."""
    c = np.clip(np.asarray(linear, dtype=np.float64), 0.0, 1.0)
    high = 1.055 * np.power(c, 1.0 / 2.4) - 0.055
    return np.where(c <= 0.0031308, 12.92 * c, high).astype(np.float32)


def aces_narkowicz(x: np.ndarray) -> np.ndarray:
    """Narkowicz's fit of the ACES filmic curve, per channel, of ``max(x, 0)``, clamped to
    [0, 1] (linear out: encode it for a screen)."""
    x = np.maximum(np.asarray(x, dtype=np.float64), 0.0)
    y = x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14)
    return np.clip(y, 0.0, 1.0).astype(np.float32)


def display_encode(linear: np.ndarray, display: str = DEFAULT_DISPLAY,
                   exposure: float = 1.0) -> np.ndarray:  # fmt: skip
    """What the display stage shows of linear values, in [0, 1] (float32): times ``exposure``,
    then the transform ``display`` (one of :data:`DISPLAY_TRANSFORMS`). NaN reads 0 and
    +infinity 1, as a PNG file has them; the views mark them instead.

    Examples
    --------
    >>> import numpy as np
    >>> [round(float(display_encode(np.float32(0.18), d)) * 255) for d in DISPLAY_TRANSFORMS]
    [118, 46, 141]
    """
    code = display_code(display)
    a = np.asarray(linear, dtype=np.float32) * np.float32(exposure)
    a = np.nan_to_num(a, nan=0.0, posinf=1.0, neginf=0.0)
    if code == 2:
        a = aces_narkowicz(a)
    if code == 1:
        return np.clip(a, 0.0, 1.0).astype(np.float32)
    return srgb_encode(a)


#: The display stage's transform (GLSL, inside ``main``; ``vl_shown`` in, encoded in place):
#: ``vl_display_transform`` 0 sRGB, 1 linear, 2 filmic, as :func:`display_encode`.
TRANSFORM_GLSL = """  if (vl_display_transform == 2) {
    vec3 vl_x = max(vl_shown, vec3(0.0));
    vl_shown = clamp(vl_x * (2.51 * vl_x + 0.03) / (vl_x * (2.43 * vl_x + 0.59) + 0.14),
                     0.0, 1.0);
  }
  vl_shown = clamp(vl_shown, 0.0, 1.0);
  if (vl_display_transform != 1)
    vl_shown = mix(12.92 * vl_shown, 1.055 * pow(vl_shown, vec3(1.0 / 2.4)) - 0.055,
                   step(vec3(0.0031308), vl_shown));"""
