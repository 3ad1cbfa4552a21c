"""Opening the files a loader reads: a regular file, under a size cap, never a device,
FIFO or socket (which could be read forever or block forever); and short summaries of
values for error messages (a YAML value may be a billion-laughs structure)."""

from __future__ import annotations

import errno
import os
import reprlib
import stat
from pathlib import Path
from typing import BinaryIO

from ..errors import EnvironmentProblem, InputError

#: errno values that mean the path is wrong (bad input), not the machine.
_INPUT_ERRNOS = {
    errno.ENOENT,
    errno.EISDIR,
    errno.ENOTDIR,
    errno.EACCES,
    errno.EPERM,
    errno.ELOOP,
    errno.ENAMETOOLONG,
    errno.ENXIO,  # a socket, or a device without a driver
    errno.ENODEV,
    errno.EINVAL,
}

_KINDS = (
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISSOCK, "a socket"),
)


def _size(n: float) -> str:
    for unit, k in (("GiB", 1024**3), ("MiB", 1024**2), ("KiB", 1024)):
        if n >= k:
            return f"{n / k:.3g} {unit}"
    return f"{n:.0f} bytes"


def open_regular(path: Path, what: str, max_bytes: int, missing: str = "") -> BinaryIO:
    """`path` opened for reading in binary, after checking that it is a regular file of
    at most `max_bytes` bytes; else an InputError naming `what` and the cause (`missing`:
    the message for a path that does not exist, default "WHAT not found: PATH").

    The file is opened without blocking (a FIFO would otherwise wait for a writer) and
    checked on the open descriptor, so a path swapped after the check is still caught."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as e:
        raise _os_error(path, what, e, missing) from None
    except ValueError:  # a NUL character in the path
        raise InputError(f"{what} {brief(str(path))} is not a valid path") from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise InputError(f"{what} {path} is a folder, not a file")
        if not stat.S_ISREG(st.st_mode):
            kind = next((k for test, k in _KINDS if test(st.st_mode)), "not a regular file")
            raise InputError(f"{what} {path} is {kind}, not a regular file")
        if st.st_size > max_bytes:
            raise InputError(
                f"{what} {path} is {_size(st.st_size)}, over the limit of {_size(max_bytes)} "
                "for this kind of file"
            )
        os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_regular(path: Path, what: str, max_bytes: int, missing: str = "") -> bytes:
    """The bytes of the regular file `path` (see `open_regular`), at most `max_bytes`."""
    with open_regular(path, what, max_bytes, missing) as f:
        try:
            size = os.fstat(f.fileno()).st_size
            parts = [f.read(size + 1)]  # a buffer of the file's size, not of the cap
            total = len(parts[0])
            while total > size and total <= max_bytes:  # it grew while being read
                more = f.read(1 << 20)
                if not more:
                    break
                parts.append(more)
                total += len(more)
        except OSError as e:
            raise _os_error(path, what, e) from None
    if total > max_bytes:
        raise InputError(f"{what} {path} is over the limit of {_size(max_bytes)}")
    return parts[0] if len(parts) == 1 else b"".join(parts)


def _os_error(path: Path, what: str, e: OSError, missing: str = "") -> Exception:
    if e.errno == errno.ENOENT:
        return InputError(missing or f"{what} not found: {path}")
    if e.errno == errno.EISDIR:
        return InputError(f"{what} {path} is a folder, not a file")
    reason = e.strerror or str(e) or type(e).__name__
    if e.errno in _INPUT_ERRNOS:
        return InputError(f"cannot read {what} {path}: {reason}")
    return EnvironmentProblem(f"cannot read {what} {path}: {reason}")


_BRIEF = reprlib.Repr()
_BRIEF.maxlevel = 2
_BRIEF.maxlist = _BRIEF.maxtuple = _BRIEF.maxdict = _BRIEF.maxset = 4
_BRIEF.maxstring = _BRIEF.maxother = _BRIEF.maxlong = 40


def brief(value: object, limit: int = 80) -> str:
    """A repr of `value` of at most `limit` characters, whatever its size or nesting: at
    most four items of a list at each of two levels, long strings cut in the middle."""
    text = _BRIEF.repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
