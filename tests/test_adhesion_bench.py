"""The lattice benchmark runs (tiny sizes) and reports the contract's keys."""

from __future__ import annotations

from adhesion.bench import run_bench


def test_run_bench_quick_reports_the_contract_keys():
    out = run_bench(quick=True)
    for k in (
        "central_node_steps_per_s",
        "componentwise_node_steps_per_s",
        "layer_with_ball_node_steps_per_s",
        "memory_bandwidth_GBps",
        "bound_node_steps_per_s",
    ):
        assert out[k] > 0, k
    assert out["bound_node_steps_per_s"] == out["memory_bandwidth_GBps"] * 1e9 / out["bytes_per_node_step"]
