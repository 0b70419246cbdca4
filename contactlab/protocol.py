"""What every simulator offers, so that the command, compare, the sweep, the studies and the demo
drive all of them the same way (:func:`contactlab.session.execute` runs one into a directory).

A :class:`Simulation` is a named schema and a ``run``; its :class:`Result` is the configuration,
a flat JSON summary, named tables and ``save``. The lattice's is ``adhesion.simulation.SLIDE``,
the FE's ``fem_indent.simulation.INDENT``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from contactlab.config import Config, Schema

if TYPE_CHECKING:
    from contactlab.rundir import RunDir


@runtime_checkable
class Result(Protocol):
    """One run's outcome.

    config: the configuration it ran with; summary: flat JSON (names -> numbers, strings, None);
    tables: named DataFrames (the CSV files of its run directory, by stem); save(rundir): writes
    the run directory as the command does (config.toml, run.json, the tables, the figures) and
    returns the figures written.
    """

    config: Config

    @property
    def summary(self) -> Mapping[str, Any]: ...

    @property
    def tables(self) -> Mapping[str, Any]: ...

    def save(self, rundir: str | Path) -> list[Path]: ...


@runtime_checkable
class Simulation(Protocol):
    """A simulator as the run protocol sees it.

    name: the ``contactlab`` command that runs it (``slide``, ``indent``); schema(): its
    configuration schema; run(config, rundir, **options): runs one configuration. With a
    :class:`~contactlab.rundir.RunDir` it writes its files there as it goes (what was computed
    before a failure or a signal is kept); with None it only computes. Raises RunFailure (exit 1),
    InputError (exit 2) or Interrupted like every command.
    """

    name: str

    def schema(self) -> Schema: ...

    def run(self, config: Config, rundir: RunDir | None = None, **options: Any) -> Result: ...
