"""The ``contactlab`` command: the core's ``demo`` and ``bench`` and the subcommands each package
registers (:mod:`contactlab.registry`).

Shared behaviour lives here: ``--quiet``, ``-v``, ``--out DIR`` (refuses a non-empty directory
unless ``--force``), ``--figure-format`` (commands that write figures), ``CONFIG`` and
``--set section.key=value`` for commands with a schema,
``config.toml`` and ``run.json`` in every run directory, and the exit codes
0 ok, 1 failure during the run (partial results kept), 2 bad input.
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import logging
import os
import sys
import time
import traceback
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

import contactlab
from contactlab.commands import Command, Context
from contactlab.config import Config
from contactlab.errors import InputError, NothingToDo, RunFailure
from contactlab.progress import configure, library_warnings_to, numba_compile_time
from contactlab.registry import registered_commands
from contactlab.rundir import RunDir
from contactlab.session import RunSession, outcome, terminate_like_interrupt

log = logging.getLogger("contactlab")


def available_commands() -> list[Command]:
    """The core's commands (demo, bench), then every registered package's."""
    from contactlab.bench import BENCH_COMMAND
    from contactlab.demo import DEMO_COMMAND, SAMPLES_COMMAND

    return [DEMO_COMMAND, SAMPLES_COMMAND, BENCH_COMMAND, *registered_commands()]


def _common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quiet", action="store_true", help="no progress bars, warnings only")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more messages (debug)")


class _OneLineParser(argparse.ArgumentParser):
    """argparse, but a wrong argument is refused in one line (exit 2), like every other bad input;
    the usage is what ``--help`` is for."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} ({self.prog} --help lists the arguments)\n")


def _figure_formats(text: str) -> tuple[str, ...]:
    """``--figure-format``'s value, checked (argparse refuses it in one line, exit 2)."""
    from contactlab.figures import parse_formats

    try:
        return parse_formats(text)
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc).split(": ", 1)[-1]) from None


def build_parser(commands: Sequence[Command]) -> argparse.ArgumentParser:
    parser = _OneLineParser(
        prog="contactlab",
        description="Adhesive and frictional contact: experiment analysis, lattice and FE simulators.",
    )
    parser.add_argument("--version", action="version", version=f"contactlab {contactlab.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    with_schema = {c.name: c for c in commands if c.schema is not None}

    cfg = sub.add_parser("config", help="print a full default configuration as commented TOML")
    cfg.add_argument("which", choices=sorted(with_schema), help="which configuration")
    _common(cfg)

    for c in commands:
        epilog = c.schema().help_text() if c.schema is not None else None
        p = sub.add_parser(
            c.name,
            help=c.help,
            description=c.description or c.help,
            epilog=epilog,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        if c.schema is not None:
            p.add_argument("config", nargs="?", metavar="CONFIG", help="TOML configuration file (defaults if omitted)")
            p.add_argument(
                "--set",
                action="append",
                default=[],
                metavar="SECTION.KEY=VALUE",
                help="override one key (repeatable); the value is read as TOML",
            )
        if c.writes:
            p.add_argument("--out", required=True, metavar="DIR", help="output directory")
            p.add_argument("--force", action="store_true", help="write into a non-empty output directory")
        if c.figures:
            p.add_argument(
                "--figure-format",
                type=_figure_formats,
                default=None,
                metavar="FMT[,FMT...]",
                help="the figures' formats, any of png, svg, pdf, comma-separated (default png); "
                "each figure is written once per format beside the others",
            )
        if c.add_arguments is not None:
            c.add_arguments(p)
        _common(p)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    commands = available_commands()
    parser = build_parser(commands)
    args = parser.parse_args(argv)
    configure(quiet=getattr(args, "quiet", False), verbose=getattr(args, "verbose", 0))
    if args.command is None:
        parser.print_help()
        return 0
    if args.command == "config":
        schema = next(c.schema for c in commands if c.name == args.which and c.schema)()
        sys.stdout.write(schema.to_toml())
        return 0
    command = next(c for c in commands if c.name == args.command)
    if getattr(args, "figure_format", None):  # here and in every child process the run starts
        from contactlab.figures import set_formats

        set_formats(args.figure_format)
    return execute(command, args, argv)


def _load_config(command: Command, args: argparse.Namespace) -> Config | None:
    """The run's configuration: CONFIG and --set over the defaults, or with ``--resume DIR`` the
    saved run's own (CONFIG and --set refused there: the saved run decides every key)."""
    if command.schema is None:
        return None
    resume = getattr(args, "resume", None)
    if resume and command.resumed_config is not None:
        given = (["CONFIG"] if args.config else []) + (["--set"] if args.set else [])
        if given:
            raise InputError(
                f"--resume {resume}: continues the saved run with its own configuration ({resume}/config.toml); "
                f"{' and '.join(given)} cannot change it (start a new run without --resume instead)"
            )
        return command.resumed_config(Path(resume))
    return command.schema().load(args.config, args.set)


def command_inputs(command: Command, args: argparse.Namespace) -> list[tuple[str, str]]:
    """The input paths of this invocation, each with the name the user gave it by: CONFIG and the
    command's declared inputs (a repeatable option gives each of its paths)."""
    found: list[tuple[str, str]] = []
    if getattr(args, "config", None):
        found.append(("CONFIG", args.config))
    for dest, label in command.inputs:
        value = getattr(args, dest, None)
        for v in value if isinstance(value, list | tuple) else [value]:
            if v:
                found.append((label, str(v)))
    return found


def execute(command: Command, args: argparse.Namespace, argv: list[str]) -> int:
    """Load the config, check the inputs, run the command in its :class:`RunSession`, map the
    outcome to an exit code and one line on stderr.

    Bad input (InputError) is refused before the run directory is touched: the configuration,
    --out against the inputs, the command's ``prepare`` (its inputs), then the directory. A
    failure during the run keeps what was computed; SIGINT and SIGTERM alike record the signal
    in run.json and say where the run stopped. No traceback reaches the user for a failure they
    caused; an internal error prints one line, and its traceback with -v.
    """
    session: RunSession | None = None
    try:
        config = _load_config(command, args)
        if command.writes:
            continues = command.continues is not None and command.continues(args, config)
            session = RunSession(
                command.name, args.out, config=config, argv=argv, force=args.force, continues=continues,
                inputs=command_inputs(command, args),
            )  # fmt: skip
        t_prepare = time.perf_counter()
        prepared = command.prepare(args, config) if command.prepare is not None else None
        if session is None:
            with terminate_like_interrupt(), library_warnings_to(None), numba_compile_time():
                ctx = Context(args=args, config=config, run_dir=None, quiet=args.quiet, prepared=prepared)
                code = command.run(ctx) or 0
            return code
        if command.prepare is not None:
            session.stages["inputs"] = time.perf_counter() - t_prepare
        with session as run_dir:
            ctx = Context(args=args, config=config, run_dir=run_dir, quiet=args.quiet, prepared=prepared)
            session.code = command.run(ctx) or 0
        return session.code
    except NothingToDo as exc:
        print(f"contactlab {command.name}: {exc}")
        return 0
    except BaseException as exc:
        if isinstance(exc, SystemExit | GeneratorExit):
            raise
        return _report(command, exc, session.rundir if session is not None else None, getattr(args, "verbose", 0))


def _report(command: Command, exc: BaseException, run_dir: RunDir | None, verbose: int) -> int:
    """One line on stderr for a run that ended with ``exc`` (and where its results are); its exit code."""
    code, message = outcome(exc)
    name = command.name
    if isinstance(exc, InputError):
        print(f"contactlab {name}: error: {message}", file=sys.stderr)
        return code
    if isinstance(exc, RunFailure | KeyboardInterrupt):
        print(f"contactlab {name}: " + (message if code > 2 else f"run failed: {message}"), file=sys.stderr)
    else:
        if verbose:
            traceback.print_exception(exc)
        print(f"contactlab {name}: run failed: {message} (internal error; -v shows where)", file=sys.stderr)
    if run_dir is not None:
        print(f"contactlab {name}: results so far are in {run_dir.path}", file=sys.stderr)
    return code


def entry_point() -> None:
    """The console script: :func:`main`, then the end of the process without the interpreter's
    teardown, which frees every module's objects one by one (numba's and LLVM's compiled code,
    matplotlib, pandas: 0.25 s a user waits for after a small run). Everything is written by
    then; the exit handlers (temporary files, child processes) still run and the streams are
    flushed."""
    code = main()
    logging.shutdown()
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(code)
