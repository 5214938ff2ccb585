"""How the views display their pictures: exposure, clipped-pixel marks and the display
transform, in the document.

The display is part of the session (``exposure``, ``mark_clipped`` and ``display`` of
:class:`~vislight.scene.document.Views`, written to ``[views]`` where not the default): a
saved session reopens as it was shown, as tev's and Blender's view settings do. A display
change is a change of the document like any other (one undo step per slider drag, the
modified mark), but it only changes what is shown on screen: never what is measured, the
pixel probe, the clipped counts (over 1 after exposure, before the transform) nor the image
files written. The display transforms (:mod:`vislight.shaders.display`: sRGB, linear, ACES
filmic), their titles and the colours the views mark pixels with are re-exported here for the
UI's menus, header and legend.
"""

from __future__ import annotations

import numpy as np

from vislight.app.events import EventKind
from vislight.app.history import Change
from vislight.scene.document import Scene
from vislight.scene.limits import FLOAT32_SAFE
from vislight.shaders.compose import BAD_PIXEL_RGB, CLIPPED_PIXEL_RGB
from vislight.shaders.display import (
    DEFAULT_DISPLAY,
    DISPLAY_TITLES,
    DISPLAY_TRANSFORMS,
    display_code,
    display_encode,
)

__all__ = [
    "BAD_PIXEL_RGB",
    "CLIPPED_PIXEL_RGB",
    "DEFAULT_DISPLAY",
    "DISPLAY_TITLES",
    "DISPLAY_TRANSFORMS",
    "DisplayActions",
    "display_encode",
]


class DisplayActions:
    """The display's user action (mixed into :class:`vislight.app.state.AppModel`, which has
    ``scene`` and ``edit``)."""

    @property
    def exposure(self) -> float:
        """The views' exposure: the colour shown is the colour times it (1 without views)."""
        return self.scene.views.exposure if self.scene and self.scene.views else 1.0

    @property
    def mark_clipped(self) -> bool:
        """Whether the views mark the pixels clipped on screen."""
        return bool(self.scene and self.scene.views and self.scene.views.mark_clipped)

    @property
    def display_transform(self) -> str:
        """The views' display transform (one of :data:`DISPLAY_TRANSFORMS`)."""
        return self.scene.views.display if self.scene and self.scene.views else DEFAULT_DISPLAY

    def set_display(
        self,
        exposure: float | None = None,
        mark_clipped: bool | None = None,
        transform: str | None = None,
    ) -> Change:
        """The views' exposure (positive, float32-safe), whether pixels clipped (over 1 after
        exposure) are marked and the display transform (one of :data:`DISPLAY_TRANSFORMS`): a
        change of the document's views (consecutive exposures are one undo step), emitting
        ``CHANGED`` (aspect ``display``) and then ``DISPLAY``."""
        if transform is not None:
            display_code(transform)  # a ValueError naming the choices
        if exposure is not None:
            ok = isinstance(exposure, (int, float)) and np.isfinite(exposure)
            if not (ok and 1 / FLOAT32_SAFE <= exposure <= FLOAT32_SAFE):
                raise ValueError(f"exposure must be a positive number, got {exposure!r}")

        def fn(s: Scene) -> None:
            if exposure is not None:
                s.views.exposure = float(exposure)
            if mark_clipped is not None:
                s.views.mark_clipped = bool(mark_clipped)
            if transform is not None:
                s.views.display = transform

        only_exposure = mark_clipped is None and transform is None
        text = ("exposure" if only_exposure else
                "clipped-pixel marks" if transform is None else "display transform")  # fmt: skip
        change = self.edit(text, fn, merge="display:exposure" if only_exposure else None)
        self.emit(EventKind.DISPLAY)
        return change

    @staticmethod
    def _show_display(scene_view, scene: Scene) -> None:
        """The document's display in one view (values only)."""
        v = scene.views
        want = (v.exposure, v.mark_clipped, v.display) if v is not None else (
            1.0, False, DEFAULT_DISPLAY)  # fmt: skip
        if (scene_view.exposure, scene_view.mark_clipped, scene_view.transform) != want:
            scene_view.set_display(*want)
