"""The model registry: built-in and third-party models, one mechanism.

Every model, built-in or not, comes in through the entry-point group
``vislight.models``. A third-party package needs nothing but an entry in its
own ``pyproject.toml``::

    [project.entry-points."vislight.models"]
    toon = "vislight_toon:Toon"

An entry point may name a model class or a list/tuple of model classes.
:func:`register` adds a model at run time. A plugin that fails to import or
declares a bad schema is recorded in :attr:`Registry.errors` with its name and
the reason; every other model keeps working. So is a broken plugin of a model
loaded from an entry point (its ``plugin_errors``: the ``microfacet`` model's
term plugins, :mod:`vislight.models.terms`).
"""

from __future__ import annotations

import traceback
from collections.abc import Iterator
from contextlib import nullcontext
from dataclasses import dataclass
from importlib import metadata
from typing import Any

from .base import LightingModel
from .guard import PluginExit, PluginTimeout, import_timeout, plugin_code

__all__ = [
    "ENTRY_POINT_GROUP",
    "PluginError",
    "describe_import_failure",
    "plugin_entry_points",
    "DuplicateModelError",
    "UnknownModelError",
    "Registry",
    "default_registry",
    "register",
    "get_model",
]

#: The entry-point group every model comes in through, built-in or third-party.
ENTRY_POINT_GROUP = "vislight.models"


@dataclass(frozen=True)
class PluginError:
    """A model plugin (or a microfacet term plugin) that could not be used, and why.

    Attributes
    ----------
    name : str
        The entry point's, the file's or the model's name.
    source : str
        Where it came from (``entry point toon = vislight_toon:Toon in vislight-toon 0.1``,
        ``plugin file /path/toon.py``).
    reason : str
        What went wrong, in one line.
    kind : str
        ``"model"``, or ``"term"`` for a term of the ``microfacet`` model
        (:mod:`vislight.models.terms`).
    """

    name: str
    source: str
    reason: str
    kind: str = "model"

    def __str__(self) -> str:
        return f"{self.kind} plugin {self.name!r} ({self.source}): {self.reason}"


class DuplicateModelError(ValueError):
    """Two models claim the same name."""


class UnknownModelError(KeyError):
    """No model of that name is registered."""

    def __str__(self) -> str:  # KeyError quotes its argument otherwise
        return str(self.args[0])


def describe_import_failure(exc: BaseException) -> str:
    r"""What a plugin's import raised, in one line.

    ``SystemExit`` and ``KeyboardInterrupt`` included: a plugin that calls ``sys.exit()``
    is a broken plugin, not an exit.

    Parameters
    ----------
    exc : BaseException
        What the import raised.

    Returns
    -------
    str
        ``TypeName: message`` on one line (whitespace collapsed).

    Examples
    --------
    >>> describe_import_failure(ValueError("bad\n  value"))
    'ValueError: bad value'
    >>> describe_import_failure(SystemExit(2))
    'called sys.exit(2) while being imported'
    """
    if isinstance(exc, (PluginTimeout, PluginExit)):
        return f"{exc} while being imported"
    if isinstance(exc, SystemExit):
        return f"called sys.exit({exc.code!r}) while being imported"
    if isinstance(exc, KeyboardInterrupt):
        return "raised KeyboardInterrupt while being imported"
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _describe_exception(exc: BaseException) -> str:
    last = traceback.extract_tb(exc.__traceback__)[-1:] if exc.__traceback__ else []
    where = f" (at {last[0].filename}:{last[0].lineno})" if last else ""
    return f"{describe_import_failure(exc)}{where}"


class Registry:
    """Lighting models by name, with the source each came from.

    Attributes
    ----------
    errors : list of PluginError
        The plugins that could not be used (failed imports, bad declarations, taken names).

    Examples
    --------
    >>> from vislight.models.lambert import Lambert
    >>> r = Registry()
    >>> r.register(Lambert) is Lambert
    True
    >>> r.names(), "lambert" in r, len(r)
    (['lambert'], True, 1)
    >>> r.get("lambrt")
    Traceback (most recent call last):
    ...
    vislight.models.registry.UnknownModelError: unknown model 'lambrt' (available: lambert)
    """

    def __init__(self) -> None:
        self._models: dict[str, type[LightingModel]] = {}
        self._sources: dict[str, str] = {}
        self.errors: list[PluginError] = []

    # ------------------------------------------------------------------
    def load_entry_points(self, group: str = ENTRY_POINT_GROUP) -> Registry:
        """Load every model of an entry-point group; failures go to :attr:`errors`.

        The built-ins come first, so that a third party cannot shadow them; then the
        others by distribution. An entry point names a model class or a list of them.

        Parameters
        ----------
        group : str
            The entry-point group (:data:`ENTRY_POINT_GROUP`).

        Returns
        -------
        Registry
            This registry.
        """
        for name, source, loaded in plugin_entry_points(group, "model plugin"):
            if isinstance(loaded, BaseException):
                self.errors.append(PluginError(name, source, _describe_exception(loaded)))
                continue
            models = loaded
            for m in models:
                if not (isinstance(m, type) and issubclass(m, LightingModel)):
                    self.errors.append(
                        PluginError(name, source, f"{m!r} is not a LightingModel subclass")
                    )
                    continue
                try:
                    self.register(m, source)
                except DuplicateModelError as exc:
                    self.errors.append(PluginError(m.name, source, str(exc)))
                    continue
                # a composed model's own broken plugins (the microfacet model's terms)
                self.errors.extend(e for e in m.plugin_errors if e not in self.errors)
        return self

    def register(
        self, model: type[LightingModel], source: str | None = None
    ) -> type[LightingModel]:
        """Add a model; usable as a class decorator.

        Parameters
        ----------
        model : type of LightingModel
            The model class (registering the same class again is a no-op).
        source : str, optional
            Where it comes from, for listings and errors (default: ``register() of
            <module>.<class>``).

        Returns
        -------
        type of LightingModel
            ``model``.

        Raises
        ------
        TypeError
            ``model`` is not a :class:`LightingModel` subclass.
        DuplicateModelError
            Another class has its name; the message names both sources.
        """
        if not (isinstance(model, type) and issubclass(model, LightingModel)):
            raise TypeError(f"{model!r} is not a LightingModel subclass")
        source = source or f"register() of {model.__module__}.{model.__qualname__}"
        old = self._models.get(model.name)
        if old is not None and old is not model:
            raise DuplicateModelError(
                f"model name {model.name!r} is taken: {self._sources[model.name]} and {source}"
            )
        self._models[model.name] = model
        self._sources[model.name] = source
        return model

    def unregister(self, name: str) -> None:
        """Remove the model called ``name`` (nothing happens if there is none).

        Parameters
        ----------
        name : str
            The model's name.
        """
        self._models.pop(name, None)
        self._sources.pop(name, None)

    # ------------------------------------------------------------------
    def get(self, name: str) -> type[LightingModel]:
        """The model called ``name``.

        Parameters
        ----------
        name : str
            The model's name.

        Returns
        -------
        type of LightingModel

        Raises
        ------
        UnknownModelError
            No such model: the message lists the available ones, or says why a plugin of
            that name is not available (its :class:`PluginError`).
        """
        try:
            return self._models[name]
        except KeyError:
            broken = [e for e in self.errors if e.name == name]
            if broken:
                raise UnknownModelError(f"model {name!r} is not available: {broken[0]}") from None
            raise UnknownModelError(
                f"unknown model {name!r} (available: {', '.join(self.names())})"
            ) from None

    def source(self, name: str) -> str:
        """Where the model called ``name`` came from (``KeyError`` if it is not registered).

        Parameters
        ----------
        name : str
            The model's name.

        Returns
        -------
        str
            The entry point, the plugin file or ``register() of <module>.<class>``.
        """
        return self._sources[name]

    def names(self) -> list[str]:
        """Model names, in listing order (``order``, then name)."""
        return [m.name for m in self.models()]

    def models(self) -> list[type[LightingModel]]:
        """Model classes, in listing order (``order``, then name)."""
        return sorted(self._models.values(), key=lambda m: (m.order, m.name))

    def __contains__(self, name: object) -> bool:
        return name in self._models

    def __iter__(self) -> Iterator[type[LightingModel]]:
        return iter(self.models())

    def __len__(self) -> int:
        return len(self._models)


_default: Registry | None = None


def default_registry() -> Registry:
    """The process-wide registry, loaded from entry points on first use.

    Returns
    -------
    Registry
        The same registry at every call.
    """
    global _default
    if _default is None:
        _default = Registry().load_entry_points()
    return _default


def register(model: type[LightingModel], source: str | None = None) -> type[LightingModel]:
    """Register a model in the default registry (also a class decorator).

    A package's model needs no call: its entry point registers it. Call it (or decorate
    the class with it) for a model defined at run time, e.g. in a test.

    Parameters
    ----------
    model : type of LightingModel
        The model class.
    source : str, optional
        Where it comes from (:meth:`Registry.register`).

    Returns
    -------
    type of LightingModel
        ``model``.

    Raises
    ------
    DuplicateModelError
        Its name is taken by another class.
    """
    return default_registry().register(model, source)


def get_model(name: str) -> type[LightingModel]:
    """The registered model called ``name`` (in the default registry).

    Parameters
    ----------
    name : str
        The model's name (``vislight models`` lists them).

    Returns
    -------
    type of LightingModel

    Raises
    ------
    UnknownModelError
        No such model (the message lists the available ones).

    Examples
    --------
    >>> get_model("blinn-phong").label
    'Blinn-Phong'
    """
    return default_registry().get(name)


def plugin_entry_points(
    group: str, what: str
) -> Iterator[tuple[str, str, list[Any] | BaseException]]:
    """Load the entry points of a plugin group, the built-ins first (in their declared order,
    so that a third party cannot shadow them), then the others by distribution, each once.

    A third party's import runs under its time budget with its prints on stderr
    (:func:`~vislight.models.guard.plugin_code`); whatever it raises is handed back, not raised.

    Parameters
    ----------
    group : str
        The entry-point group.
    what : str
        What its plugins are, for the time budget's message (``"model plugin"``).

    Yields
    ------
    name : str
        The entry point's name.
    source : str
        ``entry point NAME = VALUE in DISTRIBUTION VERSION``.
    loaded : list or BaseException
        What it names (a list as it is, anything else as a list of one), or what its import
        raised.
    """
    eps = list(metadata.entry_points(group=group))
    eps.sort(
        key=lambda e: (
            (0, "") if e.value.startswith("vislight.") else (1, e.dist.name if e.dist else "")
        )
    )
    seen: set[tuple[str, str]] = set()
    for ep in eps:
        if (ep.name, ep.value) in seen:  # the same distribution visible twice on sys.path
            continue
        seen.add((ep.name, ep.value))
        dist = f"{ep.dist.name} {ep.dist.version}" if ep.dist else "unknown distribution"
        source = f"entry point {ep.name} = {ep.value} in {dist}"
        guard = plugin_code(import_timeout(), f"{what} {ep.name!r} ({source})")
        try:
            with nullcontext() if ep.value.startswith("vislight.") else guard:
                obj = ep.load()
        except BaseException as exc:  # noqa: BLE001 - a plugin may raise anything, exits too
            yield ep.name, source, exc
            continue
        yield ep.name, source, list(obj) if isinstance(obj, (list, tuple)) else [obj]
