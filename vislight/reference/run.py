"""Running reference renders: the child process, progress, cancellation and the on-disk cache."""

from __future__ import annotations

import hashlib
import json
import math
import os
import queue as queue_mod
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from vislight.files import atomic_write, cache_dir
from vislight.reference.child import uses_builtin_integrator
from vislight.reference.spec import (
    ReferenceCancelled,
    ReferenceError,
    ReferenceResult,
    ReferenceSpec,
    mitsuba_version,
)

# ----------------------------------------------------------------------
# Cache and variant
_PROBE_CODE = """
import mitsuba as mi
mi.set_variant('llvm_ad_rgb')
s = mi.load_dict({'type': 'scene', 'integrator': {'type': 'direct'},
    'sensor': {'type': 'perspective', 'film': {'type': 'hdrfilm', 'width': 8, 'height': 8}},
    'shape': {'type': 'sphere', 'center': [0, 0, -4]},
    'light': {'type': 'directional', 'direction': [0, 0, -1]}})
img = mi.render(s, spp=2)
import numpy as np
assert np.isfinite(np.array(img)).all()
print('ok')
"""
_VARIANT: str | None = None


def probe_variant(timeout: float = 120.0) -> str:
    """``llvm_ad_rgb`` if a tiny render with it succeeds in a child process, else ``scalar_rgb``.

    ``$VISLIGHT_MITSUBA_VARIANT`` overrides. The answer is remembered for the
    process and in the cache folder (per Mitsuba version and LLVM path).
    """
    global _VARIANT
    env = os.environ.get("VISLIGHT_MITSUBA_VARIANT")
    if env:
        return env
    if _VARIANT is not None:
        return _VARIANT
    tag = hashlib.sha256(
        f"{mitsuba_version()} {os.environ.get('DRJIT_LIBLLVM_PATH', '')}".encode()
    ).hexdigest()[:16]
    memo = cache_dir() / f"variant-{tag}.txt"
    try:
        _VARIANT = memo.read_text().strip() or None
    except OSError:
        _VARIANT = None
    if _VARIANT is None:
        try:
            r = subprocess.run(
                [sys.executable, "-c", _PROBE_CODE], capture_output=True, text=True, timeout=timeout
            )
            ok = r.returncode == 0 and "ok" in r.stdout
        except (OSError, subprocess.TimeoutExpired):
            ok = False
        _VARIANT = "llvm_ad_rgb" if ok else "scalar_rgb"
        try:
            atomic_write(memo, _VARIANT)
        except OSError:
            pass
    return _VARIANT


def _load_result(path: Path, key: str, cached: bool) -> ReferenceResult:
    with np.load(path, allow_pickle=False) as z:
        brdf = (
            {"wi": z["brdf_wi"], "wo": z["brdf_wo"], "value": z["brdf_value"]}
            if "brdf_value" in z.files
            else None
        )
        if "variance" not in z.files:
            raise ValueError("an entry of a cache before reference variances")
        return ReferenceResult(
            variance=z["variance"],
            chunks=int(z["chunks"]),
            ended_by=str(z["ended_by"]) if "ended_by" in z.files else "spp",
            image=z["image"],
            coverage=z["coverage"],
            spp=int(z["spp"]),
            estimated_error=float(z["estimated_error"]),
            history=json.loads(str(z["history"])),
            seconds=0.0 if cached else float(z["seconds"]),
            variant=str(z["variant"]),
            integrator=str(z["integrator"]),
            brdf=brdf,
            key=key,
            cached=cached,
        )


def _is_cancelled(cancel) -> bool:
    if cancel is None:
        return False
    if hasattr(cancel, "is_set"):
        return bool(cancel.is_set())
    return bool(cancel())


def render_reference(
    spec: ReferenceSpec,
    progress: Callable[[float, str], None] | None = None,
    cancel: Any = None,
    use_cache: bool = True,
    cache: Path | None = None,
    timeout: float | None = None,
) -> ReferenceResult:
    """Render ``spec`` with Mitsuba in a child process (or take it from the cache).

    Parameters
    ----------
    spec : ReferenceSpec
    progress : callable(fraction, message), optional
        Called from the calling thread as chunks finish (``fraction`` of
        ``max_spp``; 1.0 when done). Safe to forward to a Qt signal.
    cancel : threading.Event or callable returning bool, optional
        Polled every 50 ms; when set the child is terminated and
        :class:`ReferenceCancelled` is raised. Nothing is cached then.
    use_cache : bool
        Read and write the cache.
    cache : Path, optional
        Cache folder (default :func:`cache_dir`).
    timeout : float, optional
        Seconds before the child is terminated and :class:`ReferenceError` raised.

    Returns
    -------
    ReferenceResult
    """
    key = spec.key()
    folder = Path(cache) if cache is not None else cache_dir()
    path = folder / f"{key}.npz"
    if use_cache and path.is_file():
        res = _from_cache(path, key, progress)
        if res is not None:
            return res
    try:
        import mitsuba  # noqa: F401 - fail here, clearly, not in the child
    except ImportError:
        raise ReferenceError(
            "the reference needs Mitsuba 3: pip install 'vislight[reference]'"
        ) from None
    settings = spec.settings()
    # A measured material's BSDF is a Python plugin, written for scalar_rgb.
    builtin = uses_builtin_integrator(settings) and "measured" not in settings
    variant = probe_variant() if builtin else "scalar_rgb"
    with tempfile.TemporaryDirectory(prefix="vislight-ref-") as td:
        proc, t0 = _start_child(spec, settings, Path(td), variant)
        q = _pump(proc)
        if progress:
            progress(
                0.0, f"reference: {spec.preset}, {spec.integrator}, {spec.size[0]}x{spec.size[1]}"
            )
        done = None
        try:
            done = _wait_for_child(proc, q, progress, cancel, timeout, t0)
        finally:
            _end_child(proc, terminate=done is None)
        res = _load_result(done, key, cached=False)
        if use_cache:
            try:
                atomic_write(path, done.read_bytes())
            except OSError:
                pass
        if progress:
            progress(
                1.0,
                f"reference done: {res.spp} spp, estimated error {res.estimated_error:.2%}, "
                f"{res.seconds:.1f} s",
            )
        return res


def _from_cache(path: Path, key: str, progress) -> ReferenceResult | None:
    """The cached render at ``path``; None (and the entry removed) where it is damaged."""
    try:
        res = _load_result(path, key, cached=True)
        if progress:
            progress(
                1.0,
                f"reference from cache: {res.spp} spp, estimated error {res.estimated_error:.2%}",
            )
        return res
    except Exception:  # noqa: BLE001 - a damaged entry is re-rendered
        path.unlink(missing_ok=True)
        return None


def _start_child(
    spec: ReferenceSpec, settings: dict[str, Any], folder: Path, variant: str
) -> tuple[subprocess.Popen, float]:
    """The child process rendering ``spec``, its mesh and settings written into ``folder``,
    and its start (:func:`time.monotonic`)."""
    mesh_path = folder / "mesh.npz"
    env = {} if spec.env_radiance is None else {"env_radiance": spec.env_radiance}
    np.savez(mesh_path, points=spec.points, normals=spec.normals, faces=spec.faces, **env)
    settings_path = folder / "settings.json"
    settings_path.write_text(json.dumps(settings, default=float))
    out = folder / "result.npz"
    t0 = time.monotonic()
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "vislight.reference.child",
            str(settings_path),
            str(mesh_path),
            str(out),
            variant,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    return proc, t0


def _pump(proc: subprocess.Popen) -> queue_mod.Queue:
    """The child's stdout and stderr lines on one queue as ``(tag, line)``, ``None`` at the end
    of each (``tag``: ``"out"`` or ``"err"``)."""
    q: queue_mod.Queue = queue_mod.Queue()

    def pump(stream, tag):
        for line in stream:
            q.put((tag, line))
        q.put((tag, None))

    threads = [
        threading.Thread(target=pump, args=(proc.stdout, "out"), daemon=True),
        threading.Thread(target=pump, args=(proc.stderr, "err"), daemon=True),
    ]
    for t in threads:
        t.start()
    return q


def _wait_for_child(proc, q, progress, cancel, timeout, t0: float) -> Path:
    """The result file the child reports done, its progress forwarded; raises
    :class:`ReferenceCancelled`, or :class:`ReferenceError` when it fails, dies or times out."""
    stderr: list[str] = []
    closed = 0
    while True:
        if _is_cancelled(cancel):
            raise ReferenceCancelled("reference render cancelled")
        if timeout is not None and time.monotonic() - t0 > timeout:
            raise ReferenceError(f"reference render took longer than {timeout:g} s")
        try:
            tag, line = q.get(timeout=0.05)
        except queue_mod.Empty:
            continue
        if line is None:
            closed += 1
            if closed == 2:
                proc.wait()
                tail = "".join(stderr[-20:]).strip()
                raise ReferenceError(
                    f"the reference process died (exit status {proc.returncode})"
                    + (f":\n{tail}" if tail else "")
                )
            continue
        if tag == "err":
            stderr.append(line)
            continue
        try:
            msg = json.loads(line[line.find("[") :])  # (after a stray escape code)
        except ValueError:
            continue
        if msg[0] == "progress":
            _, spp, total, err = msg
            if progress:
                e = (
                    ""
                    if not (err is not None and math.isfinite(err))
                    else f", estimated error {err:.2%}"
                )
                progress(min(spp / total, 1.0), f"reference: {spp:.0f} of {total} spp{e}")
        elif msg[0] == "done":
            return Path(msg[1])
        else:
            raise ReferenceError("the reference render failed:\n" + msg[1])


def _end_child(proc: subprocess.Popen, terminate: bool) -> None:
    """The child waited for (killed after 10 s); first terminated if ``terminate`` and it
    still runs."""
    if terminate and proc.poll() is None:
        proc.terminate()
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
