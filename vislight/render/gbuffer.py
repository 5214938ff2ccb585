"""What every pixel of an off-screen frame sees: its normal and position in view coordinates.

:func:`surface_buffers` renders the compared object of an
:class:`~vislight.render.offscreen.OffscreenRenderer` twice more with its fragment
code replaced, writing the values vislight's shading glue starts from (the
normal ``vl_n`` after VTK's normal code, the position ``vertexVC``) into the float
target, then puts the object's own shader back. The pixels are the renderer's own,
so a reference computed from them (:mod:`vislight.reference.exact`) lines up with
every model's frame exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vislight.render import vtkerrors
from vislight.render.shading import matrix_array

__all__ = ["SurfaceBuffers", "surface_buffers"]

_NORMAL = (
    "  vec3 vl_n = dot(normalVCVSOutput, normalVCVSOutput) > 0.5 ? normalVCVSOutput : "
    "vec3(0.0, 0.0, 1.0);\n  gl_FragData[0] = vec4(vl_n, 1.0);\n"
)
_POSITION = "  gl_FragData[0] = vec4(vertexVC.xyz, 1.0);\n"


@dataclass
class SurfaceBuffers:
    """Per-pixel geometry of one frame, row 0 at the top.

    Attributes
    ----------
    normal, position : ndarray (H, W, 3) float32
        The unit normal and the position in view coordinates (the camera at the
        origin looking down -z), as the fragment shader sees them.
    coverage : ndarray (H, W) bool
        Pixels the object covers.
    view_matrix : ndarray (4, 4)
        The camera's world-to-view transform.
    parallel : bool
        Orthographic projection (``v = (0, 0, 1)``), else ``v = -position / |position|``.
    """

    normal: np.ndarray
    position: np.ndarray
    coverage: np.ndarray
    view_matrix: np.ndarray
    parallel: bool

    def view_vectors(self) -> np.ndarray:
        """``v`` towards the viewer at every pixel, as the glue computes it."""
        if self.parallel:
            return np.broadcast_to(np.array([0.0, 0.0, 1.0]), self.position.shape)
        p = -self.position.astype(np.float64)
        return p / np.maximum(np.linalg.norm(p, axis=-1, keepdims=True), 1e-30)


def _frame(renderer, actor, code: str) -> np.ndarray:
    sp = actor.GetShaderProperty()
    sp.ClearAllFragmentShaderReplacements()
    sp.AddFragmentShaderReplacement("//VTK::Light::Dec", True, "//VTK::Light::Dec", False)
    sp.AddFragmentShaderReplacement("//VTK::Light::Impl", True, code, False)
    # VTK multiplies the colour by the actor's first texture (a model's own table, say): not
    # a normal's or a position's
    sp.AddFragmentShaderReplacement("//VTK::TCoord::Impl", True, "", False)
    with vtkerrors.collect():
        renderer.window.Render()
    rgba = renderer.read_target()
    renderer.release_context()
    return rgba


def surface_buffers(renderer) -> SurfaceBuffers:
    """The compared object's normals and positions at every pixel of ``renderer``'s frame.

    ``renderer`` is an :class:`~vislight.render.offscreen.OffscreenRenderer` with a scene
    loaded; its other objects and markers are hidden for these two frames, and the
    object's shader is put back afterwards.
    """
    view = renderer.view
    subject = view.subject
    if subject is None:
        raise RuntimeError("nothing to render: call load(scene) first")
    actor = subject.actor
    hidden = []
    for a in renderer.renderer.GetActors():
        if a is not actor and a.GetVisibility():
            a.VisibilityOff()
            hidden.append(a)
    try:
        normal = _frame(renderer, actor, _NORMAL)
        position = _frame(renderer, actor, _POSITION)
    finally:
        for a in hidden:
            a.VisibilityOn()
        subject.shader.reinstall()
    cam = renderer.renderer.GetActiveCamera()
    return SurfaceBuffers(
        normal=np.ascontiguousarray(normal[..., :3]),
        position=np.ascontiguousarray(position[..., :3]),
        coverage=normal[..., 3] > 0,
        view_matrix=matrix_array(cam.GetViewTransformMatrix()),
        parallel=bool(cam.GetParallelProjection()),
    )
