"""Find what the installed packages add to the ``contactlab`` command.

Each package names one :class:`~contactlab.commands.Registration` in the ``contactlab.packages``
entry-point group of its ``pyproject.toml``::

    [project.entry-points."contactlab.packages"]
    adhesion = "adhesion.registration:REGISTRATION"

Loading a registration imports only the package's light command modules (heavy imports live
inside the callables). A package whose registration fails to load is reported on stderr and left
out, so one broken package does not take the whole command down.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from functools import cache
from importlib.metadata import entry_points

from contactlab.commands import BenchTarget, Command, CommandSimulation, CompileProbe, DemoStage, Registration
from contactlab.protocol import Simulation

ENTRY_POINT_GROUP = "contactlab.packages"

log = logging.getLogger("contactlab")


@cache
def registrations() -> tuple[Registration, ...]:
    """Every package's registration, in entry-point name order."""
    found: list[Registration] = []
    for ep in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
        try:
            reg = ep.load()
        except Exception as exc:  # a broken package must not hide the others
            log.warning("contactlab: package %s left out: %s: %s", ep.name, type(exc).__name__, exc)
            continue
        if not isinstance(reg, Registration):
            log.warning("contactlab: package %s left out: %s is not a Registration", ep.name, ep.value)
            continue
        found.append(reg)
    return tuple(found)


def _unique(items: Sequence, what: str) -> list:
    seen: dict[str, object] = {}
    for item in items:
        if item.name in seen:
            raise RuntimeError(f"two packages register the {what} {item.name!r}")
        seen[item.name] = item
    return list(items)


def registered_commands() -> list[Command]:
    """The subcommands of every registered package."""
    return _unique([c for r in registrations() for c in r.commands], "command")


def demo_stages() -> list[DemoStage]:
    """The demo stages of every registered package, in their run order."""
    return sorted(_unique([s for r in registrations() for s in r.demo_stages], "demo stage"), key=lambda s: s.order)


def bench_targets() -> dict[str, BenchTarget]:
    """The bench targets of every registered package, by name."""
    return {b.name: b for b in _unique([b for r in registrations() for b in r.bench_targets], "bench target")}


def compile_probes() -> list[CompileProbe]:
    """The compile probes of every registered package."""
    return _unique([c for r in registrations() for c in r.compile_probes], "compile probe")


def simulation_named(command: str) -> Simulation:
    """The :class:`~contactlab.protocol.Simulation` the registered command ``command`` runs
    (``slide``, ``indent``; a sweepable command that names none is run as a
    :class:`~contactlab.commands.CommandSimulation`); KeyError when it runs none."""
    for c in registered_commands():
        if c.name == command and c.simulation is not None:
            return c.simulation()
        if c.name == command and c.sweepable and c.schema is not None:
            return CommandSimulation(c)
    raise KeyError(command)
