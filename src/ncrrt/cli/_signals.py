"""SIGINT, SIGTERM and SIGHUP as one line and exit 130, from the first instant of `main`."""

from __future__ import annotations

import os
import signal
import sys
from contextlib import suppress

#: Signals that end a command with exit 130 and one line.
STOP_SIGNALS = ("SIGINT", "SIGTERM", "SIGHUP")


def _compiling():
    """`ncrrt._config.compiling` once ncrrt is imported (nothing compiles before)."""
    config = sys.modules.get("ncrrt._config")
    return getattr(config, "compiling", None)


def _in_teardown(frame) -> bool:
    """Whether Python code under `frame` runs where C code would drop an exception, or
    where one would leave an object half closed: a destructor (``__del__``), or
    llvmlite's bindings (its callbacks from LLVM, and its wrappers that free LLVM objects
    and then mark them freed)."""
    llvmlite = sys.modules.get("llvmlite")
    where = os.path.dirname(getattr(llvmlite, "__file__", None) or "")
    where = where + os.sep if where else None
    while frame is not None:
        code = frame.f_code
        if code.co_name == "__del__" or (where and code.co_filename.startswith(where)):
            return True
        frame = frame.f_back
    return False


class Stopper:
    """SIGINT, SIGTERM and SIGHUP as KeyboardInterrupt in the main thread, for the whole
    of `main`, raised only where nothing is left half made.

    - While the main thread compiles or loads kernels (inside `ncrrt._config.compiling`)
      a signal is held, and raised as the outermost such block ends: numba runs Python
      callbacks from LLVM's C code there, and C drops an exception raised in one,
      leaving a library half made (its next use failed with "no compiled object yet",
      or crashed the process). When `at_once` is set (the ``ncrrt`` script, whose
      process ends with the command) it runs instead, at once: it writes the line and
      ends the process, so a long first compile is not waited for. A second signal
      while one is held raises at once (a compile that hangs can still be stopped).
    - In a destructor or in llvmlite's bindings (`_in_teardown`) it is delivered again
      a moment later.
    - A signal that still arrives while Python runs a callback from C (another library's)
      raises there, and C code drops the exception ("Exception ignored ..."): the
      unraisable hook keeps it off stderr and delivers the signal again a moment later,
      until it lands in ordinary code. An exception that C code drops after a signal was
      raised (`interrupted`) is kept off stderr too: it is the interrupt's consequence,
      and the command is ending with its one line.

    Once that line is being written (`said`), signals are ignored: the exit code is
    decided, and the line stays the only one."""

    def __init__(self) -> None:
        self.old: dict = {}
        self.signum = signal.SIGINT
        self.active = False
        self.said = False
        self.pending = False
        self.interrupted = False
        self.old_hook = None
        self.at_once = None  # called for a signal held by a compile, if set
        self.held = False  # a signal is held until the compile ends
        import threading

        self.lock = threading.Lock()  # `again`'s check and its signal, against `restore`

    def install(self) -> None:
        import threading

        if threading.current_thread() is not threading.main_thread():
            return  # only the main thread may set handlers
        # active, and our hook in place, before the first handler: a signal the instant
        # that handler is in place is already the command's
        self.active = True
        self.old_hook, sys.unraisablehook = sys.unraisablehook, self.unraisable
        for name in STOP_SIGNALS:
            sig = getattr(signal, name, None)
            if sig is None or signal.getsignal(sig) is signal.SIG_IGN:
                continue  # an ignored signal (nohup, a background job) stays ignored
            self.old[sig] = signal.signal(sig, self.handle)

    def handle(self, signum, frame):
        if not self.active or self.said:
            return
        self.signum = signum
        self.interrupted = True
        compiling = _compiling()
        if compiling is not None and compiling.busy() and not self.held:
            self.held = True
            if self.at_once is not None:
                self.at_once()
            compiling.at_end(self.deliver)
            return
        # a second signal while one is held (a compile that does not end) raises now
        if _in_teardown(frame):
            self.later()
            return
        raise KeyboardInterrupt

    def deliver(self) -> None:
        """The held signal, as a compile or load ends (`compiling.at_end`)."""
        self.held = False
        if self.active and not self.said:
            raise KeyboardInterrupt

    def unraisable(self, u) -> None:
        if self.active and isinstance(u.exc_value, KeyboardInterrupt):
            self.later()
            return
        if self.active and self.interrupted:  # what the interrupt left behind (above)
            return
        self.old_hook(u)

    def later(self) -> None:
        """The signal delivered again in 50 ms (one delivery for any number asked
        meanwhile)."""
        if self.pending:
            return
        import threading

        self.pending = True
        threading.Thread(target=self.again, name="ncrrt-signal", daemon=True).start()

    def again(self) -> None:
        import threading
        import time

        time.sleep(0.05)
        self.pending = False
        with self.lock:  # not after `restore`: the old handlers would get it
            if not self.active or self.said:
                return
            if hasattr(signal, "pthread_kill"):  # a real signal: it ends a blocking wait too
                with suppress(OSError, ValueError):
                    signal.pthread_kill(threading.main_thread().ident, self.signum)
            else:  # pragma: no cover - Windows
                import _thread

                _thread.interrupt_main(self.signum)

    def restore(self) -> None:
        if not self.active:
            return
        with self.lock:
            self.active = False
        compiling = _compiling()
        if compiling is not None:
            compiling.at_end(None)  # a held signal ends with the command
        # a hook put on top of ours meanwhile (ncrrt's own, `run_inputs.RAISED`, when the
        # command's plan imported it first) stays: ours, inactive, passes all on
        if sys.unraisablehook == self.unraisable:  # bound methods: equal, not identical
            sys.unraisablehook = self.old_hook
        for sig, handler in self.old.items():
            signal.signal(sig, handler)
