"""What a run needs is checked before it starts: a configuration that cannot run on this
machine is bad input (exit 2), saying how much it needs and the limit."""

from __future__ import annotations

import pytest

from contactlab import limits
from contactlab.errors import InputError


def test_memory_and_steps_limits(monkeypatch):
    monkeypatch.setattr(limits, "available_memory_bytes", lambda: 10 * 2**30)
    limits.check_memory(7 * 2**30, "a run", "a.b")  # within 80 % of 10 GiB
    with pytest.raises(InputError, match=r"a\.b: a run needs about 9 GiB of memory; this machine has 10 GiB"):
        limits.check_memory(9 * 2**30, "a run", "a.b")
    limits.check_steps(1e9, "the protocol", "run.dt")
    for steps in (1e11, float("inf"), float("nan")):
        with pytest.raises(InputError, match="run.dt"):
            limits.check_steps(steps, "the protocol", "run.dt")


def test_the_machine_reports_its_memory():
    avail = limits.available_memory_bytes()
    assert avail is None or avail > 2**20


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("slide", "--set", 'lattice.geometry="block"', "--set", "lattice.nx=8192", "--set", "lattice.ny=8192",
          "--set", "lattice.nz=4096"), "GiB of memory"),
        (("slide", "--set", "run.dt=1e-300"), "steps"),
        (("slide", "--set", "protocol.velocity=1e-300"), "steps"),
        (("indent", "--set", "time.dt=1e-12"), "time.dt"),
    ],
)  # fmt: skip
def test_runs_that_cannot_run_here_are_refused_before_they_start(cli, tmp_path, args, needle):
    out = tmp_path / "o"
    res = cli(*args, "--out", out, "--quiet")
    assert res.returncode == 2, res.stderr
    assert needle in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert not out.exists()
