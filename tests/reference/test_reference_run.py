"""Running a reference render (vislight.reference.run): the child's failures, the timeout, a
damaged cache entry and the progress a caller sees. Tiny renders: 16x12 pixels, a few spp."""

from __future__ import annotations

from dataclasses import replace

import pytest

pytest.importorskip("mitsuba")

from vislight.reference import ReferenceError, render_reference, spec_from_scene  # noqa: E402
from vislight.scene.document import Scene  # noqa: E402


@pytest.fixture(scope="module")
def spec():
    return spec_from_scene(
        Scene.single(mesh="sphere"), (16, 12), "diffuse", min_spp=2, max_spp=4, brdf_samples=8
    )


def test_a_failing_child_is_one_error_with_its_traceback_and_nothing_is_cached(spec, tmp_path):
    camera = {k: v for k, v in spec.camera.items() if k != "view_angle"}
    camera["parallel"] = False  # a perspective sensor without its field of view
    with pytest.raises(ReferenceError, match="the reference render failed:") as info:
        render_reference(replace(spec, camera=camera), cache=tmp_path)
    assert "KeyError: 'view_angle'" in str(info.value)
    assert list(tmp_path.iterdir()) == []


def test_a_render_past_its_timeout_is_stopped(spec, tmp_path):
    slow = replace(spec, min_spp=1 << 20, max_spp=1 << 20, chunk_spp=1, target_error=0.0)
    with pytest.raises(ReferenceError, match=r"took longer than 0\.5 s"):
        render_reference(slow, cache=tmp_path, timeout=0.5)
    assert list(tmp_path.iterdir()) == []


def test_progress_then_the_cache_and_a_damaged_entry_rendered_again(spec, tmp_path):
    seen = []
    first = render_reference(spec, cache=tmp_path, progress=lambda f, m: seen.append((f, m)))
    assert not first.cached and first.spp == spec.max_spp
    assert seen[0] == (0.0, "reference: diffuse, direct, 16x12")
    assert seen[-1][0] == 1.0 and seen[-1][1].startswith(f"reference done: {spec.max_spp} spp")
    assert [f for f, _ in seen] == sorted(f for f, _ in seen)
    assert (tmp_path / f"{spec.key()}.npz").is_file()

    seen.clear()
    again = render_reference(spec, cache=tmp_path, progress=lambda f, m: seen.append((f, m)))
    assert again.cached and (again.image == first.image).all()
    assert [m for _, m in seen] == [
        f"reference from cache: {spec.max_spp} spp, estimated error {first.estimated_error:.2%}"
    ]

    (tmp_path / f"{spec.key()}.npz").write_bytes(b"not an npz")
    redone = render_reference(spec, cache=tmp_path)
    assert not redone.cached and (redone.image == first.image).all()
    assert render_reference(spec, cache=tmp_path).cached
