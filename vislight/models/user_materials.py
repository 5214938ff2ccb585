"""The user's own measured materials: MERL tables in the user's materials folder (NumPy only).

``vislight materials --add FILE.binary [--name N]`` validates a raw MERL table
(:func:`vislight.models.merl_table.read_table`) and copies it to ``N.binary`` in
:func:`folder` (``$XDG_DATA_HOME/vislight/materials``, else
``~/.local/share/vislight/materials``): atomically, a temporary file in that folder renamed
over the name, so the folder never holds half a table. ``--remove N`` deletes it. Each table
there is a material of the source ``user``, listed with the shipped ones
(:func:`vislight.models.measured_data.materials`): the measured model's ``material``, the
reference ``user:N``, the study's ``--materials user`` and the app's browser.

A table that was damaged after it was added is left out of the list with one line
(:func:`problems`) rather than stopping the others.
"""

from __future__ import annotations

import os
import re
import shutil
from functools import lru_cache
from pathlib import Path

from .merl_table import FILE_BYTES, MerlTable, MerlTableError, read_table

__all__ = [
    "SUFFIX",
    "NAME_PATTERN",
    "UserMaterialError",
    "folder",
    "names",
    "path_of",
    "table",
    "problems",
    "add",
    "remove",
    "check_name",
]

#: The suffix of a table in the folder.
SUFFIX = ".binary"
#: What a user material's name may be: a lower-case letter, then letters, digits, ``_`` and
#: single ``-`` (a choice of the measured model's ``material``), at most 64 characters.
NAME_PATTERN = re.compile(r"(?=.{1,64}$)[a-z][a-z0-9_]*(-[a-z0-9_]+)*")


class UserMaterialError(ValueError):
    """A user material cannot be added or removed (one line: the name or file and why)."""


def folder() -> Path:
    """The user's materials folder (it may not exist yet).

    Returns
    -------
    Path
        ``$XDG_DATA_HOME/vislight/materials``, else ``~/.local/share/vislight/materials``.
    """
    base = os.environ.get("XDG_DATA_HOME") or os.path.join(os.path.expanduser("~"), ".local/share")
    return Path(base) / "vislight" / "materials"


def check_name(name: str) -> str:
    """``name`` if it can name a user material, else :class:`UserMaterialError`.

    Examples
    --------
    >>> check_name("my-paint")
    'my-paint'
    """
    if not isinstance(name, str) or not NAME_PATTERN.fullmatch(name):
        raise UserMaterialError(
            f"material name {name!r}: use lower-case letters, digits, '_' and single '-' "
            "(at most 64, starting with a letter)"
        )
    return name


def names() -> list[str]:
    """The user materials in the folder, sorted (damaged tables included: see :func:`problems`).

    Returns
    -------
    list of str
    """
    d = folder()
    if not d.is_dir():
        return []
    out = []
    for p in d.iterdir():
        if p.suffix == SUFFIX and NAME_PATTERN.fullmatch(p.stem) and p.is_file():
            out.append(p.stem)
    return sorted(out)


def path_of(name: str) -> Path:
    """Where user material ``name``'s table is (or would be)."""
    return folder() / f"{check_name(name)}{SUFFIX}"


@lru_cache(maxsize=4)
def _table(path: str, mtime_ns: int, size: int) -> MerlTable:
    return read_table(path)


def table(name_or_path: str | os.PathLike) -> MerlTable:
    """A user material's table (or any table file), read once per version of the file.

    Parameters
    ----------
    name_or_path : str or path-like
        A user material's name, or a path (a :class:`~pathlib.Path`, or a string with a ``/``).

    Returns
    -------
    MerlTable

    Raises
    ------
    MerlTableError
        The file is missing, unreadable or not a MERL table.
    """
    s = str(name_or_path)
    p = Path(s) if isinstance(name_or_path, os.PathLike) or os.sep in s else path_of(s)
    try:
        st = p.stat()
    except OSError as exc:
        raise MerlTableError(
            f"MERL table {str(p)!r}: cannot be read ({exc.strerror or type(exc).__name__})"
        ) from None
    return _table(str(p), st.st_mtime_ns, st.st_size)


def problems() -> list[str]:
    """One line per table in the folder that is no longer a MERL table (its size is checked,
    not its values: those are checked where it is read)."""
    out = []
    for n in names():
        size = path_of(n).stat().st_size
        if size != FILE_BYTES:
            out.append(f"user material {n!r}: {path_of(n)} is {size} bytes, not a MERL table")
    return out


def add(source: str | os.PathLike, name: str | None = None, shipped: tuple[str, ...] = ()) -> Path:
    """Validate a MERL table and copy it into the folder as ``name`` (atomically).

    Parameters
    ----------
    source : path-like
        The ``.binary`` file.
    name : str, optional
        The material's name (default: the file's name without its suffix, lower-cased).
    shipped : tuple of str
        Names that are taken (the shipped materials).

    Returns
    -------
    Path
        The copy.

    Raises
    ------
    MerlTableError
        ``source`` is not a MERL table.
    UserMaterialError
        A bad or taken name, or the folder cannot be written.
    """
    src = Path(source)
    if name is None:
        name = src.stem.lower()
    check_name(name)
    same = {n.replace("-", "_") for n in shipped}  # one GLSL constant each (MATERIAL_A_B)
    if name.replace("-", "_") in same:
        raise UserMaterialError(
            f"material name {name!r} is a shipped material's: choose another with --name"
        )
    taken = [n for n in names() if n != name and n.replace("-", "_") == name.replace("-", "_")]
    if taken:
        raise UserMaterialError(
            f"material name {name!r} differs from user material {taken[0]!r} only in '-' and "
            "'_': choose another with --name"
        )
    read_table(src)  # one line if it is not a MERL table
    dest = path_of(name)
    if dest.exists():
        raise UserMaterialError(
            f"user material {name!r} exists ({dest}): remove it first "
            f"(vislight materials --remove {name})"
        )
    tmp = dest.with_name(f".{dest.name}.{os.getpid()}.tmp")
    try:
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, tmp)
        os.replace(tmp, dest)
    except OSError as exc:
        raise UserMaterialError(
            f"cannot write {dest}: {exc.strerror or type(exc).__name__}"
        ) from None
    finally:
        tmp.unlink(missing_ok=True)
    return dest


def remove(name: str) -> Path:
    """Delete user material ``name``'s table.

    Returns
    -------
    Path
        The file removed.

    Raises
    ------
    UserMaterialError
        No such user material, or it cannot be removed.
    """
    p = path_of(name)
    if not p.is_file():
        known = ", ".join(names()) or "none"
        raise UserMaterialError(f"no user material {name!r} (user materials: {known})")
    try:
        p.unlink()
    except OSError as exc:
        raise UserMaterialError(
            f"cannot remove {p}: {exc.strerror or type(exc).__name__}"
        ) from None
    return p
