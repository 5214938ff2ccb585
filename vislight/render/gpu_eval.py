"""Evaluate a model's GLSL on the GPU for arbitrary, exact ``(n, l, v)`` triples. No Qt.

Rendering a mesh only reaches the directions its geometry and camera happen to
produce, through interpolated normals. :class:`GPUEvaluator` instead feeds the
model's composed ``vl_diffuse`` / ``vl_specular`` (the same prelude and
snippets :func:`vislight.shaders.compose.compose` gives VTK's fragment shader) the
float32 vectors you choose, one per pixel, and reads the results back from a
float32 framebuffer:

* every sample is a one-pixel quad of an orthographic view in which world
  units are pixels, so each pixel centre is covered by exactly one quad;
* ``n``, ``l`` and ``v`` are per-vertex attributes (float32, exact), passed to
  the fragment shader as ``flat`` varyings (no interpolation);
* the fragment writes ``vec4(D, S, 0, 1)``: alpha 1 marks a covered sample.

The inputs are used as given (not normalised): pass unit vectors rounded to
float32 and evaluate the NumPy reference on the same rounded values.
"""

from __future__ import annotations

import hashlib
import re
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from vislight.models.base import LightingModel
from vislight.models.sampling import SAMPLING_GLSL
from vislight.render import vtkerrors
from vislight.render.environment import ModelTextures
from vislight.render.offscreen import FloatWindow
from vislight.render.shading import ShaderCompileError, set_uniform
from vislight.shaders.compose import compose, parse_compile_log

__all__ = ["GPUEvaluator", "TERM_EXPRESSIONS"]

#: Quad meshes (one per render of up to ``size`` samples) kept for inputs evaluated again.
QUAD_CACHE = 4
#: GLSL expressions of the two terms, in the order of :meth:`GPUEvaluator.evaluate`'s result.
TERM_EXPRESSIONS = {"diffuse": "vl_diffuse(n, l, v)", "specular": "vl_specular(n, l, v)"}

_VS_DEC = """//VTK::Normal::Dec
in vec3 vl_in_n;
in vec3 vl_in_l;
in vec3 vl_in_v;
flat out vec3 vl_n_vs;
flat out vec3 vl_l_vs;
flat out vec3 vl_v_vs;
"""
_VS_IMPL = """//VTK::Normal::Impl
  vl_n_vs = vl_in_n;
  vl_l_vs = vl_in_l;
  vl_v_vs = vl_in_v;
"""
_FS_IN = "flat in vec3 vl_n_vs;\nflat in vec3 vl_l_vs;\nflat in vec3 vl_v_vs;\n"


class GPUEvaluator(FloatWindow):
    """Runs composed model GLSL on exact inputs, ``width x height`` samples per render.

    Parameters
    ----------
    size : (width, height)
        Framebuffer size: the number of samples evaluated by one render.
    registry : Registry, optional
        Where model names are looked up (default: the process-wide registry).

    Examples
    --------
    >>> with GPUEvaluator() as gpu:                        # doctest: +SKIP
    ...     d, s = gpu.evaluate(Phong, n, l, v, {"shininess": 64.0})
    """

    def __init__(self, size: tuple[int, int] = (64, 64), registry=None) -> None:
        import pyvista as pv

        super().__init__(size, registry)
        self.plotter.add_light(pv.Light(light_type="headlight"))
        self._use_float_target()
        w, h = self.size
        cam = self.renderer.GetActiveCamera()
        cam.ParallelProjectionOn()
        cam.SetFocalPoint(w / 2.0, h / 2.0, 0.0)
        cam.SetPosition(w / 2.0, h / 2.0, 1.0)
        cam.SetViewUp(0.0, 1.0, 0.0)
        cam.SetParallelScale(h / 2.0)
        cam.SetClippingRange(0.1, 10.0)
        self._actors: dict[
            tuple, tuple[Any, Any, Any]
        ] = {}  # key -> (actor, mapper, composed shader)
        self._shown = None
        self.renders = 0
        self._textures = ModelTextures()  # the models' own textures (one per sampler)
        self._poly_cache: OrderedDict[bytes, tuple[Any, np.ndarray, np.ndarray]] = OrderedDict()

    @property
    def capacity(self) -> int:
        """Samples per render."""
        return self.size[0] * self.size[1]

    @property
    def device(self) -> str:
        """The OpenGL renderer string."""
        caps = self.window.ReportCapabilities() or ""
        m = re.search(r"OpenGL renderer string:\s*(.+)", caps)
        return m.group(1).strip() if m else "unknown"

    # ------------------------------------------------------------------
    def _model(self, model) -> type[LightingModel]:
        return self.registry.get(model) if isinstance(model, str) else model

    def _actor(self, model: type[LightingModel], exprs: tuple[str, ...]):
        key = (model, exprs)
        sampled = any("vl_sample" in e or "vl_smp_" in e for e in exprs)
        if key in self._actors:
            return self._actors[key]
        from vtkmodules.vtkRenderingCore import vtkActor
        from vtkmodules.vtkRenderingOpenGL2 import vtkOpenGLPolyDataMapper

        shader = compose(model, [])
        mapper = vtkOpenGLPolyDataMapper()
        mapper.ScalarVisibilityOff()
        for attr, array in (("vl_in_n", "vl_n"), ("vl_in_l", "vl_l"), ("vl_in_v", "vl_v")):
            mapper.MapDataArrayToVertexAttribute(attr, array, 0, -1)  # 0: FIELD_ASSOCIATION_POINTS
        actor = vtkActor()
        actor.SetMapper(mapper)
        sp = actor.GetShaderProperty()
        sp.AddVertexShaderReplacement("//VTK::Normal::Dec", True, _VS_DEC, False)
        sp.AddVertexShaderReplacement("//VTK::Normal::Impl", True, _VS_IMPL, False)
        dec = shader.declarations
        if sampled and model.sampling is not None:  # the model's sampling routine and helpers
            dec += "\n" + SAMPLING_GLSL + model.sampling.glsl
        sp.AddFragmentShaderReplacement("//VTK::Light::Dec", True, _FS_IN + dec, False)
        channels = list(exprs) + ["0.0"] * (3 - len(exprs))
        # The tangent frame along y, as LightingModel.evaluate's default (for models that need it).
        frame = "  vl_t = vl_tangent(n, vec3(0.0, 1.0, 0.0));\n  vl_b = cross(n, vl_t);\n"
        impl = (
            "  vec3 n = vl_n_vs;\n  vec3 l = vl_l_vs;\n  vec3 v = vl_v_vs;\n"
            + frame
            + f"  gl_FragData[0] = vec4({channels[0]}, {channels[1]}, {channels[2]}, 1.0);\n"
        )
        sp.AddFragmentShaderReplacement("//VTK::Light::Impl", True, impl, False)
        if shader.texture_code:  # the model's own tables: readers after VTK's samplers
            sp.AddFragmentShaderReplacement(
                "//VTK::TCoord::Dec", True, "//VTK::TCoord::Dec\n" + shader.texture_code, False
            )
            sp.AddFragmentShaderReplacement("//VTK::TCoord::Impl", True, "", False)
        self._actors[key] = (actor, mapper, shader)
        return self._actors[key]

    def _show(self, actor) -> None:
        if self._shown is not actor:
            if self._shown is not None:
                self.renderer.RemoveActor(self._shown)
            self.renderer.AddActor(actor)
            self._shown = actor

    def _cached_quads(self, n: np.ndarray, l: np.ndarray, v: np.ndarray):
        """:meth:`_quads`, the same object for the same inputs as one of the last few calls
        (the hard-case checks evaluate one set of directions under every parameter setting)."""
        digest = hashlib.blake2b(digest_size=16)
        for a in (n, l, v):
            digest.update(str(a.shape).encode())
            digest.update(np.ascontiguousarray(a, dtype=np.float32).tobytes())
        key = digest.digest()
        if key in self._poly_cache:
            self._poly_cache.move_to_end(key)
            return self._poly_cache[key]
        made = self._quads(n, l, v)
        self._poly_cache[key] = made
        while len(self._poly_cache) > QUAD_CACHE:
            self._poly_cache.popitem(last=False)
        return made

    def _quads(self, n: np.ndarray, l: np.ndarray, v: np.ndarray):
        import pyvista as pv

        w, _ = self.size
        k = len(n)
        i = np.arange(k)
        x, y = (i % w).astype(np.float64), (i // w).astype(np.float64)
        corners = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
        pts = np.zeros((k, 4, 3))
        pts[:, :, 0] = x[:, None] + corners[:, 0]
        pts[:, :, 1] = y[:, None] + corners[:, 1]
        base = 4 * i[:, None]
        faces = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]], axis=1).reshape(-1, 3)
        poly = pv.PolyData.from_regular_faces(pts.reshape(-1, 3), faces)
        for name, a in (("vl_n", n), ("vl_l", l), ("vl_v", v)):
            poly.point_data[name] = np.repeat(a, 4, axis=0)
        return poly, x.astype(int), y.astype(int)

    # ------------------------------------------------------------------
    def run(
        self,
        model,
        n,
        l,
        v,
        values: Mapping[str, Any] | None = None,
        exprs: Sequence[str] = ("vl_diffuse(n, l, v)",),
    ) -> np.ndarray:
        """Evaluate up to three GLSL float expressions of ``n``, ``l``, ``v``.

        Parameters
        ----------
        model : LightingModel subclass or name
            Its composed prelude, snippets and parameter uniforms are in scope.
        n, l, v : array_like (..., 3)
            Inputs, broadcast together and rounded to float32.
        values : mapping, optional
            Parameter values (validated; defaults fill the rest).
        exprs : sequence of str
            GLSL expressions (``"vl_specular(n, l, v)"``, ``"n.x"``...). Expressions that call
            the model's sampling routine (``vl_sample(n, v, l.xy).x``, ``vl_sample_pdf(n, v,
            l)``) get its GLSL and :data:`vislight.models.sampling.SAMPLING_GLSL` in scope.

        Returns
        -------
        ndarray (..., len(exprs)), float64 holding the GPU's float32 results.

        Raises
        ------
        ShaderCompileError
            If the composed code does not compile.
        """
        model = self._model(model)
        exprs = tuple(exprs)
        if not 1 <= len(exprs) <= 3:
            raise ValueError("between one and three expressions")
        p = model.resolve(values)
        compiled = model.specialise(p)  # the variant of a specialised choice (its code alone)
        n, l, v = (np.asarray(a, dtype=np.float32) for a in (n, l, v))
        shape = np.broadcast_shapes(n.shape, l.shape, v.shape)
        if shape[-1:] != (3,):
            raise ValueError(f"n, l, v must have shape (..., 3), got {shape}")
        flat = [np.ascontiguousarray(np.broadcast_to(a, shape).reshape(-1, 3)) for a in (n, l, v)]
        total = flat[0].shape[0]
        actor, mapper, shader = self._actor(compiled, exprs)
        self._show(actor)
        uniforms = actor.GetShaderProperty().GetFragmentCustomUniforms()
        for prm in model.all_params():
            if prm.name not in model.variant_params:  # compiled in, no uniform
                set_uniform(uniforms, prm.uniform, prm.glsl_value(p[prm.name]))
        for name, data in model.data_arrays(p).items():  # the model's own data arrays
            set_uniform(uniforms, name, data)
        for name, tex in self._textures.textures(model, p).items():  # the model's own
            if actor.GetProperty().GetTexture(name) is not tex:
                actor.GetProperty().SetTexture(name, tex)
        out = np.empty((total, len(exprs)))
        h = self.size[1]
        for start in range(0, max(total, 1), self.capacity):
            stop = min(start + self.capacity, total)
            if stop <= start:
                break
            poly, x, y = self._cached_quads(*(a[start:stop] for a in flat))
            mapper.SetInputData(poly)
            with vtkerrors.collect() as messages:
                self.window.Render()
            self.renders += 1
            log = "\n".join(m for m in messages if vtkerrors.is_shader_error(m))
            if log:
                raise ShaderCompileError(model.name, parse_compile_log(log, shader), log)
            rgba = self.read_target()  # row 0 at the top
            self.release_context()
            px = rgba[h - 1 - y, x]
            if not np.all(px[:, 3] == 1.0):
                raise RuntimeError(
                    f"GPU evaluator: {int(np.sum(px[:, 3] != 1.0))} samples were not rasterised"
                )
            out[start:stop] = px[:, : len(exprs)]
        return out.reshape(shape[:-1] + (len(exprs),))

    def evaluate(
        self, model, n, l, v, values: Mapping[str, Any] | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(D, S)`` of ``model`` on the GPU, zeros for a term it does not supply
        (the twin of :meth:`LightingModel.evaluate`)."""
        model = self._model(model)
        terms = model.supplied_terms()
        res = self.run(model, n, l, v, values, [TERM_EXPRESSIONS[t] for t in terms])
        zeros = np.zeros(res.shape[:-1])
        d = res[..., terms.index("diffuse")] if "diffuse" in terms else zeros
        s = res[..., terms.index("specular")] if "specular" in terms else zeros
        return d, s

    # ------------------------------------------------------------------
    def close(self) -> None:
        self._actors.clear()
        self._poly_cache.clear()
        super().close()
