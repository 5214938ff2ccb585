"""Run a lighting model on a VTK actor through fragment-shader replacements.

:class:`ModelShader` owns the replacements and the custom uniforms of one
actor. Values (model parameters, material, light colours and positions) are
uploaded as uniforms and never recompile; the program changes only when the
variant (the object's effect set, :mod:`vislight.shaders.effects`) changes: model,
a specialised choice (:meth:`~vislight.models.base.LightingModel.specialise`: the
microfacet model's terms), number or kind of lights, attenuation, presence of a texture,
and ``ks`` moving between 0 and a positive value.
Camera-dependent uniforms are refreshed from the renderer's ``StartEvent``,
so they are right for every render, interactive or not.

A GLSL error does not raise inside VTK; :func:`vislight.render.vtkerrors.collect`
captures the log and :meth:`ModelShader.check_compile` turns it into a
:class:`ShaderCompileError` mapped to the snippet's own lines, after which the
last good variant is restored.

Compiled programs are cached: VTK's shader cache (one per render window)
keeps every program it has compiled, keyed by its source, so switching back
to a variant already rendered binds its program again without compiling it.
:attr:`ModelShader.compile_count` counts only the switches that do compile.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from vislight.models.base import LightingModel
from vislight.render import vtkerrors
from vislight.render.environment import ENV_TEXTURE_SAMPLERS, EnvironmentShading, ModelTextures
from vislight.scene.images import image_problem
from vislight.scene.lights import Light
from vislight.scene.material import resolve_material
from vislight.shaders.compose import (
    NORMAL_SAMPLER,
    SHADOW_GUARD,
    SHADOW_TAIL,
    TANGENT_VS_DEC,
    TANGENT_VS_IMPL,
    ComposedShader,
    camera_uniform_values,
    compose_effects,
    derive,
    display_stage,
    parse_compile_log,
    uniform_values,
)
from vislight.shaders.display import DEFAULT_DISPLAY, display_code

__all__ = ["ModelShader", "ShaderCompileError", "TextureError", "load_texture"]


class ShaderCompileError(RuntimeError):
    """The composed GLSL of a model does not compile."""

    def __init__(self, model: str, entries: list[str], log: str = "") -> None:
        self.model = model
        self.entries = entries
        self.log = log
        detail = "\n  ".join(entries) if entries else (log.strip().splitlines() or ["(no log)"])[-1]
        super().__init__(f"GLSL of model {model!r} does not compile:\n  {detail}")


class TextureError(ValueError):
    """An image file cannot be used as a texture."""


def load_texture(path, role: str = "") -> Any:
    """A ``vtkTexture`` from an image file (PNG, JPEG...), repeat-wrapped, mipmapped.

    Raises :class:`TextureError` (one line: the role, the file and why) for a file
    that is not an image VTK reads.
    """
    import pyvista as pv
    from vtkmodules.vtkIOImage import vtkImageReader2Factory

    what = f"{role} texture" if role else "texture"
    problem = image_problem(path)
    if problem is None:
        # VTK's reader itself (not pyvista's read_texture, which logs VTK's errors and warns):
        # its errors come to vislight's output window, and a damaged file is refused.
        reader = vtkImageReader2Factory.CreateImageReader2(str(path))
        if reader is None:
            problem = "VTK has no reader for it"
        else:
            reader.SetFileName(str(path))
            with vtkerrors.collect() as messages:
                reader.Update()
            image = pv.wrap(reader.GetOutput())
            if messages or image is None or image.n_points < 1:
                problem = "VTK cannot read it (a damaged or truncated image?)"
    if problem is not None:
        raise TextureError(f"cannot use {str(path)!r} as the {what}: {problem}")
    tex = pv.Texture(image)
    tex.SetInterpolate(True)
    tex.SetRepeat(True)
    tex.SetMipmap(True)
    return tex


def matrix_array(m) -> np.ndarray:
    """A ``vtkMatrix4x4`` as a 4 x 4 NumPy array."""
    return np.array([[m.GetElement(r, c) for c in range(4)] for r in range(4)])


def set_uniform(uniforms, name: str, value: Any) -> None:
    """Set one custom uniform: a float, an int (or bool), an ``(r, g, b)`` tuple, a 1-D array
    (``float[N]``: a model's data array), a ``(3, 3)`` one (``mat3``: the tangents' matrix) or
    an ``(N, 4, 4)`` one (``mat4[N]``, each matrix column by column: a light loop's array)."""
    if isinstance(value, np.ndarray) and value.shape == (3, 3):  # a mat3, column by column
        uniforms.SetUniformMatrix3x3(name, np.asarray(value, np.float32).T.ravel().tolist())
    elif isinstance(value, np.ndarray) and value.ndim == 3:
        a = np.ascontiguousarray(value, dtype=np.float32)
        uniforms.SetUniformMatrix4x4v(name, int(a.shape[0]), a.ravel().tolist())
    elif isinstance(value, np.ndarray):
        a = np.ascontiguousarray(value, dtype=np.float32).ravel()
        uniforms.SetUniform1fv(name, int(a.size), a.tolist())
    elif isinstance(value, tuple) and len(value) == 2:
        uniforms.SetUniform2f(name, list(value))
    elif isinstance(value, tuple):
        uniforms.SetUniform3f(name, list(value))
    elif isinstance(value, (bool, int, np.integer)):
        uniforms.SetUniformi(name, int(value))
    else:
        uniforms.SetUniformf(name, float(value))


_WHITE: list = []


def install_replacements(
    shader_property,
    declarations: str,
    implementation: str,
    vtk_shadows: bool,
    texture_code: str = "",
) -> None:
    """Put vislight's declarations and implementation in place of VTK's light code.

    With ``vtk_shadows`` the program also runs in VTK's shadow-map passes:
    the baking pass writes depth after VTK's own light code, so that code
    stays behind vislight's, compiled only where the shadow lookup is absent
    (:data:`~vislight.shaders.compose.SHADOW_TAIL`); in the shadow pass
    (:data:`~vislight.shaders.compose.SHADOW_GUARD` defines ``VL_SHADOWS``) VTK's
    light code and shadow factors are compiled out and vislight looks the
    maps up itself. ``texture_code`` (the model's texture readers,
    :func:`vislight.shaders.compose.texture_code`) goes after VTK's sampler declarations.
    """
    sp = shader_property
    sp.AddFragmentShaderReplacement("//VTK::Light::Dec", True, declarations, False)
    if texture_code:  # after VTK's sampler declarations (the prototypes are in declarations)
        sp.AddFragmentShaderReplacement(
            "//VTK::TCoord::Dec", True, "//VTK::TCoord::Dec\n" + texture_code, False
        )
    if vtk_shadows:
        sp.AddFragmentShaderReplacement(
            "//VTK::Light::Impl", True, implementation + SHADOW_TAIL, False
        )
        sp.AddFragmentShaderReplacement(SHADOW_GUARD[0], False, SHADOW_GUARD[1], False)
    else:
        sp.AddFragmentShaderReplacement("//VTK::Light::Impl", True, implementation, False)


#: ``ModelShader.update(environment=_KEEP)``: leave the environment as it is.
_KEEP: Any = object()


def _white_texture() -> Any:
    """A 1x1 white ``vtkTexture`` (bound where the uber-shader's sampler has no texture)."""
    if not _WHITE:
        import pyvista as pv

        _WHITE.append(pv.numpy_to_texture(np.full((1, 1, 3), 255, dtype=np.uint8)))
    return _WHITE[0]


class ModelShader(EnvironmentShading):
    """Shades one actor with one lighting model.

    Parameters
    ----------
    actor : vtkActor
        The actor; its mapper's polydata needs point normals (and texture
        coordinates when a texture is used).
    renderer : vtkRenderer
        The renderer whose camera the actor is seen through.
    model : LightingModel subclass
    params, material : mapping, optional
        Parameter and material values (validated; defaults fill the rest).
    lights : sequence of Light
        Already resolved (positions and spot directions set).
    ambient : float or (r, g, b)
        Ambient light ``Ia``.
    textures : mapping, optional
        ``{"diffuse": vtkTexture, "specular": vtkTexture, "normal": vtkTexture}``;
        any may be missing. A normal map needs texture coordinates on the mesh.
    all_effects : bool
        Use the all-effects uber-shader instead of the shader specialised to
        the effect set (:mod:`vislight.shaders.effects`).
    shadow_lights : sequence of int
        Lights whose shadows are rendered (the renderer must run VTK's
        shadow-map pass with matching VTK lights, see
        :class:`vislight.render.sceneview.SceneView`).

    Attributes
    ----------
    shader : ComposedShader
        The composed code of the current variant.
    variant_count : int
        How many times the variant changed (construction included): every
        switch of the fragment-shader replacements to a different
        :class:`~vislight.shaders.effects.ShaderKey`, and every
        :meth:`restore_last_good`.
    compile_count : int
        How many of those switches compile a program: the switches to a
        variant this shader has not rendered before. Returning to a variant
        already rendered (and not reported as failing by
        :meth:`check_compile`) reuses the program in VTK's shader cache and
        does not count. A variant replaced before it was ever rendered is
        counted although VTK never compiled it (the count errs on the high
        side, never the low).

    Notes
    -----
    The variant follows the effect set: the specular term is compiled only
    when ``ks > 0``, so a material change that moves ``ks`` from 0 to a
    positive value (or back) changes the variant; other value changes never
    do. A variant is recorded as compiled when a render starts with it (the
    renderer's ``StartEvent``, with the actor visible), and forgotten again
    when :meth:`check_compile` finds that it failed, so that trying it again
    counts as a compile (VTK does retry it).
    """

    def __init__(
        self,
        actor,
        renderer,
        model: type[LightingModel],
        params=None,
        material=None,
        lights: Sequence[Light] = (),
        ambient: Any = 0.1,
        textures: Mapping[str, Any] | None = None,
        all_effects: bool = False,
        shadow_lights: Sequence[int] = (),
        display: bool = False,
        environment=None,
        env_textures: Mapping[str, Any] | None = None,
    ):
        self.actor = actor
        self._init_environment(environment, env_textures)
        self.display = bool(display)
        #: The display stage's exposure, whether clipped pixels are marked and the display
        #: transform (``display``; one of :data:`vislight.shaders.display.DISPLAY_TRANSFORMS`).
        self.exposure = 1.0
        self.mark_clipped = False
        self.transform = DEFAULT_DISPLAY
        self.renderer = renderer
        self.model = model
        self.params = model.resolve(params)
        self.material = resolve_material(material)
        self.lights: list[Light] = list(lights)
        self.ambient = ambient
        self.textures: dict[str, Any] = {k: v for k, v in (textures or {}).items() if v is not None}
        self.all_effects = bool(all_effects)
        self.shadow_lights: tuple[int, ...] = tuple(shadow_lights)
        self.shader: ComposedShader | None = None
        # (model, params, lights, textures) of the last variant that compiled
        self._good: tuple | None = None
        #: The key of the last variant :meth:`check_compile` found compiled (None: none yet).
        self.good_key = None
        # ShaderKeys rendered by this shader (compiled in VTK's shader cache)
        self._rendered: set = set()
        self.compile_count = 0
        self.variant_count = 0
        self._observer = renderer.AddObserver("StartEvent", self._on_start)
        # samplers of models' own textures bound on the actor (removed when another model shows)
        self._own_samplers: list[str] = []
        self._model_textures = ModelTextures()
        self._rebuild()

    # ------------------------------------------------------------------
    # Structure
    def _rebuild(self) -> None:
        casting = self.shadow_lights
        model = self.model.specialise(self.params)  # a specialised choice's variant
        shader = compose_effects(
            derive(model, self.lights, self.material, "diffuse" in self.textures,
                   "specular" in self.textures, shadow_lights=casting, receivers=bool(casting),
                   normal_map="normal" in self.textures, environment=self.environment),
            self.all_effects,
        )  # fmt: skip
        same = self.shader is not None and shader.key == self.shader.key
        self._bind_textures(shader)
        if same:
            self.shader = shader
            self.push_values()
            return
        sp = self.actor.GetShaderProperty()
        sp.ClearAllFragmentShaderReplacements()
        sp.ClearAllVertexShaderReplacements()
        sp.GetFragmentCustomUniforms().RemoveAllUniforms()
        if shader.reads("vl_tangent_axis"):  # the tangent frame: the mesh's tangents too
            sp.AddVertexShaderReplacement("//VTK::Normal::Dec", True, TANGENT_VS_DEC, False)
            sp.AddVertexShaderReplacement("//VTK::Normal::Impl", True, TANGENT_VS_IMPL, False)
        impl = display_stage(shader.implementation) if self.display else shader.implementation
        impl = self._accumulated_stage(shader, impl)
        install_replacements(sp, shader.declarations, impl, shader.vtk_shadows, shader.texture_code)
        if shader.samplers:
            # VTK multiplies the colour by the first texture itself; the model samples its own.
            sp.AddFragmentShaderReplacement("//VTK::TCoord::Impl", True, "", False)
        self.shader = shader
        self.variant_count += 1
        if shader.key not in self._rendered:
            self.compile_count += (
                1  # compiled at the next render; otherwise VTK binds its cached program
            )
        self.push_values()

    def _bind_textures(self, shader: ComposedShader) -> None:
        """Bind the textures ``shader`` samples (the same variant may take other images)."""
        prop = self.actor.GetProperty()
        bound = {}
        # The uber-shader samples both maps; a missing one is a white 1x1 texture (switched off).
        for role, sampler in (("diffuse", "vl_tex_diffuse"), ("specular", "vl_tex_specular"),
                              ("normal", NORMAL_SAMPLER)):  # fmt: skip
            if sampler in shader.samplers:
                bound[sampler] = self.textures.get(role) or _white_texture()
        bound.update(self._environment_bound(shader))
        own = [t.uniform for t in self.model.all_textures()]
        if own:  # the model's own tables (LightingModel.textures), for its parameter values
            bound.update(self._model_textures.textures(self.model, self.params))
        self._own_samplers = sorted(set(self._own_samplers) | set(own))
        names = ("vl_tex_diffuse", "vl_tex_specular", NORMAL_SAMPLER, *ENV_TEXTURE_SAMPLERS)
        for name in (*names, *self._own_samplers):
            if name not in bound:
                prop.RemoveTexture(name)
            elif prop.GetTexture(name) is not bound[name]:
                prop.SetTexture(name, bound[name])

    def update(
        self,
        model: type[LightingModel] | None = None,
        params: Mapping[str, Any] | None = None,
        material: Mapping[str, Any] | None = None,
        lights: Sequence[Light] | None = None,
        ambient: Any = None,
        textures: Mapping[str, Any] | None = None,
        all_effects: bool | None = None,
        shadow_lights: Sequence[int] | None = None,
        environment: Any = _KEEP,
        env_textures: Mapping[str, Any] | None = None,
    ) -> None:
        """Change any of these at once (None: unchanged). ``params`` replaces all parameter
        values (defaults fill the rest). The program is rebuilt only if the variant changes;
        values alone only update uniforms. ``environment`` (with ``env_textures``) is the
        scene's environment; :data:`_KEEP` (the default) leaves it, None removes it."""
        structural = False
        if model is not None and model is not self.model:
            self.model, structural = model, True
        if params is not None or structural:
            self.params = self.model.resolve(params if params is not None else {})
            # a specialised choice (the microfacet model's terms) selects the code: a variant
            structural |= self.shader is None or (
                self.model.specialise(self.params) is not self.shader.model
            )
        if material is not None:
            new = resolve_material(material)
            structural |= new != self.material
            self.material = new
        if lights is not None:
            lights = list(lights)
            structural |= lights != self.lights
            self.lights = lights
        if ambient is not None:
            self.ambient = ambient
        if textures is not None:
            new_tex = {k: v for k, v in textures.items() if v is not None}
            structural |= new_tex.keys() != self.textures.keys() or any(
                new_tex[k] is not self.textures[k] for k in new_tex
            )
            self.textures = new_tex
        if all_effects is not None and bool(all_effects) != self.all_effects:
            self.all_effects, structural = bool(all_effects), True
        if shadow_lights is not None and tuple(shadow_lights) != self.shadow_lights:
            self.shadow_lights, structural = tuple(shadow_lights), True
        if environment is not _KEEP:
            structural |= self._environment_changed(environment, env_textures)
        if structural:
            self._rebuild()
        else:
            self.push_values()

    def set_all_effects(self, on: bool) -> None:
        """Use the all-effects uber-shader (every effect compiled, switched by uniforms) or not."""
        self.all_effects = bool(on)
        self._rebuild()

    def set_shadows(self, shadow_lights: Sequence[int]) -> None:
        """Which lights' shadows are rendered; a change is a new variant."""
        self.shadow_lights = tuple(shadow_lights)
        self._rebuild()

    @property
    def effects(self):
        """The :class:`~vislight.shaders.effects.EffectSet` of the current variant."""
        return self.shader.effects if self.shader is not None else None

    def set_model(
        self,
        model: type[LightingModel],
        params: Mapping[str, Any] | None = None,
        keep_values: bool = True,
    ) -> None:
        """Switch model; parameter values that still exist are kept (unless ``keep_values`` is
        False)."""
        old = self.params if keep_values else {}
        kept = {}
        for p in model.all_params():
            if p.name in old:
                try:
                    kept[p.name] = p.coerce(old[p.name])
                except ValueError:
                    pass
        kept.update(params or {})
        self.params = model.resolve(kept)
        self.model = model
        self._rebuild()

    def set_lights(
        self, lights: Sequence[Light], shadow_lights: Sequence[int] | None = None
    ) -> None:
        """New lights (and, if given, the lights whose shadows are rendered); recompiles
        only when their number, kinds, attenuation or shadows change."""
        self.lights = list(lights)
        if shadow_lights is not None:
            self.shadow_lights = tuple(shadow_lights)
        self._rebuild()

    def set_textures(self, diffuse=None, specular=None, normal=None) -> None:
        """Set or clear (None) the diffuse texture, the specular map and the normal map."""
        self.textures = {
            k: v
            for k, v in (("diffuse", diffuse), ("specular", specular), ("normal", normal))
            if v is not None
        }
        self._rebuild()

    # ------------------------------------------------------------------
    # Values: uniforms only, never a recompile
    def set_params(self, **values: Any) -> None:
        new = dict(self.params)
        for k, v in values.items():
            new[k] = v
        self.params = self.model.resolve(new)
        self.push_values()

    def set_material(self, **values: Any) -> None:
        new = dict(self.material)
        new.update(values)
        self.material = resolve_material(new)
        # ks = 0 <-> ks > 0 switches the specular term (a variant); otherwise values only
        self._rebuild()

    def set_ambient(self, ambient: Any) -> None:
        self.ambient = ambient
        self.push_values()

    def push_values(self) -> None:
        """Upload every value (parameters, material, lights, camera) as uniforms (and bind the
        model's own textures for its parameter values)."""
        assert self.shader is not None
        if self.model.all_textures():
            self._bind_textures(self.shader)
        u = self.actor.GetShaderProperty().GetFragmentCustomUniforms()
        for name, value in uniform_values(
            self.shader, self.params, self.material, self.lights, self.ambient
        ).items():
            set_uniform(u, name, value)
        self._push_camera()
        for name, value in self._environment_values().items():
            set_uniform(u, name, value)
        if self.display:
            u.SetUniformf("vl_exposure", float(self.exposure))
            u.SetUniformi("vl_display_flags", 1 if self.mark_clipped else 0)
            u.SetUniformi("vl_display_transform", display_code(self.transform))

    def set_display(
        self,
        exposure: float | None = None,
        mark_clipped: bool | None = None,
        transform: str | None = None,
    ) -> None:
        """The display stage's exposure (the colour shown is the colour times it), whether
        pixels clipped (over 1 after exposure) are marked and the display transform (one of
        :data:`vislight.shaders.display.DISPLAY_TRANSFORMS`); values only (``display``
        shaders)."""
        if transform is not None:
            display_code(transform)  # a ValueError for an unknown name
            self.transform = transform
        if exposure is not None:
            self.exposure = float(exposure)
        if mark_clipped is not None:
            self.mark_clipped = bool(mark_clipped)
        self.push_values()

    def _push_camera(self) -> None:
        cam = self.renderer.GetActiveCamera()
        view = matrix_array(cam.GetViewTransformMatrix())
        u = self.actor.GetShaderProperty().GetFragmentCustomUniforms()
        # The object's matrix only where the code reads it (the tangent frame's axis).
        model = (
            matrix_array(self.actor.GetMatrix()) if self.shader.reads("vl_tangent_axis") else None
        )
        values = camera_uniform_values(
            self.shader,
            self.lights,
            view,
            bool(cam.GetParallelProjection()),
            self.renderer.GetTiledAspectRatio(),
            model,
        )
        values.update(self._environment_camera_values(view[:3, :3]))
        for name, value in values.items():
            set_uniform(u, name, value)

    def _on_start(self, *_: Any) -> None:
        if self.shader is not None:
            self._push_camera()
            if self.actor.GetVisibility():
                self._rendered.add(
                    self.shader.key
                )  # VTK compiles it in this render (or has it cached)

    @property
    def will_compile(self) -> bool:
        """Whether the next render compiles this shader's variant (not drawn before here)."""
        return (
            self.shader is not None
            and bool(self.actor.GetVisibility())
            and self.shader.key not in self._rendered
        )

    # ------------------------------------------------------------------
    def check_compile(self, messages: Sequence[str]) -> None:
        """Raise :class:`ShaderCompileError` if ``messages`` (VTK errors of the
        last render) report a compile failure of this shader; otherwise record
        the current variant as good."""
        log = "\n".join(m for m in messages if vtkerrors.is_shader_error(m))
        if not log:
            self._good = (
                self.model,
                dict(self.params),
                list(self.lights),
                dict(self.textures),
                dict(self.material),
            )
            self.good_key = self.shader.key if self.shader is not None else None
            return
        self._rendered.discard(self.shader.key)  # not a cached good program: a retry compiles again
        entries = parse_compile_log(log, self.shader)
        raise ShaderCompileError(self.model.name, entries, log)

    def restore_last_good(self) -> bool:
        """Go back to the last variant that compiled; False if there was none.

        Its program is still in VTK's shader cache: this is a variant switch
        (``variant_count``) but not a compile (``compile_count``)."""
        if self._good is None:
            return False
        model, params, lights, textures, material = self._good
        self.model, self.params, self.lights, self.textures, self.material = (
            model,
            params,
            lights,
            textures,
            material,
        )
        self.shader = None
        self._rebuild()
        return True

    def reinstall(self) -> None:
        """Install the current variant's replacements and values again (after something else,
        such as :func:`vislight.render.gbuffer.surface_buffers`, replaced them)."""
        self.shader = None
        self._rebuild()

    def detach(self) -> None:
        """Remove the replacements and the camera observer."""
        self.renderer.RemoveObserver(self._observer)
        sp = self.actor.GetShaderProperty()
        sp.ClearAllFragmentShaderReplacements()
        sp.GetFragmentCustomUniforms().RemoveAllUniforms()
