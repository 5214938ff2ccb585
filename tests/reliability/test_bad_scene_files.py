"""Scene and session files that are not what they should be: one line naming the file and the
problem (with the key path and line where there is one), exit 1, nothing written."""

from __future__ import annotations

import os

import pytest

from reliability.catalogue import (
    GOOD_SCENE,
    SCENE_HEAD,
    Case,
    assert_refused,
    check_case,
    child_env,
    params,
    run_cli,
    scene,
    snapshot,
)
from vislight.scene.limits import MAX_SCENE_FILE_BYTES, MAX_TOML_DEPTH
from vislight.scene.reading import SessionError, load_scene, read_bounded, scene_from_toml
from vislight.scene.validation import MAX_UNKNOWN_KEYS

pytestmark = pytest.mark.gpu  # children of these tests may render

RENDER = ["scene", "render", "s.toml", "--size", "16", "--out", "old.png"]
INFO = ["scene", "info", "s.toml"]
SESSION = ["cost", "--scene", "s.toml", "--models", "lambert", "--json", "old.toml"]


def _nested(depth: int) -> str:
    return "a = " + "[" * depth + "]" * depth + "\n"


def _unknown_params(n: int) -> str:
    return scene("[objects.params]\n" + "".join(f"p{i} = 1\n" for i in range(n)))


def _huge(path):
    with open(path, "wb") as f:  # sparse: no disk used
        f.truncate(MAX_SCENE_FILE_BYTES + 1)


def case(id, text, *says, argv=RENDER, files=None):
    return Case(id, argv, ["s.toml", *says], {"s.toml": text, **(files or {})})


CASES = [
    case("nested-5000-deep", _nested(5000), f"nest deeper than {MAX_TOML_DEPTH} levels"),
    case("nested-40-deep", SCENE_HEAD + _nested(40), f"deeper than {MAX_TOML_DEPTH}"),
    case(
        "nested-5000-deep-as-a-session",
        _nested(5000),
        f"deeper than {MAX_TOML_DEPTH}",
        argv=SESSION,
    ),
    case(
        "model-is-a-list",
        scene("", objects='[[objects]]\nmodel = ["lambert"]\n'),
        "objects.0.model (line 5): expected a model name, got ['lambert']",
    ),
    case(
        "view-model-is-a-list",
        scene('[views.right]\nmodel = ["lambert"]\n').replace("version = 1", "version = 2"),
        "views.right.model",
        "expected a model name",
    ),
    case(
        "legacy-view-model-is-a-list",
        '[vislight]\nformat = "session"\n[views.left]\nmodel = ["lambert"]\n',
        "views.left.model",
        "expected a model name",
        argv=SESSION,
    ),
    case(
        "latin-1",
        scene("[objects.params]\n# caf\xe9\n").encode("latin-1"),
        "line 7: byte 0xe9 is not UTF-8",
    ),
    case("binary-garbage", b"\x00\xff\xfe garbage \x80", "not UTF-8"),
    case("not-toml", "[vislight\nformat = scene\n", "not valid TOML"),
    case("empty-as-a-scene", "", "vislight.format: expected 'scene'"),
    case("empty-as-a-session", "", "the file is empty", argv=SESSION),
    case("blank-as-a-session", "\n  \n# nothing\n", "not a vislight session", argv=SESSION),
    case(
        "other-toml-as-a-session",
        '[project]\nname = "x"\n',
        "it has no [vislight] table",
        argv=SESSION,
    ),
    case(
        "other-toml-as-a-session-in-the-app",
        "[tool.ruff]\nline-length = 100\n",
        "it has no [vislight] table",
        argv=["--session", "s.toml", "--screenshot", "old.png"],
    ),
    case(
        "20000-unknown-parameters",
        _unknown_params(20000),
        "objects.0.params.p0 (line 7): model 'lambert' has no parameter 'p0'",
        f"p{MAX_UNKNOWN_KEYS - 1}'",
        f"{20000 - MAX_UNKNOWN_KEYS} more parameters",
        argv=INFO,
    ),
    case(
        "20000-unknown-keys",
        scene("[scene]\n" + "".join(f"k{i} = 1\n" for i in range(20000))),
        "scene.k0 (line 7): unknown key",
        f"{20000 - MAX_UNKNOWN_KEYS} more unknown keys",
        argv=INFO,
    ),
    case("larger-than-the-limit", _huge, f"at most {MAX_SCENE_FILE_BYTES} bytes"),
    case("a-folder", lambda p: p.mkdir(), "cannot read the file"),
    case("wrong-version", GOOD_SCENE.replace("version = 1", "version = 9"), "version 9"),
    case("wrong-format", GOOD_SCENE.replace('"scene"', '"mesh"', 1), "expected 'scene'"),
    case("no-objects", SCENE_HEAD, "a scene needs at least one object"),
    case(
        "objects-not-an-array",
        "objects = 3\n" + SCENE_HEAD,
        "objects (line 1): must be an array of tables",
    ),
    case("unknown-model", scene("", objects='[[objects]]\nmodel = "nope"\n'), "unknown model"),
    case(
        "parameter-above-max",
        scene("[objects.params]\nsigma = 4.0\n", objects='[[objects]]\nmodel = "oren-nayar"\n'),
        "objects.0.params.sigma (line 7): sigma=4 is above its maximum",
    ),
    case(
        "duplicate-object-names",
        scene("", objects='[[objects]]\nname = "a"\n[[objects]]\nname = "a"\n'),
        "duplicate object name 'a'",
    ),
    case(
        "missing-mesh-file",
        scene("", objects='[[objects]]\nmesh = "gone.obj"\n'),
        "objects.0.mesh (line 5)",
        "'gone.obj'",
    ),
    case(
        "light-kind-laser",
        scene('[[lights]]\nkind = "laser"\n'),
        "lights.0.kind (line 7): expected one of point, directional, spot",
    ),
    case(
        "lights-not-tables",
        "lights = [1, 2]\n" + SCENE_HEAD + "[[objects]]\n",
        "lights (line 1): must be an array of tables",
    ),
    case(
        "views-in-version-1",
        scene("[views.right]\nmodel = 'phong'\n"),
        "views: needs version = 2",
    ),
    case(
        "views-object-unknown",
        scene('[views]\nobject = "ghost"\n').replace("version = 1", "version = 2"),
        "views.object",
        "'ghost'",
    ),
    case(
        "side-of-a-plain-scene",
        GOOD_SCENE,
        "--side right",
        "has no [views] table",
        argv=["scene", "render", "s.toml", "--side", "right", "--out", "old.png"],
    ),
    Case(
        "missing-file",
        ["scene", "render", "nowhere.toml", "--out", "old.png"],
        ["nowhere.toml", "cannot read the file"],
    ),
    Case(
        "missing-session-in-the-app",
        ["--session", "nowhere.toml", "--screenshot", "old.png"],
        ["nowhere.toml"],
    ),
]


@pytest.mark.bad_input
@pytest.mark.parametrize("case", params(CASES))
def test_bad_scene_file(case, ws, cli):
    check_case(case, ws, cli)


def test_unknown_keys_are_reported_in_linear_time_and_short():
    """The 20,000-parameter file: the first MAX_UNKNOWN_KEYS and a count (the whole
    validation is one pass; the line index is built once)."""
    with pytest.raises(SessionError) as info:
        scene_from_toml(_unknown_params(20000))
    errors = info.value.errors
    assert len(errors) == MAX_UNKNOWN_KEYS + 1
    assert errors[-1].endswith(
        f"{20000 - MAX_UNKNOWN_KEYS} more parameters model 'lambert' does not have"
    )
    assert len(str(info.value)) < 3000


def test_load_scene_names_the_file_and_the_line(tmp_path):
    p = tmp_path / "x.toml"
    p.write_bytes(GOOD_SCENE.encode() + b"# \xff\n")
    with pytest.raises(SessionError, match=r"x.toml: line 6: byte 0xff is not UTF-8"):
        load_scene(p)
    p.write_text("")
    with pytest.raises(SessionError, match="the file is empty"):
        load_scene(p, sessions=True)
    p.write_bytes(b"\xef\xbb\xbf" + GOOD_SCENE.encode())  # a UTF-8 byte-order mark is fine
    assert load_scene(p).objects[0].mesh == "sphere"


@pytest.mark.bad_input
@pytest.mark.parametrize(
    "kind,says",
    [("fifo", "not a regular file (a FIFO)"), ("dev-zero", "(a character device)")],
)
def test_scene_file_that_is_not_a_regular_file(kind, says, ws, tmp_path):
    """A FIFO must not hang the command and a link to ``/dev/zero`` must not be read without
    end (the file is beside the working folder: its snapshot reads every file)."""
    path = tmp_path / "s.toml"
    if kind == "fifo":
        os.mkfifo(path)
    else:
        path.symlink_to("/dev/zero")
    before = snapshot(ws)
    proc = run_cli(["scene", "info", str(path)], ws, child_env(tmp_path), timeout=120)
    assert_refused(proc, ["s.toml", "cannot read the file", says], ws, before)


def test_read_bounded_reads_at_most_its_limit(tmp_path):
    p = tmp_path / "f"
    p.write_bytes(b"x" * 10)
    assert read_bounded(p, 10) == b"x" * 10
    with pytest.raises(OSError, match="the file is 10 bytes; vislight reads files of at most 9"):
        read_bounded(p, 9)
    with pytest.raises(ValueError, match="cannot read the file: No such file"):
        read_bounded(tmp_path / "gone", 9, ValueError)
