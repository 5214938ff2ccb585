"""``--plugins DIR`` on every command (``check`` included) and the one plugin-folder set-up.
The commands run in this process (``vislight.cli.main``), each with a registry of its own."""

from __future__ import annotations

import json

import pytest

from vislight.models import Registry
from vislight.models.plugins import PluginFolders, load_plugins

MODEL_SRC = """
import numpy as np
from vislight.models import LightingModel, FloatParam

class Flat(LightingModel):
    name = "NAME"
    terms = ("diffuse",)
    params = (FloatParam("level", 0.5, 0.0, 1.0),)
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return u_level; }"
    def diffuse(self, n, l, v, p):
        return np.full(n.shape[:-1], p["level"])
"""


@pytest.fixture
def plugin_dir(tmp_path):
    folder = tmp_path / "my-models"
    folder.mkdir()
    (folder / "flat.py").write_text(MODEL_SRC.replace("NAME", "flat-file"))
    return folder


@pytest.mark.gpu
@pytest.mark.parametrize("where", ["after", "before"])
def test_check_loads_plugins(plugin_dir, where, run_cli_own_registry):
    """``vislight check --plugins DIR --model M`` (as the README tells plugin authors)."""
    run_cli = run_cli_own_registry
    args = ["--model", "flat-file", "--kind", "light", "--size", "16"]
    if where == "after":
        proc = run_cli("check", "--plugins", plugin_dir, *args)
    else:  # the top-level option, before the command
        proc = run_cli("--plugins", plugin_dir, "check", *args)
    assert proc.returncode == 0, proc.stderr
    rows = [l for l in proc.stdout.splitlines() if l.startswith("flat-file ")]
    assert len(rows) == 6 and all(l.endswith("  ok") for l in rows), proc.stdout
    assert "6 rows, 0 failed" in proc.stdout
    assert "warning" not in proc.stderr, proc.stderr


def test_check_help_lists_plugins(run_cli):
    proc = run_cli("check", "--help")
    assert proc.returncode == 0
    assert "--plugins DIR" in proc.stdout and "also load model plugins" in proc.stdout


@pytest.mark.parametrize(
    "command",
    [
        ["models"],
        ["models", "--json"],
        ["check", "--model", "nope"],
        ["render", "--size", "8", "--out", "x.png"],
        ["compare", "--size", "8", "--out", "pair"],
    ],
)
def test_a_missing_plugin_folder_is_one_warning_line(
    tmp_path, plugin_dir, command, run_cli_own_registry
):
    missing = tmp_path / "no-such-folder"
    proc = run_cli_own_registry(
        command[0], "--plugins", plugin_dir, "--plugins", missing, *command[1:], cwd=tmp_path
    )
    warnings = [l for l in proc.stderr.splitlines() if "warning" in l]
    assert warnings == [f"vislight: warning: plugin folder {str(missing)!r} does not exist"], (
        proc.stderr
    )
    if command[0] == "check":  # the error of the command itself still comes, after the warning
        assert proc.returncode == 1 and "unknown model 'nope'" in proc.stderr.splitlines()[-1]
    else:
        assert proc.returncode == 0, proc.stderr
    if command == ["models", "--json"]:  # the existing folder's models are loaded all the same
        assert "flat-file" in {m["name"] for m in json.loads(proc.stdout)}


def test_load_plugins_user_folder_named_folders_and_warnings(tmp_path, plugin_dir, monkeypatch):
    user = tmp_path / "user-plugins"
    user.mkdir()
    (user / "mine.py").write_text(MODEL_SRC.replace("NAME", "user-flat"))
    a_file = tmp_path / "not-a-folder.py"
    a_file.write_text("x = 1\n")
    missing = tmp_path / "missing"
    monkeypatch.setenv("VISLIGHT_PLUGINS", str(user))

    reg = Registry().load_entry_points()
    plugins = load_plugins(reg, [plugin_dir, missing, a_file])
    assert isinstance(plugins, PluginFolders)
    assert plugins.folders == [user, plugin_dir, missing, a_file]
    assert "user-flat" in reg and "flat-file" in reg and "lambert" in reg
    assert sorted(plugins.names()) == ["flat-file", "user-flat"]
    assert plugins.warnings == [
        f"plugin folder {str(missing)!r} does not exist",
        f"plugin folder {str(a_file)!r} is not a folder",
    ]
    assert not [e for e in reg.errors if e.source.startswith("plugin file")]

    reg2 = Registry().load_entry_points()
    plugins2 = load_plugins(reg2, [plugin_dir], user=False)
    assert plugins2.folders == [plugin_dir] and plugins2.warnings == []
    assert "flat-file" in reg2 and "user-flat" not in reg2

    (plugin_dir / "flat.py").unlink()  # what it returns reloads
    plugins.reload()
    assert "flat-file" not in reg and "user-flat" in reg

    # the per-user folder need not exist: no warning for it
    monkeypatch.setenv("VISLIGHT_PLUGINS", str(tmp_path / "nobody"))
    plugins = load_plugins(Registry().load_entry_points())
    assert plugins.folders == [tmp_path / "nobody"] and plugins.warnings == []
