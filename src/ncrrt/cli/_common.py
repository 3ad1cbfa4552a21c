"""What the commands share: exit codes, the parser class, argument types, the options
several commands take (images, workers, declared planner parameters), the output checks
and the compile notice. Imports only the standard library at load time."""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
from collections.abc import Sequence
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any, TextIO

from ..errors import EnvironmentProblem, InputError

EXIT_FOUND = 0
EXIT_NO_PATH = 1
EXIT_BAD_INPUT = 2
EXIT_ENVIRONMENT = 3
EXIT_INTERNAL = 4
EXIT_INTERRUPTED = 130
PLOT_SUFFIXES = (".png", ".svg", ".pdf")


class Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def count(text: str) -> int:
    """An integer given as digits or in scientific notation with an integral value
    (``1e6``); argparse turns the ValueError into one line."""
    t = text.strip().replace("_", "")
    try:
        return int(t)
    except ValueError:
        pass
    try:
        v = float(t)
    except ValueError:
        raise ValueError(text) from None
    if not (math.isfinite(v) and v.is_integer()):
        raise ValueError(text)
    return int(v)


count.__name__ = "int"  # argparse names the type in its message: "invalid int value"


def say(line: str) -> None:
    """Write `line` on stderr; nothing when there is none (closed, or None)."""
    stream = sys.stderr
    if stream is None:
        return
    with suppress(AttributeError, OSError, ValueError):
        stream.write(line + "\n")
        stream.flush()


def stderr_tty() -> bool:
    """True when stderr is a terminal (False when it is closed or None)."""
    try:
        return bool(sys.stderr.isatty())
    except (AttributeError, OSError, ValueError):
        return False


#: Options whose value is a point: ``--start -9,-9`` is that option's value, not an option.
POINT_OPTIONS = ("--start", "--goal", "--buckets")
_NEGATIVE = re.compile(r"-\s*[0-9.]")


def join_points(argv: Sequence[str]) -> list[str]:
    """`argv` with ``--start -9,-9`` written as ``--start=-9,-9``, so argparse takes a
    negative coordinate as the option's value (it takes "-9,-9" for an option)."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if a == "--":
            out.extend(argv[i:])
            break
        if a in POINT_OPTIONS and i + 1 < len(argv) and _NEGATIVE.match(argv[i + 1]):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def point(text: str, name: str, dim: int = 2) -> tuple[float, ...]:
    """``X,Y`` (or `dim` numbers: a scenario's own configuration, e.g. X,Y,HEADING for a
    footprint or a car) as finite numbers, or an InputError naming option `name`."""
    parts = text.replace(" ", "").split(",")
    try:
        vals = tuple(float(p) for p in parts)
    except ValueError:
        vals = ()
    if len(vals) != dim or not all(math.isfinite(v) for v in vals):
        what = "X,Y (two numbers)" if dim == 2 else f"{dim} numbers"
        raise InputError(f"--{name} must be {what}, got {text!r}")
    return vals


def settings(items: Sequence[str]) -> dict[str, str]:
    """``--set NAME=VALUE`` items as a dict (values still text)."""
    out: dict[str, str] = {}
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not name or not value.strip():
            raise InputError(f"--set takes NAME=VALUE, got {item!r}")
        if name in out:
            raise InputError(f"parameter {name} is set twice")
        out[name] = value.strip()
    return out


def check_output(path: Path, force: bool, what: str) -> None:
    """Refuse a picture file `path` that cannot be written, before any work starts."""
    if path.suffix.lower() not in PLOT_SUFFIXES:
        raise InputError(f"{what} must end in {', '.join(PLOT_SUFFIXES)}, got {path}")
    if path.exists() and not force:
        raise InputError(f"{what} {path} exists; pass --force to overwrite it")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"cannot write {what} {path}: folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise EnvironmentProblem(f"cannot write {what} {path}: folder {parent} is not writable")


def image_options(p: argparse.ArgumentParser) -> None:
    """--threshold and --invert: how an image's grey levels become obstacles."""
    from ..formats.image import GreyRule

    p.add_argument(
        "--threshold",
        type=float,
        default=None,
        help="images: grey level below which a pixel is an obstacle "
        f"(default {GreyRule().threshold:g})",
    )
    p.add_argument("--invert", action="store_true", help="images: light pixels are obstacles")
    p.add_argument(
        "--trinary",
        action="store_true",
        help="images: map_server's trinary rule instead of --threshold (occupancy 1 - grey: "
        "free below 0.196, occupied above 0.65, the grey between unknown and blocked unless "
        "--unknown-free)",
    )


def load(args):
    """The map of ``args.map``, read as the map options say."""
    from ..formats import load_map

    return load_map(
        args.map,
        threshold=args.threshold,
        invert=args.invert,
        unknown_free=args.unknown_free,
        robot_radius=args.robot_radius,
        trinary=args.trinary,
    )


@contextmanager
def warnings_as_lines(command: str):
    """Within it, a `MidGreyWarning` (a map read with much of its unknown grey as free) is
    one line on stderr, ``ncrrt COMMAND: warning: ...``, not Python's two-line warning."""
    import warnings

    with warnings.catch_warnings():
        shown = warnings.showwarning

        def show(message, category, filename, lineno, file=None, line=None):
            # by name: the class lives beside numpy, which this module does not import
            if category.__name__ == "MidGreyWarning":
                say(f"ncrrt {command}: warning: {' '.join(str(message).split())}")
            else:
                shown(message, category, filename, lineno, file, line)

        warnings.showwarning = show
        yield


def worker_options(p: argparse.ArgumentParser) -> None:
    """--workers and --force-workers."""
    p.add_argument(
        "--workers",
        type=count,
        default=-1,
        help="worker processes (-1: all cores; more than the cores are capped unless "
        "--force-workers)",
    )
    p.add_argument(
        "--force-workers",
        action="store_true",
        help="start --workers processes even when that is more than the cores",
    )


def note_workers(args) -> None:
    """One line on stderr when --workers is capped at the number of cores."""
    from ..limits import effective_workers

    if args.workers > 0 and not args.force_workers:
        n = effective_workers(args.workers)
        if n < args.workers:
            say(
                f"ncrrt {args.command}: note: --workers {args.workers} capped at the {n} "
                "cores (pass --force-workers to start more)"
            )


def param_option(
    p: argparse.ArgumentParser, flag: str, param: Any, *, note: str = "", **kw: Any
) -> None:
    """`flag` for the declared planner parameter `param` (a `ncrrt.Param`): not given, it
    is None and the planner's default applies. Its help is the declaration's text, the
    paper's symbol and the declared default (`note` adds to the default)."""
    default = param.default
    shown = f"{default:g}" if isinstance(default, float) else str(default)
    symbol = f"{param.symbol}; " if param.symbol != "-" else ""
    text = f"{param.doc} ({symbol}default {shown}{note})"
    p.add_argument(flag, help=text.replace("%", "%%"), **kw)


def default_help(text: str) -> str:
    """`text` with argparse's own default appended: "(default VALUE)"."""
    return f"{text} (default %(default)s)"


COMPILE_NOTICE = (
    "ncrrt: compiling the planner (the first run of a planner takes up to a minute; "
    "the compiled code is cached on disk, so later runs start at once)"
)


@contextmanager
def notice_if_slow(message: str, after: float = 2.0, stream: TextIO | None = None):
    """Write `message` (one line) on `stream` (default stderr) once, if the block is still
    running `after` seconds after it began, and only when `stream` is a terminal: a
    first run's silent compile otherwise looks like a hang, and scripts, pipes and tests
    see nothing."""
    stream = sys.stderr if stream is None else stream
    try:
        tty = stream.isatty()
    except (AttributeError, ValueError):  # a closed or file-like stream
        tty = False
    if not tty:
        yield
        return
    import threading

    def speak() -> None:
        with suppress(OSError, ValueError):  # the stream closed meanwhile
            print(message, file=stream, flush=True)

    timer = threading.Timer(after, speak)
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()
