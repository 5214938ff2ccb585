"""Plugin code under a time budget, its output and its failures its own.

Everything a plugin runs, the import of its file or entry point and every call of its NumPy
twin (:meth:`~vislight.models.LightingModel.evaluate` and its siblings), runs inside
:func:`plugin_code`:

- **a time budget**: a watchdog (``SIGALRM`` through ``setitimer``) raises
  :class:`PluginTimeout` in the main thread when the budget is spent, and again every half
  second until the plugin's code gives up (a plugin that catches it does not escape). A
  watchdog rather than a child process: the twin's arrays stay in this process (no pickling
  of millions of directions per call), and a busy loop, ``threading.Event().wait()``, a
  ``time.sleep`` or an ``open`` of a FIFO are all interrupted. What it cannot interrupt is
  one long call into C that does not return to Python (a huge NumPy operation); off the main
  thread (the app's workers) there is no budget. The defaults are
  :data:`IMPORT_TIMEOUT` and :data:`CALL_TIMEOUT`; ``$VISLIGHT_PLUGIN_TIMEOUT`` or
  ``--plugin-timeout SECONDS`` (:func:`set_timeout`) sets both, 0 turns them off;
- **standard output** is standard error while plugin code runs, so that ``models --json``
  and ``materials --json`` stay JSON when a plugin prints;
- **exits** are refused: ``os._exit`` raises :class:`PluginExit` instead (``sys.exit`` is a
  ``SystemExit`` already); ``sys.setrecursionlimit`` is put back afterwards.

Built-in models (``vislight.models.*``) are not guarded: :func:`is_plugin`.

Examples
--------
>>> import time
>>> with plugin_code(0.2):
...     time.sleep(5)
Traceback (most recent call last):
...
vislight.models.guard.PluginTimeout: took longer than 0.2 s (the plugin time budget)
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator

__all__ = [
    "MAX_GLSL_BYTES",
    "IMPORT_TIMEOUT",
    "CALL_TIMEOUT",
    "TIMEOUT_ENV",
    "PluginTimeout",
    "PluginExit",
    "PluginCallError",
    "set_timeout",
    "import_timeout",
    "call_timeout",
    "is_plugin",
    "plugin_code",
    "plugin_call",
    "exit_now",
]

#: Seconds a plugin file's or entry point's import may take.
IMPORT_TIMEOUT = 10.0
#: Seconds one call of a plugin's NumPy twin may take.
CALL_TIMEOUT = 30.0
#: Bytes of a model's GLSL snippet (a 1 MB one crashed the driver while compiling); a larger
#: one is a :class:`~vislight.models.schema.SchemaError` when its class is defined.
MAX_GLSL_BYTES = 256 * 1024
#: The environment variable that sets both budgets (seconds; 0: none).
TIMEOUT_ENV = "VISLIGHT_PLUGIN_TIMEOUT"

_override: float | None = None
_ran = False  # whether plugin code ran in this process (exit_now)
_fired = 0
_label = "a model plugin"
_real_exit = os._exit
#: Timeouts raised (every half second) in plugin code that catches them, before the process
#: ends with one line and exit status 1: nothing else stops a thread that will not stop.
GRACE_ALARMS = 10
_depth = 0
_armed = False
_budget = 0.0


class PluginTimeout(BaseException):
    """The plugin's code ran past its time budget (a ``BaseException``, so that a plugin's
    ``except Exception`` does not swallow it)."""


class PluginExit(BaseException):
    """The plugin called ``os._exit``."""


class PluginCallError(RuntimeError):
    """A call of a plugin's NumPy twin failed: one line naming the model, its file and the
    call (``vislight: error: ...``, exit status 1)."""


def set_timeout(seconds: float | None) -> None:
    """Set both budgets (``--plugin-timeout``); None: back to the environment or defaults.

    Parameters
    ----------
    seconds : float or None
        Seconds; 0 turns the budget off.
    """
    global _override
    if seconds is not None and not seconds >= 0:
        raise ValueError(f"a plugin time budget must be 0 or more seconds, got {seconds!r}")
    _override = seconds


def _from_env() -> float | None:
    text = os.environ.get(TIMEOUT_ENV, "").strip()
    if not text:
        return None
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not value >= 0:
        raise ValueError(f"${TIMEOUT_ENV}: expected 0 or more seconds, got {text!r}")
    return value


def import_timeout() -> float:
    """The import budget in seconds (0: none)."""
    if _override is not None:
        return _override
    env = _from_env()
    return IMPORT_TIMEOUT if env is None else env


def call_timeout() -> float:
    """The budget of one twin call in seconds (0: none)."""
    if _override is not None:
        return _override
    env = _from_env()
    return CALL_TIMEOUT if env is None else env


def is_plugin(cls: type) -> bool:
    """Whether a model class is a plugin's (not defined in ``vislight`` itself).

    Parameters
    ----------
    cls : type
        A model class.

    Returns
    -------
    bool
    """
    module = getattr(cls, "__module__", "") or ""
    return not (module == "vislight" or module.startswith("vislight."))


def _on_alarm(_signum, _frame) -> None:
    global _fired
    if not _armed:
        return
    _fired += 1
    if _fired > GRACE_ALARMS:  # it catches the timeout and goes on: end the process
        with contextlib.suppress(Exception):
            sys.__stderr__.write(
                f"vislight: error: {_label}: ignored its time budget of {_budget:g} s "
                "(caught the timeout and went on); vislight stops\n"
            )
            sys.__stderr__.flush()
        _real_exit(1)
    raise PluginTimeout(f"took longer than {_budget:g} s (the plugin time budget)")


def _refuse_exit(code=0) -> None:
    raise PluginExit(f"called os._exit({code!r})")


@contextlib.contextmanager
def plugin_code(budget: float, label: str = "a model plugin") -> Iterator[None]:
    """Run the ``with`` block as plugin code: under ``budget`` seconds (0: no budget; only
    in the main thread), standard output sent to standard error, ``os._exit`` refused, the
    recursion limit put back.

    Nested blocks run under the outermost one's budget. Plugin code that catches the
    timeout and goes on gets it again every half second; after :data:`GRACE_ALARMS` the
    process ends with one line naming ``label`` and exit status 1.

    Parameters
    ----------
    budget : float
        Seconds.
    label : str
        Who runs (``model plugin 'x' (plugin file x.py)``), for that line.

    Raises
    ------
    PluginTimeout
        The budget was spent (raised inside the block).
    """
    global _depth, _armed, _budget, _ran, _fired, _label
    if _depth:
        _depth += 1
        try:
            yield
        finally:
            _depth -= 1
        return
    timed = (
        budget > 0
        and hasattr(signal, "setitimer")
        and threading.current_thread() is threading.main_thread()
    )
    old_exit, old_limit, old_stdout = os._exit, sys.getrecursionlimit(), sys.stdout
    old_handler, old_timer, started = None, (0.0, 0.0), 0.0
    _depth = 1
    _ran = True
    try:
        os._exit = _refuse_exit
        if old_stdout is not None and sys.stderr is not None:
            sys.stdout = sys.stderr
        if timed:
            old_handler = signal.signal(signal.SIGALRM, _on_alarm)
            _budget, _fired, _label, _armed = budget, 0, label, True
            started = time.monotonic()
            old_timer = signal.setitimer(signal.ITIMER_REAL, budget, 0.5)
        yield
    finally:
        _armed = False
        if timed:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old_handler or signal.SIG_DFL)
            if old_timer[0] > 0:  # someone else's alarm (a test runner's timeout): put back
                left = max(old_timer[0] - (time.monotonic() - started), 0.001)
                signal.setitimer(signal.ITIMER_REAL, left, old_timer[1])
        _depth = 0
        os._exit = old_exit
        sys.stdout = old_stdout  # also where the plugin replaced it
        sys.setrecursionlimit(max(old_limit, 100))


def exit_now(rc: int) -> int:
    """End the process with ``rc`` now if plugin code ran in it, else return ``rc``.

    Standard output and error are flushed, then ``os._exit``: a plugin's non-daemon thread
    would keep the process alive after the command, and its ``atexit`` handler could block
    or change the exit status. (vislight itself registers no ``atexit`` handler.)

    Parameters
    ----------
    rc : int
        The exit status.

    Returns
    -------
    int
        ``rc``, where no plugin code ran.
    """
    if not _ran:
        return rc
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(rc if isinstance(rc, int) else 1)


def _where(cls: type) -> str:
    module = sys.modules.get(getattr(cls, "__module__", ""), None)
    path = getattr(module, "__file__", None)
    return f" ({path})" if path else ""


def describe(exc: BaseException) -> str:
    """What plugin code raised, in one line (its type and message, whitespace collapsed).

    Parameters
    ----------
    exc : BaseException
        The exception.

    Returns
    -------
    str
    """
    if isinstance(exc, (PluginTimeout, PluginExit)):
        return str(exc)
    if isinstance(exc, SystemExit):
        return f"called sys.exit({exc.code!r})"
    if isinstance(exc, KeyboardInterrupt):
        return "raised KeyboardInterrupt"
    text = " ".join(str(exc).split())
    return f"raised {type(exc).__name__}: {text}" if text else f"raised {type(exc).__name__}"


@contextlib.contextmanager
def plugin_call(cls: type, call: str, exceptions: bool = True) -> Iterator[None]:
    """A call of a model's NumPy twin; for a plugin's model (:func:`is_plugin`) under
    :func:`plugin_code` with :func:`call_timeout`, anything it raises a
    :class:`PluginCallError` naming the model, its file and ``call``.

    Parameters
    ----------
    cls : type
        The model class.
    call : str
        What is called (``"Toon.diffuse()"``).
    exceptions : bool
        Also turn the plugin's ordinary exceptions (``Exception``) into a
        :class:`PluginCallError`; False: only exits, interrupts and the budget (for a caller
        that reports what the plugin raised itself).

    Raises
    ------
    PluginCallError
        Anything the plugin's code raised, exits and interrupts included, or its time
        budget spent.
    """
    if not is_plugin(cls):
        yield
        return
    try:
        name = getattr(cls, "name", cls.__qualname__)
        with plugin_code(call_timeout(), f"model plugin {name!r}{_where(cls)}: {call}"):
            yield
    except PluginCallError:
        raise
    except BaseException as exc:  # noqa: BLE001 - a plugin may raise anything
        if _depth or (not exceptions and isinstance(exc, Exception)):
            raise  # an inner call (the outermost one names it), or the caller's to report
        raise PluginCallError(
            f"model plugin {name!r}{_where(cls)}: {call} {describe(exc)}"
        ) from None
