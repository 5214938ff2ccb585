"""The measured materials in the app: shown in a view, offered with their thumbnails.

Qt-free: the material browser (:mod:`vislight.ui.material_browser`) lists
:func:`available_materials`, calls :func:`show_measured` and draws :func:`thumbnail`. The
user's own MERL tables (``vislight materials --add``) are materials like the shipped ones.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from vislight.analysis.thumbnails import lit_sphere
from vislight.app.history import Change
from vislight.app.state import AppModel, kept_values
from vislight.models import measured_data
from vislight.models.measured import Measured, refresh_materials
from vislight.scene.document import Scene

__all__ = ["MODEL", "available_materials", "show_measured", "thumbnail"]

#: The model that shows a measured material.
MODEL = Measured.name


def available_materials() -> list[measured_data.Material]:
    """Every measured material, the user's MERL tables in the materials folder as they are now
    included (the measured model's ``material`` choices are read again: a table added while
    the app runs is offered; one no longer a MERL table is left out)."""
    refresh_materials()
    return measured_data.materials()


def show_measured(app: AppModel, side: str, material: str) -> Change:
    """Show ``material`` in ``side``'s view: the ``measured`` model with that material, as one
    change (one undo step; values of the view's parameters the model also has are kept).
    ``ParamValueError`` names an unknown material."""
    model = app.models.get(MODEL)
    model.resolve({"material": material})

    def fn(s: Scene) -> None:
        view = s.view(side)
        view.params = {**kept_values(model, view.params), "material": material}
        view.model = model.name

    return app.edit(f"{side} view: {material}", fn)


@lru_cache(maxsize=512)
def thumbnail(material: str, size: int = 48, display: str = "srgb") -> np.ndarray:
    """A lit sphere of ``material``, RGBA uint8 (cached): what a view shows of it under the
    thumbnails' lights and camera (:func:`vislight.analysis.thumbnails.thumbnail_scene`)
    through the display transform ``display``, on any object (a measured material is not
    scaled by the object's material or textures)."""
    measured_data.material(material)  # UnknownMaterialError names the closest ones
    img = lit_sphere(Measured, {"material": material}, size=size, display=display)
    img.setflags(write=False)
    return img
