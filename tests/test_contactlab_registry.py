"""The app layer: the core finds every package's commands, demo stages and bench targets through
entry points, never by naming a package, and a broken package does not take the command down."""

from __future__ import annotations

import subprocess
import sys

import pytest

from contactlab import registry
from contactlab.commands import BenchTarget, Command, DemoStage, Registration

PACKAGES = {"adhesion", "analysis", "compare", "fem_indent", "sweep"}


def test_each_package_registers_its_commands_stages_and_bench():
    regs = {r.package: r for r in registry.registrations()}
    assert set(regs) == PACKAGES
    assert {c.name for c in regs["analysis"].commands} == {"frames", "curves"}
    assert {c.name for c in regs["adhesion"].commands} == {"slide"}
    assert {c.name for c in regs["fem_indent"].commands} == {"indent", "fit"}
    assert {c.name for c in regs["sweep"].commands} == {"sweep", "study"}  # the FE studies run as sweeps
    assert {c.name for c in regs["compare"].commands} == {"compare"}
    assert [s.name for s in registry.demo_stages()] == ["experiment", "slide", "indent", "fit", "compare"]
    assert set(registry.bench_targets()) == {"lattice", "fem", "frames", "sweep", "compare"}


def test_the_core_imports_no_package_until_it_loads_the_registrations():
    code = (
        "import sys, contactlab.cli, contactlab.demo, contactlab.bench, contactlab.report;"
        "print(sorted({m.split('.')[0] for m in sys.modules}"
        " & {'adhesion', 'analysis', 'compare', 'fem_indent', 'sweep'}))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_help_imports_no_kernels():
    code = (
        "import sys; from contactlab.cli import main\n"
        "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
        "print(sorted({m.split('.')[0] for m in sys.modules} & {'numba', 'matplotlib', 'cv2', 'scipy'}))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"


class _FakeEntryPoint:
    def __init__(self, name: str, load):
        self.name, self.value, self.load = name, f"{name}:REGISTRATION", load


def _boom():
    raise ImportError("no module named boom")


def _patch(monkeypatch, eps):
    monkeypatch.setattr(registry, "entry_points", lambda group: eps)
    registry.registrations.cache_clear()


@pytest.fixture(autouse=True)
def _fresh_cache():
    registry.registrations.cache_clear()
    yield
    registry.registrations.cache_clear()


def test_a_broken_package_is_left_out_with_a_warning(monkeypatch, caplog):
    good = Registration("good", commands=(Command("hello", "says hello", lambda ctx: 0, writes=False),))
    _patch(monkeypatch, [_FakeEntryPoint("broken", _boom), _FakeEntryPoint("good", lambda: good)])
    assert [r.package for r in registry.registrations()] == ["good"]
    assert "broken" in caplog.text and "no module named boom" in caplog.text


def test_two_packages_registering_one_name_is_an_error(monkeypatch):
    one = Registration("one", bench_targets=(BenchTarget("x", "", lambda quick: {}),))
    two = Registration("two", bench_targets=(BenchTarget("x", "", lambda quick: {}),))
    _patch(monkeypatch, [_FakeEntryPoint("one", lambda: one), _FakeEntryPoint("two", lambda: two)])
    with pytest.raises(RuntimeError, match="bench target 'x'"):
        registry.bench_targets()


def test_demo_stages_run_in_their_order(monkeypatch):
    late = Registration("late", demo_stages=(DemoStage("b", "B", lambda d, q: [], "s.json", order=50),))
    early = Registration("early", demo_stages=(DemoStage("a", "A", lambda d, q: [], "s.json", order=5),))
    _patch(monkeypatch, [_FakeEntryPoint("late", lambda: late), _FakeEntryPoint("early", lambda: early)])
    assert [s.name for s in registry.demo_stages()] == ["a", "b"]


def test_entry_points_name_registrations():
    """Each entry point of the group loads a Registration. (Its class is importlib.metadata's, or
    importlib_metadata's once a library in the process (dask) has installed that backport's finder:
    a run of `contactlab sweep` in the test process does.)"""
    eps = [ep for ep in registry.entry_points(group=registry.ENTRY_POINT_GROUP)]
    assert {ep.name for ep in eps} == PACKAGES
    assert all(ep.group == registry.ENTRY_POINT_GROUP for ep in eps)
    assert all(isinstance(ep.load(), Registration) for ep in eps)
