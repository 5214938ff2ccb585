"""vislight.render.wipe: another view's pixels drawn 1:1 over a render window."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.render.offscreen import configure_vtk
from vislight.render.wipe import DIVIDER_RGB, ImageOverlay

W, H = 48, 32
BACKGROUND = (0, 0, 255)

pytestmark = pytest.mark.gpu


@pytest.fixture
def window():
    configure_vtk()
    import vtkmodules.vtkRenderingOpenGL2  # noqa: F401 - the OpenGL window classes
    from vtkmodules.vtkRenderingCore import vtkRenderer, vtkRenderWindow

    win = vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(W, H)
    win.SetMultiSamples(0)
    ren = vtkRenderer()
    ren.SetBackground(*(c / 255 for c in BACKGROUND))
    win.AddRenderer(ren)
    yield win
    win.Finalize()


def pixels(win) -> np.ndarray:
    """The window's colour buffer, H x W x 3, row 0 at the top."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter

    win.Render()
    grab = vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.ReadFrontBufferOff()
    grab.Update()
    img = grab.GetOutput()
    w, h, _ = img.GetDimensions()
    a = vtk_to_numpy(img.GetPointData().GetScalars()).reshape(h, w, -1)[::-1, :, :3]
    return np.ascontiguousarray(a)


def test_the_left_columns_are_the_image_and_the_rest_the_window(window):
    rng = np.random.default_rng(1)
    image = rng.integers(0, 256, (H, W, 3), dtype=np.uint8)
    overlay = ImageOverlay(window)
    assert not overlay.visible
    assert (pixels(window) == BACKGROUND).all()  # hidden: the window's own drawing
    overlay.show(image, 20, divider=True)
    got = pixels(window)
    assert overlay.visible
    np.testing.assert_array_equal(got[:, :20], image[:, :20])  # 1:1, row 0 at the top
    assert (got[:, 20] == DIVIDER_RGB).all()
    assert (got[:, 21:] == BACKGROUND).all()


def test_the_whole_image_without_a_divider_and_none_hides_it(window):
    image = np.zeros((H, W, 3), np.uint8)
    image[: H // 2] = (200, 10, 10)  # top half red: the image is not drawn upside down
    overlay = ImageOverlay(window)
    overlay.show(image, W)
    got = pixels(window)
    np.testing.assert_array_equal(got, image)
    overlay.show(image, 0)
    assert not overlay.visible
    assert (pixels(window) == BACKGROUND).all()
    overlay.close()
    assert (pixels(window) == BACKGROUND).all()
