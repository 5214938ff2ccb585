"""Off-screen rendering: a scene in, a float image (and timings) out. No Qt.

On a machine without a display VTK renders through EGL (Mesa llvmpipe here).
The image is read back from a float32 framebuffer, so values are linear and
unclamped (see :class:`RenderResult`).
"""

from __future__ import annotations

import os
import re
import statistics
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from vislight.models import default_registry
from vislight.render import vtkerrors
from vislight.render.imageio import to_uint8
from vislight.render.meshes import MeshData
from vislight.render.sceneview import ObjectView, SceneView
from vislight.render.shading import ModelShader
from vislight.scene.document import Scene
from vislight.shaders.display import DEFAULT_DISPLAY

__all__ = [
    "BESIDE_QT_ON_X",
    "configure_vtk",
    "BadPixels",
    "bad_pixel_mask",
    "RenderResult",
    "FloatWindow",
    "OffscreenRenderer",
    "render_scene",
]


#: The off-screen window class beside Qt views on X: GLX, as Qt's own views. An EGL context in
#: the same process as Qt's GLX ones loses its drawing to them (measured: the second off-screen
#: frame after Qt painted read back black, intermittently).
BESIDE_QT_ON_X = "vtkXOpenGLRenderWindow"


def configure_vtk(window: str | None = None) -> None:
    """Process-wide VTK set-up: off-screen windows through EGL (or the class ``window``, which
    wins over the environment), errors captured.

    Without ``window``, ``VTK_DEFAULT_OPENGL_WINDOW`` set in the environment takes precedence.
    The app's views create their own window class; the app asks for :data:`BESIDE_QT_ON_X` for
    its off-screen renders (difference mode) when Qt draws through X.
    """
    if window is not None:
        os.environ["VTK_DEFAULT_OPENGL_WINDOW"] = window
    else:
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    vtkerrors.install()


def bad_pixel_mask(linear: np.ndarray) -> np.ndarray:
    """``H x W`` bool: pixels with a channel that is NaN, infinite or negative."""
    a = np.asarray(linear)
    with np.errstate(invalid="ignore"):
        return ~np.isfinite(a).all(axis=-1) | (a < 0).any(axis=-1)


@dataclass(frozen=True)
class BadPixels:
    """The pixels of one object whose model produced values that are not finite and
    non-negative, in one frame (:attr:`RenderResult.bad_pixels`).

    A pixel counts once: as NaN if a channel is NaN, else as Inf if one is
    infinite, else as negative.
    """

    object: str
    model: str
    nan: int = 0
    inf: int = 0
    negative: int = 0

    @property
    def count(self) -> int:
        return self.nan + self.inf + self.negative

    @classmethod
    def of(cls, obj: str, model: str, pixels: np.ndarray) -> BadPixels:
        """Counts of ``pixels`` (N x 3, the bad pixels' values)."""
        nan = np.isnan(pixels).any(axis=-1)
        inf = np.isinf(pixels).any(axis=-1) & ~nan
        n_nan, n_inf = int(nan.sum()), int(inf.sum())
        return cls(obj, model, n_nan, n_inf, len(pixels) - n_nan - n_inf)

    def __str__(self) -> str:
        kinds = ", ".join(
            f"{n} {what}"
            for n, what in ((self.nan, "NaN"), (self.inf, "Inf"), (self.negative, "negative"))
            if n
        )
        return (
            f"model {self.model!r} (object {self.object!r}) produced {self.count} NaN, Inf or "
            f"negative pixels ({kinds})"
        )


@dataclass
class RenderResult:
    """One rendered frame.

    Attributes
    ----------
    linear : ndarray, float32, H x W x 3
        Linear values straight from the float framebuffer, unclamped, row 0
        at the top, background 0.
    coverage : ndarray, bool, H x W
        Pixels covered by geometry (the object and light markers).
    bad_pixels : tuple of BadPixels
        Per object (whose model produced them): pixels that are NaN, infinite
        or negative; empty when every pixel is a finite non-negative value.
        :meth:`bad_mask` gives where they are.
    """

    linear: np.ndarray
    coverage: np.ndarray
    bad_pixels: tuple[BadPixels, ...] = ()

    def rgb8(self, display: str = DEFAULT_DISPLAY) -> np.ndarray:
        """8-bit image of :attr:`linear` through the display transform ``display`` (sRGB by
        default; ``linear``: clamped to [0, 1], as the thesis): :func:`to_uint8`."""
        return to_uint8(self.linear, display)

    def bad_mask(self) -> np.ndarray:
        """``H x W`` bool: the pixels counted in :attr:`bad_pixels`."""
        return bad_pixel_mask(self.linear)

    @property
    def bad_count(self) -> int:
        """How many pixels are NaN, infinite or negative."""
        return sum(b.count for b in self.bad_pixels)


class _FloatTarget:
    """A float32 colour framebuffer as the renderer's pass, read back to NumPy."""

    def __init__(self, renderer) -> None:
        from vtkmodules.vtkRenderingOpenGL2 import (
            vtkFramebufferPass,
            vtkRenderStepsPass,
            vtkTextureObject,
        )

        self.pass_ = vtkFramebufferPass()
        self.pass_.SetColorFormat(vtkTextureObject.Float32)
        self.pass_.SetDelegatePass(vtkRenderStepsPass())
        renderer.SetPass(self.pass_)

    def read(self) -> np.ndarray:
        from vtkmodules.vtkCommonCore import VTK_FLOAT

        tex = self.pass_.GetColorTexture()
        w, h, c = tex.GetWidth(), tex.GetHeight(), tex.GetComponents()
        pbo = tex.Download()
        buf = np.empty(w * h * c, dtype=np.float32)
        pbo.Download1D(VTK_FLOAT, buf, buf.size, 1, 0)
        return buf.reshape(h, w, c)[::-1].copy()

    def release(self, window) -> None:
        self.pass_.ReleaseGraphicsResources(window)


class FloatWindow:
    """An off-screen window (EGL, multisampling off, black background) whose
    renderer draws into a float32 target; the base of the off-screen renderers.

    Parameters
    ----------
    size : (width, height)
        Framebuffer size in pixels.
    registry : Registry, optional
        Where model names are looked up (default: the process-wide registry).
    """

    def __init__(self, size: tuple[int, int] = (800, 600), registry=None) -> None:
        configure_vtk()
        import pyvista as pv

        self.size = (int(size[0]), int(size[1]))
        self.registry = registry if registry is not None else default_registry()
        self.plotter = pv.Plotter(off_screen=True, window_size=list(self.size), lighting=None)
        # Multisampling would dominate frame times and blur the float read-back.
        self.plotter.render_window.SetMultiSamples(0)
        self.plotter.set_background((0.0, 0.0, 0.0))
        self.renderer = self.plotter.renderer
        self.window = self.plotter.render_window
        self._float: _FloatTarget | None = None
        self._scene_pass = None  # the passes the scene needs (shadow maps), None: VTK's default
        self._to_window = False

    def _delegate(self, render_pass) -> None:
        """Render through ``render_pass`` (None: VTK's default steps), into the float target
        or, after :meth:`draw_to_window`, into the window's framebuffer."""
        from vtkmodules.vtkRenderingOpenGL2 import vtkRenderStepsPass

        self._scene_pass = render_pass
        if self._to_window:
            self.renderer.SetPass(render_pass)
        else:
            self._float.pass_.SetDelegatePass(
                render_pass if render_pass is not None else vtkRenderStepsPass()
            )

    def draw_to_window(self, on: bool = True) -> None:
        """Draw into the window's own 8-bit framebuffer, as the app's views do (True), or into
        the float target (False, the default; reading images back needs it). The float
        target's extra framebuffer and copy cost a few ms a frame (4.5-7.7 ms at 768 x 768 on
        llvmpipe, the example scenes): frame times of what the app draws are measured with this
        on."""
        if self._float is None or bool(on) == self._to_window:
            return
        self._to_window = bool(on)
        if self._to_window:
            self.renderer.SetPass(self._scene_pass)
        else:
            self.renderer.SetPass(self._float.pass_)
            self._delegate(self._scene_pass)

    def release_context(self) -> None:
        """Make no OpenGL context current on this thread.

        An EGL context left current after an off-screen frame keeps Qt's views in the same
        process from making theirs current ("QOpenGLWidget: Failed to make context current"),
        so every off-screen frame ends here; the next render makes it current again.
        """
        self.window.ReleaseCurrent()

    def read_target(self) -> np.ndarray:
        """The float target's last frame, H x W x 4 float32, row 0 at the top."""
        return self._float.read()

    def _use_float_target(self) -> None:
        """Render into the float32 target from now on (after the window's set-up)."""
        self._float = _FloatTarget(self.renderer)

    @property
    def device(self) -> str:
        """The OpenGL renderer string (e.g. ``llvmpipe (LLVM 15.0.6, 256 bits)``)."""
        caps = self.window.ReportCapabilities() or ""
        m = re.search(r"OpenGL renderer string:\s*(.+)", caps)
        return m.group(1).strip() if m else "unknown"

    def close(self) -> None:
        if self._float is not None:
            self._float.release(self.window)
            self._float = None
        self.plotter.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


class OffscreenRenderer(FloatWindow):
    """Renders :class:`~vislight.scene.document.Scene` documents off screen (float read-back).

    Every object is its own actor with its own
    :class:`~vislight.render.shading.ModelShader` (its own variant, specialised
    to its effect set, or the all-effects uber-shader); when the scene calls
    for shadows the float target renders through VTK's shadow-map passes. The
    app's views are the same :class:`~vislight.render.sceneview.SceneView`, so
    they show what this renders.

    Parameters
    ----------
    size : (width, height)
        Framebuffer size in pixels.
    registry : Registry, optional
        Where model names are looked up (default: the process-wide registry).
    """

    def __init__(self, size: tuple[int, int] = (800, 600), registry=None) -> None:
        super().__init__(size, registry)
        self.view = SceneView(self.plotter, install_pass=self._delegate, registry=self.registry)
        self._use_float_target()
        self.scene: Scene | None = None

    @property
    def shader(self) -> ModelShader | None:
        """The compared object's shader (the only object's, in a one-object scene)."""
        return self.view.shader

    @property
    def mesh(self) -> MeshData | None:
        return self.view.mesh

    @property
    def objects(self) -> list[ObjectView]:
        """Every object's actor, mesh and shader, in the document's order."""
        return list(self.view.objects)

    @property
    def shaders(self) -> list[ModelShader]:
        return self.view.shaders

    # ------------------------------------------------------------------
    def load(
        self,
        scene: Scene,
        all_effects: bool = False,
        markers: bool = False,
        side: str | None = None,
    ) -> None:
        """Set up ``scene``: every object, the lights, the background and the camera.

        ``all_effects`` renders with the all-effects uber-shader (for comparison
        with the specialised one); ``markers`` draws a sphere at each point and
        spot light; ``side`` renders an app session as that view shows it.
        Every input is validated before anything changes: on an error the
        previous scene stays as it was.
        """
        if side is not None:
            scene = scene.for_side(side)
        self.view.show(scene, all_effects=all_effects, markers=markers)
        self.scene = scene
        self.view.place_camera(scene.camera)

    def set_view(self, view: str, projection: str = "perspective") -> None:
        self.view.set_view(view, projection)

    # ------------------------------------------------------------------
    def render(self) -> RenderResult:
        """Render one frame and read it back. Raises
        :class:`~vislight.render.shading.ShaderCompileError` if the model's GLSL fails."""
        if self.shader is None:
            raise RuntimeError("nothing to render: call load(scene) first")
        if self._to_window:
            raise RuntimeError(
                "render() reads the float target back: call draw_to_window(False) first"
            )
        self.window.MakeCurrent()  # another window (a Qt view) may have made its own current
        with vtkerrors.collect() as messages:
            self.window.Render()
        for shader in self.view.shaders:
            try:
                shader.check_compile(messages)
            except Exception:
                shader.restore_last_good()
                raise
        rgba = self.read_target()
        rgb = np.ascontiguousarray(rgba[..., :3])
        mask = bad_pixel_mask(rgb)
        bad = self._attribute(rgb, mask) if mask.any() else ()
        self.release_context()
        return RenderResult(rgb, rgba[..., 3] > 0, bad)

    def _attribute(self, rgb: np.ndarray, mask: np.ndarray) -> tuple[BadPixels, ...]:
        """Which object's model produced the bad pixels ``mask`` of the frame ``rgb``.

        With several objects, each is rendered alone (only when a frame has bad
        pixels): a bad pixel belongs to the object whose own frame has it bad too.
        """
        objects = self.view.objects

        def name(ov) -> tuple[str, str]:
            model = ov.obj.model if isinstance(ov.obj.model, str) else ov.obj.model.name
            return ov.obj.name, model

        if len(objects) == 1:
            return (BadPixels.of(*name(objects[0]), rgb[mask]),)
        visible = [ov.actor.GetVisibility() for ov in objects]
        out, left = [], mask.copy()
        try:
            for k, ov in enumerate(objects):
                if not visible[k]:
                    continue
                for j, other in enumerate(objects):
                    other.actor.SetVisibility(visible[j] and j == k)
                self.window.Render()
                own = left & bad_pixel_mask(self.read_target()[..., :3])
                if own.any():
                    out.append(BadPixels.of(*name(ov), rgb[own]))
                    left &= ~own
        finally:
            for ov, v in zip(objects, visible):
                ov.actor.SetVisibility(v)
        if left.any():  # only in the whole frame (shadows): the scene's, not one object's
            out.append(BadPixels.of("(scene)", "(several)", rgb[left]))
        return tuple(out)

    def time_frames(self, frames: int) -> dict[str, Any]:
        """Render ``frames`` frames (after one warm-up) and time each one."""
        self.render()
        times = []
        for _ in range(max(1, int(frames))):
            t0 = time.perf_counter()
            self.window.Render()
            self.window.WaitForCompletion()
            times.append((time.perf_counter() - t0) * 1000.0)
        self.release_context()
        return {
            "ms_per_frame": statistics.median(times),
            "frames": len(times),
            "device": self.device,
        }

    def close(self) -> None:
        self.view.close()
        super().close()


def render_scene(scene: Scene, size: tuple[int, int] = (800, 600), registry=None) -> RenderResult:
    """Render one scene in a fresh off-screen renderer."""
    with OffscreenRenderer(size, registry) as r:
        r.load(scene)
        return r.render()
