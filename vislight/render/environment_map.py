"""Environment maps: radiance images, their sampling tables and irradiance, and the NumPy twin
of their light on a model (what a converged frame holds). NumPy only, except Radiance ``.hdr``
files, read by VTK's reader; the maps' textures and their use in VTK's shaders and skybox are
:mod:`vislight.render.environment`'s.

:func:`environment_map` turns a :class:`~vislight.scene.environment.Environment` into an
:class:`EnvironmentMap` (cached per file and modification time): the lat-long radiance
(``H x W x 3`` float32, row 0 straight up, before ``intensity``), read with OpenEXR (``.exr``)
or VTK's ``vtkHDRReader`` (Radiance ``.hdr``), the built-in procedural sky
(:func:`sky_radiance`), or a constant. Its radiance is evaluated exactly as Mitsuba 3's
``envmap`` does (:meth:`EnvironmentMap.eval`: bilinear, column ``i`` centred at
``u = (i + 0.5) / W`` and wrapping, row ``j`` at ``v = j / (H - 1)``), which is what the shader
does too (:mod:`vislight.shaders.environment`).

Importance sampling: texel ``(i, j)`` (``u`` in ``[i/W, (i+1)/W]``, ``v`` in ``[j/H, (j+1)/H]``)
is drawn with probability proportional to the largest luminance of its 3 x 3 neighbourhood
(what the bilinear lookup in that cell reads from) times ``sin(theta)`` through a marginal
CDF over rows and one conditional CDF per row (:class:`SamplingTables`); the pdf over the
``(u, v)`` square is piecewise constant, over solid angle ``pdf_uv / (2 pi^2 sin(theta))``.

The irradiance map (:meth:`EnvironmentMap.irradiance`) holds, for normals on a lat-long grid,
``(1/pi) * integral of L(w) max(n.w, 0) dw``: what a Lambert term gets, computed once by
quadrature over the map (the exact fast variant of a purely Lambertian object).
"""

from __future__ import annotations

import hashlib
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import OpenEXR

from vislight.render import vtkerrors
from vislight.scene.environment import Environment
from vislight.scene.headers import environment_file_problem, fit_environment_width
from vislight.scene.material import resolve_material
from vislight.scene.transform import rotation

__all__ = [
    "LUMINANCE",
    "EnvironmentMap",
    "EnvironmentReadError",
    "SamplingTables",
    "environment_map",
    "read_radiance",
    "sky_radiance",
    "map_rotation",
    "directions",
    "environment_shade",
]

#: Rec. 709 luminance weights (what the sampling follows).
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
#: Irradiance map: normals on a lat-long grid of this many rows (twice as many columns).
IRRADIANCE_ROWS = 64
#: The irradiance quadrature reads the map box-filtered to at most this many columns.
IRRADIANCE_QUADRATURE_WIDTH = 256
#: Resolution of the built-in sky (columns; half as many rows).
SKY_WIDTH = 512
#: The built-in sky's sun: direction (map frame, towards the sun), angular radius (degrees),
#: radiance; sky and ground colours.
SKY_SUN = np.array([-0.5, 0.6, 0.65]) / np.linalg.norm([-0.5, 0.6, 0.65])
SKY_SUN_RADIUS = 2.0
SKY_SUN_RADIANCE = np.array([800.0, 760.0, 680.0])
SKY_ZENITH = np.array([0.10, 0.22, 0.60])
SKY_HORIZON = np.array([0.55, 0.60, 0.70])
SKY_GROUND = np.array([0.20, 0.17, 0.14])


class EnvironmentReadError(ValueError):
    """An environment image cannot be read (missing, unreadable, not an RGB image...)."""


# ----------------------------------------------------------------------
# Directions
def directions(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Unit directions (map frame) of lat-long coordinates: ``u = atan2(x, -z) / 2 pi``,
    ``v = acos(y) / pi`` (Mitsuba's ``envmap``)."""
    u, v = np.broadcast_arrays(np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64))
    th, ph = v * math.pi, u * 2 * math.pi
    s = np.sin(th)
    return np.stack([s * np.sin(ph), np.cos(th), -s * np.cos(ph)], axis=-1)


def lat_long(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(u, v)`` of unit directions (map frame), ``u`` in [0, 1)."""
    d = np.asarray(d, dtype=np.float64)
    u = np.arctan2(d[..., 0], -d[..., 2]) / (2 * math.pi)
    return u - np.floor(u), np.arccos(np.clip(d[..., 1], -1.0, 1.0)) / math.pi


def map_rotation(rotate_deg: float) -> np.ndarray:
    """The 3x3 map-to-world rotation of ``rotate`` degrees about +y (Mitsuba's
    ``ScalarTransform4f().rotate([0, 1, 0], rotate)``); world-to-map is its transpose."""
    return rotation(1, rotate_deg)


# ----------------------------------------------------------------------
# Reading
def read_radiance(path: str | Path) -> np.ndarray:
    """A lat-long radiance image as ``H x W x 3`` float32 (row 0 at the top): OpenEXR files
    through the OpenEXR library, Radiance RGBE files through VTK's ``vtkHDRReader``.
    Raises :class:`EnvironmentReadError` with one line naming the problem."""
    p = Path(path)
    if not p.is_file():
        raise EnvironmentReadError(f"cannot read environment {str(p)!r}: no such file")
    if problem := environment_file_problem(p):  # the header's size, before any reader
        raise EnvironmentReadError(f"cannot read environment {str(p)!r}: {problem}")
    suffix = p.suffix.lower()
    try:
        if suffix == ".exr":
            img = _read_exr(p)
        elif suffix in (".hdr", ".pic"):
            img = _read_hdr(p)
        else:
            raise EnvironmentReadError(
                f"cannot read environment {str(p)!r}: expected a .hdr or .exr image"
            )
    except EnvironmentReadError:
        raise
    except Exception as exc:  # noqa: BLE001 - any reader failure is the file's
        raise EnvironmentReadError(f"cannot read environment {str(p)!r}: {exc}") from None
    if img.ndim != 3 or img.shape[0] < 2 or img.shape[1] < 2:
        raise EnvironmentReadError(
            f"cannot read environment {str(p)!r}: not an image of at least 2 x 2 pixels"
        )
    img = fit_environment_width(np.ascontiguousarray(img[..., :3], dtype=np.float32), p.name)
    if not np.isfinite(img).all() or img.min() < 0:
        raise EnvironmentReadError(f"environment {str(p)!r} has negative, NaN or infinite radiance")
    return img


def _read_exr(p: Path) -> np.ndarray:
    with OpenEXR.File(str(p), separate_channels=False) as f:
        channels = f.channels()
        if "RGBA" in channels:
            img = np.asarray(channels["RGBA"].pixels)[..., :3]
        elif "RGB" in channels:
            img = np.asarray(channels["RGB"].pixels)
        elif "Y" in channels:
            y = np.asarray(channels["Y"].pixels)
            img = np.repeat(y[..., None], 3, axis=-1)
        else:
            raise EnvironmentReadError(
                f"cannot read environment {str(p)!r}: no RGB or Y channels "
                f"(has {', '.join(sorted(channels)) or 'none'})"
            )
    return np.asarray(img, dtype=np.float32)


def _read_hdr(p: Path) -> np.ndarray:
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOImage import vtkHDRReader

    r = vtkHDRReader()
    if not r.CanReadFile(str(p)):
        raise EnvironmentReadError(f"cannot read environment {str(p)!r}: not a Radiance HDR file")
    r.SetFileName(str(p))
    with vtkerrors.collect() as errors:
        r.Update()
    if errors:  # VTK's own words, their news line
        raise EnvironmentReadError(f"cannot read environment {str(p)!r}: {_vtk_news(errors[0])}")
    out = r.GetOutput()
    w, h, _ = out.GetDimensions()
    scalars = out.GetPointData().GetScalars()
    if scalars is None or w * h == 0:
        raise EnvironmentReadError(f"cannot read environment {str(p)!r}: no pixels")
    a = vtk_to_numpy(scalars).reshape(h, w, -1)
    return np.ascontiguousarray(a[::-1], dtype=np.float32)  # VTK's rows run bottom-up


def _vtk_news(message: str) -> str:
    """The line of a VTK error message that says what went wrong."""
    lines = [ln.strip() for ln in message.splitlines() if ln.strip()]
    line = lines[1] if len(lines) > 1 and lines[0].startswith(("ERROR:", "Warning:")) else lines[0]
    return re.sub(r"^vtkHDRReader \(0x[0-9a-fA-F]+\): ", "VTK's HDR reader: ", line)


def sky_radiance(width: int = SKY_WIDTH) -> np.ndarray:
    """The built-in sky: a blue gradient to a pale horizon, a sun disk and its glow above,
    brownish ground below (procedural, deterministic; row 0 straight up)."""
    h, w = width // 2, width
    v = np.arange(h) / (h - 1)
    u = (np.arange(w) + 0.5) / w
    d = directions(u[None, :], v[:, None])
    elev = np.arcsin(np.clip(d[..., 1], -1.0, 1.0))
    t = np.clip(elev / (math.pi / 2), 0.0, 1.0)[..., None]
    sky = SKY_HORIZON + (SKY_ZENITH - SKY_HORIZON) * (1.0 - (1.0 - t) ** 3)
    cos_g = np.clip(d @ SKY_SUN, -1.0, 1.0)
    gamma = np.arccos(cos_g)
    sky = sky + 1.5 * np.exp(-gamma / 0.15)[..., None] * np.array([1.0, 0.85, 0.6])
    ground = SKY_GROUND * (1.0 + 0.3 * np.cos(6 * np.arctan2(d[..., 0], -d[..., 2])))[..., None]
    blend = np.clip(0.5 + elev / math.radians(4.0), 0.0, 1.0)[..., None]
    img = ground + (sky - ground) * blend
    sun = gamma <= math.radians(SKY_SUN_RADIUS)
    img[sun] = SKY_SUN_RADIANCE
    return img.astype(np.float32)


# ----------------------------------------------------------------------
# Sampling tables
@dataclass(frozen=True)
class SamplingTables:
    """Luminance x sin(theta) importance sampling of a ``W x H`` map.

    Attributes
    ----------
    pdf_uv : ndarray (H, W) float32
        The pdf over the unit ``(u, v)`` square, constant over texel ``(i, j)``.
    marginal : ndarray (H + 1,) float32
        CDF over rows (0 first, 1 last).
    conditional : ndarray (H, W + 1) float32
        One CDF over the columns of each row.
    """

    pdf_uv: np.ndarray
    marginal: np.ndarray
    conditional: np.ndarray

    @classmethod
    def of(cls, radiance: np.ndarray) -> SamplingTables:
        h, w, _ = radiance.shape
        sin_t = np.sin((np.arange(h) + 0.5) / h * math.pi)
        lum = np.maximum(radiance.astype(np.float64) @ LUMINANCE, 0.0)
        # The radiance is looked up bilinearly (Mitsuba's), so a cell's values come from the
        # texels around it: weigh each cell by the largest luminance of its 3 x 3 neighbours
        # (columns wrap, rows clamp). Then the pdf never falls far below the radiance it is
        # sampled for (no fireflies at a bright sun's edge); it is still the exact pdf.
        pad = np.pad(lum, ((1, 1), (0, 0)), mode="edge")
        pad = np.concatenate([pad[:, -1:], pad, pad[:, :1]], axis=1)
        lum = np.max(
            [
                pad[1 + dj : 1 + dj + h, 1 + di : 1 + di + w]
                for dj in (-1, 0, 1)
                for di in (-1, 0, 1)
            ],
            axis=0,
        )
        weight = lum * sin_t[:, None]
        if not weight.sum() > 0:  # a black map: uniform in solid angle
            weight = np.broadcast_to(sin_t[:, None], (h, w)).copy()
        rows = weight.sum(axis=1)
        total = rows.sum()
        marginal = np.concatenate([[0.0], np.cumsum(rows) / total])
        marginal[-1] = 1.0
        safe = np.where(rows > 0, rows, 1.0)[:, None]
        cond = np.concatenate([np.zeros((h, 1)), np.cumsum(weight, axis=1) / safe], axis=1)
        cond[rows <= 0] = np.linspace(0.0, 1.0, w + 1)
        cond[:, -1] = 1.0
        pdf = weight / total * (w * h)
        return cls(pdf.astype(np.float32), marginal.astype(np.float32), cond.astype(np.float32))

    def packed_cdf(self) -> np.ndarray:
        """Both CDFs in one ``(H + 1) x max(W, H) + 1`` array: row ``j < H`` the conditional
        CDF of row ``j``, row ``H`` the marginal (what the shader's ``vl_env_cdf`` holds)."""
        h, w1 = self.conditional.shape
        width = max(w1, h + 1)
        out = np.ones((h + 1, width), dtype=np.float32)
        out[:h, :w1] = self.conditional
        out[h, : h + 1] = self.marginal
        return out

    def sample(self, xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """NumPy twin of the shader's sampling: ``(u, v)`` and ``pdf_uv`` for points ``xi``
        (N x 2) in the unit square (x picks the column, y the row)."""
        h, w = self.pdf_uv.shape
        xi = np.asarray(xi, dtype=np.float64)
        j = np.clip(np.searchsorted(self.marginal, xi[:, 1], side="right") - 1, 0, h - 1)
        c0, c1 = self.marginal[j], self.marginal[j + 1]
        v = (j + np.clip((xi[:, 1] - c0) / np.maximum(c1 - c0, 1e-30), 0, 1)) / h
        cond = self.conditional[j]
        i = np.clip((cond <= xi[:, :1]).sum(axis=1) - 1, 0, w - 1)
        a0, a1 = cond[np.arange(len(j)), i], cond[np.arange(len(j)), i + 1]
        u = (i + np.clip((xi[:, 0] - a0) / np.maximum(a1 - a0, 1e-30), 0, 1)) / w
        return np.stack([u, v], axis=-1), self.pdf_uv[j, i]


# ----------------------------------------------------------------------
class EnvironmentMap:
    """A loaded environment: radiance (before intensity), sampling tables, irradiance map.

    Parameters
    ----------
    radiance : ndarray (H, W, 3) float32
        Lat-long, row 0 straight up, linear radiance.
    label : str
        Where it came from (for messages).
    """

    def __init__(self, radiance: np.ndarray, label: str = "environment") -> None:
        self.radiance = np.ascontiguousarray(radiance, dtype=np.float32)
        self.label = label
        self._tables: SamplingTables | None = None
        self._irradiance: np.ndarray | None = None
        self._peak: float | None = None

    @property
    def shape(self) -> tuple[int, int]:
        return self.radiance.shape[:2]

    @property
    def peak(self) -> float:
        """The largest radiance component (before intensity)."""
        if self._peak is None:
            self._peak = float(self.radiance.max()) if self.radiance.size else 0.0
        return self._peak

    @property
    def tables(self) -> SamplingTables:
        if self._tables is None:
            self._tables = SamplingTables.of(self.radiance)
        return self._tables

    def digest(self) -> str:
        """SHA-256 of the radiance (the reference's cache key)."""
        h = hashlib.sha256(str(self.radiance.shape).encode())
        h.update(self.radiance.tobytes())
        return h.hexdigest()

    def eval(self, d: np.ndarray) -> np.ndarray:
        """Radiance towards unit directions ``d`` (..., 3, map frame), bilinear as Mitsuba's
        ``envmap``: column ``i`` at ``u = (i + 0.5) / W`` (wrapping), row ``j`` at
        ``v = j / (H - 1)``."""
        return self._bilinear(self.radiance, *lat_long(d))

    @staticmethod
    def _bilinear(img: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        h, w, _ = img.shape
        x = u * w - 0.5
        y = np.clip(v * (h - 1), 0.0, h - 1.0)
        x0 = np.floor(x)
        fx = (x - x0)[..., None]
        i0 = x0.astype(int) % w
        i1 = (i0 + 1) % w
        j0 = np.minimum(np.floor(y).astype(int), h - 2)
        fy = (y - j0)[..., None]
        top = img[j0, i0] * (1 - fx) + img[j0, i1] * fx
        bottom = img[j0 + 1, i0] * (1 - fx) + img[j0 + 1, i1] * fx
        return top * (1 - fy) + bottom * fy

    def irradiance_quadrature(self) -> tuple[np.ndarray, np.ndarray]:
        """The cells :meth:`irradiance` sums: their directions and ``L(w) sin(theta) dtheta
        dphi / pi`` there (``qh x qw x 3`` each, :data:`IRRADIANCE_QUADRATURE_WIDTH` columns),
        the radiance Mitsuba's bilinear one of the map box-filtered to at most that many
        columns (the irradiance of a normal ``n`` is ``sum max(n.w, 0) * weight``)."""
        img = self.radiance.astype(np.float64)
        h, w, _ = img.shape
        while w > IRRADIANCE_QUADRATURE_WIDTH and w % 2 == 0 and h % 2 == 0 and h > 4:
            img = 0.25 * (img[0::2, 0::2] + img[1::2, 0::2] + img[0::2, 1::2] + img[1::2, 1::2])
            h, w = h // 2, w // 2
        qw, qh = IRRADIANCE_QUADRATURE_WIDTH, IRRADIANCE_QUADRATURE_WIDTH // 2
        u = (np.arange(qw) + 0.5) / qw
        v = (np.arange(qh) + 0.5) / qh
        d = directions(u[None, :], v[:, None])
        radiance = self._bilinear(img, *lat_long(d))  # (qh, qw, 3)
        wt = np.sin(v * math.pi) * (math.pi / qh) * (2 * math.pi / qw)
        return d, radiance * (wt / math.pi)[:, None, None]

    def irradiance(self) -> np.ndarray:
        """``(1/pi) * integral of L(w) max(n.w, 0) dw`` for normals ``n`` on a lat-long grid of
        :data:`IRRADIANCE_ROWS` x twice as many (``rows x cols x 3`` float32, laid out and looked up
        as the radiance is). Midpoint rule over :data:`IRRADIANCE_QUADRATURE_WIDTH` x half as many
        cells, each ``sin(theta) dtheta dphi``, the radiance there Mitsuba's bilinear one of the map
        (box-filtered to at most that many columns first).

        The sum is computed as a convolution: ``n.w = sin(theta_n) sin(theta_w) cos(phi_n -
        phi_w) + cos(theta_n) cos(theta_w)`` depends on the azimuths through their difference
        alone, and the normals' azimuths fall on every other cell's (the quadrature has twice the
        normals' columns), so each row of normals is a circular convolution over azimuth of
        ``max(n.w, 0)`` with each row of cells, done by FFT: the very sum over every normal and
        cell (up to float64 rounding), in milliseconds rather than seconds."""
        if self._irradiance is None:
            d, lw = self.irradiance_quadrature()
            qh, qw = d.shape[:2]
            v = (np.arange(qh) + 0.5) / qh
            rows = IRRADIANCE_ROWS
            cols = 2 * rows
            ratio = qw // cols  # normal column i's azimuth is cell column ratio * i's + shift
            assert ratio * cols == qw, "the quadrature's columns: a multiple of the normals'"
            theta_n = np.arange(rows) / (rows - 1) * math.pi
            theta_w = v * math.pi
            # cos(phi_n - phi_w) for normal column i and cell column k, m = ratio * i - k (mod qw)
            shift = (ratio - 1) / 2  # (i + 1/2) ratio - (k + 1/2) - m
            cos_d = np.cos(2 * math.pi * (np.arange(qw) + shift) / qw)
            kernel = np.maximum(
                np.sin(theta_n)[:, None, None] * np.sin(theta_w)[None, :, None] * cos_d
                + np.cos(theta_n)[:, None, None] * np.cos(theta_w)[None, :, None],
                0.0,
            )  # (rows, qh, qw)
            # per frequency f: (rows x qh) @ (qh x 3), the sum over the rows of cells
            k_f = np.fft.rfft(kernel, axis=-1).transpose(2, 0, 1)  # (f, rows, qh)
            l_f = np.fft.rfft(lw, axis=1).transpose(1, 0, 2)  # (f, qh, 3)
            spectrum = np.matmul(k_f, l_f).transpose(1, 0, 2)  # (rows, f, 3)
            out = np.fft.irfft(spectrum, n=qw, axis=1)[:, ::ratio]  # (rows, cols, 3)
            self._irradiance = np.ascontiguousarray(out, dtype=np.float32)
        return self._irradiance


def environment_shade(
    model,
    n: np.ndarray,
    v: np.ndarray,
    env_map: EnvironmentMap,
    intensity: float = 1.0,
    rotate: float = 0.0,
    params: dict | None = None,
    material: dict | None = None,
    rows: int = 96,
) -> np.ndarray:
    """NumPy twin of the environment's light on ``model`` (what a converged Monte Carlo frame
    holds): ``(1/pi) * sum of L(w) (kd D + ks S) dw`` by the midpoint rule over a lat-long grid
    of ``rows`` x ``2 rows`` directions (world frame, unit ``n`` and ``v`` ``(P, 3)``), ``D`` and
    ``S`` the model's own NumPy terms; RGB ``(P, 3)``."""
    mat = resolve_material(material)
    u = (np.arange(2 * rows) + 0.5) / (2 * rows)
    vv = (np.arange(rows) + 0.5) / rows
    dm = directions(u[None, :], vv[:, None]).reshape(-1, 3)
    wt = np.broadcast_to(
        (np.sin(vv * math.pi) * (math.pi / rows) * (math.pi / rows))[:, None], (rows, 2 * rows)
    ).reshape(-1)
    radiance = env_map.eval(dm) * (intensity * wt / math.pi)[:, None]
    dw = dm @ map_rotation(rotate).T  # map to world
    n = np.asarray(n, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    out = np.zeros((len(n), 3))
    for k in range(len(n)):
        d, sp = model.evaluate(n[k][None], dw, v[k][None], params)
        out[k] = np.asarray(mat["kd"]) * (d @ radiance) + np.asarray(mat["ks"]) * (sp @ radiance)
    return out


_CACHE: dict[Any, EnvironmentMap] = {}


def environment_map(env: Environment) -> EnvironmentMap:
    """The :class:`EnvironmentMap` of an environment (cached: a file by path, size and
    modification time). Raises :class:`EnvironmentReadError` for a file that cannot be read."""
    if env.source == "file":
        p = Path(env.file)
        try:
            st = p.stat()
        except OSError:
            raise EnvironmentReadError(
                f"cannot read environment {str(p)!r}: no such file"
            ) from None
        key: Any = ("file", str(p.resolve()), st.st_size, st.st_mtime_ns)
    elif env.source == "sky":
        key = ("sky",)
    else:
        key = ("constant", env.color)
    if key not in _CACHE:
        if env.source == "file":
            m = EnvironmentMap(read_radiance(env.file), Path(env.file).name)
        elif env.source == "sky":
            m = EnvironmentMap(sky_radiance(), "sky")
        else:
            m = EnvironmentMap(np.broadcast_to(np.asarray(env.color, np.float32), (8, 16, 3)),
                               env.label())  # fmt: skip
        if len(_CACHE) > 8:
            _CACHE.clear()
        _CACHE[key] = m
    return _CACHE[key]
