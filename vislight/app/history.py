"""Changes of the app's document, what they touched, and the undo/redo history.

Every change is a :class:`Change`: the document before and after, a
description for the Edit menu, and the *aspects* it touched (computed by
:func:`aspects`, never declared by hand), so each listener refreshes only what
changed. Changes are undone by showing the document before; consecutive
changes with the same ``merge`` key (one slider dragged) are one step.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from vislight.scene.document import Scene

__all__ = ["Change", "History", "aspects"]


def aspects(before: Scene | None, after: Scene) -> frozenset[str]:
    """What differs between two documents.

    ``objects`` (objects added, removed or renamed, or another object compared),
    ``mesh`` (or its normals' crease angle), ``model:left``, ``params:left``,
    ``model:right``, ``params:right``,
    ``material``, ``textures``, ``transform`` (of the compared object),
    ``others`` (anything of another object), ``lights``, ``ambient``,
    ``background``, ``linked``, ``display`` (the views' exposure, clipped-pixel marks and
    display transform), ``camera``, ``environment``; everything for a first document.
    """
    if before is None:
        return frozenset(ALL)
    out: set[str] = set()
    if [o.name for o in before.objects] != [o.name for o in after.objects] or (
        before.subject_index() != after.subject_index()
    ):
        out.add("objects")
    else:
        i = after.subject_index()
        a, b = before.objects[i], after.objects[i]
        for name, x, y in (
            ("mesh", (a.mesh, a.crease_angle), (b.mesh, b.crease_angle)),
            ("model:left", a.model, b.model),
            ("params:left", a.params, b.params),
            ("material", a.material, b.material),
            ("textures", a.textures, b.textures),
            ("transform", a.transform, b.transform),
        ):
            if x != y:
                out.add(name)
        if [o for k, o in enumerate(before.objects) if k != i] != [
            o for k, o in enumerate(after.objects) if k != i
        ]:
            out.add("others")
    rb = before.views.right if before.views else None
    ra = after.views.right if after.views else None
    if (rb.model if rb else None) != (ra.model if ra else None):
        out.add("model:right")
    if (rb.params if rb else None) != (ra.params if ra else None):
        out.add("params:right")
    if (before.views.linked if before.views else True) != (
        after.views.linked if after.views else True
    ):
        out.add("linked")
    if _display(before) != _display(after):
        out.add("display")
    for name in ("lights", "ambient", "background", "camera", "environment"):
        if getattr(before, name) != getattr(after, name):
            out.add(name)
    return frozenset(out)


def _display(scene: Scene) -> tuple[float, bool, str]:
    v = scene.views
    return (v.exposure, v.mark_clipped, v.display) if v is not None else (1.0, False, "srgb")


#: Every aspect (a new document touches them all).
ALL = (
    "objects", "mesh", "model:left", "params:left", "model:right", "params:right", "material",
    "textures", "transform", "others", "lights", "ambient", "background", "linked", "display",
    "camera", "environment",
)  # fmt: skip


@dataclass(frozen=True)
class Change:
    """One change of the document.

    Attributes
    ----------
    text : str
        What it did, for the Edit menu (``"left view: Phong"``).
    before, after : Scene
        The whole document before and after (documents are small; meshes are
        not copied).
    aspects : frozenset of str
        What it touched (:func:`aspects`).
    merge : str or None
        Consecutive changes with the same key are one undo step.
    """

    text: str
    before: Scene
    after: Scene
    aspects: frozenset[str]
    merge: str | None = None

    def touches(self, *names: str) -> bool:
        """Whether the change touched any of these aspects."""
        return any(n in self.aspects for n in names)

    def merged(self, later: Change) -> Change:
        """This change followed by ``later``, as one."""
        return Change(
            later.text, self.before, later.after, aspects(self.before, later.after), later.merge
        )


class History:
    """Undo and redo of :class:`Change` s, with a clean mark (the document as last saved)."""

    def __init__(self, limit: int = 500) -> None:
        self.limit = limit
        self._undo: list[Change] = []
        self._redo: list[Change] = []
        self._clean: int | None = 0  # len(self._undo) at the clean mark; None: unreachable

    def push(self, change: Change) -> None:
        """Record a change that was just made."""
        if (
            change.merge is not None
            and self._undo
            and self._undo[-1].merge == change.merge
            and self._clean != len(self._undo)
        ):
            self._undo[-1] = self._undo[-1].merged(change)
        else:
            self._undo.append(change)
            if len(self._undo) > self.limit:
                del self._undo[0]
                self._clean = None if self._clean in (None, 0) else self._clean - 1
        if self._clean is not None and self._clean > len(self._undo) - 1:
            self._clean = None  # the saved state was in the redo branch
        self._redo.clear()

    @property
    def can_undo(self) -> bool:
        return bool(self._undo)

    @property
    def can_redo(self) -> bool:
        return bool(self._redo)

    def undo(self) -> Change | None:
        """The change to undo (its ``before`` is to be shown), or None."""
        if not self._undo:
            return None
        change = self._undo.pop()
        self._redo.append(change)
        return change

    def redo(self) -> Change | None:
        """The change to redo (its ``after`` is to be shown), or None."""
        if not self._redo:
            return None
        change = self._redo.pop()
        self._undo.append(change)
        return change

    def undo_text(self) -> str | None:
        return self._undo[-1].text if self._undo else None

    def redo_text(self) -> str | None:
        return self._redo[-1].text if self._redo else None

    def set_clean(self) -> None:
        """The document is saved as it is now."""
        self._clean = len(self._undo)

    @property
    def clean(self) -> bool:
        """Whether the document is as last saved (or opened)."""
        return self._clean == len(self._undo)

    def clear(self, saved: bool = True) -> None:
        """Forget every change; ``saved=False``: the document shown is in no file (a recovered
        autosave), so it counts as modified until saved."""
        self._undo.clear()
        self._redo.clear()
        self._clean = 0 if saved else None

    def __iter__(self) -> Iterable[Change]:
        return iter(self._undo)
