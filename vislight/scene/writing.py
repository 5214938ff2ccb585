"""Writing scene documents as TOML (the standard library only reads TOML)."""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path
from typing import Any

from vislight.files import atomic_write
from vislight.scene.document import Scene

__all__ = ["write_toml", "scene_to_toml", "save_scene"]


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"cannot write {v!r} to a session")
        r = repr(v)
        return r if ("." in r or "e" in r or "inf" in r) else r + ".0"
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else json.dumps(k)


def _is_table_array(v: Any) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def write_toml(data: dict[str, Any], prefix: str = "") -> str:
    """Serialise nested dicts (tables), lists of dicts (arrays of tables) and scalars.

    Parameters
    ----------
    data : dict
        The tables.
    prefix : str
        The key path of ``data`` itself (for nested tables).

    Returns
    -------
    str
        TOML text.

    Examples
    --------
    >>> print(write_toml({"scene": {"ambient": [0.1, 0.1, 0.1]}, "lights": [{"kind": "point"}]}))
    [scene]
    ambient = [0.1, 0.1, 0.1]
    <BLANKLINE>
    [[lights]]
    kind = "point"
    <BLANKLINE>
    """
    lines: list[str] = []
    for k, v in data.items():
        if not isinstance(v, dict) and not _is_table_array(v):
            lines.append(f"{_key(k)} = {_toml_value(v)}")
    for k, v in data.items():
        name = f"{prefix}.{_key(k)}" if prefix else _key(k)
        tables = [v] if isinstance(v, dict) else v if _is_table_array(v) else []
        for item in tables:
            lines.append("")
            lines.append(f"[{name}]" if isinstance(v, dict) else f"[[{name}]]")
            body = write_toml(item, name)
            if body:
                lines.append(body)
    return "\n".join(lines).strip("\n") + "\n" if lines else ""


def scene_to_toml(scene: Scene) -> str:
    """The scene file's text (with the app's ``[views]`` table where the scene has views).

    Parameters
    ----------
    scene : Scene
        A scene whose meshes and models are named (not built in code).

    Returns
    -------
    str
        TOML that :func:`~vislight.scene.reading.scene_from_toml` reads back as ``scene``.

    Examples
    --------
    >>> from vislight.scene import Scene, scene_from_toml
    >>> scene = Scene.single("sphere", "ward", {"alpha": 0.2})
    >>> scene_from_toml(scene_to_toml(scene)) == scene
    True
    """
    head = (
        "# vislight session: a scene file with the app's two views ([views])\n"
        if scene.views is not None
        else "# vislight scene\n"
    )
    return head + re.sub(r"\n{3,}", "\n\n", write_toml(scene.to_dict()))


def save_scene(scene: Scene, path: str | os.PathLike) -> Path:
    """Write the scene file atomically (a crash never leaves half a file).

    Parameters
    ----------
    scene : Scene
        The scene (:func:`scene_to_toml`).
    path : path
        The file to write.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    OSError
        The file cannot be written (:func:`vislight.files.atomic_write`).
    """
    return atomic_write(path, scene_to_toml(scene))
