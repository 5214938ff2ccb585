"""The Mitsuba side of a reference render, run in a child process (``python -m
vislight.reference.child``)."""

from __future__ import annotations

import json
import math
import sys
import threading
import time
import traceback
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vislight.models.measured_data import material_brdf
from vislight.reference.exact import measured_brdf_table
from vislight.reference.presets import PRESETS, measured_reference
from vislight.reference.spec import brdf_directions
from vislight.scene.lights import Light


# ----------------------------------------------------------------------
# The child process
def _as_light(d: Mapping[str, Any]) -> Light:
    return Light(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items()})


def _light_irradiance(mi, lt: Light, p) -> tuple[Any, Any, float]:
    """(unit direction towards the light, pi * Id * attenuation * spot, distance) at point ``p``."""
    idiff = lt.diffuse_rgb * math.pi
    if lt.kind == "directional":
        d = lt.unit_direction()
        return mi.Vector3f(*d), mi.Color3f(*idiff), math.inf
    to_l = np.asarray(lt.position) - np.array([p[0], p[1], p[2]], dtype=float)
    dist = float(np.linalg.norm(to_l))
    if dist <= 1e-12:
        return None, None, 0.0
    d = to_l / dist
    att = 1.0
    if lt.attenuated:
        c, lin, q = lt.attenuation
        att = 1.0 / max(c + lin * dist + q * dist * dist, 1e-12)
    if lt.kind == "spot":
        cs = float(np.dot(d, lt.unit_direction()))
        att *= (
            (max(cs, 0.0) ** lt.exponent if lt.exponent > 0 else 1.0)
            if cs >= lt.cos_cutoff
            else 0.0
        )
    return mi.Vector3f(*d), mi.Color3f(*(idiff * att)), dist


def _environment(mi, scene, emitter, bsdf, ctx, si, sampler, shadows: bool):
    """One MIS estimate (balance heuristic) of the environment's light reflected at ``si``:
    a direction from the emitter's own importance sampling and one from the BSDF's."""
    out = mi.Color3f(0.0)
    ds, w_em = emitter.sample_direction(si, sampler.next_2d())
    if ds.pdf > 0.0 and not (shadows and scene.ray_test(si.spawn_ray(ds.d))):
        wo = si.to_local(ds.d)
        pb = bsdf.pdf(ctx, si, wo)
        out += bsdf.eval(ctx, si, wo) * w_em * (ds.pdf / (ds.pdf + pb))
    bs, w_b = bsdf.sample(ctx, si, sampler.next_1d(), sampler.next_2d())
    if bs.pdf > 0.0 and max(w_b[0], w_b[1], w_b[2]) > 0.0:
        d = si.to_world(bs.wo)
        if not (shadows and scene.ray_test(si.spawn_ray(d))):
            far = mi.SurfaceInteraction3f()
            far.wi = -d
            dsb = mi.DirectionSample3f()
            dsb.d = d
            pe = emitter.pdf_direction(si, dsb)
            out += w_b * emitter.eval(far) * (bs.pdf / (pe + bs.pdf))
    return out


def _make_integrator(mi, light_dicts: list[dict[str, Any]], max_depth: int, shadows: bool):
    lights = [_as_light(d) for d in light_dicts]

    class VislightIntegrator(mi.SamplingIntegrator):
        """Lights as vislight defines them (irradiance pi Id a), Mitsuba's BSDFs and geometry;
        a scene's ``envmap`` emitter (the environment) by Mitsuba's own importance sampling of
        it at every vertex (next-event estimation; escaping rays add nothing)."""

        def __init__(self, props):
            super().__init__(props)

        def sample(self, scene, sampler, ray, medium=None, active=True):
            result = mi.Color3f(0.0)
            throughput = mi.Color3f(1.0)
            ctx = mi.BSDFContext()
            hit = False
            r = mi.Ray3f(ray)
            for depth in range(max_depth):
                si = scene.ray_intersect(r)
                if not si.is_valid():
                    break
                hit = hit or depth == 0
                bsdf = si.bsdf(r)
                for light in lights:
                    wl, e, dist = _light_irradiance(mi, light, si.p)
                    if wl is None or max(e[0], e[1], e[2]) <= 0.0:
                        continue
                    if shadows:
                        sray = si.spawn_ray(wl)
                        if math.isfinite(dist):
                            sray.maxt = dist * (1.0 - 1e-4)
                        if scene.ray_test(sray):
                            continue
                    f = bsdf.eval(ctx, si, si.to_local(wl))
                    result += throughput * f * e
                for emitter in scene.emitters():  # the environment (the only emitter)
                    result += throughput * _environment(mi, scene, emitter, bsdf, ctx, si,
                                                        sampler, shadows)  # fmt: skip
                if depth + 1 >= max_depth:
                    break
                bs, weight = bsdf.sample(ctx, si, sampler.next_1d(), sampler.next_2d())
                throughput = throughput * weight
                if max(throughput[0], throughput[1], throughput[2]) <= 0.0:
                    break
                r = si.spawn_ray(si.to_world(bs.wo))
            return (result, hit, [])

    return VislightIntegrator


def _look_at(mi, cam: Mapping[str, Any], aspect: float):
    t = mi.ScalarTransform4f().look_at(
        origin=cam["position"], target=cam["focal_point"], up=cam["up"]
    )
    if cam.get("parallel"):
        s = float(cam["parallel_scale"]) * aspect
        t = t @ mi.ScalarTransform4f().scale([s, s, 1.0])
    return t


def _write_ply(path: Path, pts: np.ndarray, nrm: np.ndarray, faces: np.ndarray) -> None:
    v = np.empty(len(pts), dtype=[(c, "<f4") for c in ("x", "y", "z", "nx", "ny", "nz")])
    for i, c in enumerate("xyz"):
        v[c] = pts[:, i]
        v["n" + c] = nrm[:, i]
    f = np.empty(len(faces), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    f["n"] = 3
    f["i"] = faces
    hdr = (
        "ply\nformat binary_little_endian 1.0\n"
        f"element vertex {len(pts)}\n"
        + "".join(f"property float {c}\n" for c in ("x", "y", "z", "nx", "ny", "nz"))
        + f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    with open(path, "wb") as fh:
        fh.write(hdr.encode())
        fh.write(v.tobytes())
        fh.write(f.tobytes())


def _measured_bsdf_class(mi):
    """A Mitsuba BSDF evaluating a measured material's network (scalar_rgb; cosine-weighted
    hemisphere sampling): ``f cos(theta_o)`` from :func:`vislight.models.measured_data.brdf`."""

    class MeasuredBSDF(mi.BSDF):
        def __init__(self, props):
            mi.BSDF.__init__(self, props)
            self.material = measured_reference(props["material"])
            self.m_flags = mi.BSDFFlags.GlossyReflection | mi.BSDFFlags.FrontSide
            self.m_components = [self.m_flags]

        def _f_cos(self, wi, wo):
            if wi[2] <= 0.0 or wo[2] <= 0.0:
                return mi.Color3f(0.0)
            f = material_brdf(
                self.material, _Z, np.array([wo[0], wo[1], wo[2]]), np.array([wi[0], wi[1], wi[2]])
            )
            return mi.Color3f(*(f * float(wo[2])))

        def eval(self, ctx, si, wo, active=True):
            return self._f_cos(si.wi, wo)

        def pdf(self, ctx, si, wo, active=True):
            if si.wi[2] <= 0.0 or wo[2] <= 0.0:
                return 0.0
            return mi.warp.square_to_cosine_hemisphere_pdf(wo)

        def eval_pdf(self, ctx, si, wo, active=True):
            return self.eval(ctx, si, wo), self.pdf(ctx, si, wo)

        def sample(self, ctx, si, sample1, sample2, active=True):
            bs = mi.BSDFSample3f()
            wo = mi.warp.square_to_cosine_hemisphere(sample2)
            pdf = mi.warp.square_to_cosine_hemisphere_pdf(wo)
            bs.wo, bs.pdf, bs.eta = wo, pdf, 1.0
            bs.sampled_type = int(mi.BSDFFlags.GlossyReflection)
            bs.sampled_component = 0
            if si.wi[2] <= 0.0 or pdf <= 0.0:
                return bs, mi.Color3f(0.0)
            return bs, self._f_cos(si.wi, wo) / pdf

        def to_string(self):
            return "MeasuredBSDF[]"

    return MeasuredBSDF


_Z = np.array([0.0, 0.0, 1.0])


def bsdf_dict(mi, settings: Mapping[str, Any]) -> dict[str, Any]:
    """The Mitsuba BSDF of the settings' preset; a measured material (``merl:NAME``...)
    registers and uses the network plugin ``vislight_measured``."""
    if "measured" not in settings:
        return PRESETS[settings["preset"]].bsdf_dict(settings["kd"])
    cls = _measured_bsdf_class(mi)
    mi.register_bsdf("vislight_measured", lambda props: cls(props))
    # the reference itself (merl:NAME, user:NAME, merl-binary:PATH): the plugin resolves it
    return {"type": "vislight_measured", "material": settings["preset"]}


def uses_builtin_integrator(spec_settings: Mapping[str, Any]) -> bool:
    if spec_settings.get("environment") is not None:
        return False
    return spec_settings["shadows"] and all(
        l["kind"] == "directional" for l in spec_settings["lights"]
    )


class _LineQueue:
    """The child's side of the channel: one JSON message per line on stdout."""

    def __init__(self, stream) -> None:
        self.stream = stream
        self._lock = threading.Lock()  # Mitsuba's worker threads report progress too

    def put(self, msg) -> None:
        with self._lock:
            self.stream.write(json.dumps(list(msg)) + "\n")
            self.stream.flush()


class _MitsubaLog:
    """Mitsuba's log in the child: warnings and errors on stderr (stdout is the channel), its
    render progress (the image's blocks as they finish, from its worker threads) to
    :attr:`on_fraction` (fraction of the current render). Mitsuba reports progress only at the
    Info level; its Info lines are dropped."""

    def __init__(self, mi) -> None:
        self.on_fraction = lambda fraction: None
        log = self

        class _Appender(mi.Appender):
            def append(self, level, text) -> None:
                if level >= mi.LogLevel.Warn:
                    sys.stderr.write(text + "\n")

            def log_progress(self, progress, name, formatted, eta, ptr=None) -> None:
                log.on_fraction(float(progress))

        logger = mi.logger()
        logger.clear_appenders()
        self._appender = _Appender()
        logger.add_appender(self._appender)
        mi.set_log_level(mi.LogLevel.Info)


def _child(settings: dict[str, Any], mesh_path: str, out_path: str, variant: str, q) -> None:
    """Render in the child process; report ("progress", ...), ("done", path) or ("error", text) on
    ``q``."""
    try:
        import mitsuba as mi

        builtin = uses_builtin_integrator(settings)
        variant_used = variant if builtin and "measured" not in settings else "scalar_rgb"
        mi.set_variant(variant_used)
        log = _MitsubaLog(mi)
        bsdf = bsdf_dict(mi, settings)
        mesh = np.load(mesh_path)
        tmp = Path(out_path).with_suffix(".ply")
        _write_ply(tmp, mesh["points"], mesh["normals"], mesh["faces"])
        depth = 1 if settings["integrator"] == "direct" else int(settings["max_depth"])
        scene_d: dict[str, Any] = {
            "type": "scene",
            "sensor": _sensor(mi, settings),
            "object": {
                "type": "ply",
                "filename": str(tmp),
                "face_normals": False,
                "bsdf": bsdf,
            },
        }
        env = settings.get("environment")
        env_path = Path(out_path).with_suffix(".env.exr")
        if env is not None:
            scene_d["environment"] = _envmap(mi, env, mesh["env_radiance"], env_path)
        integrator_name = _add_integrator(mi, scene_d, settings, builtin, depth)
        scene = mi.load_dict(scene_d)
        tmp.unlink(missing_ok=True)
        env_path.unlink(missing_ok=True)
        rendered = _render_progressively(mi, scene, settings, q, log)
        np.savez(
            out_path,
            **rendered,
            variant=variant_used,
            integrator=integrator_name,
            **_brdf_table(mi, settings, bsdf),
        )
        q.put(("done", out_path))
    except BaseException:  # noqa: BLE001 - everything goes back to the parent
        q.put(("error", traceback.format_exc()))


def _sensor(mi, settings: Mapping[str, Any]) -> dict[str, Any]:
    """The Mitsuba sensor of the settings' camera and size: its film and sampler."""
    w, h = settings["size"]
    cam = settings["camera"]
    film = {
        "type": "hdrfilm",
        "width": w,
        "height": h,
        "rfilter": {"type": "box"},
        "pixel_format": "rgba",
    }
    if cam.get("parallel"):
        sensor = {"type": "orthographic", "to_world": _look_at(mi, cam, w / h), "film": film}
    else:
        sensor = {
            "type": "perspective",
            "fov": float(cam["view_angle"]),
            "fov_axis": "y",
            "to_world": _look_at(mi, cam, w / h),
            "film": film,
        }
    sensor["sampler"] = {"type": "multijitter", "sample_count": settings["chunk_spp"]}
    return sensor


def _envmap(mi, env: Mapping[str, Any], radiance, path: Path) -> dict[str, Any]:
    """Mitsuba's envmap emitter of the same radiance (written to ``path``) and orientation."""
    mi.Bitmap(np.ascontiguousarray(radiance, dtype=np.float32)).write(str(path))
    return {
        "type": "envmap",
        "filename": str(path),
        "scale": float(env["intensity"]),
        "to_world": mi.ScalarTransform4f().rotate([0.0, 1.0, 0.0], float(env["rotate"])),
    }


def _add_integrator(mi, scene_d: dict[str, Any], settings, builtin: bool, depth: int) -> str:
    """The integrator into ``scene_d`` (Mitsuba's own with its directional lights where
    ``builtin``, else vislight's); its name for the report."""
    if builtin:
        integrator = (
            {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0}
            if settings["integrator"] == "direct"
            else {"type": "path", "max_depth": depth + 1}
        )
        for i, l in enumerate(settings["lights"]):
            lt = _as_light(l)
            scene_d[f"light{i}"] = {
                "type": "directional",
                "direction": list(-lt.unit_direction()),
                "irradiance": {"type": "rgb", "value": list(lt.diffuse_rgb * math.pi)},
            }
        integrator_name = integrator["type"]
    else:
        cls = _make_integrator(mi, settings["lights"], depth, settings["shadows"])
        mi.register_integrator("vislight_direct", lambda props: cls(props))
        integrator = {"type": "vislight_direct"}
        integrator_name = (
            f"vislight_direct (depth {depth}, shadows {'on' if settings['shadows'] else 'off'})"
        )
    scene_d["integrator"] = integrator
    return integrator_name


def _render_progressively(
    mi, scene, settings: Mapping[str, Any], q, log: _MitsubaLog | None = None
) -> dict[str, Any]:
    """Chunks of ``chunk_spp`` (the last one cut to end at ``max_spp`` exactly) until the
    estimated error reaches ``target_error`` (checked at ``min_spp`` and each doubling) or
    ``max_spp``, progress on ``q`` as the samples come (each chunk's blocks as Mitsuba
    finishes them, then the chunk); the result's arrays."""
    w, h = settings["size"]
    t0 = time.perf_counter()
    s1 = np.zeros((h, w, 3))
    s2 = np.zeros((h, w, 3))
    alpha = np.zeros((h, w))
    k = spp = 0
    first = int(settings.get("first_chunk", 0))  # a refinement batch: chunks after another's
    chunk, cap = settings["chunk_spp"], settings["max_spp"]
    checkpoint = settings["min_spp"]
    history = []
    err = float("nan")
    ended_by = "spp"
    state = {"done": 0, "n": chunk, "err": err}

    def blocks(fraction: float) -> None:
        if 0.0 < fraction < 1.0:
            q.put(("progress", state["done"] + fraction * state["n"], cap, state["err"]))

    if log is not None:
        log.on_fraction = blocks
    q.put(("progress", 0, cap, None))  # loaded: the first samples come next
    while True:
        n = min(chunk, cap - spp)
        state.update(done=spp, n=n, err=err)
        img = np.array(
            mi.render(scene, seed=settings["seed"] * 100003 + first + k, spp=n), dtype=np.float64
        )
        k += 1
        spp += n
        s1 += img[..., :3] * n
        s2 += img[..., :3] ** 2 * n
        alpha += img[..., 3] * n
        if spp >= checkpoint or spp >= cap:
            err = _estimated_error(s1 / spp * k, s2 / spp * k, alpha / spp * k, k)
            history.append(
                {"spp": spp, "estimated_error": err, "seconds": time.perf_counter() - t0}
            )
            checkpoint *= 2
            if err <= settings["target_error"] or spp >= cap:
                ended_by = "target" if err <= settings["target_error"] else "spp"
                q.put(("progress", spp, spp, err))
                break
        q.put(("progress", spp, cap, err))
    seconds = time.perf_counter() - t0
    return {
        "image": (s1 / spp).astype(np.float32),
        "coverage": (alpha / spp).astype(np.float32),
        "spp": spp,
        "chunks": k,
        "ended_by": ended_by,
        # chunks weighted by their samples (the last may be short): as k chunks of equal size
        "variance": _variance_of_mean(s1 / spp * k, s2 / spp * k, k).astype(np.float32),
        "estimated_error": err,
        "seconds": seconds,
        "history": json.dumps(history),
    }


def _variance_of_mean(s1, s2, k: int) -> np.ndarray:
    """Each pixel's estimated variance of the mean of ``k`` chunks (sums ``s1`` of the chunks,
    ``s2`` of their squares): the chunks' sample variance over ``k``."""
    mean = s1 / k
    if k < 2:
        return np.zeros_like(mean)
    return np.maximum(s2 / k - mean**2, 0.0) * k / (k - 1) / k


def _estimated_error(s1, s2, alpha, k: int) -> float:
    """The mean's relative RMS standard error over the object's pixels after ``k`` chunks
    (sums ``s1`` of the chunks, ``s2`` of their squares, ``alpha`` of their coverage)."""
    mean = s1 / k
    var_mean = _variance_of_mean(s1, s2, k)
    inside = (alpha / k) > 0.999
    if not inside.any():
        return 0.0
    rms = math.sqrt(float(np.mean(mean[inside] ** 2)))
    return math.sqrt(float(np.mean(var_mean[inside]))) / rms if rms > 0 else 0.0


def _brdf_table(mi, settings: Mapping[str, Any], bsdf: dict[str, Any]) -> dict[str, Any]:
    """The material's BRDF at ``brdf_samples`` direction pairs (a measured material's network
    itself; else Mitsuba's ``bsdf.eval``), as the result's ``brdf_*`` arrays."""
    n = int(settings["brdf_samples"])
    if n <= 0:
        return {}
    if "measured" in settings:  # the network itself, as the exact reference
        m = measured_reference(settings["preset"])
        table = measured_brdf_table(m, n, settings["seed"])
        return {"brdf_wi": table["wi"], "brdf_wo": table["wo"], "brdf_value": table["value"]}
    wi, wo = brdf_directions(n, settings["seed"])
    b = mi.load_dict(bsdf)
    ctx = mi.BSDFContext()
    si = mi.SurfaceInteraction3f()
    si.sh_frame = mi.Frame3f(mi.Vector3f(0.0, 0.0, 1.0))
    si.n = mi.Normal3f(0.0, 0.0, 1.0)
    vals = np.empty((n, 3))
    for i in range(n):
        si.wi = mi.Vector3f(*wi[i])
        v = b.eval(ctx, si, mi.Vector3f(*wo[i]))
        vals[i] = (v[0], v[1], v[2])
    return {"brdf_wi": wi, "brdf_wo": wo, "brdf_value": vals}


def _child_main(argv: Sequence[str]) -> int:
    settings_path, mesh_path, out_path, variant = argv
    settings = json.loads(Path(settings_path).read_text())
    _child(settings, mesh_path, out_path, variant, _LineQueue(sys.stdout))
    return 0


if __name__ == "__main__":
    sys.exit(_child_main(sys.argv[1:]))
