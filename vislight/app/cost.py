"""The cost study in the app: what accuracy costs, for the document's compared object.

:class:`CostActions` (part of :class:`vislight.app.state.AppModel`) builds a
:class:`~vislight.analysis.cost.StudyConfig` of the current document and runs
:func:`vislight.analysis.cost.run_study` as a job (:mod:`vislight.app.jobs`): its progress,
its result (a :class:`~vislight.analysis.cost.StudyResult`) or its error come to the app's
listeners as events. The names the cost panel shows are re-exported here, so that the UI
needs nothing below the app: the reference presets, the default one, the table's ns/pixel,
instruction-count and net-error cells, the reference's noise line, the Pareto plot and the
reference image's 8-bit conversion.
"""

from __future__ import annotations

from collections.abc import Sequence

from vislight.analysis.cost import DEFAULT_PRESET, StudyConfig, run_study
from vislight.analysis.cost_report import (
    ended_by_line,
    format_net,
    format_ns,
    format_ops,
    write_plot,
)
from vislight.app.events import EventKind
from vislight.app.jobs import Job
from vislight.reference import PRESETS
from vislight.reference.refine import DEFAULT_BUDGET
from vislight.reference.spec import mitsuba_version
from vislight.render.imageio import to_uint8

__all__ = [
    "DEFAULT_PRESET",
    "PRESETS",
    "CostActions",
    "StudyConfig",
    "ended_by_line",
    "format_net",
    "format_ns",
    "format_ops",
    "mitsuba_version",
    "to_uint8",
    "write_plot",
]


class CostActions:
    """The cost study's actions (mixed into :class:`vislight.app.state.AppModel`, which has
    ``scene``, ``preset``, ``projection``, ``registry`` and ``start_job``)."""

    def cost_config(
        self,
        *,
        preset: str = DEFAULT_PRESET,
        models: Sequence[str] | None = None,
        size: int = 128,
        frames: int = 11,
        integrator: str = "direct",
        max_spp: int = 64,
        reference_budget: float = DEFAULT_BUDGET,
    ) -> StudyConfig:
        """The study of the current document, seen from the views' camera preset.

        Parameters
        ----------
        preset : str
            The reference: a :data:`PRESETS` name or a measured material (``merl:NAME``).
        models : sequence of str, optional
            The models studied (default: every registered one); an unknown name raises
            :class:`~vislight.models.registry.UnknownModelError` here, before any job starts.
        size : int
            Width and height of the images, pixels.
        frames : int
            Timed frames per model.
        integrator : str
            ``"direct"`` or ``"path"`` (the reference's).
        max_spp : int
            Samples per pixel of the reference: it renders exactly this many (the spp its
            result reports), its progress coming as the samples do.
        reference_budget : float
            Seconds of rendering the reference may take while it is refined towards a quarter
            of the smallest model error (0: no refinement).
        """
        scene = self.scene.copy()  # the compared object, from the views' camera preset
        scene.camera = {"view": self.preset, "projection": self.projection}
        models = list(models) if models else None
        for m in models or []:
            self.registry.get(m)
        return StudyConfig(
            scene=scene,
            size=(size, size),
            preset=preset,
            models=models,
            frames=frames,
            integrator=integrator,
            max_spp=max_spp,
            min_spp=max_spp,
            reference_budget=reference_budget,
        )

    def start_cost_study(self, config: StudyConfig) -> Job:
        """Run the study as a job; its ``JOB_DONE`` event's ``result`` is the
        :class:`~vislight.analysis.cost.StudyResult`, a cancel stops it soon."""
        registry = self.registry
        return self.start_job(
            "cost study",
            lambda progress, cancel: run_study(
                config, progress=progress, cancel=cancel, registry=registry
            ),
        )

    def apply_fitted(self, side: str, model: str, params: dict, material: dict) -> None:
        """Put a model's fitted values into ``side``'s view (its model first, if another)
        and, if given, the fitted ``kd``, ``ks`` into the compared object's material."""
        if self.scene.view(side).model != model:
            self.set_model(side, model)
        if params:
            self.set_params(side, **params)
        for name, value in material.items():
            self.set_material(name, tuple(value))
        self.emit(EventKind.STATUS, message=f"{side} view: fitted {model} applied")
