"""The command line: parse, build objects from the registries, call the library.

One module per command (``plan``, ``info``, ``planners``, ...), each with ``add(sub)``,
its sub-parser, beside ``run(args)``, its handler; `_common` holds what several share
and `_signals` the handling of Ctrl-C and SIGTERM. This module builds the parser and
runs the command.

Exit codes: 0 done (a path was found), 1 no path within the iteration budget (or a
replay that differs), 2 bad input, 3 a problem of the environment (disk full,
permissions, a locked database, out of memory), 130 interrupted (Ctrl-C, SIGTERM or
SIGHUP, from the first instant of `main`), 4 an internal error (a bug). Codes 2, 3 and 4
print one line on stderr and no traceback; ``ncrrt --debug ...`` shows the traceback too.
Without a usable stderr (closed, or None as under some launchers) those lines are
dropped and the result still goes to stdout.

The command modules import only the standard library at load time; everything else is
imported by the command that needs it, after the signal handlers are in place.
"""

from __future__ import annotations

import argparse
import errno
import os
import sys
import traceback
from collections.abc import Sequence
from contextlib import suppress

from ..errors import EnvironmentProblem, InputError
from . import arena, bench, info, plan, planners, replay, report, reproduce, scenarios, warmup
from ._common import (
    COMPILE_NOTICE,
    EXIT_BAD_INPUT,
    EXIT_ENVIRONMENT,
    EXIT_FOUND,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_NO_PATH,
    Parser,
    join_points,
    notice_if_slow,
    say,
    warnings_as_lines,
)
from ._signals import Stopper

#: The commands, in the order ``ncrrt --help`` lists them.
COMMANDS = {
    "plan": plan,
    "info": info,
    "planners": planners,
    "scenarios": scenarios,
    "bench": bench,
    "report": report,
    "reproduce": reproduce,
    "replay": replay,
    "arena": arena,
    "warmup": warmup,
}
#: The handlers; `_run` looks each up here when it runs, so a test may replace one.
_cmd_plan = plan.run
_cmd_info = info.run
_cmd_planners = planners.run
_cmd_scenarios = scenarios.run
_cmd_bench = bench.run
_cmd_report = report.run
_cmd_reproduce = reproduce.run
_cmd_replay = replay.run
_cmd_arena = arena.run
_cmd_warmup = warmup.run
#: OSError numbers that mean the input names something wrong (exit 2); others are 3.
_INPUT_ERRNOS = {errno.ENOENT, errno.ENOTDIR, errno.EISDIR, errno.ENAMETOOLONG, errno.EINVAL}


def _build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    p = Parser(
        prog="ncrrt",
        description="Sampling-based path planning in spaces with narrow channels "
        "(NCRRT and the RRT variants it is compared with).",
    )
    p.add_argument("--version", action="version", version=f"ncrrt {__version__}")
    p.add_argument(
        "--debug",
        action="store_true",
        help="on an error, also print the Python traceback (for bug reports)",
    )
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for module in COMMANDS.values():
        module.add(sub)
    for command in sub.choices.values():  # --debug also after the command's name
        command.add_argument(
            "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
        )
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line on `argv` (default: sys.argv[1:]); returns the exit code.

    Without `argv` (the ``ncrrt`` script, ``python -m ncrrt``) the process ends with the
    command, so a signal while kernels compile or load ends it at once, with its line
    (`_exit_interrupted`); called with `argv` (tests, scripts), such a signal is raised
    as that compile or load ends (`Stopper`)."""
    stopper = Stopper()
    command = None
    try:
        stopper.install()  # first: a signal at any later instant is one line
        script = argv is None
        argv = join_points(sys.argv[1:] if argv is None else list(argv))
        parser = _build_parser()
        args = parser.parse_args(argv)
        command = args.command
        if script:
            stopper.at_once = lambda: _exit_interrupted(stopper, args.command)
        if args.command is None:
            stopper.said = True
            say(
                f"ncrrt: error: a command is required: {', '.join(COMMANDS)} "
                "(`ncrrt --help` describes them)"
            )
            return EXIT_BAD_INPUT
        code = _main(args, stopper)
        # the exit code is decided: later signals are ignored (one that the handler met
        # as `restore` begins, in the finally below, would escape `main`)
        stopper.said = True
        return code
    except KeyboardInterrupt:  # before the command ran, or while its error was classified
        if not stopper.said:
            stopper.said = True
            say(f"ncrrt{' ' + command if command else ''}: interrupted")
        return EXIT_INTERRUPTED
    except BaseException:  # SystemExit (--help, --version, a usage error)
        stopper.said = True
        raise
    finally:
        stopper.restore()


def _main(args, stopper: Stopper) -> int:
    debug = args.debug or os.environ.get("NCRRT_DEBUG", "") not in ("", "0")
    try:
        with warnings_as_lines(args.command):
            return _run(args)
    except BrokenPipeError:  # output piped into a program that stopped reading
        with suppress(OSError, ValueError, AttributeError):
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        return 0
    except (Exception, KeyboardInterrupt) as e:
        # after a signal, any exception ends the command as interrupted: a signal that
        # landed in a callback numba's compiler or cache loader runs from C is dropped
        # there (`Stopper`), and what it was building can be left half made, so that
        # its next use fails with another exception ("no compiled object yet ...")
        # before the signal is delivered again
        code, line = _classify(KeyboardInterrupt() if stopper.interrupted else e, args.command)
        if debug and sys.stderr is not None:
            with suppress(OSError, ValueError, AttributeError):
                traceback.print_exception(e)
        stopper.said = True
        say(line)
        return code


def _exit_interrupted(stopper: Stopper, command: str) -> None:
    """End the process now as an interrupted `command`: its one line, exit 130. For a
    signal held while a compile or load runs in the ``ncrrt`` script's process: nothing
    of the command's is half written then (a plan has printed nothing; `bench` keeps
    whole chunks in transactions, as after SIGKILL), and a first compile can take a
    minute."""
    stopper.said = True
    line = _classify(KeyboardInterrupt(), command)[1]
    # this runs in a signal handler: a flush it interrupted (its stream's lock held, a
    # reentrant call) must not stop the line, so the line goes to the descriptor
    for stream in (sys.stdout, sys.stderr):
        with suppress(Exception):
            stream.flush()
    try:
        os.write(sys.stderr.fileno(), f"{line}\n".encode())
    except Exception:  # no descriptor (None, closed, a file-like object)
        with suppress(Exception):
            say(line)
    os._exit(EXIT_INTERRUPTED)


def _one_line(e: BaseException) -> str:
    return " ".join(str(e).split()) or type(e).__name__


def _classify(e: BaseException, command: str) -> tuple[int, str]:
    """(exit code, the one line for stderr) of an exception that ended `command`."""
    where = f"ncrrt {command}"
    if isinstance(e, InputError):
        return EXIT_BAD_INPUT, f"{where}: error: {_one_line(e)}"
    if isinstance(e, EnvironmentProblem):
        return EXIT_ENVIRONMENT, f"{where}: error: {_one_line(e)}"
    if isinstance(e, KeyboardInterrupt):
        kept = " (the runs stored so far are kept; rerun the same command to resume)"
        return (
            EXIT_INTERRUPTED,
            f"{where}: interrupted{kept if command in ('bench', 'reproduce') else ''}",
        )
    if isinstance(e, MemoryError):
        return EXIT_ENVIRONMENT, f"{where}: error: out of memory (the limits are in the README)"
    if isinstance(e, OSError):
        code = EXIT_BAD_INPUT if e.errno in _INPUT_ERRNOS else EXIT_ENVIRONMENT
        name = f" {e.filename}" if e.filename else ""
        return code, f"{where}: error: cannot use{name}: {e.strerror or _one_line(e)}"
    from ..db import as_environment_problem, as_input_error

    env = as_environment_problem(e)
    if env is not None:
        return EXIT_ENVIRONMENT, f"{where}: error: {_one_line(env)}"
    bad = as_input_error(e)
    if bad is not None:
        return EXIT_BAD_INPUT, f"{where}: error: {_one_line(bad)}"
    return EXIT_INTERNAL, (
        f"{where}: internal error: {type(e).__name__}: {_one_line(e)} "
        "(rerun with --debug for the traceback, and please report it)"
    )


def _run(args) -> int:
    return globals()[f"_cmd_{args.command}"](args)


__all__ = [
    "COMMANDS",
    "COMPILE_NOTICE",
    "EXIT_BAD_INPUT",
    "EXIT_ENVIRONMENT",
    "EXIT_FOUND",
    "EXIT_INTERNAL",
    "EXIT_INTERRUPTED",
    "EXIT_NO_PATH",
    "main",
    "notice_if_slow",
]
