"""Validating parsed TOML: every problem reported at once, each with its key path and line."""

from __future__ import annotations

import json
import math
import tomllib
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from vislight.models import default_registry
from vislight.models.schema import ParamValueError
from vislight.scene.document import ViewState
from vislight.scene.lights import LIGHT_KINDS, Light, LightError
from vislight.scene.limits import MAX_TOML_DEPTH, scene_value_problems

__all__ = ["SessionError", "TomlReader", "parse_toml", "toml_depth", "MAX_UNKNOWN_KEYS"]

#: At most this many unknown keys of one table are listed (then a count).
MAX_UNKNOWN_KEYS = 20


class SessionError(ValueError):
    """A scene or session file is malformed; ``errors`` lists every problem found.

    Parameters
    ----------
    source : str
        The file's name.
    errors : list of str
        Every problem, one line each (``objects.0.model (line 7): unknown model 'x' ...``).

    Attributes
    ----------
    source, errors
        As given; the message joins them on one line.
    """

    def __init__(self, source: str, errors: list[str]) -> None:
        self.source = source
        self.errors = errors
        super().__init__(f"invalid session {source}: " + "; ".join(errors))


def _jsonable(v: Any) -> bool:
    try:
        json.dumps(v)
        return True
    except (TypeError, ValueError):
        return False


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


class TomlReader:
    """Validation helpers over one parsed TOML text: errors carry key paths and lines.

    Parameters
    ----------
    text : str
        The source (for line numbers).
    registry : Registry, optional
        Where model names are looked up (default: the process-wide registry).
    base : Path, optional
        Folder that relative file names are relative to.

    Attributes
    ----------
    lines : list of str
        The source's lines.
    registry : Registry
        The registry model names are looked up in.
    base : Path or None
        As given.
    errors : list of str
        The problems reported so far, each with its key path and line.
    """

    def __init__(self, text: str, registry=None, base: Path | None = None) -> None:
        self.lines = text.splitlines()
        self.registry = registry if registry is not None else default_registry()
        self.base = base
        self.errors: list[str] = []
        self._lines_by_path: dict[str, int] | None = None

    # ------------------------------------------------------------------
    def _index(self) -> dict[str, int]:
        """The first line of every table and key path (``objects.1.params.sigma``), built once."""
        out: dict[str, int] = {}
        table: list[str] = []
        array_index: dict[str, int] = {}
        for i, raw in enumerate(self.lines, start=1):
            line = raw.strip()
            if line.startswith("[["):
                name = line.strip("[] ")
                array_index[name] = array_index.get(name, -1) + 1
                table = name.split(".") + [str(array_index[name])]
            elif line.startswith("["):
                table = line.strip("[] ").split(".")
                # A sub-table of an array-of-tables element ([objects.params] after [[objects]]).
                for j in range(len(table) - 1, 0, -1):
                    head = ".".join(table[:j])
                    if head in array_index:
                        table = table[:j] + [str(array_index[head])] + table[j:]
                        break
            elif "=" in line and not line.startswith("#"):
                key = line.split("=", 1)[0].strip().strip('"')
                out.setdefault(".".join(table + [key]), i)
                continue
            else:
                continue
            out.setdefault(".".join(table), i)
        return out

    def line_of(self, path: str) -> int | None:
        """Best-effort line of a key path (``views.left.params.sigma``) in the source."""
        if self._lines_by_path is None:
            self._lines_by_path = self._index()
        return self._lines_by_path.get(path)

    def error(self, path: str, message: str) -> None:
        """Report a problem at key path ``path`` (with its line, where one is found)."""
        line = self.line_of(path)
        where = f"{path} (line {line})" if line else path
        self.errors.append(f"{where}: {message}")

    def table(self, data: dict, path: str, allowed: Iterable[str]) -> dict:
        """``data``, with every key not in ``allowed`` reported (the first
        :data:`MAX_UNKNOWN_KEYS`, then their count)."""
        allowed = set(allowed)
        unknown = [key for key in data if key not in allowed]
        expected = ", ".join(sorted(allowed))
        for key in unknown[:MAX_UNKNOWN_KEYS]:
            full = f"{path}.{key}" if path else key
            self.error(full, f"unknown key (expected one of {expected})")
        if len(unknown) > MAX_UNKNOWN_KEYS:
            self.errors.append(
                f"{path or 'the file'}: {len(unknown) - MAX_UNKNOWN_KEYS} more unknown keys"
            )
        return data

    def read_values(
        self, params, values: dict, path: str, owner: str | None = None
    ) -> dict[str, Any]:
        """``values`` checked against a schema: every bad value reported at ``path.key``.

        With ``owner`` (a model name) an unknown key is "model X has no
        parameter Y"; without, the table's own unknown-key error.
        """
        by = {p.name: p for p in params}
        if owner is None:
            self.table(values, path, by)
        out: dict[str, Any] = {}
        unknown = 0
        for key, value in values.items():
            if key not in by:
                if owner is not None:
                    unknown += 1
                    if unknown <= MAX_UNKNOWN_KEYS:
                        self.error(f"{path}.{key}", f"model {owner!r} has no parameter {key!r}")
                continue
            try:
                out[key] = by[key].coerce(tuple(value) if isinstance(value, list) else value)
            except ParamValueError as exc:
                self.error(f"{path}.{key}", str(exc))
        if unknown > MAX_UNKNOWN_KEYS:
            self.errors.append(
                f"{path}: {unknown - MAX_UNKNOWN_KEYS} more parameters model {owner!r} does not "
                "have"
            )
        return out

    def sub(self, data: dict, key: str, path: str) -> dict:
        """The sub-table ``key`` of ``data`` (``{}`` if absent; reported if not a table)."""
        value = data.get(key, {})
        if not isinstance(value, dict):
            self.error(f"{path}.{key}" if path else key, "must be a table")
            return {}
        return value

    def vec(self, value: Any, path: str, n: int = 3) -> tuple[float, ...] | None:
        """``n`` finite numbers as floats (one number is three of it), or None (reported)."""
        if _is_number(value) and n == 3:
            value = [value] * 3
        if (
            not isinstance(value, list)
            or len(value) != n
            or not all(_is_number(c) and math.isfinite(c) for c in value)
        ):
            shown = json.dumps(value) if _jsonable(value) else repr(value)
            self.error(path, f"expected {n} finite numbers, got {shown}")
            return None
        return tuple(float(c) for c in value)

    def number(self, value: Any, path: str, positive: bool = False) -> float | None:
        """A finite (``positive``: and > 0) number as a float, or None (reported)."""
        if not _is_number(value) or not math.isfinite(value) or (positive and value <= 0):
            what = "positive " if positive else ""
            self.error(path, f"expected a {what}finite number, got {value!r}")
            return None
        return float(value)

    def path_value(self, value: Any, path: str, allow_special: Iterable[str] = ()) -> str | None:
        """A name or a file path, made relative to :attr:`base` where that file exists; one of
        ``allow_special`` as it is; None (reported) for anything else."""
        if not isinstance(value, str) or not value:
            self.error(path, "expected a name or a file path")
            return None
        if value in allow_special:
            return value
        p = Path(value)
        if self.base is not None and not p.is_absolute() and (self.base / p).exists():
            return str(self.base / p)
        return value

    def model(self, name: Any, path: str):
        """The model class called ``name``, or None (reported)."""
        try:
            return self.registry.get(name)
        except (KeyError, TypeError) as exc:
            if isinstance(name, str):
                self.error(path, str(exc))
            else:
                self.error(path, f"expected a model name, got {name!r}")
            return None

    def check_values(self, scene, rename: Callable[[str], str] | None = None) -> None:
        """Report the numbers of ``scene`` the GPU cannot render
        (:func:`vislight.scene.limits.scene_value_problems`), at their key paths (``rename``
        maps a scene file's key path to this format's); only when nothing else was wrong,
        so that the document checked is the one the file describes."""
        if self.errors:
            return
        for problem in scene_value_problems(scene):
            self.error(rename(problem.path) if rename else problem.path, problem.message)

    # ------------------------------------------------------------------
    def read_lights(
        self, value: Any, where: str = "scene.lights", extra: Iterable[str] = ()
    ) -> list[Light]:
        """Lights of an array of tables at key path ``where``; keys in ``extra`` are allowed
        (``casts_shadows`` is read here). A light with an error is left out (and reported)."""
        if not isinstance(value, list) or not all(isinstance(x, dict) for x in value):
            self.error(where, f"must be an array of tables ([[{where}]])")
            return []
        fields = [
            "kind", "position", "direction", "color", "intensity", "specular_color",
            "cutoff", "exponent", "attenuation", *extra,
        ]  # fmt: skip
        lights = []
        for i, d in enumerate(value):
            path = f"{where}.{i}"
            self.table(d, path, fields)
            kw: dict[str, Any] = {}
            kind = d.get("kind", "point")
            if kind not in LIGHT_KINDS:
                self.error(
                    f"{path}.kind", f"expected one of {', '.join(LIGHT_KINDS)}, got {kind!r}"
                )
                continue
            kw["kind"] = kind
            ok = True
            for key in ("position", "direction", "color", "specular_color", "attenuation"):
                if key in d:
                    vec = self.vec(d[key], f"{path}.{key}")
                    ok &= vec is not None
                    kw[key] = vec
            if kind == "spot" and "direction" not in d:
                kw["direction"] = None
            for key in ("intensity", "cutoff", "exponent"):
                if key in d:
                    if _is_number(d[key]):
                        kw[key] = float(d[key])
                    else:
                        self.error(f"{path}.{key}", f"expected a number, got {d[key]!r}")
                        ok = False
            if "casts_shadows" in d:
                if isinstance(d["casts_shadows"], bool):
                    kw["casts_shadows"] = d["casts_shadows"]
                else:  # reported; the light is still checked for its other errors
                    self.error(f"{path}.casts_shadows", "expected true or false")
            if not ok:
                continue
            try:
                lights.append(Light(**kw))
            except LightError as exc:
                self.error(path, str(exc))
        return lights

    def read_view(self, d: dict, path: str, default_model: str) -> ViewState | None:
        """A view's table (``model``, ``params``) as a :class:`ViewState`, or None (reported)."""
        self.table(d, path, ["model", "params"])
        name = d.get("model", default_model)
        model = self.model(name, f"{path}.model")
        if model is None:
            return None
        params = self.read_values(
            model.all_params(), self.sub(d, "params", path), f"{path}.params", owner=name
        )
        return ViewState(name, params)

    def read_camera(self, d: dict) -> dict[str, Any] | None:
        """An explicit ``[camera]`` table (``position``, ``focal_point``, ``view_up``,
        ``view_angle``, ``parallel``, ``parallel_scale``) as a dict; problems reported."""
        keys = ("position", "focal_point", "view_up", "view_angle", "parallel", "parallel_scale")
        self.table(d, "camera", keys)
        cam: dict[str, Any] = {}
        for key in ("position", "focal_point", "view_up"):
            if key not in d:
                self.error("camera", f"missing {key}")
                continue
            cam[key] = self.vec(d[key], f"camera.{key}")
        for key, default in (("view_angle", 30.0), ("parallel_scale", 1.0)):
            v = d.get(key, default)
            if not _is_number(v) or not (v > 0 and math.isfinite(v)):
                self.error(f"camera.{key}", f"expected a positive number, got {v!r}")
            cam[key] = float(v) if _is_number(v) else default
        cam["parallel"] = bool(d.get("parallel", False))
        if cam.get("position") is not None and cam.get("position") == cam.get("focal_point"):
            self.error("camera.position", "equals the focal point")
        return {k: cam[k] for k in keys if k in cam}


def toml_depth(data: Any) -> int:
    """How deeply arrays and tables nest in parsed TOML (a scalar is 0; iterative).

    Examples
    --------
    >>> toml_depth(1), toml_depth({"a": [1, [2]]})
    (0, 3)
    """
    deepest = 0
    stack = [(data, 1)]
    while stack:
        value, depth = stack.pop()
        items = value.values() if isinstance(value, dict) else value
        if isinstance(value, (dict, list)):
            deepest = max(deepest, depth)
            stack.extend((v, depth + 1) for v in items if isinstance(v, (dict, list)))
    return deepest


def parse_toml(text: str, source: str) -> dict:
    """``tomllib.loads``, with its errors as :class:`SessionError`.

    Parameters
    ----------
    text : str
        TOML text.
    source : str
        The file's name, for the error.

    Returns
    -------
    dict

    Raises
    ------
    SessionError
        A syntax error, or tables and arrays nested deeper than
        :data:`~vislight.scene.limits.MAX_TOML_DEPTH`.
    """
    too_deep = SessionError(
        source, [f"arrays and tables nest deeper than {MAX_TOML_DEPTH} levels (the limit)"]
    )
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SessionError(source, [f"not valid TOML: {exc}"]) from None
    except RecursionError:  # tomllib parses nested arrays recursively
        raise too_deep from None
    if toml_depth(data) > MAX_TOML_DEPTH:
        raise too_deep
    return data
