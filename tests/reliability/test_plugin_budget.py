"""Plugins under a time budget, their failures their own: an import that blocks, exits,
prints, or is not a file is one warning and the command goes on; a NumPy twin that raises
anything or blocks is one error line naming the model, its file and the call, exit 1; a
plugin's thread or atexit handler does not keep the process alive. Every child runs under
the test's own timeout (a hung, exiting or lingering plugin: a child process; a plugin
that only raises: in this process, with a registry of its own)."""

from __future__ import annotations

import json
import os
import time

import numpy as np
import pytest

from reliability.catalogue import assert_warned, child_env, run_cli, snapshot, write_files
from vislight.models import LightingModel, guard
from vislight.models.guard import PluginCallError, plugin_call, plugin_code
from vislight.models.schema import SchemaError

#: A budget short enough for a test, long enough for an import on a loaded machine (the
#: good plugin's import is a few milliseconds; built-in models are not under the budget).
FAST = {"VISLIGHT_PLUGIN_TIMEOUT": "1"}
MODELS = ["models", "--plugins", "plugins", "--json"]
#: The plain listing: the same plugin loading without ``--json``'s instruction counts (a shader
#: compile per model), for the cases about a plugin's import and the process.
LISTING = ["models", "--plugins", "plugins"]

TWIN = """
import numpy as np
from vislight.models import LightingModel

class Twin(LightingModel):
    name = "twin"
    terms = ("diffuse",)
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) {{ return 1.0; }}"
{init}
    def diffuse(self, n, l, v, p):
{body}
"""


def twin(body: str, init: str = "") -> str:
    indent = lambda s, k: "\n".join(" " * k + ln for ln in s.splitlines())  # noqa: E731
    return TWIN.format(body=indent(body, 8), init=indent(init, 4))


def run(argv, ws, timeout=120, **env):
    return run_cli(argv, ws, child_env(ws.parent, **env), timeout=timeout)


def listed(proc) -> set[str]:
    """The model names ``vislight models`` (without ``--json``) listed on stdout."""
    lines = proc.stdout.splitlines()
    assert not [ln for ln in lines if ln.startswith("vislight:")], proc.stdout
    return {ln.split()[0] for ln in lines if ln.strip() and not ln[0].isspace()}


#: (id, plugin file content, what the warning says): ``models`` goes on and lists the models.
BLOCKING_IMPORTS = [
    ("busy-loop", "while True:\n    pass\n", "took longer than 1 s"),
    ("event-wait", "import threading\nthreading.Event().wait()\n", "took longer than 1 s"),
    ("sleep", "import time\ntime.sleep(1000)\n", "took longer than 1 s"),
    ("os-exit", "import os\nos._exit(0)\n", "called os._exit(0) while being imported (line 2)"),
    (
        "huge-glsl",
        twin("return 1.0").replace("return 1.0; }", "return 1.0; }" + " " * (1 << 20)),
        "bytes; vislight compiles snippets of at most 262144 bytes",
    ),  # fmt: skip
]


@pytest.mark.bad_input
@pytest.mark.parametrize("id,source,says", BLOCKING_IMPORTS, ids=[b[0] for b in BLOCKING_IMPORTS])
def test_plugin_import_under_budget(id, source, says, ws):
    """Each in a child; the too-large snippet with ``--json`` (valid JSON after it)."""
    name = id.replace("-", "_")
    write_files(ws, {f"plugins/{name}.py": source, "plugins/zz_good.py": twin("return 1.0")})
    if id == "huge-glsl":
        proc = run(MODELS, ws, **FAST)
        names = {m["name"] for m in json.loads(proc.stdout)}
    else:
        proc = run(LISTING, ws, **FAST)
        names = listed(proc)
    line = assert_warned(proc, [f"plugins/{name}.py", says])
    assert line.startswith(f"vislight: warning: model plugin '{name}'")
    assert {"lambert", "twin"} <= names  # the plugin after it still loads


@pytest.mark.bad_input
def test_plugin_that_catches_its_timeout_ends_the_process_with_one_line(ws):
    source = "while True:\n    try:\n        while True:\n            pass\n"
    write_files(ws, {"plugins/stubborn.py": source + "    except BaseException:\n        pass\n"})
    proc = run(MODELS, ws, timeout=90, VISLIGHT_PLUGIN_TIMEOUT="1")
    assert proc.returncode == 1 and "Traceback" not in proc.stderr, proc.stderr
    line = proc.stderr.strip().splitlines()[-1]
    assert line.startswith("vislight: error: model plugin 'stubborn' (plugin file plugins/"), line
    assert "ignored its time budget of 1 s" in line


@pytest.mark.bad_input
@pytest.mark.gpu  # --json's instruction counts render in this process
def test_plugin_print_goes_to_stderr(ws, plugin_cli):
    write_files(ws, {"plugins/noisy.py": 'print("hello from a plugin")\n' + twin("return 1.0")})
    proc = plugin_cli(MODELS)
    assert "twin" in {m["name"] for m in json.loads(proc.stdout)}
    assert "hello from a plugin" in proc.stderr


@pytest.mark.bad_input
@pytest.mark.parametrize("kind", ["fifo", "symlink-loop", "folder"])
def test_plugin_file_that_is_not_a_file(kind, ws, tmp_path):
    """A FIFO named ``x.py`` would block the import's open; a symlink loop and a folder named
    ``x.py`` cannot be read. The folder is beside the working one (its snapshot reads files)."""
    plugins = tmp_path / "plugins"
    plugins.mkdir()
    if kind == "fifo":
        os.mkfifo(plugins / "x.py")
    elif kind == "symlink-loop":
        (plugins / "x.py").symlink_to("x.py")
    else:
        (plugins / "x.py").mkdir()
    proc = run(["models", "--plugins", str(plugins)], ws, timeout=60)
    says = "Too many levels of symbolic links" if kind == "symlink-loop" else "not a regular file"
    assert_warned(proc, ["model plugin 'x'", "x.py", says])
    assert "lambert" in proc.stdout


@pytest.mark.bad_input
@pytest.mark.parametrize(
    "id,source",
    [
        (
            "thread",
            "import threading, time\nthreading.Thread(target=lambda: time.sleep(1000)).start()\n",
        ),
        ("atexit", "import atexit, time\natexit.register(lambda: time.sleep(1000))\n"),
    ],
)
def test_plugin_cannot_keep_the_process_alive(id, source, ws):
    write_files(ws, {f"plugins/{id}.py": source + twin("return 1.0")})
    start = time.monotonic()
    proc = run(LISTING, ws, timeout=90)
    assert proc.returncode == 0, proc.stderr
    assert "twin" in listed(proc)
    assert time.monotonic() - start < 80


#: (id, the twin's body, its constructor, what the error says): ``plot`` exits 1, one line.
#: The ids in :data:`CHILD` run in a child (a hang, an exit, an interrupt), the others here.
BAD_TWINS = [
    ("runtime-error", 'raise RuntimeError("boom")', "", "raised RuntimeError: boom"),
    ("keyboard-interrupt", "raise KeyboardInterrupt", "", "raised KeyboardInterrupt"),
    ("system-exit", "raise SystemExit(5)", "", "called sys.exit(5)"),
    ("os-exit", "import os\nos._exit(3)", "", "called os._exit(3)"),
    (
        "constructor-raises",
        "return 1.0",
        'def __init__(self):\n    raise ValueError("no")',
        "raised ValueError: no",
    ),
    (
        "recursion-limit-30",
        "import sys\nsys.setrecursionlimit(30)\ndef f(k):\n    return f(k + 1)\nreturn f(0)",
        "",
        "raised RecursionError",
    ),
    ("blocks", "import threading\nthreading.Event().wait()", "", "took longer than 1 s"),
    ("busy", "while True:\n    pass", "", "took longer than 1 s"),
]


CHILD = {"keyboard-interrupt", "os-exit", "blocks", "busy"}


@pytest.mark.bad_input
@pytest.mark.parametrize("id,body,init,says", BAD_TWINS, ids=[b[0] for b in BAD_TWINS])
def test_twin_failure_is_one_line(id, body, init, says, ws, plugin_cli):
    write_files(ws, {"plugins/t.py": twin(body, init)})
    before = snapshot(ws)
    argv = [
        "plot",
        "--plugins",
        "plugins",
        "--model",
        "twin",
        "--kind",
        "polar",
        "--json",
        "old.json",
    ]
    proc = run(argv, ws, **FAST) if id in CHILD else plugin_cli(argv, **FAST)
    everything = proc.stdout + proc.stderr
    assert "Traceback" not in everything, everything[-3000:]
    assert proc.returncode == 1, everything[-3000:]
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("vislight: error: model plugin 'twin' ("), lines[0]
    assert "plugins/t.py): Twin.evaluate() " in lines[0] and says in lines[0], lines[0]
    assert snapshot(ws) == before


@pytest.mark.bad_input
def test_plugin_timeout_option_is_checked(plugin_cli):
    proc = plugin_cli(["models", "--plugin-timeout", "-1"])
    assert proc.returncode == 2 and "--plugin-timeout" in proc.stderr
    assert "expected 0 to 86400 seconds" in proc.stderr


# ----------------------------------------------------------------------
# The guard itself
def test_plugin_code_restores_what_it_changes():
    limit, exit_, stdout = os.sys.getrecursionlimit(), os._exit, os.sys.stdout
    with pytest.raises(guard.PluginExit, match=r"called os._exit\(4\)"), plugin_code(5):
        os.sys.setrecursionlimit(limit + 1000)  # (a low one breaks the pytest-xdist worker)
        assert os.sys.stdout is os.sys.stderr
        os._exit(4)
    assert (os.sys.getrecursionlimit(), os._exit, os.sys.stdout) == (limit, exit_, stdout)


def test_plugin_code_times_out_and_the_timer_is_off_afterwards():
    start = time.monotonic()
    with pytest.raises(guard.PluginTimeout), plugin_code(0.3):
        while True:
            pass
    assert time.monotonic() - start < 5
    time.sleep(0.8)  # no alarm left to fire
    with plugin_code(0):  # no budget
        time.sleep(0.1)


def test_built_in_models_are_not_guarded_and_plugins_are():
    from vislight.models.lambert import Lambert

    class Raising(LightingModel):
        name = "test-raising-twin"
        terms = ("diffuse",)
        glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 1.0; }"

        def diffuse(self, n, l, v, p):
            raise ZeroDivisionError("x")

    assert not guard.is_plugin(Lambert) and guard.is_plugin(Raising)
    n = np.array([0.0, 0.0, 1.0])
    with pytest.raises(PluginCallError, match=r"'test-raising-twin'.*Raising.evaluate\(\) raised"):
        Raising.evaluate(n, n, n)
    with pytest.raises(ZeroDivisionError), plugin_call(Lambert, "x"):
        raise ZeroDivisionError


def test_glsl_larger_than_the_limit_is_a_schema_error():
    with pytest.raises(SchemaError, match="vislight compiles snippets of at most 262144 bytes"):

        class Huge(LightingModel):
            name = "test-huge-glsl"
            terms = ("diffuse",)
            glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 1.0; }" + " " * (1 << 20)

            def diffuse(self, n, l, v, p):
                return 1.0


def test_the_contract_check_of_a_blocking_twin_is_a_failing_row(monkeypatch):
    import threading

    from vislight.analysis.contract import check_numpy

    class Blocking(LightingModel):
        name = "test-blocking-twin"
        terms = ("diffuse",)
        glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 1.0; }"

        def diffuse(self, n, l, v, p):
            threading.Event().wait()

    guard.set_timeout(0.5)
    try:
        start = time.monotonic()
        rows = check_numpy(Blocking)
    finally:
        guard.set_timeout(None)
    assert time.monotonic() - start < 30
    assert rows and not rows[0].ok
    assert "Blocking.diffuse() took longer than 0.5 s" in rows[0].note


def test_plugin_code_puts_back_an_alarm_set_before_it():
    import signal

    fired = []
    old = signal.signal(signal.SIGALRM, lambda *_: fired.append(1))
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.6)
        with plugin_code(5):
            time.sleep(0.1)
        assert signal.getitimer(signal.ITIMER_REAL)[0] > 0.2
        time.sleep(1.0)
        assert fired == [1]
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


@pytest.mark.bad_input
def test_f5_with_a_plugin_that_blocks_keeps_the_window(make_main_window, tmp_path):
    from qtpy import QtWidgets

    plugins = tmp_path / "plugins"
    plugins.mkdir()
    win = make_main_window(plugin_dirs=[plugins])
    (plugins / "blocks.py").write_text("import threading\nthreading.Event().wait()\n")
    guard.set_timeout(1)
    try:
        start = time.monotonic()
        win.action_reload.trigger()
        QtWidgets.QApplication.processEvents()
    finally:
        guard.set_timeout(None)
    assert time.monotonic() - start < 30
    assert win.isVisible() and "blocks.py" in win.last_error
    assert "took longer than 1 s" in win.statusBar().currentMessage()
