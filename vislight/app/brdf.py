"""The BRDF plots in the app: both views' models as BRDFs, their plots, the albedo as a job.

:class:`BrdfActions` (part of :class:`vislight.app.state.AppModel`) gives the BRDF dock
(:mod:`vislight.ui.brdf_dock`) what it draws: each view's model with its current values and
the compared object's material (:meth:`~BrdfActions.brdfs`), one tab's plot data of both
(:meth:`~BrdfActions.brdf_plot`), the directional albedo at rest as a job
(:meth:`~BrdfActions.start_brdf_albedo`) and the incident direction of a light at a surface
point (:meth:`~BrdfActions.incident_from_light`). The plot data's names the dock and its
plots use are re-exported here, so that the UI needs nothing below the app.

What runs where: the plots and the albedo's preview take milliseconds (a slider's step
redraws them at once, on the caller's thread), the albedo's full estimate of a measured
material about 0.3 s per model -- a job (:mod:`vislight.app.jobs`), so that the window stays
responsive.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from vislight.analysis.brdf_albedo import ALBEDO_ANGLES, albedo
from vislight.analysis.brdf_plots import (
    CHANNELS,
    VIEW_COLOURS,
    Brdf,
    BrdfError,
    channel,
    lobe,
    lobe_points,
    polar,
    shown,
    slice_grid,
    slice_levels,
    theta_h_curve,
)
from vislight.app.jobs import Job
from vislight.models.glsl import tangent
from vislight.scene.document import SIDES
from vislight.shaders.equation import light_vectors

__all__ = [
    "ALBEDO_ANGLES",
    "BRDF_TABS",
    "CHANNELS",
    "VIEW_COLOURS",
    "Brdf",
    "BrdfActions",
    "BrdfError",
    "channel",
    "lobe_points",
    "shown",
    "slice_levels",
]

#: The plots, by name: ``polar``, the 3-D ``lobe``, the theta_h/theta_d ``slice``, the
#: ``albedo`` against the incident angle, ``theta-h`` (cartesian).
BRDF_TABS = ("polar", "lobe", "slice", "albedo", "theta-h")
LOBE_FREQUENCY = 24
SLICE_RESOLUTION = 90


class BrdfActions:
    """The BRDF plots' computations (mixed into :class:`vislight.app.state.AppModel`, which
    has ``scene``, ``models``, ``views`` and ``start_job``)."""

    def brdfs(self) -> list[Brdf]:
        """Both views' models (left, right) with their current values and the compared
        object's material."""
        scene = self.scene
        material = scene.subject.material
        out = []
        for side in SIDES:
            view = scene.view(side)
            model = view.model if isinstance(view.model, type) else self.models.get(view.model)
            out.append(Brdf.of(model, view.params, material))
        return out

    def brdf_plot(
        self,
        tab: str,
        theta_in: float,
        phi_in: float = 0.0,
        samples: int = 2500,
        angles: Sequence[float] = ALBEDO_ANGLES,
        brdfs: Sequence[Brdf] | None = None,
    ) -> list:
        """One plot's data of both views, computed now (left, right).

        Parameters
        ----------
        tab : str
            One of :data:`BRDF_TABS`.
        theta_in, phi_in : float
            The incident direction, degrees (the slice and the albedo use ``phi_in`` only).
        samples : int
            The albedo's directions per angle.
        angles : sequence of float
            The albedo's incident angles, degrees.
        brdfs : sequence of Brdf, optional
            What is plotted (default: :meth:`brdfs`).

        Raises
        ------
        BrdfError, ValueError
            A value the plots cannot show.
        """
        brdfs = self.brdfs() if brdfs is None else brdfs
        t, p = theta_in, phi_in
        if tab == "polar":
            return [polar(b, t, p) for b in brdfs]
        if tab == "lobe":
            return [lobe(b, t, p, LOBE_FREQUENCY) for b in brdfs]
        if tab == "slice":
            return [slice_grid(b, SLICE_RESOLUTION, 90.0, p) for b in brdfs]
        if tab == "theta-h":
            return [theta_h_curve(b, t, 90.0, p) for b in brdfs]
        if tab == "albedo":
            return [albedo(b, angles, samples=samples, phi_in_deg=p) for b in brdfs]
        raise ValueError(f"no BRDF plot {tab!r}; the plots are {', '.join(BRDF_TABS)}")

    def start_brdf_albedo(
        self,
        phi_in: float = 0.0,
        samples: int = 2500,
        angles: Sequence[float] = ALBEDO_ANGLES,
        brdfs: Sequence[Brdf] | None = None,
    ) -> Job:
        """Both views' albedo (:meth:`brdf_plot` ``"albedo"``) as a job: its ``JOB_DONE``
        event's ``result`` is the list (left, right) of
        :class:`~vislight.analysis.brdf_albedo.Albedo`. ``brdfs`` are taken now (default:
        :meth:`brdfs`), whatever the document becomes meanwhile."""
        brdfs = list(self.brdfs() if brdfs is None else brdfs)

        def work(progress, cancel):
            out = []
            for i, b in enumerate(brdfs):
                if cancel.is_set():
                    return None
                progress(i / len(brdfs), f"albedo of {b.label}")
                out.append(albedo(b, angles, samples=samples, phi_in_deg=phi_in))
            return out

        return self.start_job("BRDF albedo", work)

    def incident_from_light(
        self,
        index: int,
        position: Sequence[float],
        normal: Sequence[float],
        axis: Sequence[float] = (0.0, 1.0, 0.0),
    ) -> tuple[float, float] | None:
        """The incident direction of light ``index`` at a surface point, in the frame of the
        surface's unit ``normal`` and its tangent (from the object's ``axis``): ``(theta,
        phi)`` in degrees, theta from the normal (over 90 below the horizon). None if the
        document has no such light."""
        lights = self.views["left"].resolved_lights()
        if not 0 <= index < len(lights):
            return None
        p = np.asarray(position, dtype=float)
        n = np.asarray(normal, dtype=float)
        l = light_vectors(lights[index], p[None, :], n[None, :])[0][0]
        t = tangent(n, np.asarray(axis, dtype=float))
        x = np.cross(t, n)
        theta = math.degrees(math.acos(float(np.clip(l @ n, -1.0, 1.0))))
        phi = math.degrees(math.atan2(float(l @ t), float(l @ x))) - 180.0
        return theta, phi
