"""Another view's pixels drawn over a render window: the app's wipe and flicker.

:class:`ImageOverlay` draws an 8-bit image 1:1 in device pixels from the window's left edge,
over whatever the window's own renderer drew, on a layer of its own (no depth, no
lighting, no interaction): the wipe draws the left view's last frame left of a divider over
the right view's, the flicker the whole of it, every other beat. Both views then show
exactly the pixels the two views show, through one camera.
"""

from __future__ import annotations

import numpy as np

__all__ = ["DIVIDER_RGB", "ImageOverlay"]

#: The wipe's divider: one column of this colour at the split.
DIVIDER_RGB = (255, 255, 255)


class ImageOverlay:
    """An image over ``window`` (a ``vtkRenderWindow``), its left ``columns`` only.

    Parameters
    ----------
    window : vtkRenderWindow
        The window drawn over; a renderer of its own is added on the window's top layer.
    """

    def __init__(self, window) -> None:
        from vtkmodules.vtkRenderingCore import vtkActor2D, vtkImageMapper, vtkRenderer

        self.window = window
        self.renderer = vtkRenderer()
        layer = max(1, window.GetNumberOfLayers())
        window.SetNumberOfLayers(layer + 1)
        self.renderer.SetLayer(layer)  # (a layer above 0 keeps the colour drawn below it)
        self.renderer.InteractiveOff()
        self.mapper = vtkImageMapper()
        self.mapper.SetColorWindow(255.0)  # 8-bit values drawn as they are
        self.mapper.SetColorLevel(127.5)
        self.actor = vtkActor2D()
        self.actor.SetMapper(self.mapper)
        self.actor.SetPosition(0, 0)
        self.renderer.AddViewProp(self.actor)
        window.AddRenderer(self.renderer)
        self.image: np.ndarray | None = None  # the last image given, H x W x 3, row 0 on top
        self.columns = 0
        self.divider = False
        self.set_visible(False)

    @property
    def visible(self) -> bool:
        return bool(self.actor.GetVisibility())

    def set_visible(self, on: bool) -> None:
        self.actor.SetVisibility(bool(on))

    def show(self, image: np.ndarray, columns: int, divider: bool = False) -> None:
        """Draw the ``columns`` leftmost columns of ``image`` (H x W x 3 uint8, row 0 at the
        top, the window's device pixels) from the window's top left; ``divider``: a column of
        :data:`DIVIDER_RGB` right after them."""
        from vtkmodules.util.numpy_support import numpy_to_vtk
        from vtkmodules.vtkCommonDataModel import vtkImageData

        self.image, self.columns, self.divider = image, int(columns), bool(divider)
        h, w, _ = image.shape
        n = max(0, min(int(columns), w))
        part = image[:, :n, :3]
        if divider and n < w:
            part = np.concatenate([part, np.broadcast_to(np.uint8(DIVIDER_RGB), (h, 1, 3))], 1)
        if part.shape[1] == 0:
            self.set_visible(False)
            return
        rows = np.ascontiguousarray(part[::-1]).reshape(-1, 3)  # VTK's row 0 is the bottom
        data = vtkImageData()
        data.SetDimensions(part.shape[1], h, 1)
        data.GetPointData().SetScalars(numpy_to_vtk(rows, deep=True))
        self.mapper.SetInputData(data)
        self._data = data  # (kept alive with the mapper)
        # The image's top row on the window's top row, whatever their heights.
        _, window_h = self.window.GetSize()
        self.actor.SetPosition(0, window_h - h)
        self.set_visible(True)

    def close(self) -> None:
        self.window.RemoveRenderer(self.renderer)
