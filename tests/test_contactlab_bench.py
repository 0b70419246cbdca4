"""`contactlab bench compile`: a cold run in a fresh process with an empty numba cache compiles
its kernels, and the warm run after it compiles none."""

from __future__ import annotations

from contactlab import bench
from contactlab.commands import CompileProbe

SHORT_INDENT = ["indent", "--set", "time.end=1", "--set", "time.output_times=[0, 1]"]


def test_cold_compiles_from_scratch_and_warm_loads_from_the_cache(monkeypatch):
    probe = CompileProbe("indent", lambda: list(SHORT_INDENT), lambda: list(SHORT_INDENT))
    monkeypatch.setattr(bench, "compile_probes", lambda: [probe])
    monkeypatch.setattr(bench, "WARM_REPEATS", 1)
    figures = bench.compile_figures()
    assert figures["indent_cold_functions"] >= 1, "an empty cache must compile the FE kernels"
    assert 0 < figures["indent_cold_compile_s"] < figures["indent_cold_wall_s"]
    assert figures["indent_warm_functions"] == 0, "the warm run must load every kernel from the cache"


def test_the_cold_runs_outputs_stage_is_reported_where_its_run_json_has_one(monkeypatch):
    probe = CompileProbe("slide", lambda: ["slide"], lambda: ["slide"])
    monkeypatch.setattr(bench, "compile_probes", lambda: [probe])
    monkeypatch.setattr(bench, "WARM_REPEATS", 1)
    info = {"numba_compile_s": 3.0, "numba_functions_compiled": 2, "stages": {"simulate": 4.0, "outputs": 1.5}}
    monkeypatch.setattr(bench, "_timed_run", lambda argv, out, env: (9.0, info))
    figures = bench.compile_figures()
    assert figures["slide_cold_outputs_s"] == 1.5
    assert figures["slide_cold_compile_s"] == 3.0


def test_every_package_registers_a_probe():
    from contactlab.registry import compile_probes

    assert {p.name for p in compile_probes()} == {"slide", "central_block", "indent", "frames"}
