"""contactlab.forked: a run's independent jobs (its figures) in forked children."""

from __future__ import annotations

import os

import pytest

from contactlab import forked
from contactlab.errors import RunFailure


def _writer(path, text):
    return lambda: path.write_text(text + str(os.getpid()))


@pytest.mark.parametrize("fork", ["1", "0"])
def test_every_job_runs_to_its_end(tmp_path, monkeypatch, fork):
    monkeypatch.setenv("CONTACTLAB_FORK", fork)
    jobs = [(f"f{i}", _writer(tmp_path / f"f{i}.txt", f"job {i} in ")) for i in range(5)]
    forked.run_all(jobs, workers=2)
    pids = {int((tmp_path / f"f{i}.txt").read_text().split(" in ")[1]) for i in range(5)}
    if fork == "1" and forked.can_fork():
        assert os.getpid() not in pids and len(pids) == 5, "each job in its own child"
    else:
        assert pids == {os.getpid()}


def test_a_failing_job_is_named_and_the_others_finish(tmp_path):
    def broken():
        raise ValueError("no data to draw")

    jobs = [("a.png", _writer(tmp_path / "a", "")), ("b.png", broken), ("c.png", _writer(tmp_path / "c", ""))]
    with pytest.raises(RunFailure, match=r"b\.png \(ValueError: no data to draw\)"):
        forked.run_all(jobs, workers=2)
    assert (tmp_path / "a").is_file() and (tmp_path / "c").is_file()


def test_a_child_that_dies_is_reported(tmp_path):
    if not forked.can_fork():
        pytest.skip("no fork on this platform: jobs run in the calling process")
    jobs = [("dies", lambda: os._exit(3)), ("ok", _writer(tmp_path / "ok", ""))]
    with pytest.raises(RunFailure, match="dies"):
        forked.run_all(jobs, workers=2)
    assert (tmp_path / "ok").is_file()


@pytest.mark.parametrize("fork", ["1", "0"])
def test_each_job_hands_back_its_result_as_it_ends(monkeypatch, fork):
    import time

    monkeypatch.setenv("CONTACTLAB_FORK", fork)

    def slow():
        time.sleep(0.5)
        return ["slow.png"]

    done = list(forked.run_each([("slow", slow), ("fast", lambda: {"n": 2})], workers=2))
    assert sorted(done, key=lambda d: d[0]) == [("fast", {"n": 2}, None), ("slow", ["slow.png"], None)]
    if fork == "1" and forked.can_fork():
        assert [name for name, _, _ in done] == ["fast", "slow"], "in the order they end"


def test_parallel_kernels_do_not_fork_once_numbas_openmp_pool_runs(tmp_path):
    """A child of a process whose GNU OpenMP pool started kills itself at its first parallel
    kernel; such jobs then run in the calling process (checked in a fresh process)."""
    import subprocess
    import sys

    code = (
        "import numba, os\n"
        "from contactlab import forked\n"
        "before = forked.can_fork(parallel_kernels=True)\n"
        "numba.get_num_threads()\n"
        "layer = numba.threading_layer()\n"
        "after = forked.can_fork(parallel_kernels=True)\n"
        "print(before, layer, after, forked.can_fork())\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    if not forked.can_fork():
        pytest.skip("no fork on this platform")
    assert out[0] == "True" and out[3] == "True"
    assert out[2] == ("False" if out[1] == "omp" else "True")


@pytest.mark.parametrize("fork", ["1", "0"])
def test_meanwhile_runs_once_here_beside_the_jobs(tmp_path, monkeypatch, fork):
    monkeypatch.setenv("CONTACTLAB_FORK", fork)
    calls = []
    jobs = [(f"f{i}", _writer(tmp_path / f"f{i}.txt", "")) for i in range(3)]
    forked.run_all(jobs, workers=2, meanwhile=lambda: calls.append(os.getpid()))
    assert calls == [os.getpid()] and all((tmp_path / f"f{i}.txt").is_file() for i in range(3))

    def broken():
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        forked.run_all(jobs, workers=2, meanwhile=broken)


def _pid_and_modules(name: str) -> tuple[int, bool]:
    import sys

    return os.getpid(), name in sys.modules


def _fails() -> None:
    raise ValueError("no data to draw")


def _dies_in_a_child(parent: int) -> str:
    if os.getpid() != parent:
        os._exit(3)
    return "drawn here"


@pytest.mark.parametrize("fork", ["1", "0"])
def test_standby_runs_the_call_in_its_child_with_the_modules_imported(monkeypatch, fork):
    monkeypatch.setenv("CONTACTLAB_FORK", fork)
    with forked.Standby(("xml.dom.minidom",)) as standby:
        standby.submit(_pid_and_modules, "xml.dom.minidom")
        pid, imported = standby.result()
    if fork == "1" and forked.can_fork():
        assert pid != os.getpid() and imported, "in the child, which imported the module while waiting"
    else:
        assert pid == os.getpid()


def test_standby_names_a_failing_call():
    with forked.Standby(()) as standby:
        standby.submit(_fails)
        with pytest.raises(RunFailure, match=r"_fails failed: ValueError: no data to draw"):
            standby.result()


def test_standby_runs_the_call_here_when_its_child_is_gone():
    if not forked.can_fork():
        pytest.skip("no fork on this platform")
    with forked.Standby(()) as standby:
        standby.submit(_dies_in_a_child, os.getpid())  # killed, out of memory: the call is made here
        assert standby.result() == "drawn here"


def test_standby_left_without_a_call_ends_its_child():
    if not forked.can_fork():
        pytest.skip("no fork on this platform")
    standby = forked.Standby(())
    proc = standby._proc
    with standby:
        pass
    assert proc.exitcode == 0, "the child read the end of its pipe and ended"
    with pytest.raises(ValueError):  # interrupted: leaving with an exception does not wait
        with forked.Standby(()) as other:
            raise ValueError("a signal in the run")
    assert other._proc is None


def _writes(path: str, text: str) -> None:
    with open(path, "w") as f:
        f.write(f"{text} {os.getpid()}")


@pytest.mark.parametrize("fork", ["1", "0"])
def test_standby_starts_early_jobs_and_its_call_waits_for_them(monkeypatch, tmp_path, fork):
    monkeypatch.setenv("CONTACTLAB_FORK", fork)
    with forked.Standby(()) as standby:
        standby.submit_early(_writes, str(tmp_path / "a"), "first")
        standby.submit_early(_writes, str(tmp_path / "b"), "second")
        standby.submit(_pid_and_modules, "os")
        pid, _ = standby.result()
        # the call's value comes once the early jobs have written their files
        a, b = (tmp_path / "a").read_text().split(), (tmp_path / "b").read_text().split()
    assert (a[0], b[0]) == ("first", "second")
    if fork == "1" and forked.can_fork():
        assert len({a[1], b[1], str(pid), str(os.getpid())}) == 4, "each early job in a child of the standby's"
    else:
        assert a[1] == b[1] == str(os.getpid())
    with pytest.raises(RuntimeError, match="after submit"):
        standby.submit_early(_fails)


def test_standby_names_a_failing_early_job():
    with forked.Standby(()) as standby:
        standby.submit_early(_fails)
        standby.submit(_pid_and_modules, "os")
        with pytest.raises(RunFailure, match=r"_fails failed: ValueError: no data to draw"):
            standby.result()
