"""The catalogue of hard cases: inputs where lighting formulas break, named and explained.

Used by the test suite and by ``vislight check``. Four kinds:

``direction``
    ``(n, l, v)`` configurations where a formula divides by zero, takes an
    undefined vector or jumps: grazing light and view, the light behind the
    viewer (``l = -v``), the light behind the surface, normal incidence,
    ``l = v``, back faces. Each case holds exact points and *sweeps*: paths
    of directions through the singular configuration, on which the result
    must be continuous (:func:`sweep_jumps`).
``parameter``
    Every parameter of a model at its minimum, maximum and the values a
    slider reaches next to them, generated from the model's schema
    (:func:`parameter_settings`), so third-party models get them too.
``geometry``
    Meshes that produce bad normals or bad precision: zero-length and NaN
    normals, zero-area and sliver triangles, duplicated vertices, a mesh far
    from the origin, a tiny mesh, no normals, inverted normals.
``light``
    A point light on the surface, a spot light with a zero cut-off, a
    directional light of zero length, zero and very large intensity.

A result passes when it is finite and non-negative everywhere, continuous on
every sweep, and (on the GPU) within :func:`allowed_difference` of the NumPy
reference evaluated on the same float32 inputs.

:func:`bounded_error` measures how far the bounded formulations of a model
(documented in the built-in models' docstrings) are from its exact formulas
(the optional hooks ``exact_diffuse``, ``exact_specular`` and ``exact_region``
of :class:`~vislight.models.base.LightingModel`), on the region where the
exact ones are finite.

The package's modules, by concern (everything is re-exported here, so
``from vislight.analysis.hardcases import sweep_jumps`` keeps working):

:mod:`~vislight.analysis.hardcases.directions`
    the direction cases and their samples;
:mod:`~vislight.analysis.hardcases.parameters`
    the parameter settings generated from a schema;
:mod:`~vislight.analysis.hardcases.sweeps`
    continuity on the sweeps and the GPU/NumPy tolerance;
:mod:`~vislight.analysis.hardcases.scenes`
    the geometry and light cases (scenes rendered through VTK);
:mod:`~vislight.analysis.hardcases.bounded`
    the error of the bounded formulations.
"""

from vislight.analysis.hardcases.bounded import bounded_error
from vislight.analysis.hardcases.directions import (
    DIRECTION_CASES,
    SWEEP_HALF_WIDTH,
    SWEEP_POINTS,
    DirectionCase,
    Samples,
    X,
    Y,
    Z,
    direction_samples,
)
from vislight.analysis.hardcases.parameters import parameter_settings
from vislight.analysis.hardcases.scenes import GEOMETRY_CASES, LIGHT_CASES, SceneCase
from vislight.analysis.hardcases.sweeps import (
    BISECTIONS,
    RTOL,
    SUSPECTS,
    allowed_difference,
    perturbation_sensitivity,
    sweep_jumps,
    sweep_jumps_of_cases,
)

__all__ = [
    "SWEEP_POINTS",
    "SWEEP_HALF_WIDTH",
    "Samples",
    "DirectionCase",
    "SceneCase",
    "DIRECTION_CASES",
    "GEOMETRY_CASES",
    "LIGHT_CASES",
    "parameter_settings",
    "direction_samples",
    "sweep_jumps",
    "sweep_jumps_of_cases",
    "perturbation_sensitivity",
    "allowed_difference",
    "bounded_error",
    "BISECTIONS",
    "SUSPECTS",
    "RTOL",
    "X",
    "Y",
    "Z",
]
