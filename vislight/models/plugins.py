"""Model plugins as plain ``.py`` files in a folder: the quick edit-and-look loop.

Besides entry points, every ``*.py`` file in a plugin folder (the per-user
folder :func:`user_plugin_dir` and any ``--plugins DIR``) may define
:class:`~vislight.models.LightingModel` subclasses; each one defined in the file
is registered. :meth:`PluginFolders.reload` re-imports the files, so an edited
model is picked up without restarting. A file that fails to import is recorded
in the registry's ``errors``; the other models keep working.
:func:`load_plugins` sets the folders up and loads them (the command line and
the app alike).
"""

from __future__ import annotations

import importlib.util
import os
import stat
import sys
import traceback
from collections.abc import Iterable
from pathlib import Path

from vislight.models.base import LightingModel
from vislight.models.guard import import_timeout, plugin_code
from vislight.models.registry import (
    DuplicateModelError,
    PluginError,
    Registry,
    describe_import_failure,
)

__all__ = ["user_plugin_dir", "PluginFolders", "load_plugins"]


def user_plugin_dir() -> Path:
    """The per-user plugin folder (it need not exist).

    Returns
    -------
    Path
        ``$VISLIGHT_PLUGINS`` if set, else ``$XDG_DATA_HOME/vislight/plugins``
        (``~/.local/share/vislight/plugins`` without ``XDG_DATA_HOME``).
    """
    env = os.environ.get("VISLIGHT_PLUGINS")
    if env:
        return Path(env)
    base = os.environ.get("XDG_DATA_HOME") or os.path.join(
        os.path.expanduser("~"), ".local", "share"
    )
    return Path(base) / "vislight" / "plugins"


class PluginFolders:
    r"""The plugin folders of one registry, loadable and reloadable.

    Every ``*.py`` file of a folder (not ``_*.py``) is imported as a module of its own;
    each :class:`~vislight.models.LightingModel` subclass the file defines (with a
    ``name`` of its own) is registered, with no ``register()`` call.

    Parameters
    ----------
    registry : Registry
        Where the files' models are registered.
    folders : iterable of path
        The folders, in loading order.

    Attributes
    ----------
    registry : Registry
        The registry.
    folders : list of Path
        The folders.
    warnings : list of str
        Problems with the folders themselves.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "flat.py").write_text(
    ...     "from vislight.models import LightingModel\n"
    ...     "class Flat(LightingModel):\n"
    ...     "    name, terms, needs = 'flat', ('diffuse',), ()\n"
    ...     "    glsl = 'float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 1.0; }'\n"
    ...     "    def diffuse(self, n, l, v, p):\n"
    ...     "        return 1.0 + 0.0 * n[..., 0]\n"
    ... )
    >>> plugins = PluginFolders(Registry(), [folder])
    >>> plugins.load(), plugins.names()
    ([], ['flat'])
    """

    def __init__(self, registry: Registry, folders: Iterable[str | os.PathLike] = ()) -> None:
        self.registry = registry
        self.folders = [Path(f) for f in folders]
        self._loaded: dict[Path, list[str]] = {}  # file -> model names it registered
        #: Problems with the folders themselves (one line each), e.g. a named folder that does
        #: not exist; :func:`load_plugins` fills it.
        self.warnings: list[str] = []

    def add(self, folder: str | os.PathLike) -> None:
        """Add a folder (once), loaded by the next :meth:`load`.

        Parameters
        ----------
        folder : path
            The folder.
        """
        folder = Path(folder)
        if folder not in self.folders:
            self.folders.append(folder)

    def files(self) -> list[Path]:
        """The plugin files, folder by folder, sorted by name.

        Returns
        -------
        list of Path
            Every ``*.py`` not starting with ``_`` of the folders that exist.
        """
        out = []
        for folder in self.folders:
            if folder.is_dir():
                out += sorted(p for p in folder.glob("*.py") if not p.name.startswith("_"))
        return out

    def load(self) -> list[PluginError]:
        """(Re-)import every plugin file (also called :meth:`reload`).

        The models the previous pass registered are unregistered first, and its errors
        removed from the registry's ``errors``; an edited file's model is picked up.

        Returns
        -------
        list of PluginError
            The errors of this pass (also added to the registry's ``errors``): a file
            that fails to import (with the line), a taken name, a file without a model.
        """
        for names in self._loaded.values():
            for name in names:
                self.registry.unregister(name)
        files = self.files()
        self.registry.errors[:] = [
            e for e in self.registry.errors if not e.source.startswith("plugin file ")
        ]
        self._loaded = {}
        errors: list[PluginError] = []
        for path in files:
            source = f"plugin file {path}"
            mod_name = f"vislight_plugin_{abs(hash(os.path.abspath(path)))}"
            problem = _file_problem(path)
            if problem:
                errors.append(PluginError(path.stem, source, problem))
                continue
            try:
                spec = importlib.util.spec_from_file_location(mod_name, path)
                module = importlib.util.module_from_spec(spec)
                sys.modules[mod_name] = module
                # Under a time budget, its prints on stderr.
                with plugin_code(import_timeout(), f"model plugin {path.stem!r} ({source})"):
                    spec.loader.exec_module(module)
            except BaseException as exc:  # noqa: BLE001 - a plugin may raise anything, exits too
                sys.modules.pop(mod_name, None)
                tb = traceback.extract_tb(exc.__traceback__)
                here = os.path.abspath(path)
                where = next(
                    (
                        f" (line {f.lineno})"
                        for f in reversed(tb)
                        if os.path.abspath(f.filename) == here
                    ),
                    "",
                )
                reason = describe_import_failure(exc)
                errors.append(PluginError(path.stem, source, f"{reason}{where}"))
                continue
            names = []
            for obj in vars(module).values():
                if (
                    isinstance(obj, type)
                    and issubclass(obj, LightingModel)
                    and obj.__module__ == mod_name
                    and "name" in obj.__dict__
                ):
                    try:
                        self.registry.register(obj, source)
                        names.append(obj.name)
                    except DuplicateModelError as exc:
                        errors.append(PluginError(obj.name, source, str(exc)))
            if not names and not any(e.source == source for e in errors):
                errors.append(PluginError(path.stem, source, "defines no LightingModel subclass"))
            self._loaded[path] = names
        self.registry.errors.extend(errors)
        return errors

    reload = load

    def names(self) -> list[str]:
        """The names of the models the last :meth:`load` registered.

        Returns
        -------
        list of str
        """
        return [n for names in self._loaded.values() for n in names]


def _file_problem(path: Path) -> str | None:
    """Why a plugin file cannot be imported before it is opened: a symlink loop, a FIFO
    (whose open would block), a device or a folder named ``*.py``."""
    try:
        st = os.stat(path)
    except OSError as exc:
        return f"cannot read it: {exc.strerror or exc}"
    if not stat.S_ISREG(st.st_mode):
        return "not a regular file"
    return None


def load_plugins(
    registry: Registry, folders: Iterable[str | os.PathLike] = (), user: bool = True
) -> PluginFolders:
    """Set up the plugin folders of ``registry`` and load them.

    Parameters
    ----------
    registry : Registry
        Where the plugins' models are registered (their errors go to its ``errors``).
    folders : iterable of path
        Folders named by the user (``--plugins DIR``), loaded after the per-user folder.
    user : bool
        Also load the per-user folder, :func:`user_plugin_dir` (``$VISLIGHT_PLUGINS``
        or ``~/.local/share/vislight/plugins``); it need not exist.

    Returns
    -------
    PluginFolders
        Loaded (reload it with :meth:`PluginFolders.reload`); its ``warnings`` name
        each of ``folders`` that does not exist or is not a folder.
    """
    named = [Path(f) for f in folders]
    plugins = PluginFolders(registry, ([user_plugin_dir()] if user else []) + named)
    for folder in named:
        if not folder.exists():
            plugins.warnings.append(f"plugin folder {str(folder)!r} does not exist")
        elif not folder.is_dir():
            plugins.warnings.append(f"plugin folder {str(folder)!r} is not a folder")
    plugins.load()
    return plugins
