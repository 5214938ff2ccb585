"""The jobs of ``vislight study``: one model fitted to one measured material (NumPy only).

Each job is a pure function of its inputs (:class:`FitJob` and the
:class:`StudyGeometry` it is given), so a dask worker can run it, and its result can
be cached by a hash of those inputs (:meth:`FitJob.key`). Kept free of VTK and Qt:
a worker imports only NumPy and the models.

What one job computes, for material ``M`` and model ``X``:

* the BRDF table of ``M`` (its network at ``brdf_samples`` direction pairs, uniform in
  solid angle up to 80 degrees, :func:`vislight.reference.exact.measured_brdf_table`);
* ``X`` fitted (:func:`vislight.analysis.fit.fit_model`) in BRDF space (Ngan et al.'s
  cosine-weighted L2) or in image space (least squares over the study scene's pixels);
* ``brdf_l2``: the fit's cosine-weighted BRDF-space error (1/sr);
* ``rel_rmse``: its image error in the study scene, ``rms(X - M) / rms(M)`` over the
  object's interior pixels (every k-th, at most :data:`~vislight.analysis.cost_reference.
  MAX_IMAGE_PIXELS`), both evaluated by the NumPy twins at the renderer's own per-pixel
  normals and positions (the GPU equals them within the hard-case tolerances).
"""

from __future__ import annotations

import hashlib
import inspect
import json
import math
import sys
from dataclasses import asdict, dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from vislight import __version__
from vislight.analysis.fit import BRDFTable, ImageTable, brdf_l2, fit_model, rel_rmse
from vislight.files import atomic_write
from vislight.models import Registry, default_registry, measured_data
from vislight.models.measured import Measured
from vislight.models.plugins import load_plugins
from vislight.reference.exact import measured_brdf_table
from vislight.reference.run import cache_dir

__all__ = [
    "JOB_VERSION",
    "StudyGeometry",
    "FitJob",
    "run_job",
    "study_cache_dir",
    "read_cached",
    "write_cached",
    "result_problem",
]

#: Changes whenever what a job computes changes (part of every cache key).
JOB_VERSION = 1


@dataclass
class StudyGeometry:
    """The study scene's pixels as the renderer sees them: view coordinates, ambient 0.

    Attributes
    ----------
    n, p, v : ndarray (P, 3) float64
        Normal, position and view vector of each pixel used (the object's interior).
    lights : list of Light
        The scene's lights, resolved, in view coordinates.
    """

    n: np.ndarray
    p: np.ndarray
    v: np.ndarray
    lights: list

    def table(self, value: np.ndarray | None = None) -> ImageTable:
        value = np.zeros(self.n.shape) if value is None else value
        return ImageTable(self.n, self.p, self.v, list(self.lights), value)

    def digest(self) -> str:
        h = hashlib.sha256()
        for a in (self.n, self.p, self.v):
            h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
        h.update(json.dumps([l.to_dict() for l in self.lights], sort_keys=True).encode())
        return h.hexdigest()

    def reference(self, material: str) -> np.ndarray:
        """The measured material's pixels (``kd = 1``), (P, 3); kept for the material's next
        jobs on this worker (the last few materials)."""
        cache = self.__dict__.setdefault("_references", {})
        if material not in cache:
            d, _ = self.table().terms(Measured, {"material": material})
            if len(cache) >= 4:
                cache.pop(next(iter(cache)))
            cache[material] = d
        return cache[material]


@dataclass(frozen=True)
class FitJob:
    """One model fitted to one material (see the module docstring)."""

    material: str
    model: str
    fit: str = "brdf"
    brdf_samples: int = 4096
    grid: int = 12
    plugins: tuple[str, ...] = ()

    def key(self, geometry_digest: str, registry: Registry | None = None) -> str:
        """SHA-256 of everything the result depends on: the job, the scene's pixels, the
        material's weights, the model's code (GLSL and Python), vislight's version."""
        reg = registry if registry is not None else default_registry()
        h = hashlib.sha256()
        h.update(f"vislight-study-{JOB_VERSION}-{__version__}".encode())
        h.update(json.dumps(asdict(self), sort_keys=True).encode())
        h.update(geometry_digest.encode())
        h.update(measured_data.material_digest(self.material).encode())
        h.update(_model_code(reg.get(self.model)))
        return h.hexdigest()


@lru_cache(maxsize=64)
def _model_code(model) -> bytes:
    """A model's GLSL and Python source (and its reused diffuse model's), as a cache key hashes
    them; read once per model class (``inspect.getsource`` walks the module)."""
    out = b""
    for part in (model, model.diffuse_model):
        if part is not None:
            out += "\0".join(t for _, t in part.glsl_parts()).encode()
            try:
                out += inspect.getsource(part).encode()
            except (OSError, TypeError):
                out += part.__qualname__.encode()
    return out


@lru_cache(maxsize=8)
def _registry(plugins: tuple[str, ...]) -> Registry:
    if not plugins:
        return default_registry()
    reg = Registry().load_entry_points()
    load_plugins(reg, plugins, user=False)
    return reg


@lru_cache(maxsize=4)
def _material_table(material: str, samples: int) -> BRDFTable:
    """The material's BRDF table, kept for its next jobs on this worker."""
    return BRDFTable.from_reference(measured_brdf_table(measured_data.material(material), samples))


def run_job(job: FitJob, geometry: StudyGeometry) -> dict[str, Any]:
    """Fit ``job.model`` to ``job.material``; returns ``{"name", "params", "brdf_l2",
    "rel_rmse"}`` (``params``: the fitted model parameters and ``kd``, ``ks``)."""
    model = _registry(tuple(job.plugins)).get(job.model)
    table = _material_table(job.material, job.brdf_samples)
    ref = geometry.reference(job.material)
    target = table if job.fit == "brdf" else geometry.table(ref)
    fit = fit_model(model, target, grid=job.grid)
    kd, ks = (np.asarray(fit.material[k]) for k in ("kd", "ks"))
    d, s = geometry.table().terms(model, fit.params)
    image = d * kd + s * ks
    params = {k: (float(v) if isinstance(v, float) else v) for k, v in fit.params.items()}
    params.update({k: [float(c) for c in v] for k, v in fit.material.items()})
    return {
        "name": model.name,
        "params": params,
        "brdf_l2": brdf_l2(model, fit.params, kd, ks, table),
        "rel_rmse": rel_rmse(image, ref),
    }


# ----------------------------------------------------------------------
# The per-job cache
def study_cache_dir() -> Path:
    """Where job results are cached: ``$VISLIGHT_CACHE/study``, else
    ``$XDG_CACHE_HOME/vislight/study`` (``~/.cache/vislight/study``)."""
    return cache_dir("study")


def result_problem(result: Any) -> str | None:
    """What is wrong with a job's result (:func:`run_job`'s shape: ``{"name": str, "params":
    {...}, "brdf_l2": number >= 0, "rel_rmse": number >= 0}``, both finite), or None."""
    if not isinstance(result, dict):
        return f"a JSON {type(result).__name__}, not an object"
    if not isinstance(result.get("name"), str):
        return "no model name"
    if not isinstance(result.get("params"), dict):
        return "no params object"
    for key in ("brdf_l2", "rel_rmse"):
        v = result.get(key)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            return f"{key} is {json.dumps(v) if v is None else type(v).__name__}, not a number"
        if not (math.isfinite(v) and v >= 0):
            return f"{key} is {v}"
    return None


def read_cached(
    key: str, folder: Path | None = None, warnings: list[str] | None = None
) -> dict[str, Any] | None:
    """The cached result of the job with ``key``, or None (absent or unreadable, or of the
    wrong shape: :func:`result_problem`; the job is then run again and its entry rewritten).

    An entry of the wrong shape is one warning, appended to ``warnings`` (default: printed
    as a ``vislight: warning:`` line on stderr)."""
    path = (folder or study_cache_dir()) / f"{key}.json"
    try:
        text = path.read_text()
    except OSError:
        return None
    try:
        result = json.loads(text)
    except ValueError as exc:
        problem: str | None = f"not JSON ({exc})"
    else:
        problem = result_problem(result)
    if problem is None:
        return result
    message = f"study cache entry {path}: {problem}; fitted again"
    if warnings is None:
        print(f"vislight: warning: {message}", file=sys.stderr)
    else:
        warnings.append(message)
    return None


def write_cached(key: str, result: dict[str, Any], folder: Path | None = None) -> None:
    """Cache ``result`` under ``key`` (atomically; a failure to write is ignored)."""
    try:
        atomic_write((folder or study_cache_dir()) / f"{key}.json", json.dumps(result))
    except (OSError, ValueError):  # ValueError: not JSON (a NaN is refused before)
        pass
