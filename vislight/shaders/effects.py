"""Effect sets: what one object of a scene calls for, each effect with its reason.

The effect set of an object is derived from the scene by one function,
:func:`derive`; :func:`vislight.shaders.compose.compose_effects` builds the shader
from it, holding exactly the code of those effects. Pure Python, no VTK.

Effects (names as printed by ``vislight scene info``):

``diffuse``
    The model's diffuse term (every model has one, own or reused).
``specular``
    The specular term: only if the model has one *and* ``ks > 0`` in some
    channel (or the model is not scaled by ``ks``,
    :attr:`~vislight.models.base.LightingModel.uses_material`). Skipping it is a
    variant change: moving ``ks`` from 0 to a positive value recompiles (once; the
    variant is cached by VTK).
``variant:<choice>=<value>``
    A specialised model's choice (:attr:`~vislight.models.base.LightingModel.variant_params`,
    the ``microfacet`` model's ``d``, ``g`` and ``f``): the effect set is derived for the
    class :meth:`~vislight.models.base.LightingModel.specialise` gives for the object's
    values, which holds only the chosen code. A change of choice is a new variant, in the
    uber-shader too (as a change of model).
``diffuse-texture``, ``specular-map``
    Sampling the diffuse texture; sampling the specular map (only with the
    specular term). Only for a model that uses them
    (:attr:`~vislight.models.base.LightingModel.uses_material`): an object's texture
    that its model ignores (the measured model's) is listed, not compiled.
``view-vector``
    Computing ``v`` (towards the viewer) per fragment; only if a compiled
    term's model declares it needs it (:attr:`LightingModel.needs`).
``half-vector``
    Declared by a model whose term forms ``h = normalize(l + v)``; implies
    ``view-vector``.
``light<i>:directional|point|spot``
    The code of light ``i`` for its kind: a directional light has no position
    math; a spot light adds the cone and fall-off. There is code for exactly
    as many lights as the scene has.
``light<i>:attenuation``
    Distance attenuation of a point or spot light whose attenuation is not
    ``(1, 0, 0)``.
``normal-map``
    The object has a normal map (sampler ``vl_tex_normal``): the composed code
    perturbs the normal before the lighting, in the tangent frame of the
    texture coordinates (:data:`vislight.shaders.compose.NORMAL_MAP_CODE`).
    It is the object's, not switchable by a uniform: the uber-shader holds it
    exactly when the object has a normal map.
``environment``, ``environment:monte-carlo`` | ``environment:irradiance``
    The scene has an environment (:mod:`vislight.scene.environment`): light from every
    direction, compiled only into objects of scenes that have one
    (:mod:`vislight.shaders.environment`). ``irradiance`` where the compiled terms are Lambert's
    diffuse term alone (an exact precomputed irradiance map, no sampling), ``monte-carlo`` for
    any other model (environment and cosine samples, multiple importance sampling). The
    uber-shader holds both behind its switch ``vl_env_on``.
``shadows``, ``light<i>:shadow``
    A light casts shadows and there is more than one object (one can shade
    another): VTK's shadow-map pass renders a map per such light, and light
    ``i``'s contribution is multiplied by its visibility. VTK's shadow maps
    are spot-light maps (a cone under 90 degrees): a directional light is
    baked as a distant spot, a point light as a spot whose cone holds every
    object (a point light among the objects shadows only within 89 degrees
    of the cone's axis; the view warns). The renderer's VTK lights are the headlight
    (VTK light 0) and one per shadow-casting light, in order: light ``i``'s
    map is VTK's ``shadowMap<k - 1>``, ``k`` its rank plus one (VTK's own
    ``factor<k>``, which the composed code replaces). It needs VTK's passes,
    so like the normal map it is not switchable by a uniform: the uber-shader
    holds it exactly when the scene calls for it.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from vislight.models import default_registry
from vislight.models.base import LightingModel
from vislight.scene.lights import Light
from vislight.scene.material import resolve_material
from vislight.shaders.environment import environment_mode

__all__ = [
    "Effect",
    "EffectSet",
    "LightSlot",
    "ShaderKey",
    "shader_key",
    "object_effects",
    "derive",
    "model_digest",
    "LIGHT_EFFECTS",
    "SHADOW_KINDS",
    "UBER_LIGHTS",
]

#: Per-light effect suffixes.
LIGHT_EFFECTS = ("directional", "point", "spot", "attenuation", "shadow")
#: Light kinds whose shadows VTK's shadow-map pass renders (every kind, see ``shadows`` above).
SHADOW_KINDS = ("spot", "directional", "point")
#: Light slots of the all-effects uber-shader (more if a scene has more lights).
UBER_LIGHTS = 4


def model_digest(model: type[LightingModel]) -> str:
    """Digest of a model's GLSL: an edited and reloaded plugin is a new variant."""
    return hashlib.sha1("\0".join(text for _, text in model.glsl_parts()).encode()).hexdigest()[:12]


@dataclass(frozen=True)
class Effect:
    """One effect of an object, why it is there, and whether its code is compiled."""

    name: str
    reason: str
    compiled: bool = True


@dataclass(frozen=True)
class EffectSet:
    """The effects one object calls for (see the module docstring).

    Attributes
    ----------
    model : LightingModel subclass
    effects : tuple of Effect
        In a fixed order: terms, textures, view and half vector, lights, shadows.
    n_lights : int
        Number of lights (the shader has code for exactly this many).
    """

    model: type[LightingModel]
    effects: tuple[Effect, ...]
    n_lights: int

    def __contains__(self, name: object) -> bool:
        return any(e.name == name for e in self.effects)

    @property
    def names(self) -> tuple[str, ...]:
        """Every effect's name, compiled or not."""
        return tuple(e.name for e in self.effects)

    @property
    def compiled(self) -> tuple[str, ...]:
        """The names of the effects whose code is in the shader."""
        return tuple(e.name for e in self.effects if e.compiled)

    def reason(self, name: str) -> str:
        for e in self.effects:
            if e.name == name:
                return e.reason
        raise KeyError(name)

    def light_kind(self, i: int) -> str:
        for kind in ("directional", "point", "spot"):
            if f"light{i}:{kind}" in self:
                return kind
        raise IndexError(f"no light {i}")

    def light_attenuated(self, i: int) -> bool:
        return f"light{i}:attenuation" in self

    def shadow_factor(self, i: int) -> int | None:
        """Index ``k`` of VTK's ``factor<k>`` that holds light ``i``'s shadow, or None (no compiled
        shadow)."""
        mapped = [int(n[5:].split(":")[0]) for n in self.compiled if n.endswith(":shadow")]
        return 1 + sorted(mapped).index(i) if i in mapped else None

    def key(self, all_effects: bool = False):
        """The program variant this set selects (:class:`ShaderKey`)."""
        if all_effects:
            # The normal map (a sampler), the shadows (VTK's passes) and the environment (its
            # maps; both variants behind vl_env_on) have no switch of their own: they are in the
            # uber-shader only where the object has them.
            vtk_own = tuple(
                n
                for n in self.compiled
                if n in ("normal-map", "shadows", "environment") or n.endswith(":shadow")
            )
            return ShaderKey(
                self.model.name,
                (),
                source=model_digest(self.model),
                effects=vtk_own,
                all_effects=True,
                slots=max(UBER_LIGHTS, self.n_lights),
            )
        return ShaderKey(
            self.model.name,
            tuple(
                LightSlot(self.light_kind(i), self.light_attenuated(i))
                for i in range(self.n_lights)
            ),
            "diffuse-texture" in self.compiled,
            "specular-map" in self.compiled,
            model_digest(self.model),
            effects=self.compiled,
            slots=self.n_lights,
        )


@dataclass(frozen=True)
class LightSlot:
    """What of a light changes the program: its kind and whether it attenuates."""

    kind: str
    attenuated: bool = False

    @classmethod
    def of(cls, light: Light) -> LightSlot:
        return cls(light.kind, light.attenuated)


@dataclass(frozen=True)
class ShaderKey:
    """Everything that selects a program variant (values excluded).

    Derived from an :class:`~vislight.shaders.effects.EffectSet` by its ``key()``:
    ``effects`` are the names of the compiled effects; ``lights``,
    ``diffuse_texture`` and ``specular_texture`` restate the light slots and
    textures among them. The all-effects uber-shader has ``all_effects`` True,
    no effects (all are compiled, switched by uniforms) and ``slots`` light slots.
    """

    model: str
    lights: tuple[LightSlot, ...]
    diffuse_texture: bool = False
    specular_texture: bool = False
    #: Digest of the model's GLSL (an edited and reloaded plugin is a new variant).
    source: str = ""
    effects: tuple[str, ...] = ()
    all_effects: bool = False
    slots: int = 0

    @property
    def variant(self) -> str:
        """A short printable name of the variant: ``model/digest``
        (``model/all-effects-N/digest``)."""
        text = "\0".join(
            [self.model, self.source, *self.effects, str(self.all_effects), str(self.slots)]
        )
        tag = f"/all-effects-{self.slots}" if self.all_effects else ""
        return f"{self.model}{tag}/{hashlib.sha1(text.encode()).hexdigest()[:10]}"


def shader_key(
    model: type[LightingModel],
    lights: Sequence[Light],
    diffuse_texture: bool = False,
    specular_texture: bool = False,
    material: Mapping[str, Any] | None = None,
) -> ShaderKey:
    """The variant key of the effect set of ``model`` under these lights, textures and material."""
    return derive(model, lights, material, diffuse_texture, specular_texture).key()


def _positive(value: Any) -> bool:
    try:
        return any(
            float(c) > 0 for c in (value if isinstance(value, (list, tuple)) else [value] * 3)
        )
    except (TypeError, ValueError):
        return True


def derive(
    model: type[LightingModel],
    lights: Sequence[Light],
    material: Mapping[str, Any] | None = None,
    diffuse_texture: bool = False,
    specular_texture: bool = False,
    shadow_lights: Iterable[int] = (),
    receivers: bool = False,
    normal_map: bool = False,
    environment=None,
) -> EffectSet:
    """The effect set of one object.

    Parameters
    ----------
    model : LightingModel subclass
    lights : sequence of Light
        The scene's lights, in order.
    material : mapping, optional
        ``ka``, ``kd``, ``ks``; missing (or no material) means the defaults,
        whose ``ks`` is positive.
    diffuse_texture, specular_texture : bool
        Whether the object has a diffuse texture and a specular map.
    shadow_lights : iterable of int
        Indices of the lights that cast shadows.
    receivers : bool
        Whether some object can shade another (more than one object, or a
        self-shadowing one); shadows are called for only then.
    normal_map : bool
        Whether the object has a normal map (its mesh needs texture coordinates).
    environment : Environment, optional
        The scene's environment (:class:`vislight.scene.environment.Environment`), if any.
    """
    specular, out = _term_effects(model, resolve_material(material))
    out += _variant_effects(model)
    out += _texture_effects(model, diffuse_texture, specular_texture and specular, normal_map)
    out += _input_effects(model, specular)
    out += _light_effects(lights)
    if environment is not None:
        out += _environment_effects(model, specular, environment)
    casting = sorted(set(int(i) for i in shadow_lights if 0 <= int(i) < len(lights)))
    if casting and receivers:
        out += _shadow_effects(lights, casting)
    return EffectSet(model, tuple(out), len(lights))


def _term_effects(model: type[LightingModel], mat: Mapping[str, Any]) -> tuple[bool, list[Effect]]:
    """``diffuse`` (own or reused) and ``specular`` (a specular term and ``ks > 0``), and whether
    the specular term is compiled."""
    dm = model.diffuse_model
    out = [
        Effect(
            "diffuse",
            f"{model.name} has a diffuse term"
            if dm is None
            else f"{model.name} reuses the diffuse term of {dm.name}",
        )
    ]
    scaled = "ks" in model.uses_material
    specular = "specular" in model.supplied_terms() and (not scaled or _positive(mat["ks"]))
    if specular:
        why = f"and ks = {list(mat['ks'])} > 0" if scaled else "(ks does not scale it)"
        out.append(Effect("specular", f"{model.name} has a specular term {why}"))
    return specular, out


def _variant_effects(model: type[LightingModel]) -> list[Effect]:
    """``variant:<choice>=<value>`` of a specialised model (:meth:`LightingModel.specialise`:
    the microfacet model's ``d``, ``g``, ``f`` terms): only that choice's code is compiled."""
    values = getattr(model, "variant_values", None) or {}
    return [
        Effect(
            f"variant:{k}={v}",
            f"{model.name}'s {k} is {v}: only its code is compiled (a specialisation, not a "
            "runtime branch)",
        )
        for k, v in values.items()
    ]


def _texture_effects(
    model: type[LightingModel], diffuse: bool, specular: bool, normal_map: bool
) -> list[Effect]:
    """The sampled textures: ``diffuse-texture``, ``specular-map`` (``specular``: a map and a
    compiled specular term), ``normal-map``; a texture the model does not use
    (:attr:`LightingModel.uses_material`) is listed, not compiled."""
    out = []
    uses = model.uses_material
    if diffuse:
        used = "diffuse-texture" in uses
        why = "" if used else f", but {model.name} is not scaled by it (uses_material)"
        out.append(Effect("diffuse-texture", "the object has a diffuse texture" + why, used))
    if specular:
        used = "specular-map" in uses
        why = "" if used else f", but {model.name} is not scaled by it (uses_material)"
        out.append(
            Effect("specular-map", "the object has a specular map and a specular term" + why, used)
        )
    if normal_map:
        out.append(
            Effect("normal-map", "the object has a normal map (in its texture tangent frame)")
        )
    return out


def _input_effects(model: type[LightingModel], specular: bool) -> list[Effect]:
    """``view-vector``, ``half-vector`` and ``tangent-frame``: what the compiled terms' models
    declare they need (:attr:`LightingModel.needs`; the diffuse model's, and the model's own if
    its term is compiled; a model that declares nothing is assumed to need ``v``)."""
    dm = model.diffuse_model
    needs: dict[str, str] = {}
    parts = [(dm, "diffuse")] if dm is not None else []
    if dm is None or specular:
        parts.append((model, "specular" if dm is not None else "diffuse"))
    for m, term in parts:
        declared = m.needs
        for n in ("view-vector",) if declared is None else declared:
            why = (
                f"{m.name} does not declare its needs (assumed)"
                if declared is None
                else f"{m.name} ({term} term) needs it"
            )
            needs.setdefault(n, why)
    if "half-vector" in needs and "view-vector" not in needs:
        needs["view-vector"] = "the half vector needs it"
    out = []
    if "view-vector" in needs:
        out.append(Effect("view-vector", needs["view-vector"]))
    if "half-vector" in needs:
        out.append(
            Effect("half-vector", needs["half-vector"] + " (formed inside the model's own code)")
        )
    if "tangent-frame" in needs:
        out.append(
            Effect(
                "tangent-frame",
                needs["tangent-frame"] + " (t along the mesh's texture tangent, or "
                "without one the object's y axis in the tangent plane; b = n x t)",
            )
        )
    return out


def _light_effects(lights: Sequence[Light]) -> list[Effect]:
    """``light<i>:<kind>`` and ``light<i>:attenuation`` of every light, in order."""
    out = []
    for i, light in enumerate(lights):
        why = {
            "directional": "a directional light: one direction, no position math",
            "point": "a point light: direction from its position",
            "spot": f"a spot light: position, cone of {light.cutoff:g} degrees, "
            f"fall-off {light.exponent:g}",
        }
        out.append(Effect(f"light{i}:{light.kind}", f"light {i} is {why[light.kind]}"))
        if light.attenuated:
            out.append(
                Effect(
                    f"light{i}:attenuation",
                    f"light {i} attenuates with distance {list(light.attenuation)}",
                )
            )
    return out


def _environment_effects(model: type[LightingModel], specular: bool, environment) -> list[Effect]:
    """``environment`` and its variant: ``environment:irradiance`` for Lambert's term alone,
    ``environment:monte-carlo`` for any other."""
    out = [
        Effect(
            "environment",
            f"the scene has an environment ({environment.label()}, intensity "
            f"{environment.intensity:g}, rotated {environment.rotate:g} degrees): light from "
            "every direction",
        )
    ]
    if environment_mode(model, specular) == "irradiance":
        out.append(
            Effect(
                "environment:irradiance",
                "the compiled terms are Lambert's diffuse term alone: the exact irradiance "
                "map (no sampling)",
            )
        )
    else:
        out.append(
            Effect(
                "environment:monte-carlo",
                f"{model.name}'s terms are not Lambert's alone: Monte Carlo (environment "
                "samples by luminance x sin(theta) and cosine samples, MIS)",
            )
        )
    return out


def _shadow_effects(lights: Sequence[Light], casting: Sequence[int]) -> list[Effect]:
    """``shadows`` and ``light<i>:shadow`` of the ``casting`` lights (indices, sorted), where an
    object can shade another; compiled for the kinds VTK's shadow maps take."""
    mapped = [i for i in casting if lights[i].kind in SHADOW_KINDS]
    out = [
        Effect(
            "shadows",
            f"light(s) {', '.join(map(str, casting))} cast shadows and an object can "
            "shade another (VTK's shadow-map pass)",
            compiled=bool(mapped),
        )
    ]
    for i in casting:
        if i in mapped:
            out.append(
                Effect(
                    f"light{i}:shadow",
                    f"light {i} casts shadows: its shadow-map factor "
                    f"(VTK light {1 + mapped.index(i)})",
                )
            )
        else:  # no kind is left out today; a future kind without maps would be reported here
            out.append(
                Effect(
                    f"light{i}:shadow",
                    f"light {i} casts shadows, but VTK's shadow maps do not "
                    f"take {lights[i].kind} lights",
                    compiled=False,
                )
            )
    return out


def object_effects(scene, index: int, registry=None, textures: Mapping[str, bool] | None = None):
    """The effect set of object ``index`` of a :class:`~vislight.scene.document.Scene`.

    ``textures`` says which texture roles resolve to an image (default: from the object's
    settings, :meth:`~vislight.scene.document.SceneObject.has_texture`).
    """
    obj = scene.objects[index]
    reg = registry if registry is not None else default_registry()
    if textures is None:
        textures = {r: obj.has_texture(r) for r in ("diffuse", "specular", "normal")}
    casting = [i for i, light in enumerate(scene.lights) if light.casts_shadows]
    return derive(
        reg.get(obj.model).specialise(obj.params),
        scene.lights,
        obj.material,
        textures.get("diffuse", False),
        textures.get("specular", False),
        shadow_lights=casting,
        receivers=len(scene.objects) > 1,
        normal_map=textures.get("normal", False),
        environment=getattr(scene, "environment", None),
    )
