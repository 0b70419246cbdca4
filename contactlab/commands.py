"""The protocol a package follows to add to the ``contactlab`` command.

A package describes what it adds in one :class:`Registration`: its subcommands
(:class:`Command`), its stage of ``contactlab demo`` (:class:`DemoStage`) and its figures for
``contactlab bench`` (:class:`BenchTarget`). It names that object in the ``contactlab.packages``
entry-point group of ``pyproject.toml`` (:mod:`contactlab.registry` finds it), so the core never
names a package by import string.

The console script (:mod:`contactlab.cli`) adds the shared options, loads and validates the
configuration, prepares the run directory, saves ``config.toml``, writes ``run.json`` and maps
errors to exit codes, so a command's ``run`` only does its own work. Keep heavy imports
(numba kernels, matplotlib) inside the callables so that ``contactlab --help`` stays fast.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from contactlab.config import Config, Schema
from contactlab.protocol import Simulation
from contactlab.rundir import RunDir


@dataclass
class Context:
    """What a command's ``run`` receives.

    args: the parsed arguments; config: the validated configuration (None when the command
    has no schema); run_dir: the output directory (None when the command does not write);
    quiet: progress bars off; prepared: what the command's ``prepare`` returned (None without one).
    """

    args: argparse.Namespace
    config: Config | None
    run_dir: RunDir | None
    quiet: bool
    prepared: Any = None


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
    sweepable: one run is the command on a configuration alone (CONFIG, ``--set``, ``--out``),
      so ``contactlab sweep`` can run grids of it.
    prepare(args, config): reads and checks the inputs before the run directory is touched, so
      that bad input (InputError) leaves an existing directory as it was; its return value
      reaches ``run`` as ``ctx.prepared``.
    resumed_config(dir): for a command with ``--resume DIR``: the configuration of the run saved
      in DIR (InputError when DIR holds none that can go on). The run then uses it; CONFIG and
      ``--set`` are refused with ``--resume`` (the saved run decides every key).
    continues(args, config): True when the run already in ``--out`` is the one this run goes on
      with (``slide --resume DIR --out DIR``; a study rerun with the same configuration): then
      ``--force`` keeps its files instead of clearing the directory.
    simulation: returns the :class:`~contactlab.protocol.Simulation` the command runs (a sweepable
      command's: the sweep runs its points through :func:`contactlab.session.execute`).
    inputs: the (argument's dest, the name the user knows it by) pairs of the command's input
      paths (``("forces", "--forces")``); ``--out`` may not equal, contain or lie inside any of
      them, nor CONFIG (``contactlab.outdir.refuse_inputs_inside``). A list value is each path.
    figures: the command writes figures: it takes the shared ``--figure-format png,svg,pdf``
      (:mod:`contactlab.figures`; default png).
    summary_keys: for a sweepable command, every figure its run writes into its summary
      (``summary.json``'s keys, or ``summary.csv``'s columns), so that ``contactlab sweep`` checks
      a SPEC's ``[collect] keys`` against them before anything runs; None: not declared, not checked.
    """

    name: str
    help: str
    run: Callable[[Context], int | None]
    add_arguments: Callable[[argparse.ArgumentParser], None] | None = None
    schema: Callable[[], Schema] | None = None
    writes: bool = True
    description: str = ""
    sweepable: bool = False
    prepare: Callable[[argparse.Namespace, Config | None], Any] | None = None
    resumed_config: Callable[[Path], Config] | None = None
    continues: Callable[[argparse.Namespace, Config | None], bool] | None = None
    inputs: Sequence[tuple[str, str]] = ()
    simulation: Callable[[], Simulation] | None = None
    summary_keys: Sequence[str] | None = None
    figures: bool = False


@dataclass
class ReportTable:
    """One table of ``report.html``: every number's unit in its header or its row's name.

    title: what the table holds; columns: the header (the first names the rows' quantity, each
    other its column, with a unit where the whole column has one); rows: the row's name (with
    its unit) then one cell per other column, already formatted; kind: ``physics`` or
    ``performance`` (counters of the run, shown apart); note: a sentence under the table.
    """

    title: str
    columns: list[str]
    rows: list[list[str]]
    kind: str = "physics"
    note: str = ""


def cell(v: Any, digits: int = 4, scale: float = 1.0) -> str:
    """A number for a report table: ``digits`` significant digits (times ``scale``), ``-`` for a
    missing or undefined one, ``yes``/``no`` for a bool, a list joined by commas."""
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int | float):
        x = float(v) * scale
        return f"{x:.{digits}g}" if x == x and abs(x) != float("inf") else "-"
    if isinstance(v, list | tuple):
        return ", ".join(cell(x, digits, scale) for x in v) or "-"
    return str(v)


@dataclass
class ReportSection:
    """What a demo stage says in ``report.html`` beyond its status: its tables, a caption per
    figure (by file name: what it shows) and notes (paragraphs: what a number means, what
    cannot match)."""

    tables: list[ReportTable] = field(default_factory=list)
    captions: dict[str, str] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class DemoStage:
    """One stage of ``contactlab demo``.

    name: the stage's directory and ``--only`` choice; title: its heading in ``report.html``;
    run(stage_dir, quiet): writes the stage's outputs into stage_dir and returns the PNG figures
    to show; summary: the file in stage_dir whose headline numbers go into the report (JSON, or
    CSV: its last row) where there is no ``describe``; order: stages run in increasing order;
    describe(stage_dir): the stage's :class:`ReportSection` (named quantities with units,
    physics apart from performance, figure captions), read from what ``run`` wrote.
    """

    name: str
    title: str
    run: Callable[[Path, bool], Sequence[Path]]
    summary: str
    order: int
    describe: Callable[[Path], ReportSection] | None = None


@dataclass(frozen=True)
class BenchTarget:
    """One ``contactlab bench NAME``.

    run(quick): measures and returns the figures (name -> value); quick: tiny sizes, to check
    that the benchmark runs, not a figure.
    """

    name: str
    help: str
    run: Callable[[bool], dict[str, float]]


@dataclass(frozen=True)
class CompileProbe:
    """Two runs of a package's command that ``contactlab bench compile`` times in fresh processes.

    cold(): the ``contactlab`` arguments (without ``--out``) of the run whose first-time cost is
    measured with an empty numba cache (its configuration's kernels, compiled from scratch);
    warm(): those of a small run timed end to end once the cache holds its kernels.
    """

    name: str
    cold: Callable[[], list[str]]
    warm: Callable[[], list[str]]


@dataclass(frozen=True)
class Registration:
    """What one package adds to the command: its subcommands, demo stages, bench targets and
    compile probes."""

    package: str
    commands: Sequence[Command] = ()
    demo_stages: Sequence[DemoStage] = ()
    bench_targets: Sequence[BenchTarget] = ()
    compile_probes: Sequence[CompileProbe] = ()


@dataclass
class CommandRun:
    """The Result of a command run through :class:`CommandSimulation`: its configuration, and the
    summary.json it wrote (empty if none)."""

    config: Config
    summary: dict[str, Any]
    tables: dict[str, Any]

    def save(self, rundir: str | Path) -> list[Path]:
        raise NotImplementedError("a command's run writes its own directory; run it again with --out instead")


@dataclass(frozen=True)
class CommandSimulation:
    """A sweepable :class:`Command` that names no ``simulation`` (a package's own) seen as one: its
    schema, and its ``run`` on a :class:`Context` of the configuration alone."""

    command: Command

    @property
    def name(self) -> str:
        return self.command.name

    def schema(self) -> Schema:
        assert self.command.schema is not None
        return self.command.schema()

    def run(self, config: Config, rundir: RunDir | None = None, *, quiet: bool = True) -> CommandRun:
        import json

        if rundir is None:
            raise ValueError(f"{self.name}: a command's run needs a run directory")
        args = argparse.Namespace(config=None, set=[], out=str(rundir.path), force=True, quiet=quiet, verbose=0)
        code = self.command.run(Context(args=args, config=config, run_dir=rundir, quiet=quiet)) or 0
        if code:
            from contactlab.errors import RunFailure

            raise RunFailure(f"{self.name}: exit code {code}")
        summary_json = rundir.path / "summary.json"
        summary = json.loads(summary_json.read_text()) if summary_json.is_file() else {}
        return CommandRun(config, summary, {})
