"""Off-screen rendering: a scene in, a float image (and timings) out. No Qt.

On a machine without a display VTK renders through EGL (Mesa llvmpipe here).
The image is read back from a float32 framebuffer, so values are linear and
unclamped (see :class:`RenderResult`).
"""

from __future__ import annotations

import math
import os
import re
import statistics
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from . import vtkerrors
from .imageio import to_uint8
from .material import resolve_material
from .meshes import MeshData, get_mesh
from .models import default_registry
from .scene import Scene
from .shading import ModelShader, load_texture

__all__ = ["configure_vtk", "RenderResult", "OffscreenRenderer", "render_scene", "camera_for", "VIEW_ANGLE"]

#: Vertical field of view of the perspective camera, degrees.
VIEW_ANGLE = 30.0
#: Margin around the mesh's bounding sphere.
FIT_MARGIN = 1.1

_VIEW_DIRS = {
    "front": ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
    "side": ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    "top": ((0.0, 1.0, 0.0), (0.0, 0.0, -1.0)),
    "iso": ((1.0, 1.0, 1.0), (0.0, 1.0, 0.0)),
}


def configure_vtk() -> None:
    """Process-wide VTK set-up: off-screen windows through EGL, errors captured.

    ``VTK_DEFAULT_OPENGL_WINDOW`` set in the environment takes precedence.
    (Qt views create their own window class and are not affected.)
    """
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    vtkerrors.install()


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
    """

    linear: np.ndarray
    coverage: np.ndarray

    def rgb8(self) -> np.ndarray:
        """8-bit image: linear values clamped to [0, 1] (no gamma, as the thesis)."""
        return to_uint8(self.linear)


def camera_for(view: str, projection: str, centre: Sequence[float], radius: float) -> dict[str, Any]:
    """Camera position, focal point, up vector and zoom that frame a bounding sphere."""
    d, up = _VIEW_DIRS[view]
    d = np.asarray(d) / np.linalg.norm(d)
    r = max(float(radius), 1e-12) * FIT_MARGIN
    dist = r / math.sin(math.radians(VIEW_ANGLE / 2))
    return {
        "position": tuple(np.asarray(centre) + d * dist),
        "focal_point": tuple(centre),
        "up": up,
        "parallel": projection == "ortho",
        "parallel_scale": r,
        "distance": dist,
    }


class _FloatTarget:
    """A float32 colour framebuffer as the renderer's pass, read back to NumPy."""

    def __init__(self, renderer) -> None:
        from vtkmodules.vtkRenderingOpenGL2 import vtkFramebufferPass, vtkRenderStepsPass, vtkTextureObject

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


class OffscreenRenderer:
    """Renders :class:`Scene` objects off screen.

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
        # VTK drops normals from the shader when no light is on: keep one
        # headlight switched on; vislight's own code does the lighting.
        self.plotter.add_light(pv.Light(light_type="headlight"))
        self.window = self.plotter.render_window
        self._float = _FloatTarget(self.renderer)
        self.shader: ModelShader | None = None
        self.mesh: MeshData | None = None
        self.scene: Scene | None = None
        self._actor = None
        self._markers: list = []
        self._mesh_key: str | None = None
        self.centre = np.zeros(3)
        self.radius = 1.0

    # ------------------------------------------------------------------
    def load(self, scene: Scene) -> None:
        """Set up ``scene`` (mesh, model, lights, textures, camera)."""
        import pyvista as pv
        from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper

        model = self.registry.get(scene.model)
        params = model.resolve(scene.params)  # validate before touching the scene
        mesh_key = str(scene.mesh)
        if mesh_key != self._mesh_key:
            mesh = get_mesh(scene.mesh)
            if self._actor is not None:
                self.renderer.RemoveActor(self._actor)
            if self.shader is not None:
                self.shader.detach()
                self.shader = None
            mapper = vtkPolyDataMapper()
            mapper.SetInputData(mesh.poly)
            mapper.ScalarVisibilityOff()
            actor = vtkActor()
            actor.SetMapper(mapper)
            actor.GetProperty().SetInterpolationToPhong()
            self.renderer.AddActor(actor)
            self._actor, self.mesh, self._mesh_key = actor, mesh, mesh_key
            pts = np.asarray(mesh.poly.points)
            lo, hi = pts.min(axis=0), pts.max(axis=0)
            self.centre = (lo + hi) / 2
            self.radius = float(np.max(np.linalg.norm(pts - self.centre, axis=1))) or 1.0
        lights = [l.resolved(self.centre, self.radius) for l in scene.lights]
        textures = {
            "diffuse": self._texture(scene.diffuse_texture, "diffuse"),
            "specular": self._texture(scene.specular_texture, "specular"),
        }
        if self.shader is None:
            self.shader = ModelShader(self._actor, self.renderer, model, params, scene.material,
                                      lights, scene.ambient, textures)
        else:
            if self.shader.model is not model:
                self.shader.set_model(model, params, keep_values=False)
            else:
                self.shader.set_params(**params)
            self.shader.set_material(**resolve_material(scene.material))
            self.shader.set_ambient(scene.ambient)
            self.shader.set_textures(textures["diffuse"], textures["specular"])
            self.shader.set_lights(lights)
        for m in self._markers:
            self.renderer.RemoveActor(m)
        self._markers = []
        if scene.light_markers:
            for light in lights:
                if light.positional:
                    colour = np.asarray(light.color, dtype=float)
                    colour = colour / colour.max() if colour.max() > 0 else colour
                    sphere = pv.Sphere(radius=0.04 * self.radius, center=light.position)
                    marker = self.plotter.add_mesh(sphere, color=colour, lighting=False, pickable=False)
                    self._markers.append(marker)
        self.scene = scene
        self.set_view(scene.view, scene.projection)

    def _texture(self, spec, role: str):
        if spec is None:
            return None
        if spec == "auto":
            path = self.mesh.textures.get(role) if self.mesh else None
            return load_texture(path) if path else None
        p = Path(spec)
        if not p.is_file():
            raise FileNotFoundError(f"cannot read {role} texture {str(p)!r}: no such file")
        return load_texture(p)

    def set_view(self, view: str, projection: str = "perspective") -> None:
        cam = camera_for(view, projection, self.centre, self.radius)
        c = self.renderer.GetActiveCamera()
        c.SetFocalPoint(*cam["focal_point"])
        c.SetPosition(*cam["position"])
        c.SetViewUp(*cam["up"])
        c.SetViewAngle(VIEW_ANGLE)
        c.SetParallelProjection(cam["parallel"])
        c.SetParallelScale(cam["parallel_scale"])
        c.SetClippingRange(cam["distance"] - self.radius * 1.5, cam["distance"] + self.radius * 1.5)
        self.renderer.ResetCameraClippingRange()

    # ------------------------------------------------------------------
    def render(self) -> RenderResult:
        """Render one frame and read it back. Raises
        :class:`~vislight.shading.ShaderCompileError` if the model's GLSL fails."""
        if self.shader is None:
            raise RuntimeError("nothing to render: call load(scene) first")
        with vtkerrors.collect() as messages:
            self.window.Render()
        try:
            self.shader.check_compile(messages)
        except Exception:
            self.shader.restore_last_good()
            raise
        rgba = self._float.read()
        return RenderResult(np.ascontiguousarray(rgba[..., :3]), rgba[..., 3] > 0)

    def time_frames(self, frames: int) -> dict[str, Any]:
        """Render ``frames`` frames (after one warm-up) and time each one."""
        self.render()
        times = []
        for _ in range(max(1, int(frames))):
            t0 = time.perf_counter()
            self.window.Render()
            self.window.WaitForCompletion()
            times.append((time.perf_counter() - t0) * 1000.0)
        return {
            "ms_per_frame": statistics.median(times),
            "frames": len(times),
            "device": self.device,
        }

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
        if self.shader is not None:
            self.shader.detach()
            self.shader = None
        self.plotter.close()

    def __enter__(self) -> "OffscreenRenderer":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def render_scene(scene: Scene, size: tuple[int, int] = (800, 600), registry=None) -> RenderResult:
    """Render one scene in a fresh off-screen renderer."""
    with OffscreenRenderer(size, registry) as r:
        r.load(scene)
        return r.render()
