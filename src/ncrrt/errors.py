"""The exception types of ncrrt: bad input, and a problem with the environment."""

from __future__ import annotations


class InputError(ValueError):
    """Bad input: a parameter, a map file, a start or goal. The message says what and where.

    The command line prints the message on one line and exits with code 2.
    """


class EnvironmentProblem(OSError):
    """The input is fine but the machine is not: a full disk, a file or folder that may
    not be written, a database locked by another process, memory that ran out.

    The command line prints the message on one line and exits with code 3. Rerunning the
    same command once the cause is fixed continues where the failed one stopped.
    """

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message

    def __str__(self) -> str:
        return self.message
