"""The app without Qt: one document, shown in two views, changed only through its methods.

:class:`AppModel` holds the session -- one :class:`~vislight.scene.document.Scene`
with its :class:`~vislight.scene.document.Views` -- and the two
:class:`~vislight.render.sceneview.SceneView` s that show it (the left view the
document itself, the right view :meth:`Scene.for_side("right")
<vislight.scene.document.Scene.for_side>`). Every user action is a method:
it builds the changed document, shows it in both views (values only update uniforms; a new
variant is rendered and checked for GLSL errors at once), and only then commits it, pushing a
:class:`~vislight.app.history.Change` on the history and telling every listener. On any error
-- a bad value, an unreadable mesh, GLSL that does not compile -- the document and both views
stay as they were and the error is raised for the caller to report.

The Qt window (:mod:`vislight.ui`) only builds widgets, forwards what the user does to these
methods and redraws what a :class:`Event` says changed; tests drive it with off-screen views.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from vislight.app.brdf import BrdfActions
from vislight.app.cost import CostActions
from vislight.app.difference import CompareActions
from vislight.app.display import DisplayActions
from vislight.app.environment import EnvironmentActions
from vislight.app.events import Event, EventKind
from vislight.app.framing import CameraActions
from vislight.app.history import ALL, Change, History, aspects
from vislight.app.jobs import JobActions, Post
from vislight.models import default_registry
from vislight.models.base import LightingModel
from vislight.models.plugins import PluginFolders
from vislight.render import vtkerrors
from vislight.render.camera import CameraLink
from vislight.render.sceneview import SceneView
from vislight.render.shading import ShaderCompileError
from vislight.scene.document import SIDES, Scene, check_smooth_normals
from vislight.scene.lights import Light
from vislight.scene.material import resolve_material
from vislight.scene.writing import save_scene
from vislight.shaders.equation import light_vectors, shade

__all__ = ["AppModel", "Event", "EventKind", "kept_values"]


def kept_values(model: type[LightingModel], values: Mapping[str, Any]) -> dict[str, Any]:
    """The values among ``values`` that ``model`` has and accepts (others are dropped)."""
    kept = {}
    by = {p.name: p for p in model.all_params()}
    for name, value in values.items():
        if name in by:
            try:
                kept[name] = by[name].coerce(value)
            except ValueError:
                pass
    return kept


class _Models:
    """Model lookup for the views: the registry, except models pinned to an earlier class
    (a reloaded model whose new GLSL does not compile keeps its last good class)."""

    def __init__(self, registry) -> None:
        self.registry = registry
        self.pinned: dict[str, type[LightingModel]] = {}

    def get(self, name: str) -> type[LightingModel]:
        return self.pinned.get(name) or self.registry.get(name)


class AppModel(
    CameraActions,
    EnvironmentActions,
    DisplayActions,
    JobActions,
    CostActions,
    BrdfActions,
    CompareActions,
):
    """The app's document, its two views, the camera link and the plugin folders.

    Parameters
    ----------
    views : mapping
        ``{"left": SceneView, "right": SceneView}``, each on its own render
        window (Qt views or off-screen plotters). Their registries are
        replaced by this model's.
    registry : Registry, optional
        Models offered (default: the process-wide registry).
    plugins : PluginFolders, optional
        Folders of ``.py`` plugins that :meth:`reload_models` re-imports.
    request_render : callable, optional
        ``request_render(side)`` renders that view soon (the Qt views coalesce
        several changes into one frame); default: at once.
    post : callable, optional
        ``post(fn)`` runs ``fn`` on the thread of the listeners: how a job's events come
        back from its worker thread (:mod:`vislight.app.jobs`; the Qt window queues them to
        its GUI thread). Default: at once, on the worker thread.
    """

    def __init__(
        self,
        views: Mapping[str, SceneView],
        registry=None,
        plugins: PluginFolders | None = None,
        request_render: Callable[[str], None] | None = None,
        post: Post | None = None,
    ) -> None:
        self.registry = registry if registry is not None else default_registry()
        self.plugins = plugins if plugins is not None else PluginFolders(self.registry)
        self.models = _Models(self.registry)
        self.views = {side: views[side] for side in SIDES}
        for sv in self.views.values():
            sv.registry = self.models
        self._request_render = request_render or self.render_now
        self.history = History()
        self.scene: Scene | None = None
        self.path: Path | None = None
        self.preset = "front"
        self.projection = "perspective"
        self._frame_lights = False
        self.link = CameraLink([self.views[s].renderer for s in SIDES])
        self._listeners: list[Callable[[Event], None]] = []
        self.post = post

    # ------------------------------------------------------------------
    # Listeners
    def subscribe(self, listener: Callable[[Event], None]) -> Callable[[], None]:
        """Call ``listener(event)`` on every event; returns the function that unsubscribes."""
        self._listeners.append(listener)
        return lambda: self._listeners.remove(listener)

    def emit(self, kind: EventKind | str, change: Change | None = None, message: str = "") -> None:
        """Tell every listener: an :class:`Event` of ``kind`` (one of :class:`EventKind`)."""
        self._emit_event(Event(kind, change, message))

    def _emit_event(self, event: Event) -> None:
        for listener in list(self._listeners):
            listener(event)

    # ------------------------------------------------------------------
    # Rendering
    def window(self, side: str):
        return self.views[side].plotter.render_window

    def render_now(self, side: str) -> list[str]:
        """Render one view now; VTK's messages of that frame."""
        with vtkerrors.collect() as messages:
            self.window(side).Render()
        return messages

    def render_all(self) -> None:
        """Render both views, each once: a view the camera link already rendered (the first
        view's camera moved) is not rendered again."""
        done = self.link.propagations
        for i, side in enumerate(SIDES):
            if i > 0 and self.link.propagations != done:
                continue
            self.render_now(side)

    def render_checked(self, side: str) -> None:
        """Render now; :class:`ShaderCompileError` if an object's GLSL did not compile."""
        messages = self.render_now(side)
        for shader in self.views[side].shaders:
            shader.check_compile(messages)

    def _keys(self) -> list:
        return [
            sh.shader.key if sh.shader is not None else None
            for sv in self.views.values()
            for sh in sv.shaders
        ]

    def _show(self, scene: Scene, check: bool = False) -> None:
        """Show ``scene`` in both views. A new variant is rendered at once and checked; on any
        error both views show the current document again and the error is raised."""
        old = self.scene
        keys = self._keys()
        try:
            for side, sv in self.views.items():
                sv.show(scene.for_side(side))
                self._show_display(sv, scene)
            structural = check or self._keys() != keys
            for side in SIDES:
                if structural:
                    self.render_checked(side)
                else:
                    self._request_render(side)
        except Exception:
            if old is not None:
                for side, sv in self.views.items():
                    sv.show(old.for_side(side))
                    self._show_display(sv, old)
                    self.render_now(side)
            raise

    # ------------------------------------------------------------------
    # The document
    def commit(self, text: str, after: Scene, merge: str | None = None) -> Change:
        """Show ``after`` and make it the document (see the module docstring)."""
        before = self.scene
        self._show(after)
        self.scene = after
        change = Change(text, before, after, aspects(before, after), merge)
        self.history.push(change)
        self.emit(EventKind.CHANGED, change)
        return change

    def edit(self, text: str, fn: Callable[[Scene], None], merge: str | None = None) -> Change:
        """Commit the document changed by ``fn(copy)``."""
        after = self.scene.copy()
        fn(after)
        return self.commit(text, after, merge)

    def open(self, scene: Scene, path: str | Path | None = None, saved: bool = True) -> None:
        """Show a whole new document (the first one, a session file, a recovered autosave).

        A document without views gets them (its first object compared, its own model on the
        left, Oren-Nayar on the right). Its camera is applied; the history starts afresh.
        ``saved=False`` (a recovered autosave: its work is in no file of the user's) makes the
        document :attr:`modified` until it is saved, even after undoing every later change.
        """
        scene = scene.with_views()
        self._show(scene, check=True)
        before, self.scene = self.scene, scene
        self.path = Path(path) if path is not None else None
        self.history.clear(saved=saved)
        self.link.set_linked(scene.views.linked)
        self.apply_document_camera()
        self.emit(EventKind.OPENED, Change("open", before or scene, scene, frozenset(ALL)))

    def current_scene(self) -> Scene:
        """The document with the camera as it is now (what Save writes)."""
        s = self.scene.copy()
        s.camera = self.camera_state()
        return s

    def save(self, path: str | Path) -> Path:
        """Save the session (atomically) as a scene file with its ``[views]``."""
        out = save_scene(self.current_scene(), path)
        self.path = Path(out)
        self.history.set_clean()
        self.emit(EventKind.SAVED, message=f"saved {out}")
        return out

    @property
    def modified(self) -> bool:
        """Whether the document differs from the one opened or last saved."""
        return not self.history.clean

    def undo(self) -> Change | None:
        """Show the document before the last change."""
        return self._travel(self.history.undo(), back=True)

    def redo(self) -> Change | None:
        """Show the document after the change last undone."""
        return self._travel(self.history.redo(), back=False)

    def _travel(self, change: Change | None, back: bool) -> Change | None:
        if change is None:
            return None
        target = change.before if back else change.after
        try:
            self._show(target)
        except Exception:
            (self.history.redo if back else self.history.undo)()  # put it back
            raise
        before, self.scene = self.scene, target
        shown = Change(
            ("undo " if back else "redo ") + change.text, before, target, aspects(before, target)
        )
        self.emit(EventKind.CHANGED, shown)
        return shown

    # ------------------------------------------------------------------
    # Models and values
    def set_model(self, side: str, name: str) -> Change:
        """Show another model in ``side``; parameter values that it also has are kept."""
        model = self.models.get(name)

        def fn(s: Scene) -> None:
            view = s.view(side)
            view.params = kept_values(model, view.params)
            view.model = model.name

        return self.edit(f"{side} view: {model.label}", fn)

    def set_params(self, side: str, **values: Any) -> Change:
        """Parameter values of ``side``'s model (validated: ParamValueError names the value)."""
        current = self.scene.view(side)
        model = self.models.get(current.model)
        model.resolve({**current.params, **values})

        def fn(s: Scene) -> None:
            s.view(side).params.update(values)

        names = ",".join(sorted(values))
        return self.edit(f"{side} view: {names}", fn, merge=f"params:{side}:{names}")

    def set_material(self, name: str, value: Any) -> Change:
        """``ka``, ``kd`` or ``ks`` of the compared object."""
        resolve_material({**self.scene.subject.material, name: value})
        return self.edit(
            f"material {name}",
            lambda s: s.subject.material.__setitem__(name, value),
            merge=f"material:{name}",
        )

    def set_ambient(self, value: Any) -> Change:
        """Ambient light ``Ia``: one grey value or ``(r, g, b)``, each finite and >= 0."""
        amb = tuple(float(c) for c in (value if isinstance(value, (tuple, list)) else (value,) * 3))
        if len(amb) != 3 or not all(0.0 <= c < float("inf") for c in amb):
            raise ValueError(f"ambient light must be 3 finite numbers >= 0, got {value!r}")
        return self.edit("ambient light", lambda s: setattr(s, "ambient", amb), merge="ambient")

    def set_textures(self, diffuse: Any, specular: Any, normal: Any = None) -> Change:
        """Diffuse texture, specular map and normal map of the compared object (paths,
        ``"auto"`` or None)."""
        tex = {"diffuse": diffuse, "specular": specular, "normal": normal}
        return self.edit("textures", lambda s: setattr(s.subject, "textures", tex))

    def set_background(self, rgb: Sequence[float]) -> Change:
        rgb = tuple(float(c) for c in rgb)
        return self.edit("background", lambda s: setattr(s, "background", rgb), merge="background")

    # ------------------------------------------------------------------
    # Lights
    def set_lights(self, lights: Sequence[Light]) -> Change:
        """New lights (each with its own ``casts_shadows``)."""
        lights = list(lights)
        change = self.edit("lights", lambda s: setattr(s, "lights", lights))
        self._shadow_notes()
        return change

    def move_light(self, index: int, position: Sequence[float]) -> Change:
        """A light dragged to ``position`` (values only: no recompile)."""
        pos = tuple(float(c) for c in position)

        def fn(s: Scene) -> None:
            s.lights[index] = s.lights[index].with_(position=pos)

        return self.edit(f"move light {index + 1}", fn, merge=f"light:{index}")

    def set_shadows(self, flags: Sequence[bool]) -> Change:
        """Which lights cast shadows (one flag per light). Only the variants that change
        recompile: shadows are compiled in only where some object can shade another."""
        flags = [bool(f) for f in flags] + [False] * len(self.scene.lights)

        def fn(s: Scene) -> None:
            s.lights = [light.with_(casts_shadows=f) for light, f in zip(s.lights, flags)]

        change = self.edit("shadows", fn)
        if any(light.casts_shadows for light in self.scene.lights) and len(self.scene.objects) < 2:
            self.emit(
                EventKind.STATUS,
                message="shadows need a second object to fall on: this scene has one object, "
                "so none are simulated",
            )
        self._shadow_notes()
        return change

    def _shadow_notes(self) -> None:
        for message in self.views["left"].shadow_warnings:
            self.emit(EventKind.WARNING, message=message)

    # ------------------------------------------------------------------
    # Objects
    def set_mesh(self, mesh: str | Path) -> Change:
        """Show another object (a built-in name or a mesh file); the camera frames it."""
        mesh = str(mesh)
        change = self.edit(f"object {Path(mesh).name}", lambda s: setattr(s.subject, "mesh", mesh))
        self.set_view(self.preset)
        m = self.views["left"].mesh
        self.emit(EventKind.STATUS, message=f"{m.name}: {m.n_triangles} triangles")
        return change

    def set_smooth_normals(self, value: float | bool | None) -> Change:
        """How the compared object's mesh file gets the normals it lacks
        (:attr:`vislight.scene.document.SceneObject.smooth_normals`): a crease angle in
        degrees, True (30), False (its faces' own) or None (its format's choice)."""
        value = check_smooth_normals(value)
        return self.edit(
            "smooth normals",
            lambda s: setattr(s.subject, "smooth_normals", value),
            merge="smooth_normals",
        )

    def set_transform(self, transform: Any) -> Change:
        """Place the compared object: (translate, rotate about x, y, z in degrees, scale)."""
        placed = self.scene.subject.with_transform(transform)  # validated here

        def fn(s: Scene) -> None:
            s.objects[s.subject_index()] = placed

        return self.edit("placement", fn, merge="transform")

    def set_subject(self, name: str) -> Change | None:
        """Compare the models on another object. The views keep their models and values; the
        object compared so far keeps the left view's model."""
        if name == self.scene.subject.name:
            return None
        index = self.scene.object_index(name)

        def fn(s: Scene) -> None:
            left = s.subject
            s.objects[index] = replace(s.objects[index], model=left.model, params=dict(left.params))
            s.views.object = name

        change = self.edit(f"compare models on {name!r}", fn)
        self.emit(EventKind.STATUS, message=f"comparing the models on {name!r}")
        return change

    def add_object(self, mesh: str) -> Change:
        """Add an object (a built-in name or a mesh file) with its own model (Lambert), placed by
        :meth:`vislight.render.sceneview.SceneView.new_object`."""
        base = "floor" if mesh == "plane" else Path(mesh).stem
        name = self.scene.unique_name(base)
        obj = self.views["left"].new_object(mesh, name)  # a bad file fails here
        change = self.edit(f"add {name!r}", lambda s: s.objects.append(obj))
        self.emit(
            EventKind.STATUS, message=f"added {name!r} ({mesh}); compare models on it to place it"
        )
        return change

    def remove_object(self) -> Change:
        """Remove the compared object; the views then compare the first object left, with the
        left view's model."""
        if len(self.scene.objects) < 2:
            raise ValueError("a scene needs at least one object")
        gone = self.scene.subject.name

        def fn(s: Scene) -> None:
            left = s.subject
            s.objects = [o for o in s.objects if o.name != gone]
            s.objects[0] = replace(s.objects[0], model=left.model, params=dict(left.params))
            s.views.object = s.objects[0].name

        change = self.edit(f"remove {gone!r}", fn)
        self.emit(EventKind.STATUS, message=f"removed {gone!r}")
        return change

    def set_linked(self, on: bool) -> Change:
        """One camera for both views (True) or one each."""
        self.link.set_linked(on)
        change = self.edit(
            "link cameras" if on else "unlink cameras",
            lambda s: setattr(s.views, "linked", bool(on)),
        )
        self.render_all()
        return change

    # ------------------------------------------------------------------
    # The pixel probe
    def probe(self, point: Sequence[float], normal: Sequence[float], index: int) -> dict:
        """What the two views compute at a surface point of object ``index`` (world
        coordinates): each side's linear RGB (the shading equation in NumPy, textures left
        out), ``n.l`` of every light, ``n.v``, the object's name."""
        p = np.asarray(point, dtype=float)
        n = np.asarray(normal, dtype=float)
        n = n / (np.linalg.norm(n) or 1.0)
        cam = self.views["left"].renderer.GetActiveCamera()
        if cam.GetParallelProjection():
            v = np.asarray(cam.GetPosition()) - np.asarray(cam.GetFocalPoint())
        else:
            v = np.asarray(cam.GetPosition()) - p
        v = v / (np.linalg.norm(v) or 1.0)
        lights = self.views["left"].resolved_lights()
        out: dict[str, Any] = {
            "object": self.scene.objects[index].name,
            "position": tuple(float(c) for c in p),
            "n_dot_v": float(n @ v),
            "n_dot_l": [float(n @ light_vectors(lt, p[None], n[None])[0][0]) for lt in lights],
        }
        for side in SIDES:
            obj = self.scene.for_side(side).objects[index]
            shown = self.views[side].objects
            # the tangent the views' shaders use: the mesh's (or the object's y axis)
            axis = shown[index].tangent_axis(p) if index < len(shown) else obj.matrix()[:3, 1]
            rgb = shade(self.models.get(obj.model), n[None], p[None], v[None], lights, obj.params,
                        obj.material, self.scene.ambient, tangent_axis=axis)[0]  # fmt: skip
            out[side] = tuple(float(c) for c in rgb)
        return out

    # ------------------------------------------------------------------
    # Plugins
    def reload_models(self) -> list[str]:
        """Re-import the plugin files and show every model's new code.

        Values that a model still has are kept, others dropped; a model that is gone is
        replaced by Lambert; a model whose new GLSL does not compile keeps its last good
        code in the views. Returns the messages for the user, one per problem (empty:
        all went well).
        """
        in_use = {o.model for o in self.scene.objects} | {self.scene.views.right.model}
        old = {name: self.models.get(name) for name in in_use}
        self.models.pinned.clear()
        errors = [str(e) for e in self.plugins.reload()]
        scene = self.scene.copy()
        where = {id(v): w for v, w in self._model_slots(scene)}
        for view, _ in self._model_slots(scene):
            if view.model not in self.registry:
                errors.append(f"model {view.model!r} is gone after reloading; {where[id(view)]} "
                              "shows Lambert")  # fmt: skip
                view.model, view.params = "lambert", {}
            else:
                view.params = kept_values(self.registry.get(view.model), view.params)
        for _ in range(len(in_use) + 1):
            try:
                self._show(scene, check=True)
                break
            except ShaderCompileError as exc:
                if exc.model not in old or exc.model in self.models.pinned:
                    raise
                self.models.pinned[exc.model] = old[exc.model]
                errors.append(f"{str(exc).splitlines()[0]} {'; '.join(exc.entries)}; the views "
                              "keep its last good code")  # fmt: skip
        before, self.scene = self.scene, scene
        self.emit(EventKind.CHANGED, Change("reload models", before, scene, aspects(before, scene)))
        return errors

    @staticmethod
    def _model_slots(scene: Scene):
        """Every (model, params) holder of the document and where it is shown."""
        for obj in scene.objects:
            yield obj, ("the left view" if obj is scene.subject else f"object {obj.name!r}")
        yield scene.views.right, "the right view"

    def close(self) -> None:
        """Cancel the running jobs (without waiting), release the views' shaders and the
        camera link."""
        self.cancel_jobs()
        self.link.close()
        for sv in self.views.values():
            sv.close()
