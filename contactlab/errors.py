"""The two kinds of failure the `contactlab` command distinguishes by exit code."""

from __future__ import annotations


class InputError(Exception):
    """Bad input or configuration (exit code 2).

    The message names the file, the key or column, the value and what is allowed.
    """

    exit_code = 2


class RunFailure(Exception):
    """A failure during a run (exit code 1). Results computed so far are kept on disk.

    The message says where the run stopped (time, step, increment).
    """

    exit_code = 1


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM arrived (exit code 128 + the signal's number). Like Ctrl-C, it unwinds
    the run so that every command keeps what it computed; ``signal_name`` says which signal."""

    def __init__(self, signum: int, where: str = "") -> None:
        import signal

        self.signum = signum
        self.signal_name = signal.Signals(signum).name
        super().__init__(where or self.signal_name)


class NothingToDo(Exception):
    """The run asked for is already done (``slide --resume`` of a complete run): the command says
    so and exits 0, leaving every file as it is."""
