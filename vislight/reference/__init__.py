"""Physically based reference renders with Mitsuba 3, in a child process, cached on disk.

The reference renders the same mesh (its vertex normals included), the same
camera (projection, vertical field of view, pixel grid) and the same lights
as vislight, with a physically based Mitsuba material (:data:`PRESETS`).

Unit conversion (vislight's shading equation against radiometry)
----------------------------------------------------------------
vislight's Lambert term is ``kd * Id * max(n.l, 0)``: no ``1/pi`` and no
distance fall-off. Mitsuba computes ``L = f * cos(theta_l) * E`` with
``f = kd / pi`` for its ``diffuse`` material. The reference therefore lights
every surface point with the *irradiance* ``E = pi * Id * a``, where ``Id``
is the light's colour times intensity and ``a`` vislight's own attenuation
(``1 / (c + l d + q d^2)``, 1 by default: no ``1/d^2``) times the spot
factor (``cos^exponent`` inside the hard cone). Then ``L = kd * Id * a * n.l``
exactly, and for any material ``L = Id * a * pi * f * cos(theta_l)``: in
vislight's units ``D`` and ``S`` are ``pi * BRDF * cos(theta_l)``. This is
done by a small integrator of our own (``vislight_direct``, registered with
``mi.register_integrator``) that computes the light direction and the
irradiance analytically and asks Mitsuba's BSDF for ``f * cos`` (the
material, geometry, camera and sampling are Mitsuba's). Output is linear
float RGB (no sRGB encoding). The ambient term is not part of the reference:
the study renders both sides with ambient 0.

Integrators
-----------
``direct``
    One bounce from the lights, no shadow rays by default (the like-for-like
    reference for local models, which have no shadows either; on coarse
    smooth-shaded meshes shadow rays would hit the flat facets).
``path``
    ``max_depth`` bounces with shadow rays and BSDF-sampled continuation:
    shadows and interreflection, what no local model captures.

Mitsuba variant
---------------
``scalar_rgb`` works as installed. ``llvm_ad_rgb`` needs LLVM 19 and
*aborts the process* with an older one, so :func:`probe_variant` tries it in
a child process. Mitsuba's own ``direct``/``path`` integrators (used when
every light is directional and shadows are on: a ``directional`` emitter
with ``irradiance = pi * Id`` has exactly vislight's units) run on the
probed variant; our integrator (any other light, or no shadows) is written
for ``scalar_rgb`` and always runs there. Every render runs in a child process anyway
(:func:`render_reference`), which is also what makes cancellation immediate.

Progressive convergence
-----------------------
The image is accumulated from independent renders of ``chunk_spp`` samples
per pixel (different seeds). At ``min_spp``, ``2 min_spp``, ... the relative
RMSE of the mean is estimated from the spread of the chunks
(``sqrt(mean(var_chunk / K)) / rms(mean)`` over fully covered pixels) and the
render stops once it is below ``target_error`` or ``max_spp`` is reached.

Cache
-----
Results are stored as ``.npz`` under :func:`cache_dir` (``$VISLIGHT_CACHE``,
else ``$XDG_CACHE_HOME/vislight/reference``, else
``~/.cache/vislight/reference``), keyed by a SHA-256 of everything that
affects the render: mesh arrays, camera, size, lights, material, preset,
integrator settings, sampling settings, the BRDF table's settings, the
Mitsuba version and :data:`CACHE_VERSION`.
"""

from vislight.reference.presets import PRESETS, Preset, list_presets
from vislight.reference.run import cache_dir, probe_variant, render_reference
from vislight.reference.spec import (
    BRDF_MAX_THETA_DEG,
    CACHE_VERSION,
    ReferenceCancelled,
    ReferenceError,
    ReferenceResult,
    ReferenceSpec,
    brdf_directions,
    camera_from_vtk,
    spec_from_scene,
)

__all__ = [
    "CACHE_VERSION",
    "BRDF_MAX_THETA_DEG",
    "Preset",
    "PRESETS",
    "ReferenceSpec",
    "ReferenceResult",
    "ReferenceCancelled",
    "ReferenceError",
    "spec_from_scene",
    "camera_from_vtk",
    "render_reference",
    "cache_dir",
    "probe_variant",
    "brdf_directions",
    "list_presets",
]
