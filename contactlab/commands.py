"""The protocol a package follows to add a subcommand to ``contactlab``.

Each package lists its subcommands in ``<package>/commands.py`` as ``COMMANDS: list[Command]``.
The console script (:mod:`analysis.cli`) adds the shared options, loads and validates the
configuration, prepares the run directory, saves ``config.toml``, writes ``run.json`` and maps
errors to exit codes, so a command's ``run`` only does its own work. Keep heavy imports
(numba kernels, matplotlib) inside ``run`` so that ``contactlab --help`` stays fast.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass

from contactlab.config import Config, Schema
from contactlab.rundir import RunDir


@dataclass
class Context:
    """What a command's ``run`` receives.

    args: the parsed arguments; config: the validated configuration (None when the command
    has no schema); run_dir: the output directory (None when the command does not write);
    quiet: progress bars off.
    """

    args: argparse.Namespace
    config: Config | None
    run_dir: RunDir | None
    quiet: bool


@dataclass(frozen=True)
class Command:
    """One subcommand.

    name, help: as shown by ``contactlab --help``.
    run: does the work; returns an exit code (None means 0); raises InputError (exit 2) or
      RunFailure (exit 1) after keeping what it computed.
    add_arguments: adds the command's own options to its parser.
    schema: returns the configuration schema; the command then takes an optional CONFIG file
      and ``--set section.key=value`` and ``contactlab config <name>`` prints its defaults.
    writes: the command takes ``--out DIR`` (required) and ``--force``.
    """

    name: str
    help: str
    run: Callable[[Context], int | None]
    add_arguments: Callable[[argparse.ArgumentParser], None] | None = None
    schema: Callable[[], Schema] | None = None
    writes: bool = True
    description: str = ""
