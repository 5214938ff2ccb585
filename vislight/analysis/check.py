"""The hard-case catalogue against the GPU, as table rows (``vislight check``).

For every model (built-in or third-party) and every case of
:mod:`vislight.analysis.hardcases`:

* ``direction`` and ``parameter`` rows (:func:`check_directions`): the model's
  composed GLSL is run on exact float32 inputs by
  :class:`vislight.render.gpu_eval.GPUEvaluator`, for every parameter setting x
  every direction sample; the NumPy reference is evaluated on the same float32
  values. A row passes when GPU and NumPy values are finite and non-negative,
  every GPU value is within :func:`~vislight.analysis.hardcases.allowed_difference`
  of NumPy, and no sweep has a jump (:func:`~vislight.analysis.hardcases.sweep_jumps`,
  float64; all cases of a setting bisected together,
  :func:`~vislight.analysis.hardcases.sweep_jumps_of_cases`).
* ``geometry`` and ``light`` rows (:func:`check_scenes`): the scene is rendered
  through VTK (the whole shading equation, orthographic front view, float
  framebuffer) and compared with :func:`vislight.shaders.equation.shade` per pixel.
* reciprocity and energy rows (:func:`check_physics`, ``--physics``) for what
  each model claims (:attr:`~vislight.models.base.LightingModel.claims`).

A failing row says what went wrong (:class:`~vislight.analysis.check_rows.Row`,
defined exactly in docs/hard-cases.md): the model's ``term`` (``diffuse`` or ``specular``), the
``side`` that went wrong (``gpu``, ``numpy``, ``both``, or ``disagree``: the
two differ beyond the tolerance and no exact formula says which one is off),
and the ``worst`` input (``n``, ``l``, ``v``, the parameter values, both sides'
values there and the exact formula's), with one entry per failing term in
``failures``.

The command itself is :mod:`vislight.cli.check`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vislight.analysis import hardcases as hc
from vislight.analysis.check_rows import (
    PROBLEMS,
    SHADING,
    SIDES,
    Row,
    as_json,
    describe_failure,
    format_table,
)
from vislight.analysis.physics import (
    ENERGY_TOLERANCE,
    VIEW_COSINES,
    claim_applies,
    directional_albedo,
    reciprocity_error,
)
from vislight.scene.document import Scene
from vislight.shaders.equation import light_vectors, shade

__all__ = [
    "Row",
    "SIDES",
    "check_directions",
    "check_scenes",
    "check_physics",
    "describe_failure",
    "format_table",
]

#: Pixel tolerance of the rendered geometry and light cases (as tests/models/test_gpu_models.py),
#: x max(1, peak).
SCENE_TOL = 0.01
#: Rendered scenes leave out pixels this close to the terminator (interpolated normals, ~1e-4 off).
TERMINATOR_BAND = 0.02
#: Input perturbation (relative) and repetitions of the sensitivity of models that are
#: discontinuous by design: a sample this close to a step may land on either side on the GPU.
DISCONTINUOUS_PERTURBATION = (2.0**-16, 16)


def _f32(a: np.ndarray) -> np.ndarray:
    return np.asarray(a, dtype=np.float32).astype(np.float64)


def _stats(
    model: str,
    kind: str,
    case: str,
    ref: Sequence[np.ndarray],
    gpu: Sequence[np.ndarray],
    allowed: Sequence[np.ndarray],
    jump: float,
    allow_jump: bool = False,
) -> Row:
    bad = 0
    worst = 0.0
    diff = 0.0
    ratio = 0.0
    for r, g, a in zip(ref, gpu, allowed):
        for x in (r, g):
            bad += int(np.sum(~np.isfinite(x)) + np.sum(x < 0))
            fin = x[np.isfinite(x)]
            if fin.size:
                worst = max(worst, float(np.max(np.abs(fin))))
        d = _abs_diff(g, r)
        if d.size:
            diff = max(diff, float(np.max(d)))
            ratio = max(ratio, float(np.max(d / a)))
    ok = bad == 0 and ratio <= 1.0 and (jump == 0.0 or allow_jump)
    return Row(model, kind, case, worst, diff, ratio, jump, bad, int(ref[0].size), ok)


def _abs_diff(g: np.ndarray, r: np.ndarray) -> np.ndarray:
    """``|g - r|``, ``inf`` where either is not finite."""
    with np.errstate(invalid="ignore"):
        d = np.abs(g - r)
    return np.where(np.isfinite(d), d, np.inf)


def _bad(x: np.ndarray) -> np.ndarray:
    """Where values are non-finite or negative."""
    with np.errstate(invalid="ignore"):
        return ~np.isfinite(x) | (x < 0)


@dataclass
class _Case:
    """One direction case under one parameter setting: the inputs and both sides' terms."""

    model: Any
    setting: str
    direction_case: str
    p: Mapping[str, Any]
    inputs: tuple[np.ndarray, np.ndarray, np.ndarray]  # float32 values, as float64
    samples: Any  # hc.Samples of the case (its sweeps)
    f64: tuple[np.ndarray, np.ndarray]  # NumPy on the unrounded inputs (the sweeps' values)
    ref: tuple[np.ndarray, np.ndarray]  # NumPy on the float32 inputs
    gpu: tuple[np.ndarray, np.ndarray]
    allowed: tuple[np.ndarray, np.ndarray]
    jumps: tuple[float, float]


def _exact_at(c: _Case, term: str, i: int) -> float | None:
    """The exact formula of ``term`` at sample ``i``, where the model has one and the input
    is in its exact region (where the bounded term equals it); else None."""
    if term not in c.model.exact_terms():
        return None
    n, l, v = (x[i] for x in c.inputs)
    try:
        value, region = c.model.evaluate_exact(n, l, v, c.p)[term]
    except Exception:  # noqa: BLE001 - a plugin's hook may raise anything
        return None
    e = float(value)
    return e if bool(region) and math.isfinite(e) else None


def _entry(c: _Case, which: int, i: int) -> dict[str, Any]:
    """The input of sample ``i`` with both sides' values of term ``which`` there."""
    term = ("diffuse", "specular")[which]
    return {
        "setting": c.setting,
        "direction_case": c.direction_case,
        "n": as_json(c.inputs[0][i]),
        "l": as_json(c.inputs[1][i]),
        "v": as_json(c.inputs[2][i]),
        "params": as_json(dict(c.p)),
        "gpu": float(c.gpu[which][i]),
        "numpy": float(c.ref[which][i]),
        "exact": _exact_at(c, term, i),
        "allowed": float(c.allowed[which][i]),
        "ratio": float(_abs_diff(c.gpu[which][i], c.ref[which][i]) / c.allowed[which][i]),
    }


def _side_off_exact(entry: dict[str, Any]) -> str:
    """Which side is off the exact formula (``disagree`` where there is none)."""
    e = entry["exact"]
    if e is None:
        return "disagree"
    gpu_off = abs(entry["gpu"] - e) > entry["allowed"]
    numpy_off = abs(entry["numpy"] - e) > entry["allowed"]
    return {(True, True): "both", (True, False): "gpu", (False, True): "numpy"}.get(
        (gpu_off, numpy_off), "disagree"
    )


def _jump_at(c: _Case, which: int) -> int:
    """The sample before the largest step of term ``which`` on the case's sweeps."""
    f = c.f64[which]
    best, at = -1.0, 0
    for a, b in c.samples.sweeps:
        if b - a < 2:
            continue
        steps = np.abs(np.diff(f[a:b]))
        steps = np.where(np.isfinite(steps), steps, np.inf)
        k = int(np.argmax(steps))
        if steps[k] > best:
            best, at = float(steps[k]), a + k
    return at


def _term_failures(c: _Case, which: int, allow_jump: bool) -> list[dict[str, Any]]:
    """What went wrong with one term on one case: a bad value, a difference, a jump."""
    term = ("diffuse", "specular")[which]
    g, r = c.gpu[which], c.ref[which]
    bad_g, bad_r = _bad(g), _bad(r)
    out = []
    if bad_g.any() or bad_r.any():
        side = "both" if bad_g.any() and bad_r.any() else "gpu" if bad_g.any() else "numpy"
        both = bad_g & bad_r
        i = int(np.argmax(both if both.any() else bad_g | bad_r))
        out.append({"term": term, "side": side, "problem": PROBLEMS[0], **_entry(c, which, i)})
    else:
        ratio = _abs_diff(g, r) / c.allowed[which]
        i = int(np.argmax(ratio)) if ratio.size else 0
        if ratio.size and ratio[i] > 1.0:
            e = _entry(c, which, i)
            out.append({"term": term, "side": _side_off_exact(e), "problem": "difference", **e})
    if c.jumps[which] > 0.0 and not allow_jump:
        e = _entry(c, which, _jump_at(c, which))
        out.append({"term": term, "side": "numpy", "problem": "jump", **e})
    return out


def _case_row(c: _Case, discontinuous: bool) -> Row:
    """The direction row of one case under one setting, with what went wrong."""
    row = _stats(
        c.model.name,
        "direction",
        c.direction_case,
        c.ref,
        c.gpu,
        c.allowed,
        max(c.jumps),
        discontinuous,
    )
    for which in range(2):
        row.failures += _term_failures(c, which, discontinuous)
    row.set_failures(row.failures)
    if not row.failures and c.ref[0].size:
        ratios = [float(np.max(_abs_diff(g, r) / a)) for g, r, a in zip(c.gpu, c.ref, c.allowed)]
        which = int(np.argmax(ratios))
        i = int(np.argmax(_abs_diff(c.gpu[which], c.ref[which]) / c.allowed[which]))
        row.term, row.worst = ("diffuse", "specular")[which], _entry(c, which, i)
    return row


def check_directions(
    model, gpu, settings=None, cases=None, discontinuous=False
) -> tuple[list[Row], list[Row]]:
    """Direction rows and parameter rows of one model (see the module docstring).

    Parameters
    ----------
    model : LightingModel subclass
    gpu : GPUEvaluator
    settings : list of (name, values), optional
        Default: :func:`~vislight.analysis.hardcases.parameter_settings` of the model.
    cases : sequence of str, optional
        Direction case names (default: all).
    discontinuous : bool
        The model is discontinuous by design (cel shading): jumps on the sweeps
        are reported but do not fail, and the sensitivity that widens the allowed
        difference uses :data:`DISCONTINUOUS_PERTURBATION`, so that a sample next
        to a step may take the value on its other side.

    Returns
    -------
    (list of Row, list of Row)
        One row per direction case (every setting) and one per parameter
        setting (every case); a failing row names its term, side and worst
        input (:class:`Row`).
    """
    samples = hc.direction_samples(cases)
    names = list(samples)
    offsets = np.cumsum([0] + [len(samples[c]) for c in names])
    n = np.concatenate([samples[c].n for c in names])
    l = np.concatenate([samples[c].l for c in names])
    v = np.concatenate([samples[c].v for c in names])
    n32, l32, v32 = _f32(n), _f32(l), _f32(v)
    by_case = {c: Row(model.name, "direction", c) for c in names}
    by_param: list[Row] = []
    for pname, values in settings or hc.parameter_settings(model):
        p = model.resolve(values)
        d64, s64 = model.evaluate(n, l, v, p)
        dref, sref = model.evaluate(n32, l32, v32, p)
        rel, reps = DISCONTINUOUS_PERTURBATION if discontinuous else (2.0**-21, 2)
        sd, ss = hc.perturbation_sensitivity(
            model, n32, l32, v32, p, reps=reps, rel=rel, terms=(dref, sref)
        )
        dg, sg = gpu.evaluate(model, n32, l32, v32, p)
        prow = Row(model.name, "parameter", pname)
        sls = [slice(offsets[i], offsets[i + 1]) for i in range(len(names))]
        jumps = hc.sweep_jumps_of_cases(
            model, p, [samples[c] for c in names], [(d64[sl], s64[sl]) for sl in sls]
        )
        for i, c in enumerate(names):
            sl = sls[i]
            case = _Case(
                model,
                pname,
                c,
                p,
                (n32[sl], l32[sl], v32[sl]),
                samples[c],
                (d64[sl], s64[sl]),
                (dref[sl], sref[sl]),
                (dg[sl], sg[sl]),
                (hc.allowed_difference(dref[sl], sd[sl]), hc.allowed_difference(sref[sl], ss[sl])),
                jumps[i],
            )
            row = _case_row(case, discontinuous)
            if not row.ok:
                row.note = f"fails at {pname}"
            by_case[c].merge(row)
            row.case = pname
            row.kind = "parameter"
            row.note = f"fails in {c}" if not row.ok else ""
            prow.merge(row)
        by_param.append(prow)
    return list(by_case.values()), by_param


def _pixel_world(renderer, size) -> tuple[np.ndarray, np.ndarray]:
    cam = renderer.renderer.GetActiveCamera()
    w, h = size
    scale = cam.GetParallelScale()
    fx, fy, _ = cam.GetFocalPoint()
    cx = ((np.arange(w) + 0.5) / w * 2.0 - 1.0) * scale * (w / h)
    cy = -((np.arange(h) + 0.5) / h * 2.0 - 1.0) * scale
    return np.broadcast_arrays(fx + cx[None, :], fy + cy[:, None])


@dataclass
class _Pixels:
    """A rendered scene case: the image, the compared pixels and their NumPy reference."""

    img: np.ndarray  # (h, w, 3), the GPU's
    mask: np.ndarray  # (h, w) compared pixels
    nrm: np.ndarray  # (h, w, 3) analytic normals
    pos: np.ndarray  # (h, w, 3) surface points
    ref: np.ndarray  # (mask.sum(), 3), NumPy's shading of the compared pixels
    allowed: float
    lights: list
    model: Any

    def entry(self, rc: tuple[int, int]) -> dict[str, Any]:
        """The input and both sides' RGB values at pixel ``rc`` (row, column)."""
        y, x = rc
        k = int(np.sum(self.mask[:y]) + np.sum(self.mask[y, :x])) if self.mask[y, x] else None
        n, p = self.nrm[y, x], self.pos[y, x]
        l = light_vectors(self.lights[0], p[None], n[None])[0][0] if self.lights else None
        got, ref = self.img[y, x], self.ref[k] if k is not None else None
        d = float(np.max(_abs_diff(got, ref))) if ref is not None else math.inf
        return {
            "pixel": [int(y), int(x)],
            "n": as_json(n),
            "l": as_json(l),
            "v": [0.0, 0.0, 1.0],
            "position": as_json(p),
            "params": as_json(dict(self.model.resolve({}))),
            "gpu": as_json(got),
            "numpy": as_json(ref),
            "exact": None,
            "allowed": self.allowed,
            "ratio": d / self.allowed,
        }


def _describe_scene_row(row: Row, px: _Pixels, discontinuous: bool) -> None:
    """Set a rendered row's term (``shading``), side and worst pixel."""
    row.term = SHADING
    bad_img = np.any(_bad(px.img), axis=-1)
    bad_ref = np.zeros_like(px.mask)
    bad_ref[px.mask] = np.any(_bad(px.ref), axis=-1)
    failure = None
    if bad_img.any() or bad_ref.any():
        both = bad_img & bad_ref
        side = "both" if bad_img.any() and bad_ref.any() else "gpu" if bad_img.any() else "numpy"
        where = both if both.any() else bad_img | bad_ref
        if (where & px.mask).any():  # a compared pixel: both sides' values are known there
            where = where & px.mask
        rc = np.unravel_index(int(np.argmax(where)), where.shape)
        failure = {"term": SHADING, "side": side, "problem": PROBLEMS[0], **px.entry(rc)}
    elif px.mask.any():
        d = np.zeros(px.mask.shape)
        d[px.mask] = np.max(_abs_diff(px.img[px.mask], px.ref), axis=-1)
        rc = np.unravel_index(int(np.argmax(d)), d.shape)
        entry = px.entry(rc)
        if not discontinuous and row.diff_ratio > 1.0:
            failure = {"term": SHADING, "side": "disagree", "problem": "difference", **entry}
        row.worst = entry
    if failure is not None:
        row.set_failures([failure])


def check_scenes(
    model, renderer, cases=None, kinds=("geometry", "light"), discontinuous=False
) -> list[Row]:
    """Geometry and light rows of one model, rendered through VTK (default parameters).

    ``discontinuous``: the model is discontinuous by design; a pixel next to a
    step may differ from the reference by the step (interpolated normals), so
    the per-pixel difference is reported but does not fail.
    """
    all_cases = [c for c in hc.GEOMETRY_CASES + hc.LIGHT_CASES if c.kind in kinds]
    if cases is not None:
        all_cases = [c for c in all_cases if c.name in cases]
    rows = []
    for case in all_cases:
        mesh, lights, expect = case.build()
        scene = Scene.single(
            mesh=mesh,
            model=model.name,
            lights=lights,
            ambient=0.1,
            view="front",
            projection="ortho",
            diffuse_texture=None,
            specular_texture=None,
        )
        renderer.load(scene)
        img = renderer.render().linear.astype(np.float64)
        x, y = _pixel_world(renderer, renderer.size)
        mask, nrm, pos = expect(x, y)
        resolved = renderer.view.resolved_lights()
        if any(lt.kind == "directional" for lt in resolved):
            d = resolved[0].unit_direction()
            mask = mask & (np.abs(np.sum(nrm * d, axis=-1)) >= TERMINATOR_BAND)
        bad = int(np.sum(~np.isfinite(img)) + np.sum(img < 0))
        got = img[mask]
        frame = any("tangent-frame" in (m.needs or ()) for m in (model, model.diffuse_model) if m)
        ref = shade(
            model,
            nrm[mask],
            pos[mask],
            np.broadcast_to([0.0, 0.0, 1.0], (int(mask.sum()), 3)),
            resolved,
            {},
            {},
            0.1,
            # the mesh's own tangents, as the shader interpolates them (or the y-axis fallback)
            tangent_axis=renderer.view.objects[0].tangent_axes(pos[mask]) if frame else (0, 1, 0),
        )
        scale = max(1.0, float(np.max(np.abs(ref))) if ref.size else 1.0)
        diff = _abs_diff(got, ref)
        worst_diff = float(np.max(diff)) if diff.size else 0.0
        fin = img[np.isfinite(img)]
        row = Row(
            model.name,
            case.kind,
            case.name,
            float(np.max(np.abs(fin))) if fin.size else math.inf,
            worst_diff,
            worst_diff / (SCENE_TOL * scale),
            0.0,
            bad,
            int(mask.sum()),
        )
        row.ok = bad == 0 and (discontinuous or row.diff_ratio <= 1.0) and mask.sum() > 0
        if mask.sum() == 0:
            row.note = "no pixel to compare"
        pixels = _Pixels(img, mask, nrm, pos, ref, SCENE_TOL * scale, resolved, model)
        _describe_scene_row(row, pixels, discontinuous)
        rows.append(row)
    return rows


def check_physics(model) -> list[Row]:
    """Reciprocity and energy rows for the settings where the model claims them."""
    rows = []
    for pname, values in hc.parameter_settings(model):
        if claim_applies(model, "reciprocal", values):
            err = reciprocity_error(model, values)
            rows.append(
                Row(
                    model.name,
                    "reciprocity",
                    pname,
                    err,
                    0.0,
                    err / 1e-9,
                    0.0,
                    0,
                    0,
                    err <= 1e-9,
                    "relative BRDF asymmetry",
                    side="" if err <= 1e-9 else "numpy",
                )
            )
        if claim_applies(model, "energy-conserving", values):
            rho = max(max(directional_albedo(model, values, cv)) for cv in VIEW_COSINES)
            rows.append(
                Row(
                    model.name,
                    "energy",
                    pname,
                    rho,
                    0.0,
                    0.0,
                    0.0,
                    0,
                    0,
                    rho <= 1.0 + ENERGY_TOLERANCE,
                    "largest directional albedo of a term",
                    side="" if rho <= 1.0 + ENERGY_TOLERANCE else "numpy",
                )
            )
    return rows
