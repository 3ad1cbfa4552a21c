"""SIGINT, SIGTERM and SIGHUP as one line and exit 130, from the first instant of `main`."""

from __future__ import annotations

import signal
import sys
from contextlib import suppress

#: Signals that end a command with exit 130 and one line.
STOP_SIGNALS = ("SIGINT", "SIGTERM", "SIGHUP")


class Stopper:
    """SIGINT, SIGTERM and SIGHUP as KeyboardInterrupt in the main thread, for the whole
    of `main`. A signal that arrives while Python runs a callback from C (numba's compiler
    calls some while it compiles or loads the cache) raises there, and C code drops the
    exception ("Exception ignored ..."): the unraisable hook then keeps it off stderr and
    delivers the signal again a moment later, until it lands in ordinary code. An
    exception that C code drops after a signal was raised (`interrupted`) is kept off
    stderr too: it is the interrupt's consequence (a destructor of an object the
    KeyboardInterrupt left half made, as llvmlite's while numba compiles), and the
    command is ending with its one line. Once that line is being written (`said`),
    signals are ignored: the exit code is decided, and the line stays the only one."""

    def __init__(self) -> None:
        self.old: dict = {}
        self.signum = signal.SIGINT
        self.active = False
        self.said = False
        self.pending = False
        self.interrupted = False
        self.old_hook = None

    def install(self) -> None:
        import threading

        if threading.current_thread() is not threading.main_thread():
            return  # only the main thread may set handlers
        for name in STOP_SIGNALS:
            sig = getattr(signal, name, None)
            if sig is None or signal.getsignal(sig) is signal.SIG_IGN:
                continue  # an ignored signal (nohup, a background job) stays ignored
            self.old[sig] = signal.signal(sig, self.handle)
        self.old_hook, sys.unraisablehook = sys.unraisablehook, self.unraisable
        self.active = True

    def handle(self, signum, frame):
        if not self.active or self.said:
            return
        self.signum = signum
        self.interrupted = True
        raise KeyboardInterrupt

    def unraisable(self, u) -> None:
        if self.active and isinstance(u.exc_value, KeyboardInterrupt):
            if not self.pending:  # one delivery again for any number dropped meanwhile
                import threading

                self.pending = True
                threading.Thread(target=self.again, name="ncrrt-signal", daemon=True).start()
            return
        if self.active and self.interrupted:  # what the interrupt left behind (above)
            return
        self.old_hook(u)

    def again(self) -> None:
        import threading
        import time

        time.sleep(0.05)
        self.pending = False
        if not self.active or self.said:
            return
        if hasattr(signal, "pthread_kill"):  # a real signal, so it ends a blocking wait too
            with suppress(OSError, ValueError):
                signal.pthread_kill(threading.main_thread().ident, self.signum)
        else:  # pragma: no cover - Windows
            import _thread

            _thread.interrupt_main(self.signum)

    def restore(self) -> None:
        if not self.active:
            return
        self.active = False
        # a hook put on top of ours meanwhile (ncrrt's own, `run_inputs.RAISED`, when the
        # command's plan imported it first) stays: ours, inactive, passes all on
        if sys.unraisablehook == self.unraisable:  # bound methods: equal, not identical
            sys.unraisablehook = self.old_hook
        for sig, handler in self.old.items():
            signal.signal(sig, handler)
