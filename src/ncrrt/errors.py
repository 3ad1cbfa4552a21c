"""The one exception type for bad input."""

from __future__ import annotations


class InputError(ValueError):
    """Bad input: a parameter, a map file, a start or goal. The message says what and where.

    The command line prints the message on one line and exits with code 2.
    """
