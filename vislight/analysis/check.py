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
  float64).
* ``geometry`` and ``light`` rows (:func:`check_scenes`): the scene is rendered
  through VTK (the whole shading equation, orthographic front view, float
  framebuffer) and compared with :func:`vislight.shaders.equation.shade` per pixel.
* reciprocity and energy rows (:func:`check_physics`, ``--physics``) for what
  each model claims (:attr:`~vislight.models.base.LightingModel.claims`).

The command itself is :mod:`vislight.cli.check`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from vislight.analysis import hardcases as hc
from vislight.analysis.physics import (
    ENERGY_TOLERANCE,
    VIEW_COSINES,
    claim_applies,
    directional_albedo,
    reciprocity_error,
)
from vislight.scene.document import Scene
from vislight.shaders.equation import shade

__all__ = [
    "Row",
    "check_directions",
    "check_scenes",
    "check_physics",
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


@dataclass
class Row:
    """One line of the table."""

    model: str
    kind: str
    case: str
    worst_value: float = 0.0
    worst_diff: float = 0.0
    diff_ratio: float = 0.0  # worst diff / allowed diff (<= 1 passes)
    jump: float = 0.0
    bad_values: int = 0  # non-finite or negative
    samples: int = 0
    ok: bool = True
    note: str = ""

    def merge(self, other: Row) -> None:
        self.worst_value = max(self.worst_value, other.worst_value)
        self.worst_diff = max(self.worst_diff, other.worst_diff)
        self.diff_ratio = max(self.diff_ratio, other.diff_ratio)
        self.jump = max(self.jump, other.jump)
        self.bad_values += other.bad_values
        self.samples += other.samples
        self.ok = self.ok and other.ok
        if other.note and other.note not in self.note:
            self.note = (self.note + "; " if self.note else "") + other.note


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
        with np.errstate(invalid="ignore"):
            d = np.abs(g - r)
        d = np.where(np.isfinite(d), d, np.inf)
        if d.size:
            diff = max(diff, float(np.max(d)))
            ratio = max(ratio, float(np.max(d / a)))
    ok = bad == 0 and ratio <= 1.0 and (jump == 0.0 or allow_jump)
    return Row(model, kind, case, worst, diff, ratio, jump, bad, int(ref[0].size), ok)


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
        sd, ss = hc.perturbation_sensitivity(model, n32, l32, v32, p, reps=reps, rel=rel)
        dg, sg = gpu.evaluate(model, n32, l32, v32, p)
        prow = Row(model.name, "parameter", pname)
        for i, c in enumerate(names):
            sl = slice(offsets[i], offsets[i + 1])
            jd, js = hc.sweep_jumps(model, p, samples[c], (d64[sl], s64[sl]))
            row = _stats(
                model.name,
                "direction",
                c,
                (dref[sl], sref[sl]),
                (dg[sl], sg[sl]),
                (hc.allowed_difference(dref[sl], sd[sl]), hc.allowed_difference(sref[sl], ss[sl])),
                max(jd, js),
                discontinuous,
            )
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
        ref = shade(
            model,
            nrm[mask],
            pos[mask],
            np.broadcast_to([0.0, 0.0, 1.0], (int(mask.sum()), 3)),
            resolved,
            {},
            {},
            0.1,
        )
        scale = max(1.0, float(np.max(np.abs(ref))) if ref.size else 1.0)
        diff = np.abs(got - ref)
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
                )
            )
    return rows


def format_table(rows: Iterable[Row]) -> str:
    """The rows as a text table."""
    head = (
        f"{'model':<12} {'kind':<11} {'case':<40} {'worst value':>11} {'|GPU-NumPy|':>11} "
        f"{'/allowed':>8} {'jump':>8}  result"
    )
    lines = [head, "-" * len(head)]
    for r in rows:
        res = "ok" if r.ok else "FAIL"
        if r.bad_values:
            res += f" ({r.bad_values} non-finite or negative)"
        if r.note and not r.ok:
            res += f" [{r.note}]"
        lines.append(
            f"{r.model:<12} {r.kind:<11} {r.case[:40]:<40} "
            f"{r.worst_value:>11.4g} {r.worst_diff:>11.3g} "
            f"{r.diff_ratio:>8.3f} {r.jump:>8.3g}  {res}"
        )
    return "\n".join(lines)
