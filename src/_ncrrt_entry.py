"""The ``ncrrt`` command's entry point, kept outside the package on purpose.

Importing anything inside ``ncrrt`` first runs ``ncrrt/__init__.py``, which imports
numpy, scipy and numba: 1-4 s in which `ncrrt.cli.main` has not yet put its signal
handlers in place. This module imports only the standard library, so its handlers for
SIGINT, SIGTERM and SIGHUP are in place from the command's first instant: a signal
during those imports ends the command at once with exit 130 and the one line
``ncrrt: interrupted`` on stderr (nothing is open or written yet, so there is nothing to
clean up). Once `ncrrt.cli.main` runs, its own handlers take over (they save and later
restore these). A signal the parent set to be ignored (nohup) stays ignored.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys

#: The signals that end the command with exit 130 and one line, as in `ncrrt.cli`.
STOP_SIGNALS = ("SIGINT", "SIGTERM", "SIGHUP")
EXIT_INTERRUPTED = 130


def _interrupted(signum, frame) -> None:
    with contextlib.suppress(OSError):  # stderr closed: the exit code still says it
        os.write(2, b"ncrrt: interrupted\n")
    os._exit(EXIT_INTERRUPTED)


def main() -> int:
    """Run ``ncrrt`` on sys.argv[1:]: the early handlers, then `ncrrt.cli.main`."""
    old = {}
    for name in STOP_SIGNALS:
        sig = getattr(signal, name, None)
        if sig is not None and signal.getsignal(sig) is not signal.SIG_IGN:
            old[sig] = signal.signal(sig, _interrupted)
    from ncrrt.cli import main as cli_main  # the heavy imports

    try:
        return cli_main()
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
