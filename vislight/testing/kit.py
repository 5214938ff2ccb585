"""``check_model``: every vislight check of one model class, as one assertion."""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from typing import Any

from vislight.analysis.check import Row, check_directions, check_scenes, format_table
from vislight.analysis.contract import check_claims, check_numpy
from vislight.models import LightingModel, Registry, default_registry
from vislight.render.gpu_eval import GPUEvaluator
from vislight.render.offscreen import OffscreenRenderer

__all__ = ["KINDS", "GPU_SIZE", "SCENE_SIZE", "check_model", "registered"]

#: What :func:`check_model` runs, in order: the NumPy contract, the declared claims, the
#: direction and parameter cases on the GPU, the geometry and light cases rendered through VTK.
KINDS = ("numpy", "claims", "direction", "parameter", "geometry", "light")
#: Framebuffer of the GPU evaluator :func:`check_model` makes when given none (as vislight check).
GPU_SIZE = (128, 128)
#: Image size of the scene cases when :func:`check_model` makes its own renderer.
SCENE_SIZE = (48, 48)


@contextmanager
def registered(registry: Registry, model: type[LightingModel]) -> Iterator[Registry]:
    """``registry`` with ``model`` registered under its name for the duration of the block.

    A different model of the same name is put back afterwards; a registry that
    already holds ``model`` is left as it is.
    """
    old = registry.get(model.name) if model.name in registry else None
    if old is model:
        yield registry
        return
    source = registry.source(model.name) if old is not None else None
    registry.unregister(model.name)
    registry.register(model, f"vislight.testing.check_model({model.__qualname__})")
    try:
        yield registry
    finally:
        registry.unregister(model.name)
        if old is not None:
            registry.register(old, source)


@contextmanager
def _gpu(gpu) -> Iterator[Any]:
    if gpu is not None:
        yield gpu
        return
    with GPUEvaluator(GPU_SIZE) as made:
        yield made


@contextmanager
def _renderer(renderer, model) -> Iterator[Any]:
    if renderer is not None:
        with registered(renderer.registry, model):
            yield renderer
        return
    reg = Registry()
    reg.register(model, f"vislight.testing.check_model({model.__qualname__})")
    with OffscreenRenderer(SCENE_SIZE, reg) as made:
        yield made


def _error_row(model, kind: str, exc: BaseException) -> Row:
    """A failing row for a check that raised (the model's code, its GLSL)."""
    text = " ".join(str(exc).split())
    return Row(model.name, kind, "(raised)", ok=False, note=f"{type(exc).__name__}: {text}")


def check_model(
    model: type[LightingModel] | str,
    *,
    discontinuous: bool = False,
    kinds: Iterable[str] = KINDS,
    settings: Sequence[tuple[str, Mapping[str, Any]]] | None = None,
    cases: Sequence[str] | None = None,
    gpu=None,
    renderer=None,
) -> list[Row]:
    """Run vislight's checks on one model class; raise ``AssertionError`` with a table of failures.

    The checks are those of ``vislight check`` (:mod:`vislight.analysis.check`)
    plus the NumPy contract (:mod:`vislight.analysis.contract`), by kind:

    ``numpy``
        the model's NumPy terms return finite, non-negative real arrays of the
        broadcast shape, broadcast single vectors, leave their inputs alone,
        for every parameter setting of its schema (extremes included);
    ``claims``
        each declared claim is known and applies to some setting; reciprocity
        and energy conservation hold where claimed;
    ``direction``, ``parameter``
        the composed GLSL on the GPU against the NumPy code on the hard
        direction cases x every parameter setting: finite, non-negative,
        within the allowed difference, no jump on a sweep;
    ``geometry``, ``light``
        the degenerate meshes and odd lights rendered through VTK against the
        NumPy shading equation (default parameters).

    Parameters
    ----------
    model : LightingModel subclass or str
        The class (registered or not), or a registered model's name.
    discontinuous : bool
        The model is discontinuous by design (cel shading, hard thresholds):
        jumps on the sweeps are reported but do not fail, the GPU may take
        the value on the other side of a step at samples next to it, and the
        rendered scenes are judged on finite, non-negative pixels only.
    kinds : iterable of str
        A subset of :data:`KINDS` (default: all; ``("numpy", "claims")``
        needs no GPU).
    settings : list of (name, values), optional
        Parameter settings (default: the schema's extremes,
        :func:`~vislight.analysis.hardcases.parameter_settings`).
    cases : sequence of str, optional
        Direction case names (default: all).
    gpu : GPUEvaluator, optional
        Reused for the direction cases (default: one made and closed here).
    renderer : OffscreenRenderer, optional
        Reused for the scene cases; ``model`` is registered in its registry
        while they run (default: one of :data:`SCENE_SIZE` made here).

    Returns
    -------
    list of Row
        Every row, when all of them pass (each with its ``term`` and ``worst``
        input: the one closest to failing).

    Raises
    ------
    AssertionError
        If any row fails: the message is the table of the failing rows, each
        ending with what went wrong: the term (``diffuse``, ``specular``), the
        side (the GPU, the NumPy twin, both, or the two disagreeing), the worst
        input (``n``, ``l``, ``v``, the parameter values) and both sides'
        values there (:class:`~vislight.analysis.check.Row`,
        docs/hard-cases.md).
    ValueError
        For an unknown kind.
    """
    __tracebackhide__ = True  # pytest: show the table, not this function
    if isinstance(model, str):
        model = default_registry().get(model)
    kinds = _known_kinds(kinds)
    rows = _numpy_rows(model, kinds, settings, cases)
    rows += _gpu_rows(model, kinds, settings, cases, discontinuous, gpu)
    rows += _scene_rows(model, kinds, discontinuous, renderer)
    _assert_all_pass(model, rows)
    return rows


def _known_kinds(kinds: Iterable[str]) -> tuple[str, ...]:
    """``kinds`` as a tuple; ``ValueError`` for one not in :data:`KINDS`."""
    kinds = tuple(kinds)
    unknown = [k for k in kinds if k not in KINDS]
    if unknown:
        raise ValueError(f"unknown kind {unknown[0]!r} (expected some of {', '.join(KINDS)})")
    return kinds


def _numpy_rows(model, kinds, settings, cases) -> list[Row]:
    """The ``numpy`` and ``claims`` rows: no GPU needed."""
    rows: list[Row] = []
    if "numpy" in kinds:
        rows += check_numpy(model, settings, cases)
    if "claims" in kinds:
        try:
            rows += check_claims(model)
        except Exception as exc:  # noqa: BLE001 - a plugin may raise anything
            rows.append(_error_row(model, "claims", exc))
    return rows


def _gpu_rows(model, kinds, settings, cases, discontinuous, gpu) -> list[Row]:
    """The ``direction`` and ``parameter`` rows: the composed GLSL on exact inputs."""
    if "direction" not in kinds and "parameter" not in kinds:
        return []
    try:
        with _gpu(gpu) as g:
            by_case, by_param = check_directions(
                model, g, settings, cases, discontinuous=discontinuous
            )
    except Exception as exc:  # noqa: BLE001 - GLSL that does not compile, a raising term...
        return [_error_row(model, "direction", exc)]
    return (by_case if "direction" in kinds else []) + (by_param if "parameter" in kinds else [])


def _scene_rows(model, kinds, discontinuous, renderer) -> list[Row]:
    """The ``geometry`` and ``light`` rows: degenerate meshes and odd lights through VTK."""
    scene_kinds = tuple(k for k in kinds if k in ("geometry", "light"))
    if not scene_kinds:
        return []
    try:
        with _renderer(renderer, model) as r:
            return check_scenes(model, r, kinds=scene_kinds, discontinuous=discontinuous)
    except Exception as exc:  # noqa: BLE001
        return [_error_row(model, scene_kinds[0], exc)]


def _assert_all_pass(model, rows: Sequence[Row]) -> None:
    """Raise ``AssertionError`` with the table of the failing rows, if any."""
    __tracebackhide__ = True
    failed = [r for r in rows if not r.ok]
    if failed:
        raise AssertionError(
            f"check_model({model.name}): {len(failed)} of {len(rows)} checks failed\n"
            + format_table(failed)
        )
