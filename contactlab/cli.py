"""The ``contactlab`` command: the core's ``demo`` and ``bench`` and the subcommands each package
registers (:mod:`contactlab.registry`).

Shared behaviour lives here: ``--quiet``, ``-v``, ``--out DIR`` (refuses a non-empty directory
unless ``--force``), ``CONFIG`` and ``--set section.key=value`` for commands with a schema,
``config.toml`` and ``run.json`` in every run directory, and the exit codes
0 ok, 1 failure during the run (partial results kept), 2 bad input.
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import logging
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import NoReturn

import contactlab
from contactlab.commands import Command, Context
from contactlab.config import Config
from contactlab.errors import InputError, Interrupted, RunFailure
from contactlab.outdir import OutLock, lock_out_dir, prepare_out_dir, refuse_inputs_inside
from contactlab.progress import configure, library_warnings_to, numba_compile_time
from contactlab.registry import registered_commands
from contactlab.rundir import RunDir

log = logging.getLogger("contactlab")


def available_commands() -> list[Command]:
    """The core's commands (demo, bench), then every registered package's."""
    from contactlab.bench import BENCH_COMMAND
    from contactlab.demo import DEMO_COMMAND

    return [DEMO_COMMAND, BENCH_COMMAND, *registered_commands()]


def _common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quiet", action="store_true", help="no progress bars, warnings only")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more messages (debug)")


class _OneLineParser(argparse.ArgumentParser):
    """argparse, but a wrong argument is refused in one line (exit 2), like every other bad input;
    the usage is what ``--help`` is for."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} ({self.prog} --help lists the arguments)\n")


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
    return execute(command, args, argv)


@contextlib.contextmanager
def _terminate_like_interrupt() -> Iterator[None]:
    """SIGTERM unwinds the run as Ctrl-C does (raising Interrupted), so every command keeps its
    results on either signal. Only the main thread can take signals; elsewhere nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: object) -> None:
        raise Interrupted(signum)

    old = {s: signal.signal(s, handler) for s in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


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


#: the files every run directory has (besides run.json)
ALWAYS_WRITTEN = ("config.toml", "log.txt")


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


def _check_out_against_inputs(command: Command, args: argparse.Namespace, config: Config | None) -> None:
    """Refuse an --out that equals, contains or lies inside an input (but a run that goes on in its
    own directory, ``slide --resume DIR --out DIR``)."""
    continues = command.continues is not None and command.continues(args, config)
    refuse_inputs_inside(args.out, command_inputs(command, args), allow=[Path(args.out)] if continues else [])


def _open_out_dir(command: Command, args: argparse.Namespace, config: Config | None) -> OutLock:
    """Lock --out and clear what an earlier run there owned (--force); nothing is touched when any
    of it is refused."""
    continues = command.continues is not None and command.continues(args, config)
    lock = lock_out_dir(args.out)
    try:
        prepare_out_dir(args.out, force=args.force, continues=continues)
        if not continues:  # left after clearing an earlier run's files: the user's, never replaced
            for name in ALWAYS_WRITTEN:
                if (Path(args.out) / name).exists():
                    raise InputError(
                        f"--out {args.out}: holds a {name} that contactlab did not write, and every run writes "
                        f"one; move it or choose another directory"
                    )
    except InputError:
        lock.release(drop_if_created=True)
        raise
    return lock


def execute(command: Command, args: argparse.Namespace, argv: list[str]) -> int:
    """Load the config, prepare the run directory, run, record the outcome, map exit codes.

    Bad input (InputError) is refused before the run directory is touched: the configuration, then
    the command's ``prepare`` (its inputs), then the directory. A failure during the
    run keeps what was computed; SIGINT and SIGTERM alike record the signal in run.json and say
    where the run stopped. No traceback reaches the user for a failure they caused; an internal
    error prints one line, and its traceback with -v.
    """
    run_dir: RunDir | None = None
    lock: OutLock | None = None
    verbose = getattr(args, "verbose", 0)
    try:
        config = _load_config(command, args)
        if command.writes:
            _check_out_against_inputs(command, args, config)
        t_prepare = time.perf_counter()
        prepared = command.prepare(args, config) if command.prepare is not None else None
        t_prepare = time.perf_counter() - t_prepare
        if command.writes:
            lock = _open_out_dir(command, args, config)
            run_dir = RunDir(args.out, command=command.name, argv=argv)
            if command.prepare is not None:
                run_dir.info["stages"]["inputs"] = t_prepare
            if config is not None:
                run_dir.write_text("config.toml", config.to_toml())
        log_file = run_dir.path / "log.txt" if run_dir is not None else None
        with (
            _terminate_like_interrupt(),
            library_warnings_to(log_file) as warned,
            numba_compile_time() as compiled,
        ):
            ctx = Context(args=args, config=config, run_dir=run_dir, quiet=args.quiet, prepared=prepared)
            code = command.run(ctx) or 0
        if run_dir is not None:
            run_dir.record(
                numba_compile_s=compiled.seconds, numba_functions_compiled=compiled.functions, warnings=warned.count
            )
            if warned.count:
                log.warning("%d warnings from the libraries, in %s", warned.count, log_file)
        message = "ok" if code == 0 else f"exit code {code}"
    except InputError as exc:
        code, message = 2, str(exc)
        print(f"contactlab {command.name}: error: {message}", file=sys.stderr)
    except RunFailure as exc:
        code, message = 1, str(exc)
        print(f"contactlab {command.name}: run failed: {message}", file=sys.stderr)
        if run_dir is not None:
            print(f"contactlab {command.name}: results so far are in {run_dir.path}", file=sys.stderr)
    except KeyboardInterrupt as exc:
        signum = exc.signum if isinstance(exc, Interrupted) else signal.SIGINT
        name = signal.Signals(signum).name
        detail = str(exc) if str(exc) and str(exc) != name else ""
        code, message = 128 + int(signum), f"interrupted ({name})" + (f": {detail}" if detail else "")
        print(f"contactlab {command.name}: {message}", file=sys.stderr)
        if run_dir is not None:
            run_dir.record(signal=name)
            print(f"contactlab {command.name}: results so far are in {run_dir.path}", file=sys.stderr)
    except Exception as exc:  # an unexpected failure is still recorded in run.json
        code, message = 1, f"{type(exc).__name__}: {exc}"
        if verbose:
            traceback.print_exc()
        print(f"contactlab {command.name}: run failed: {message} (internal error; -v shows where)", file=sys.stderr)
    if run_dir is not None:
        try:
            run_dir.finish(code, message)
        except RunFailure as exc:  # run.json itself could not be written (a full disk)
            print(f"contactlab {command.name}: {exc}", file=sys.stderr)
            code = code or 1
    if lock is not None:
        lock.release()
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
