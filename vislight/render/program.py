"""The full fragment-shader source VTK compiles for an object: after vislight's replacements and
VTK's own (its lights, textures, normals), as its ``vtkShaderProgram`` holds it.

The source is taken from the mapper's ``UpdateShaderEvent`` (its call data is the program
bound for the frame), so it is the program of the actor's own pass, not of a framebuffer pass
drawn after it. :func:`vislight.shaders.spirv.count_ops` counts its instructions.
"""

from __future__ import annotations

from typing import Any

__all__ = ["fragment_source"]


def fragment_source(renderer: Any, index: int = 0) -> str:
    """The fragment shader of object ``index`` in one frame rendered by ``renderer``.

    Parameters
    ----------
    renderer : OffscreenRenderer
        A loaded :class:`~vislight.render.offscreen.OffscreenRenderer` (any renderer whose
        ``view`` is a :class:`~vislight.render.sceneview.SceneView` and ``render()`` draws).
    index : int
        The object (in the view's order).

    Returns
    -------
    str
        The source, ``#version`` line included.
    """
    from vtkmodules.util.misc import calldata_type
    from vtkmodules.vtkCommonCore import VTK_OBJECT, vtkCommand

    got: list[str] = []

    @calldata_type(VTK_OBJECT)
    def on_update(_obj, _event, program) -> None:
        if program is not None:
            got.append(program.GetFragmentShader().GetSource())

    mapper = renderer.view.objects[index].actor.GetMapper()
    tag = mapper.AddObserver(vtkCommand.UpdateShaderEvent, on_update)
    try:
        renderer.render()
    finally:
        mapper.RemoveObserver(tag)
    if not got:
        raise RuntimeError("the object's program was not bound in the frame (is it visible?)")
    return got[-1]
