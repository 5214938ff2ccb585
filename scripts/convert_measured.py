#!/usr/bin/env python3
"""Convert the neural BRDF encodings of 159 measured materials into ``assets/measured/``.

Reads the three archives of ``../shared/data/measured/`` (Sztrajman et al. 2021,
from the public repository asztr/Neural-BRDF, MIT licence): one Keras ``.h5``
per material, a fully connected network 6 -> 21 (ReLU) -> 21 (ReLU) -> 3 whose
output is followed by ``max(exp(x) - 1, 0)``. Writes

* ``assets/measured/nbrdf.npz``: the material names and sources and every
  network's weights (float32, ``w1 (M, 6, 21)``, ``b1 (M, 21)``, ``w2 (M, 21, 21)``,
  ``b2``, ``w3 (M, 21, 3)``, ``b3``), each material's representative colour
  (its directional albedo seen from the normal, RGB), a SHA-256 of the weights
  (checked on load) and the provenance;
* ``assets/measured/LICENSE``: the source's MIT licence;
* ``assets/measured/README.md``: what the file is and where it comes from.

h5py is needed here only (``pip install h5py``); at run time NumPy alone reads the
``.npz`` (:mod:`vislight.models.measured_data`). Deterministic: the same archives give the
same file. Run ``python scripts/convert_measured.py [DATA_DIR]``; the outputs are committed.
"""

from __future__ import annotations

import hashlib
import io
import json
import re
import sys
import zipfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from vislight.models.measured_data import (  # noqa: E402
    ARCHIVES,
    SOURCE_COMMIT,
    albedo,
    weights_digest,
)

#: ``../shared/data/measured`` of the repository (of a worktree beside it: one level up more).
CANDIDATES = [base / "shared" / "data" / "measured" for base in (ROOT.parent, ROOT.parents[1])]
OUT = ROOT / "assets" / "measured"
LAYERS = ("dense_1", "dense_2", "dense_3")


def read_h5(data: bytes) -> dict[str, np.ndarray]:
    """The kernels and biases of one Keras ``.h5`` (``dense_i/dense_i/kernel:0``, ``bias:0``)."""
    import h5py

    with h5py.File(io.BytesIO(data), "r") as f:
        out = {}
        for i, layer in enumerate(LAYERS, start=1):
            out[f"w{i}"] = np.asarray(f[f"{layer}/{layer}/kernel:0"], dtype=np.float32)
            out[f"b{i}"] = np.asarray(f[f"{layer}/{layer}/bias:0"], dtype=np.float32)
    return out


def read_archive(path: Path) -> list[tuple[str, dict[str, np.ndarray]]]:
    """``(name, weights)`` of every ``.h5`` in the archive, by name."""
    out = []
    with zipfile.ZipFile(path) as z:
        for member in sorted(z.namelist()):
            if member.endswith(".h5") and "/npy/" not in member:
                out.append((Path(member).stem, read_h5(z.read(member))))
    return out


def main(argv: list[str]) -> int:
    data = Path(argv[0]) if argv else next((c for c in CANDIDATES if c.is_dir()), CANDIDATES[0])
    names, sources, arrays = [], [], {k: [] for k in ("w1", "b1", "w2", "b2", "w3", "b3")}
    archives = {}
    for source, archive in ARCHIVES.items():
        path = data / archive
        archives[source] = {
            "file": archive,
            "sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
        }
        for name, w in read_archive(path):
            names.append(name)
            sources.append(source)
            for k in arrays:
                arrays[k].append(w[k])
    if len(set(names)) != len(names):
        raise SystemExit("material names are not unique across the archives")
    stacked = {k: np.stack(v).astype(np.float32) for k, v in arrays.items()}
    rho = np.stack([albedo({k: v[i] for k, v in stacked.items()}) for i in range(len(names))])
    provenance = {
        "repository": "asztr/Neural-BRDF",
        "commit": SOURCE_COMMIT,
        "folder": "data/",
        "archives": archives,
        "paper": "Sztrajman, Rainer, Ritschel, Weyrich, 'Neural BRDF Representation and "
        "Importance Sampling', Computer Graphics Forum 2021",
        "licence": "MIT (LICENSE beside this file)",
        "converted_by": "scripts/convert_measured.py",
    }
    OUT.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    np.savez_compressed(
        buf,
        names=np.array(names),
        sources=np.array(sources),
        albedo=rho.astype(np.float32),
        digest=np.array(weights_digest(stacked)),
        provenance=np.array(json.dumps(provenance, sort_keys=True)),
        **stacked,
    )
    (OUT / "nbrdf.npz").write_bytes(_deterministic_zip(buf.getvalue()))
    licence = (data / "LICENSE-Neural-BRDF").read_text()
    (OUT / "LICENSE").write_text(licence)
    counts = {s: sources.count(s) for s in ARCHIVES}
    print(
        f"wrote {OUT / 'nbrdf.npz'}: {len(names)} materials "
        + ", ".join(f"{n} {s}" for s, n in counts.items())
        + f", {(OUT / 'nbrdf.npz').stat().st_size} bytes"
    )
    return 0


def _deterministic_zip(data: bytes) -> bytes:
    """The same ``.npz`` with every member's timestamp fixed (byte-identical reruns)."""
    src = zipfile.ZipFile(io.BytesIO(data))
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        for info in src.infolist():
            fixed = zipfile.ZipInfo(info.filename, date_time=(1980, 1, 1, 0, 0, 0))
            fixed.compress_type = zipfile.ZIP_DEFLATED
            fixed.external_attr = info.external_attr
            dst.writestr(fixed, src.read(info.filename))
    return out.getvalue()


if __name__ == "__main__":
    assert re.fullmatch(r"[0-9a-f]{40}", SOURCE_COMMIT)
    sys.exit(main(sys.argv[1:]))
