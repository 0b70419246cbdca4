"""The lattice benchmark runs (tiny sizes) and reports the contract's keys."""

from __future__ import annotations

import pytest

from adhesion.bench import run_bench


def test_run_bench_quick_reports_the_contract_keys():
    out = run_bench(quick=True)
    for k in (
        "central_node_steps_per_s",
        "componentwise_node_steps_per_s",
        "componentwise_one_step_node_steps_per_s",
        "componentwise_two_step_node_steps_per_s",
        "layer_with_ball_node_steps_per_s",
        "memory_bandwidth_GBps",
        "bound_node_steps_per_s",
    ):
        assert out[k] > 0, k
    # GB/s -> B/s does not round-trip exactly in floating point
    bound = out["memory_bandwidth_GBps"] * 1e9 / out["bytes_per_node_step"]
    assert out["bound_node_steps_per_s"] == pytest.approx(bound, rel=1e-12)
