"""Measured materials as neural BRDFs: the data file, the network and its coordinates (NumPy only).

159 measured isotropic materials (100 MERL, Matusik et al. 2003; 51 of the RGL
material database, Dupuy and Jakob 2018; 8 of Nielsen et al. 2015), each encoded by
Sztrajman, Rainer, Ritschel and Weyrich ("Neural BRDF Representation and Importance
Sampling", CGF 2021; public repository asztr/Neural-BRDF, MIT licence) as a fully
connected network ``6 -> 21 (ReLU) -> 21 (ReLU) -> 3`` (675 weights) followed by
``max(exp(x) - 1, 0)``: the BRDF ``f`` in linear RGB, 1/sr.

The data file
-------------
``assets/measured/nbrdf.npz`` (``$VISLIGHT_ASSETS/measured/nbrdf.npz``), made once by
``scripts/convert_measured.py`` from the archives (h5py at build time only): names,
sources, float32 weights, each material's representative colour (:func:`albedo`), a
SHA-256 of the weights checked on load (:class:`MeasuredDataError` names the file and
what is wrong) and the provenance.

Coordinates
-----------
The network's input is the Rusinkiewicz half/difference parametrisation with
``phi_h = 0``: ``(sin theta_h, 0, cos theta_h, d_x, d_y, d_z)``, ``d`` the light
direction ``l`` rotated by ``-phi_h`` about the normal and then by ``-theta_h``
about the binormal (``io_to_hd`` of the source). In closed form, with ``h =
normalize(l + v)``, ``c = n.h`` and the unit vector ``u = (n - c h) / |n - c h|``
(the normal's direction across ``h``), ``sin theta_h = |n - c h|`` (which, unlike
``sqrt(1 - c^2)``, keeps its precision in float32 near ``h = n``)::

    d = (-(l.u), -(l.(h x u)), l.h)

(:func:`hd_inputs`; equal to the two rotations, see the tests). Where ``h = n``
(``theta_h = 0``) ``u`` is any unit vector across ``h`` (the source sets
``phi_h = 0`` there).

Symmetrised evaluation
----------------------
Exchanging ``l`` and ``v`` maps ``d`` to ``(-d_x, -d_y, d_z)`` (``phi_d -> phi_d + pi``),
and so does ``u`` changing sign where ``h`` crosses the normal. The measured data are
reciprocal (MERL tabulates ``phi_d`` over ``[0, pi)`` only), the networks only nearly so,
and a network evaluated at one of the two is discontinuous where the half vector
crosses the normal. :func:`brdf` therefore evaluates ``(N(d) + N(d')) / 2`` with
``d' = (-d_x, -d_y, d_z)``: exactly reciprocal and continuous there, the mean of the
two values the network gives for the same pair of directions (:func:`network` is
the raw network, exactly as the source's evaluator computes it).

At the mirror direction itself (``h = n``) the frame across ``h`` is undefined, and
in float32 it is rounding's choice; the networks are not quite isotropic there
(their values vary by up to a few per cent with ``phi_d``). Within ``sin theta_h <``
:data:`MIRROR_BLEND` (0.06 degrees) :func:`brdf` therefore blends, with a smoothstep
of ``sin theta_h``, into the network in the frame that holds ``l`` (``d_y = 0``,
``d_x = -|d_xy|``): deterministic on the GPU and in NumPy, and continuous.
"""

from __future__ import annotations

import difflib
import hashlib
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache, lru_cache
from pathlib import Path

import numpy as np

from . import merl_table, user_materials
from .glsl import dot, vl_horizon, vl_safe_normalize

__all__ = [
    "ARCHIVES",
    "SOURCES",
    "SOURCE_COMMIT",
    "WEIGHT_KEYS",
    "MeasuredDataError",
    "UnknownMaterialError",
    "Material",
    "MeasuredData",
    "data_path",
    "load",
    "clear_cache",
    "material_digest",
    "materials",
    "material",
    "file_material",
    "material_brdf",
    "table_brdf",
    "closest_names",
    "network",
    "hd_inputs",
    "brdf",
    "albedo",
    "weights_digest",
    "pack_weights",
    "PACKED_VEC4",
    "PACKED_FLOATS",
    "MAX_EXPONENT",
    "MIRROR_BLEND",
    "FRAME_FLOOR",
]

#: The archive of each source in ``shared/data/measured/``.
ARCHIVES = {
    "merl": "merl_nbrdf.zip",
    "rgl": "rgl-isotropic_nbrdf.zip",
    "nielsen": "nielsen_nbrdf.zip",
}
#: The sources, in listing order: the shipped ones, then ``user`` (the user's own MERL tables,
#: :mod:`vislight.models.user_materials`).
SOURCES = (*ARCHIVES, "user")
#: The commit of asztr/Neural-BRDF the archives come from (its folder ``data/``, unchanged).
SOURCE_COMMIT = "e229dda3308c78f05e57dbc9455326884f766301"
#: The weight arrays of one network, in order.
WEIGHT_KEYS = ("w1", "b1", "w2", "b2", "w3", "b3")
_SHAPES = {"w1": (6, 21), "b1": (21,), "w2": (21, 21), "b2": (21,), "w3": (21, 3), "b3": (3,)}


class MeasuredDataError(RuntimeError):
    """The measured-material data file is missing or damaged (the message names it)."""


class UnknownMaterialError(ValueError):
    """No measured material of that name (the message lists the closest names)."""


@dataclass(frozen=True)
class Material:
    """One measured material.

    Attributes
    ----------
    name : str
        Its name in the source (``alum-bronze``, ``paper_white_rgb``, ``cardboard``).
    source : str
        ``merl``, ``rgl`` or ``nielsen``.
    index : int
        Its row in the data file (-1: a MERL table).
    albedo : (r, g, b)
        Directional albedo seen from the normal (:func:`albedo`): the representative colour.
    path : Path or None
        A MERL table's file (a ``user`` material, or one a reference ``merl-binary:PATH``
        names, :func:`file_material`); None for a neural material.

    Examples
    --------
    >>> m = material("alum-bronze")
    >>> m.source, m.colour.startswith("#")
    ('merl', True)
    """

    name: str
    source: str
    index: int
    albedo: tuple[float, float, float]
    path: Path | None = None

    @property
    def colour(self) -> str:
        """The representative colour as ``#rrggbb`` (albedo clipped to [0, 1], sRGB-encoded)."""
        c = np.clip(np.asarray(self.albedo, dtype=float), 0.0, 1.0)
        s = np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)
        return "#" + "".join(f"{int(round(x * 255)):02x}" for x in s)

    def to_dict(self) -> dict:
        """The material as JSON-ready values (``vislight materials --json``).

        Returns
        -------
        dict
            ``name``, ``source``, ``colour`` (:attr:`colour`) and ``albedo`` (6 decimals).
        """
        return {
            "name": self.name,
            "source": self.source,
            "colour": self.colour,
            "albedo": [round(float(x), 6) for x in self.albedo],
        }


@dataclass(frozen=True)
class MeasuredData:
    """The whole data file, validated (see :func:`load`).

    Attributes
    ----------
    path : Path
        The file read.
    materials : tuple of Material
        Every material, in the file's order (by source, then name).
    weights : mapping
        ``{key: (materials, ...) float32 array}`` for each of :data:`WEIGHT_KEYS`.
    provenance : mapping
        Where the networks come from: the source repository's commit and each archive's
        SHA-256.
    """

    path: Path
    materials: tuple[Material, ...]
    weights: Mapping[str, np.ndarray]  # key -> (M, ...) float32
    provenance: Mapping[str, object]

    def weights_of(self, name: str) -> dict[str, np.ndarray]:
        """One material's network.

        Parameters
        ----------
        name : str
            The material's name.

        Returns
        -------
        dict
            ``{key: float32 array}`` for each of :data:`WEIGHT_KEYS`: what :func:`network`,
            :func:`brdf` and :func:`pack_weights` take.

        Raises
        ------
        UnknownMaterialError
            No material of that name.
        """
        m = material(name)
        if m.path is not None:
            raise UnknownMaterialError(f"{name!r} is a MERL table ({m.path}), not a neural BRDF")
        return {k: self.weights[k][m.index] for k in WEIGHT_KEYS}


def data_path() -> Path:
    """Where the data file is.

    Returns
    -------
    Path
        ``$VISLIGHT_ASSETS/measured/nbrdf.npz``, else the repository's
        ``assets/measured/nbrdf.npz``.
    """
    env = os.environ.get("VISLIGHT_ASSETS")
    base = Path(env) if env else _REPOSITORY_ASSETS
    return base / "measured" / "nbrdf.npz"


#: The repository's assets folder, resolved once (:func:`data_path` is called for every
#: evaluation of a material: resolving the path each time was a quarter of a fit's time).
_REPOSITORY_ASSETS = Path(__file__).resolve().parents[2] / "assets"


def weights_digest(weights: Mapping[str, np.ndarray]) -> str:
    """SHA-256 of the stacked float32 weight arrays (shapes included).

    Parameters
    ----------
    weights : mapping
        ``{key: array}`` for each of :data:`WEIGHT_KEYS`, hashed in that order.

    Returns
    -------
    str
        The hex digest.
    """
    h = hashlib.sha256()
    for k in WEIGHT_KEYS:
        a = np.ascontiguousarray(weights[k], dtype=np.float32)
        h.update(f"{k}{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _damaged(path: Path, why: str) -> MeasuredDataError:
    return MeasuredDataError(
        f"measured materials: {path} is damaged ({why}); restore it from the repository "
        "or run scripts/convert_measured.py"
    )


def _read(path: Path) -> MeasuredData:
    if not path.is_file():
        return _missing(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except Exception as exc:  # noqa: BLE001 - any failure to read is a damaged file
        raise _damaged(path, f"{type(exc).__name__}: {exc}") from None
    needed = ("names", "sources", "albedo", "digest", "provenance", *WEIGHT_KEYS)
    missing = [k for k in needed if k not in arrays]
    if missing:
        raise _damaged(path, f"no array {missing[0]!r}")
    names = [str(x) for x in arrays["names"]]
    sources = [str(x) for x in arrays["sources"]]
    m = len(names)
    if len(sources) != m or m == 0:
        raise _damaged(path, f"{m} names but {len(sources)} sources")
    for k in WEIGHT_KEYS:
        if arrays[k].shape != (m, *_SHAPES[k]) or arrays[k].dtype != np.float32:
            raise _damaged(
                path,
                f"{k} is {arrays[k].dtype} {arrays[k].shape}, expected float32 {(m, *_SHAPES[k])}",
            )
    if weights_digest(arrays) != str(arrays["digest"]):
        raise _damaged(path, "the weights do not match their SHA-256")
    if any(s not in ARCHIVES for s in sources) or len(set(names)) != m:
        raise _damaged(path, "unknown source or repeated name")
    rho = np.asarray(arrays["albedo"], dtype=np.float64).reshape(m, 3)
    mats = tuple(
        Material(n, s, i, tuple(float(x) for x in rho[i]))
        for i, (n, s) in enumerate(zip(names, sources))
    )
    try:
        provenance = json.loads(str(arrays["provenance"]))
    except ValueError:
        raise _damaged(path, "unreadable provenance") from None
    weights = {k: arrays[k] for k in WEIGHT_KEYS}
    for a in weights.values():
        a.setflags(write=False)
    return MeasuredData(path, mats, weights, provenance)


def _missing(path: Path):
    raise MeasuredDataError(
        f"measured materials: no data file {path}; restore it from the repository "
        "or run scripts/convert_measured.py"
    )


@lru_cache(maxsize=4)
def _load(path: str) -> MeasuredData:
    return _read(Path(path))


def load() -> MeasuredData:
    """The data file, read and validated once per process.

    Returns
    -------
    MeasuredData

    Raises
    ------
    MeasuredDataError
        The file is missing or damaged (truncated, weights that do not match their SHA-256);
        the message names the file and what to do.
    """
    return _load(str(data_path()))


def clear_cache() -> None:
    """Forget the data file read by :func:`load` (the next call reads it again)."""
    _load.cache_clear()
    _material_digest.cache_clear()


@cache
def _material_digest(path: str, name: str) -> str:
    w = _load(path).weights_of(name)
    return weights_digest({k: a[None] for k, a in w.items()})


def material_digest(name: str | Material) -> str:
    """What caches key on: the :func:`weights_digest` of a material's network, or the SHA-256
    of a MERL table's file.

    Parameters
    ----------
    name : str or Material
        The material (its name, or the :class:`Material` itself: one of :func:`file_material`).

    Returns
    -------
    str
        The hex digest, computed once per process (a table's: once per version of the file).
    """
    m = name if isinstance(name, Material) else material(name)
    if m.path is not None:
        return "merl-" + user_materials.table(m.path).digest
    return _material_digest(str(data_path()), m.name)


def _user_materials() -> list[Material]:
    out = []
    for n in user_materials.names():
        p = user_materials.path_of(n)
        try:
            t = user_materials.table(p)
        except merl_table.MerlTableError:
            continue  # left out; user_materials.problems() says why
        out.append(Material(n, "user", -1, _table_albedo(t.digest, str(p)), p))
    return out


@lru_cache(maxsize=64)
def _table_albedo(digest: str, path: str) -> tuple[float, float, float]:
    rho = _albedo_of(lambda n, l, v: _table_brdf(Path(path), n, l, v))
    return tuple(float(x) for x in rho)


def materials(source: str | None = None) -> list[Material]:
    """Every material, in the file's order (by source, then name), then the user's own
    (:mod:`vislight.models.user_materials`, sorted by name).

    Parameters
    ----------
    source : str, optional
        Only the materials of one of :data:`SOURCES`.

    Returns
    -------
    list of Material

    Raises
    ------
    ValueError
        An unknown source.

    Examples
    --------
    >>> len(materials("merl")), len(materials("nielsen"))
    (100, 8)
    """
    if source is not None and source not in SOURCES:
        raise ValueError(f"unknown source {source!r} (sources: {', '.join(SOURCES)})")
    shipped = [m for m in load().materials if source is None or m.source == source]
    return shipped + (_user_materials() if source in (None, "user") else [])


def closest_names(name: str, count: int = 5) -> list[str]:
    """The material names closest to ``name`` (by spelling), best first.

    Parameters
    ----------
    name : str
        A name, perhaps misspelt.
    count : int
        At most this many names.

    Returns
    -------
    list of str
        Close spellings, then names that contain ``name``.

    Examples
    --------
    >>> closest_names("alum-bronz", 1)
    ['alum-bronze']
    """
    names = [m.name for m in load().materials] + user_materials.names()
    close = difflib.get_close_matches(name, names, n=count, cutoff=0.4)
    if len(close) < count:
        low = name.lower()
        close += [n for n in names if low and low in n and n not in close][: count - len(close)]
    return close


def material(name: str) -> Material:
    """The material called ``name``: a shipped one, else one of the user's.

    Parameters
    ----------
    name : str
        Its name (``vislight materials`` lists them).

    Returns
    -------
    Material

    Raises
    ------
    UnknownMaterialError
        No such material; the message lists the closest names.
    MerlTableError
        A user material whose table is no longer a MERL table (one line).
    """
    for m in load().materials:
        if m.name == name:
            return m
    if name in user_materials.names():
        p = user_materials.path_of(name)
        t = user_materials.table(p)  # MerlTableError: one line
        return Material(name, "user", -1, _table_albedo(t.digest, str(p)), p)
    close = closest_names(name)
    hint = f"closest: {', '.join(close)}" if close else "see vislight materials"
    raise UnknownMaterialError(f"unknown measured material {name!r} ({hint})")


def file_material(path: str | os.PathLike) -> Material:
    """A MERL table file as a material of the source ``merl-binary`` (the reference
    ``merl-binary:PATH``), named after the file.

    Raises
    ------
    MerlTableError
        Not a MERL table (one line).
    """
    p = Path(path).expanduser().resolve()
    t = user_materials.table(p)
    return Material(p.stem, "merl-binary", -1, _table_albedo(t.digest, str(p)), p)


def table_brdf(table: merl_table.MerlTable, n, l, v) -> np.ndarray:
    """A MERL table's BRDF ``f(l, v)`` by the MERL lookup, times the horizon fades (as
    :func:`brdf`: 0 below either horizon).

    Parameters
    ----------
    table : MerlTable
        :func:`vislight.models.merl_table.read_table`'s.
    n, l, v : array_like (..., 3)
        Unit normal, towards the light, towards the viewer.

    Returns
    -------
    ndarray (..., 3)
        1/sr, RGB, float64: the bin of the Rusinkiewicz angles of :func:`hd_inputs`
        (:func:`vislight.models.merl_table.lookup`); within ``sin theta_h <``
        :data:`MIRROR_BLEND` of the mirror direction, where the frame across ``h`` and so
        ``phi_d`` are float rounding's choice, the bin ``phi_d = 0`` (deterministic on the
        GPU and in NumPy).
    """
    x = hd_inputs(n, l, v)
    theta_h, theta_d, phi_d = merl_table.angles(x)
    # near the mirror direction phi_d is the rounding's choice: bin 0 (as the GLSL)
    phi_d = np.where(x[..., 0] < MIRROR_BLEND, 0.0, phi_d)
    f = merl_table.lookup(table, theta_h, theta_d, phi_d)
    n, l, v = (np.asarray(a, dtype=np.float64) for a in (n, l, v))
    return f * (vl_horizon(dot(n, l)) * vl_horizon(dot(n, v)))[..., None]


def _table_brdf(path: Path, n, l, v) -> np.ndarray:
    return table_brdf(user_materials.table(path), n, l, v)


def material_brdf(m: str | Material, n, l, v) -> np.ndarray:
    """A material's BRDF ``f`` (1/sr, RGB, horizon fades included), whatever it is made of.

    Parameters
    ----------
    m : str or Material
        The material (a name: :func:`material`).
    n, l, v : array_like (..., 3)
        Unit normal, towards the light, towards the viewer.

    Returns
    -------
    ndarray (..., 3)
        A neural material's :func:`brdf`; a MERL table's lookup
        (:func:`vislight.models.merl_table.lookup`) with the same horizon fades.
    """
    mat = m if isinstance(m, Material) else material(m)
    if mat.path is not None:
        return _table_brdf(mat.path, n, l, v)
    return brdf(load().weights_of(mat.name), n, l, v)


# ----------------------------------------------------------------------
# The network
#: Largest pre-activation of the output layer before ``exp`` in :func:`brdf` (and the GLSL):
#: float32 stays finite.
MAX_EXPONENT = 80.0


def network(
    weights: Mapping[str, np.ndarray], x: np.ndarray, max_exponent: float | None = None
) -> np.ndarray:
    """The raw network, exactly as the source's evaluator computes it.

    ``max(exp(W3 r(W2 r(W1 x + b1) + b2) + b3) - 1, 0)`` in float64, ``r`` the ReLU.

    Parameters
    ----------
    weights : mapping
        One material's network (:meth:`MeasuredData.weights_of`).
    x : ndarray (..., 6)
        Inputs (:func:`hd_inputs`).
    max_exponent : float, optional
        Clamp of the output layer's pre-activation (``None``: unclamped, as the source).

    Returns
    -------
    ndarray (..., 3)
        The BRDF in linear RGB, 1/sr.
    """
    x = np.asarray(x, dtype=np.float64)
    w = {k: np.asarray(weights[k], dtype=np.float64) for k in WEIGHT_KEYS}
    a = np.maximum(x @ w["w1"] + w["b1"], 0.0)
    a = np.maximum(a @ w["w2"] + w["b2"], 0.0)
    y = a @ w["w3"] + w["b3"]
    if max_exponent is not None:
        y = np.minimum(y, max_exponent)
    with np.errstate(over="ignore"):
        return np.maximum(np.expm1(y), 0.0)


#: ``sin theta_h`` below which the frame across ``h`` is taken as undefined (rounding noise).
FRAME_FLOOR = 1e-6
#: ``sin theta_h`` below which :func:`brdf` blends into the frame that holds ``l`` (module
#: docstring): 1e-3 rad, 0.06 degrees from the mirror direction.
MIRROR_BLEND = 1e-3


def hd_inputs(n, l, v) -> np.ndarray:
    """The network's inputs for a pair of directions (see "Coordinates" in the module docstring).

    Parameters
    ----------
    n, l, v : array_like (..., 3)
        Unit normal, direction towards the light, towards the viewer (broadcast together).

    Returns
    -------
    ndarray (..., 6)
        ``(sin theta_h, 0, cos theta_h, d_x, d_y, d_z)``, float64; where ``h = n``, ``u`` is
        :func:`~vislight.models.glsl.tangent`'s construction along x.
    """
    n, l, v = (np.asarray(a, dtype=np.float64) for a in (n, l, v))
    shape = np.broadcast_shapes(n.shape, l.shape, v.shape)
    n, l, v = (np.broadcast_to(a, shape) for a in (n, l, v))
    h = vl_safe_normalize(l + v, n)
    nh = dot(n, h)
    c = np.clip(nh, -1.0, 1.0)
    across = n - nh[..., None] * h  # unclipped: perpendicular to h even where |n| > 1 (rounding)
    across = across - dot(across, h)[..., None] * h  # once more: what rounding left along h
    alt = np.where((np.abs(h[..., 0]) < 0.9)[..., None], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    alt = alt - dot(alt, h)[..., None] * h
    sh = np.minimum(np.sqrt(dot(across, across)), 1.0)  # sin(theta_h), exact near h = n
    # Below FRAME_FLOOR across is rounding noise (it may even lie along h): the fallback frame.
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(
            (sh > FRAME_FLOOR)[..., None],
            across / np.where(sh > FRAME_FLOOR, sh, 1.0)[..., None],
            vl_safe_normalize(alt, n),
        )
    b = np.cross(h, u)
    return np.stack([sh, np.zeros_like(sh), c, -dot(l, u), -dot(l, b), dot(l, h)], axis=-1)


def _symmetric(weights: Mapping[str, np.ndarray], x: np.ndarray) -> np.ndarray:
    """``(N(x) + N(x')) / 2``, ``x'`` with ``d_x``, ``d_y`` negated, the exponent clamped."""
    xr = x * np.array([1.0, 1.0, 1.0, -1.0, -1.0, 1.0])
    return 0.5 * (network(weights, x, MAX_EXPONENT) + network(weights, xr, MAX_EXPONENT))


def brdf(weights: Mapping[str, np.ndarray], n, l, v) -> np.ndarray:
    """The material's BRDF ``f``: the measured model's NumPy twin.

    Symmetrised and blended near the mirror direction (module docstring), times the horizon
    fades ``H(n.l) H(n.v)`` (0 where either direction is below the surface); the exponent
    clamped at :data:`MAX_EXPONENT`.

    Parameters
    ----------
    weights : mapping
        One material's network (:meth:`MeasuredData.weights_of`).
    n, l, v : array_like (..., 3)
        Unit normal, direction towards the light, towards the viewer.

    Returns
    -------
    ndarray (..., 3)
        ``f`` in linear RGB, 1/sr, float64.

    Examples
    --------
    Reciprocal (to rounding):

    >>> w = load().weights_of("gold-metallic-paint")
    >>> n, l, v = [0, 0, 1.0], [0, 0.6, 0.8], [0.6, 0, 0.8]
    >>> bool(np.allclose(brdf(w, n, l, v), brdf(w, n, v, l), rtol=1e-12, atol=0))
    True
    """
    x = hd_inputs(n, l, v)
    f = _symmetric(weights, x)
    near = x[..., 0] < MIRROR_BLEND
    if np.any(near):
        # Near the mirror direction the frame across h is rounding's choice: blend into the
        # frame that holds l, q = (-|q|, 0) (phi_d = pi), with a smoothstep of sin(theta_h).
        xn = x[near].copy()
        ll, vv = (
            np.broadcast_to(np.asarray(a, dtype=np.float64), x.shape[:-1] + (3,))[near]
            for a in (l, v)
        )
        hh = vl_safe_normalize(ll + vv, np.array([0.0, 0.0, 1.0]))
        cr = np.cross(ll, hh)
        xn[:, 3] = -np.sqrt(dot(cr, cr))  # -sin(theta_d) = -|l x h|
        xn[:, 4] = 0.0
        t = xn[:, 0] / MIRROR_BLEND
        s = (t * t * (3.0 - 2.0 * t))[:, None]
        f[near] = s * f[near] + (1.0 - s) * _symmetric(weights, xn)
    n, l, v = (np.asarray(a, dtype=np.float64) for a in (n, l, v))
    w = vl_horizon(dot(n, l)) * vl_horizon(dot(n, v))
    return f * w[..., None]


def albedo(weights: Mapping[str, np.ndarray], steps: int = 128) -> np.ndarray:
    """Directional albedo seen from the normal, ``int f(l, n) cos theta_l dl``: the
    representative colour.

    Parameters
    ----------
    weights : mapping
        One material's network.
    steps : int
        Midpoint rule on ``steps`` polar angles (dense near the normal, where a mirror-like
        material's peak is) times ``steps / 2`` azimuths.

    Returns
    -------
    ndarray (3,)
        RGB.
    """
    return _albedo_of(lambda n, l, v: brdf(weights, n, l, v), steps)


def _albedo_of(f, steps: int = 128) -> np.ndarray:
    """:func:`albedo` of any ``f(n, l, v) -> (..., 3)``."""
    theta = (np.arange(steps) + 0.5) * (0.5 * np.pi / steps)
    phi = (np.arange(steps // 2) + 0.5) * (2.0 * np.pi / (steps // 2))
    t, p = np.meshgrid(theta, phi, indexing="ij")
    l = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1)
    z3 = np.array([0.0, 0.0, 1.0])
    f = np.asarray(f(z3, l.reshape(-1, 3), z3)).reshape(t.shape + (3,))
    weight = (np.sin(t) * np.cos(t))[..., None] * (0.5 * np.pi / steps) * (2.0 * np.pi / len(phi))
    return np.sum(f * weight, axis=(0, 1))


# ----------------------------------------------------------------------
# The network as GLSL uniforms
#: vec4s of :func:`pack_weights`: layer 1 (21 x 2), layer 2 (21 x 6), layer 3 (3 x 6).
PACKED_VEC4 = 21 * 2 + 21 * 6 + 3 * 6
#: Floats of :func:`pack_weights` (``4 PACKED_VEC4``).
PACKED_FLOATS = 4 * PACKED_VEC4


def pack_weights(weights: Mapping[str, np.ndarray]) -> np.ndarray:
    """One network as :data:`PACKED_VEC4` vec4s, flat: the layout the measured model's GLSL reads.

    Layer 1, neuron ``j``: ``(w[hx], w[hz], w[dz], b)`` and ``(w[dx], w[dy], 0, 0)`` (``hy`` is 0);
    layers 2 and 3, neuron ``j``: its 21 input weights and its bias in 6 vec4s (the bias at
    input 21, where the previous layer holds a constant 1).

    Parameters
    ----------
    weights : mapping
        One material's network.

    Returns
    -------
    ndarray (PACKED_FLOATS,)
        float32, the uniform array ``u_nbrdf``.
    """
    w1, b1 = np.asarray(weights["w1"], np.float64), np.asarray(weights["b1"], np.float64)
    out = []
    for j in range(21):
        out.append([w1[0, j], w1[2, j], w1[5, j], b1[j]])
        out.append([w1[3, j], w1[4, j], 0.0, 0.0])
    for wk, bk, units in (("w2", "b2", 21), ("w3", "b3", 3)):
        w, b = np.asarray(weights[wk], np.float64), np.asarray(weights[bk], np.float64)
        for j in range(units):
            col = np.zeros(24)
            col[:21] = w[:, j]
            col[21] = b[j]
            out += list(col.reshape(6, 4))
    packed = np.asarray(out, dtype=np.float32)
    assert packed.shape == (PACKED_VEC4, 4)
    return packed.ravel()
