"""Raw MERL BRDF tables (``.binary``): reading, validating, writing, the MERL lookup (NumPy only).

The format (Matusik et al. 2003, ``BRDFRead.cpp``; ``shared/design/merl-format.md``):
little-endian, three ``int32`` dimensions ``90, 90, 180`` (``theta_h``, ``theta_d``,
``phi_d``), then ``3 x 90 x 90 x 180`` ``float64`` values, channel-major (all red, then green,
then blue), within a channel ``phi_d_index + 180 (theta_d_index + 90 theta_h_index)``. A file of
any other size or dimensions is not a MERL table (:class:`MerlTableError`, one line naming the
file and what is wrong; so are NaN or infinite values and a file that cannot be read).

The lookup
----------
For a pair of directions the Rusinkiewicz half/difference angles (``theta_h``, ``theta_d``,
``phi_d``: :func:`vislight.models.measured_data.hd_inputs`, the neural materials' coordinates)
index the table as the reference reader does, nearest bin, no interpolation:

* ``theta_h_index = floor(sqrt(theta_h / (pi/2)) 90)`` (the square-root mapping: dense bins
  near the mirror direction), clamped to ``[0, 89]``;
* ``theta_d_index = floor(theta_d / (pi/2) 90)``, clamped;
* ``phi_d`` folded into ``[0, pi)`` by reciprocity (``phi_d < 0``: ``+ pi``), then
  ``floor(phi_d / pi 180)``, clamped to ``[0, 179]``.

The stored value times the channel's scale (:data:`SCALE`: ``1/1500``, ``1.15/1500``,
``1.66/1500`` for red, green, blue) is the BRDF in 1/sr. Negative stored values mark samples
that were not measured: they are missing, read as 0 (no reflectance) by the lookup and by the
GPU atlas alike, and :attr:`MerlTable.missing` counts them (``vislight materials`` shows it).

On the GPU
----------
:func:`atlas` lays the table out as one float32 RGB 2D texture (``1800 x 810`` texels,
17.5 MB): the ``theta_d x phi_d`` slice of ``theta_h`` index ``i`` is the tile
``(i mod 10, i div 10)`` of ``180 x 90`` texels, read with ``texelFetch`` at the integer
indices above (:data:`GLSL_LOOKUP`), so the GPU and NumPy read the same sample.
"""

from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = [
    "DIMS",
    "SCALE",
    "FILE_BYTES",
    "ATLAS_COLUMNS",
    "ATLAS_SHAPE",
    "GLSL_LOOKUP",
    "MerlTableError",
    "MerlTable",
    "read_table",
    "write_table",
    "table_from_function",
    "bin_centres",
    "indices",
    "angles",
    "lookup",
    "atlas",
]

#: The dimensions a table's header must give: ``theta_h``, ``theta_d``, ``phi_d`` bins.
DIMS = (90, 90, 180)
#: The per-channel factors from stored values to the BRDF in 1/sr (red, green, blue).
SCALE = (1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0)
_SAMPLES = DIMS[0] * DIMS[1] * DIMS[2]
#: The size of a MERL table in bytes: the header and three channels of float64.
FILE_BYTES = 3 * 4 + 3 * _SAMPLES * 8
#: ``theta_h`` tiles per row of :func:`atlas`.
ATLAS_COLUMNS = 10
#: The shape of :func:`atlas`: rows (``theta_d`` x 9 tile rows), columns (``phi_d`` x 10), RGB.
ATLAS_SHAPE = (DIMS[1] * (DIMS[0] // ATLAS_COLUMNS), DIMS[2] * ATLAS_COLUMNS, 3)

#: GLSL of the lookup's bins, ``ivec2 vl_merl_texel(float theta_h, float theta_d, float phi_d)``:
#: the texel of :func:`atlas` that holds the bin :func:`indices` gives (read with ``texelFetch``).
GLSL_LOOKUP = f"""// The MERL lookup (vislight.models.merl_table): the atlas texel of a bin
ivec2 vl_merl_texel(float theta_h, float theta_d, float phi_d) {{
  const float HALF_PI = 1.5707963267948966;
  int ih = clamp(int(floor(sqrt(max(theta_h, 0.0) / HALF_PI) * 90.0)), 0, 89);
  int id = clamp(int(floor(theta_d / HALF_PI * 90.0)), 0, 89);
  float p = phi_d < 0.0 ? phi_d + VL_PI : phi_d;
  int ip = clamp(int(floor(p / VL_PI * 180.0)), 0, 179);
  return ivec2(ip + 180 * (ih % {ATLAS_COLUMNS}), id + 90 * (ih / {ATLAS_COLUMNS}));
}}
"""


class MerlTableError(ValueError):
    """A file is not a usable MERL table (one line: the file and what is wrong)."""


@dataclass(frozen=True)
class MerlTable:
    """A MERL table read and validated (:func:`read_table`).

    Attributes
    ----------
    path : Path
        The file read.
    rgb : ndarray (90, 90, 180, 3)
        float32 BRDF in 1/sr (the stored values times :data:`SCALE`), missing samples 0;
        indexed ``[theta_h, theta_d, phi_d, channel]``.
    missing : int
        How many samples (of the three channels) were negative: not measured.
    digest : str
        SHA-256 of the file's bytes (what caches key on).
    """

    path: Path
    rgb: np.ndarray = field(repr=False)
    missing: int
    digest: str


def _bad(path, why: str) -> MerlTableError:
    return MerlTableError(f"MERL table {str(path)!r}: {why}")


def read_table(path: str | os.PathLike) -> MerlTable:
    """Read and validate a MERL table.

    Parameters
    ----------
    path : path-like
        A ``.binary`` file.

    Returns
    -------
    MerlTable

    Raises
    ------
    MerlTableError
        One line naming the file: unreadable, wrong size (truncated), wrong dimensions,
        NaN or infinite values.
    """
    p = Path(path)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise _bad(p, f"cannot be read ({exc.strerror or type(exc).__name__})") from None
    if len(raw) < 12:
        raise _bad(p, f"{len(raw)} bytes: too short for the header of a MERL table")
    dims = tuple(int(x) for x in np.frombuffer(raw[:12], dtype="<i4"))
    if dims != DIMS:
        raise _bad(p, f"dimensions {dims}, a MERL table has {DIMS}")
    if len(raw) != FILE_BYTES:
        raise _bad(p, f"{len(raw)} bytes, a MERL table has {FILE_BYTES} (truncated or padded)")
    values = np.frombuffer(raw, dtype="<f8", offset=12).reshape(3, *DIMS)
    finite = np.isfinite(values)
    if not finite.all():
        bad = int(values.size - np.count_nonzero(finite))
        raise _bad(p, f"{bad} values are NaN or infinite")
    missing = values < 0.0
    scale = np.asarray(SCALE, dtype=np.float64)[:, None, None, None]
    rgb = np.where(missing, 0.0, values * scale).astype(np.float32)
    rgb = np.ascontiguousarray(np.moveaxis(rgb, 0, -1))
    rgb.setflags(write=False)
    return MerlTable(p, rgb, int(np.count_nonzero(missing)), hashlib.sha256(raw).hexdigest())


def write_table(path: str | os.PathLike, rgb: np.ndarray) -> Path:
    """Write a MERL table from BRDF values in 1/sr (atomically: a temporary file, renamed).

    Parameters
    ----------
    path : path-like
        Where.
    rgb : ndarray (90, 90, 180, 3)
        The BRDF per bin and channel, 1/sr (negative: missing); stored divided by
        :data:`SCALE`.

    Returns
    -------
    Path
        ``path``.
    """
    a = np.asarray(rgb, dtype=np.float64)
    if a.shape != (*DIMS, 3):
        raise ValueError(f"a MERL table is {(*DIMS, 3)} values, got {a.shape}")
    stored = np.moveaxis(a, -1, 0) / np.asarray(SCALE)[:, None, None, None]
    stored = np.where(np.moveaxis(a, -1, 0) < 0.0, -1.0, stored)
    p = Path(path)
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as fh:
            fh.write(np.asarray(DIMS, dtype="<i4").tobytes())
            fh.write(np.ascontiguousarray(stored, dtype="<f8").tobytes())
        os.replace(tmp, p)
    finally:
        tmp.unlink(missing_ok=True)
    return p


def bin_centres() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The angles at the centre of each bin: ``theta_h`` (90,), ``theta_d`` (90,), ``phi_d`` (180,).

    ``theta_h`` at the centre of its square-root bin, ``((i + 1/2) / 90)^2 pi/2``.

    Examples
    --------
    >>> th, td, pd = bin_centres()
    >>> [int(x) for x in indices(th, td[:90], pd[:90])[0][:3]]
    [0, 1, 2]
    """
    half = 0.5 * math.pi
    th = ((np.arange(DIMS[0]) + 0.5) / DIMS[0]) ** 2 * half
    td = (np.arange(DIMS[1]) + 0.5) / DIMS[1] * half
    pd = (np.arange(DIMS[2]) + 0.5) / DIMS[2] * math.pi
    return th, td, pd


def table_from_function(f) -> np.ndarray:
    """A table's values from a function of the angles, at every bin centre (:func:`bin_centres`).

    Parameters
    ----------
    f : callable
        ``f(theta_h, theta_d, phi_d) -> (..., 3)`` BRDF in 1/sr, on broadcast float64 arrays.

    Returns
    -------
    ndarray (90, 90, 180, 3)
        float64, for :func:`write_table`.
    """
    th, td, pd = bin_centres()
    t, d, p = np.meshgrid(th, td, pd, indexing="ij")
    return np.broadcast_to(np.asarray(f(t, d, p), dtype=np.float64), (*DIMS, 3))


def indices(theta_h, theta_d, phi_d) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The bins of the MERL lookup (module docstring), as integer arrays.

    Parameters
    ----------
    theta_h, theta_d, phi_d : array_like
        Rusinkiewicz angles, radians (``phi_d`` in ``(-pi, pi]``).

    Returns
    -------
    (ih, id, ip) : tuple of int ndarray
    """
    half = 0.5 * math.pi
    th = np.maximum(np.asarray(theta_h, dtype=np.float64), 0.0)
    ih = np.clip(np.floor(np.sqrt(th / half) * DIMS[0]), 0, DIMS[0] - 1).astype(np.intp)
    td = np.asarray(theta_d, dtype=np.float64)
    i_d = np.clip(np.floor(td / half * DIMS[1]), 0, DIMS[1] - 1).astype(np.intp)
    pd = np.asarray(phi_d, dtype=np.float64)
    pd = np.where(pd < 0.0, pd + math.pi, pd)
    ip = np.clip(np.floor(pd / math.pi * DIMS[2]), 0, DIMS[2] - 1).astype(np.intp)
    return ih, i_d, ip


def angles(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(theta_h, theta_d, phi_d)`` of :func:`vislight.models.measured_data.hd_inputs`' rows
    (``phi_d`` 0 where ``d_x = d_y = 0``, as the GLSL has it).

    Parameters
    ----------
    x : ndarray (..., 6)
        ``(sin theta_h, 0, cos theta_h, d_x, d_y, d_z)``.

    Returns
    -------
    tuple of ndarray
    """
    theta_h = np.arctan2(x[..., 0], x[..., 2])
    theta_d = np.arctan2(np.hypot(x[..., 3], x[..., 4]), x[..., 5])  # not acos: exact near 0
    phi_d = np.arctan2(x[..., 4], x[..., 3])
    return theta_h, theta_d, phi_d


def lookup(table: MerlTable, theta_h, theta_d, phi_d) -> np.ndarray:
    """The table's BRDF (1/sr, RGB) at Rusinkiewicz angles, by the MERL lookup (nearest bin).

    Parameters
    ----------
    table : MerlTable
    theta_h, theta_d, phi_d : array_like
        Radians, broadcast together (:func:`angles` of a pair of directions); for directions
        themselves see :func:`vislight.models.measured_data.table_brdf`.

    Returns
    -------
    ndarray (..., 3)
        float64.
    """
    ih, i_d, ip = indices(theta_h, theta_d, phi_d)
    return table.rgb[ih, i_d, ip].astype(np.float64)


def atlas(table: MerlTable) -> np.ndarray:
    """The table as one float32 RGB image for the GPU (module docstring): :data:`ATLAS_SHAPE`.

    Parameters
    ----------
    table : MerlTable

    Returns
    -------
    ndarray (810, 1800, 3)
        float32; texel ``(ip + 180 (ih mod 10), id + 90 (ih div 10))`` is bin ``(ih, id, ip)``.
    """
    rows = DIMS[0] // ATLAS_COLUMNS
    a = table.rgb.reshape(rows, ATLAS_COLUMNS, DIMS[1], DIMS[2], 3)  # [ih//10, ih%10, id, ip]
    a = a.transpose(0, 2, 1, 3, 4)  # [ih//10, id, ih%10, ip]
    return np.ascontiguousarray(a.reshape(ATLAS_SHAPE), dtype=np.float32)
