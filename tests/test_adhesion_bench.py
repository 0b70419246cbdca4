"""The lattice benchmark runs (tiny sizes), reports the contract's keys, and counts the bytes of
a componentwise node-step from the arrays the sweep streams."""

from __future__ import annotations

from conftest import adhesion_model

from adhesion.bench import run_bench
from adhesion.model import initial_state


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
    # the componentwise block's sweep reads a node's present u and v (U[cur], V[cur]: three
    # components each) and its diagonal stiffness and writes the new u and v (U[nxt], V[nxt]);
    # the neighbours' u come from cache. Counted here from the arrays of a float64 model.
    m = adhesion_model({"lattice.geometry": "block", "lattice.springs": "componentwise", "lattice.nz": 4})
    st = initial_state(m)
    words = 2 * st.U.shape[1] + 2 * st.V.shape[1] + (m.diag.size // m.grid.size)
    assert out["bytes_per_node_step"] == words * st.U.itemsize == 13 * 8
