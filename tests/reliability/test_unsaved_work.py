"""Unsaved work is kept where files cannot be written: HOME, the autosave folder or the settings
location a file (or a path under one: a read-only place, also for root). The app starts, says
so once (status bar and standard error, one line naming the path and the reason) and keeps the
session in memory."""

from __future__ import annotations

import pytest
from qtpy import QtCore

from reliability.catalogue import assert_warned, child_env, read_only, run_cli


def _blocker(tmp_path):
    """A regular file where a folder is wanted (root is not stopped by a folder's mode bits)."""
    f = tmp_path / "file"
    f.write_text("not a folder\n")
    return f


def _one_warning(proc, says):
    line = assert_warned(proc, says)
    warnings = [x for x in proc.stderr.splitlines() if x.startswith("vislight: warning: ")]
    assert warnings.count(line) == 1  # once
    return line


@pytest.mark.bad_input
def test_app_starts_with_home_a_file(ws, tmp_path):
    home = _blocker(tmp_path)
    env = child_env(tmp_path, HOME=str(home))
    for key in ("VISLIGHT_AUTOSAVE", "XDG_STATE_HOME", "XDG_CONFIG_HOME"):
        env.pop(key, None)
    proc = run_cli(["--screenshot", ws / "w.png"], ws, env)
    autosave = _one_warning(proc, ["autosave off", str(home), "Not a directory"])
    assert "in memory" in autosave
    _one_warning(proc, ["window layout and recent files are not kept", str(home)])
    assert (ws / "w.png").is_file()  # the window opened
    assert home.read_text() == "not a folder\n"


@pytest.mark.bad_input
def test_app_starts_with_home_read_only(ws, tmp_path):
    env = child_env(tmp_path)
    for key in ("VISLIGHT_AUTOSAVE", "XDG_STATE_HOME", "XDG_CONFIG_HOME"):
        env.pop(key, None)
    with read_only(tmp_path / "home") as home:  # immutable: read-only also for root
        env["HOME"] = str(home)
        proc = run_cli(["--screenshot", ws / "w.png"], ws, env)
        assert list(home.iterdir()) == []
    _one_warning(proc, ["autosave off", str(home / ".local")])
    _one_warning(proc, ["window layout and recent files are not kept", str(home / ".config")])
    assert (ws / "w.png").is_file()


@pytest.mark.bad_input
def test_app_starts_with_the_autosave_folder_a_file(ws, tmp_path):
    folder = _blocker(tmp_path)
    proc = run_cli(["--screenshot", ws / "w.png"], ws,
                   child_env(tmp_path, VISLIGHT_AUTOSAVE=str(folder)))  # fmt: skip
    _one_warning(proc, ["autosave off", f"{folder} is a file, not a folder"])
    assert (ws / "w.png").is_file()


@pytest.mark.bad_input
def test_app_starts_with_the_settings_location_under_a_file(ws, tmp_path):
    config = _blocker(tmp_path) / "config"
    proc = run_cli(["--screenshot", ws / "w.png"], ws,
                   child_env(tmp_path, XDG_CONFIG_HOME=str(config)))  # fmt: skip
    _one_warning(proc, ["window layout and recent files are not kept", str(tmp_path / "file")])
    assert "autosave off" not in proc.stderr
    assert (ws / "w.png").is_file()


@pytest.mark.bad_input
def test_app_without_an_autosave_keeps_the_session_in_memory_and_says_so_once(
    make_main_window, tmp_path, capfd
):
    folder = _blocker(tmp_path) / "autosave"  # read-only: under a file
    capfd.readouterr()
    win = make_main_window(autosave_dir=folder)
    err = capfd.readouterr().err.splitlines()
    said = [line for line in err if "autosave off" in line]
    assert len(said) == 1 and str(tmp_path / "file") in said[0] and "in memory" in said[0]
    assert "autosave off" in win.statusBar().currentMessage()
    for sigma in (0.3, 0.4, 0.5):
        win.model.set_params("right", sigma=sigma)
        assert win.autosave() is None  # nothing to write to, and nothing said again
    assert sum("autosave" in e for e in win.errors) == 1
    assert win.model.scene.view("right").params["sigma"] == 0.5 and win.model.modified
    win.save_session(tmp_path / "saved.toml")  # saving elsewhere works
    assert not win.model.modified


@pytest.mark.bad_input
def test_app_with_settings_it_cannot_write_starts_and_closes(make_main_window, tmp_path, capfd):
    path = _blocker(tmp_path) / "vislight" / "vislight.ini"
    capfd.readouterr()
    win = make_main_window(settings=QtCore.QSettings(str(path), QtCore.QSettings.IniFormat))
    err = capfd.readouterr().err
    assert err.count("window layout and recent files are not kept") == 1
    assert str(tmp_path / "file") in err and "window layout" in win.statusBar().currentMessage()
    win.save_session(tmp_path / "a.toml")  # a recent file: kept in memory for this run
    assert win.close()
    assert "Traceback" not in capfd.readouterr().err


@pytest.mark.bad_input
def test_app_whose_settings_fail_when_it_closes_says_so_once(make_main_window, tmp_path, capfd):
    folder = tmp_path / "config"
    win = make_main_window(
        settings=QtCore.QSettings(str(folder / "vislight.ini"), QtCore.QSettings.IniFormat)
    )
    assert win.storage_problems == []  # writable at start
    folder.rmdir()
    folder.write_text("now a file\n")  # meanwhile, a file where the folder was
    capfd.readouterr()
    assert win.close()
    err = capfd.readouterr().err.splitlines()
    said = [line for line in err if "window layout and recent files are not kept" in line]
    assert len(said) == 1 and said[0].startswith("vislight: warning: ")
    assert str(folder / "vislight.ini") in said[0] and "Traceback" not in "\n".join(err)
