"""``contactlab bench lattice``: node-steps per second of the fused kernel and the bandwidth bound.

- ``central_node_steps_per_s`` / ``componentwise_node_steps_per_s``: the 128 x 128 x 32 block,
  float64, all cores (numba threads), damping on, no ball. The componentwise block steps two at a
  time (:func:`adhesion.kernels.pairs._pair_band`) where its state is over twice the last-level cache
  (:func:`adhesion.machine.pairs_pay`); ``componentwise_one_step_node_steps_per_s`` and
  ``componentwise_two_step_node_steps_per_s`` are the same block with either sweep, measured
  alongside.
- ``layer_with_ball_node_steps_per_s``: the 512 x 512 layer while the ball slides (default
  interaction parameters, d = 1), including the per-sample observables.
- ``memory_bandwidth_GBps``: a measured parallel triad (a = b + s c, counted as 24 bytes per
  element like STREAM), and ``bound_node_steps_per_s`` = bandwidth / ``bytes_per_node_step``:
  the componentwise sweep streams 13 words per node (u, v and the diagonal stiffness read;
  u', v' written: ping-pong) = 104 bytes in float64 (52 in float32); the neighbours' u come
  from cache. Counted with the write-allocate reads that both the triad (32 bytes moved per
  element) and the sweep (6 more words: 152 bytes) really cause, the bound is
  ``bound_rfo_node_steps_per_s``. Two steps a sweep read u, v and the diagonal and write
  u', v' once for two steps (the middle step stays in cache): ``pair_bytes_per_node_step`` = 76
  with the write-allocate reads, and ``bound_pair_rfo_node_steps_per_s`` the bound it implies.
  The central block streams 14 words
  (``central_bytes_per_node_step`` = 112: u, v, the weights and the diagonal read, u', v'
  written; the nine tensions of a node stay in a cache-sized tile of its band of rows), so its
  bound is ``bound_central_node_steps_per_s``; it computes nine square roots a node and runs
  well below that bound.
- The 128 x 128 x 32 block's state (u, v twice, the diagonal: about 60 MB in float64) may fit in
  the machine's last-level cache, and then it can run above the DRAM bound (an AMD EPYC here has
  32 MB, an earlier host more): ``cache_bandwidth_GBps``
  is the triad over arrays of the same total size (3 x 2 M elements) and
  ``bound_cache_node_steps_per_s`` the componentwise bound it implies.

Each figure is the median of ``repeats`` timings (the machine is shared; say so when quoting).
"""

from __future__ import annotations

import statistics
import time

import numba as nb
import numpy as np

from adhesion.config import schema


@nb.njit(parallel=True, cache=True)
def _triad(a, b, c, s):
    for i in nb.prange(a.size):
        a[i] = b[i] + s * c[i]


def memory_bandwidth(n: int = 20_000_000, repeats: int = 5) -> float:
    """Sustained bytes/s of a parallel triad over three float64 arrays (24 bytes per element)."""
    a = np.zeros(n)
    b = np.ones(n)
    c = np.ones(n)
    _triad(a, b, c, 0.5)
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        _triad(a, b, c, 0.5)
        ts.append(time.perf_counter() - t)
    return 24.0 * n / statistics.median(ts)


def _block_rate(
    springs: str, nx: int, nz: int, steps: int, repeats: int, precision: str = "float64", pairs: bool | None = None
) -> float:
    # numba kernels: 0.15-0.4 s to import, not wanted by `import adhesion.bench`
    from adhesion import kernels as K
    from adhesion import simulate as S
    from adhesion.machine import pair_rings
    from adhesion.model import build_model, initial_state

    cfg = schema().load(
        None,
        [
            "lattice.geometry='block'",
            f"lattice.nx={nx}",
            f"lattice.ny={nx}",
            f"lattice.nz={nz}",
            f"lattice.springs='{springs}'",
            "ball.radius=2.0",
            "protocol.indentation=0.0",
            "protocol.slide_distance=0",
            "lattice.thermostat='none'",
            f"run.precision='{precision}'",
        ],
    )
    m = build_model(cfg)
    if pairs is not None:
        m.ip[K.I_PAIRS] = int(pairs)
        if pairs:
            m.ring = pair_rings(m.grid, cfg.run.threads, m.dtype)
    st = initial_state(m)
    rng = np.random.default_rng(0)
    mob = m.kind.ravel() >= 2
    st.U[st.cur][:, mob] = 0.01 * rng.standard_normal((3, int(mob.sum())))
    ph = m.phases[0]
    S.advance(m, st, 2, ph, ball=False)
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        S.advance(m, st, steps, ph, ball=False)
        ts.append(time.perf_counter() - t)
    return m.grid.mobile_nodes * steps / statistics.median(ts)


def _layer_ball_rate(n: int, steps: int, repeats: int) -> float:
    # numba kernels: 0.15-0.4 s to import, not wanted by `import adhesion.bench`
    from adhesion import simulate as S
    from adhesion.model import build_model, initial_state

    cfg = schema().load(
        None,
        [
            f"lattice.nx={n}",
            f"lattice.ny={n}",
            "protocol.approach_time=5",
            "protocol.hold_time=0",
            "protocol.slide_distance=20",
            "run.snapshot_every=0",
            "protocol.indentation=1.0",
        ]
        + (["ball.radius=20"] if n < 200 else []),
    )
    m = build_model(cfg)
    st = initial_state(m)
    app = m.phases[0]
    S.advance(m, st, app.end, app)  # the approach, untimed
    slide = next(p for p in m.phases if p.name == "slide")
    se = cfg.run.sample_every
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        done = 0
        while done < steps:
            k = min(se, steps - done)
            S.advance(m, st, k, slide)
            S.observe(m, st, "slide")
            done += k
        ts.append(time.perf_counter() - t)
    return m.grid.mobile_nodes * steps / statistics.median(ts)


def run_bench(quick: bool = False) -> dict[str, float]:
    """The lattice benchmark figures (node-steps per second; see the module doc)."""
    if quick:
        nx, nz, steps, rep, n_layer, bw_n = 16, 4, 4, 2, 64, 1_000_000
    else:
        nx, nz, steps, rep, n_layer, bw_n = 128, 32, 60, 5, 512, 20_000_000
    out: dict[str, float] = {}
    out["central_node_steps_per_s"] = _block_rate("central", nx, nz, steps, rep)
    out["componentwise_node_steps_per_s"] = _block_rate("componentwise", nx, nz, steps, rep)
    out["componentwise_one_step_node_steps_per_s"] = _block_rate("componentwise", nx, nz, steps, rep, pairs=False)
    out["componentwise_two_step_node_steps_per_s"] = _block_rate("componentwise", nx, nz, steps, rep, pairs=True)
    out["layer_with_ball_node_steps_per_s"] = _layer_ball_rate(n_layer, 4 * steps, rep)
    out["central_float32_node_steps_per_s"] = _block_rate("central", nx, nz, steps, rep, "float32")
    out["componentwise_float32_node_steps_per_s"] = _block_rate("componentwise", nx, nz, steps, rep, "float32")
    bw = memory_bandwidth(bw_n, rep)
    out["memory_bandwidth_GBps"] = bw / 1e9
    out["bytes_per_node_step"] = 104.0
    out["bound_node_steps_per_s"] = bw / 104.0
    out["bound_rfo_node_steps_per_s"] = bw * (32.0 / 24.0) / 152.0
    out["pair_bytes_per_node_step"] = 76.0
    out["bound_pair_rfo_node_steps_per_s"] = bw * (32.0 / 24.0) / 76.0
    out["bound_float32_node_steps_per_s"] = bw / 52.0
    out["central_bytes_per_node_step"] = 112.0
    out["bound_central_node_steps_per_s"] = bw / 112.0
    cbw = memory_bandwidth(max(bw_n // 10, 1000), rep)
    out["cache_bandwidth_GBps"] = cbw / 1e9
    out["bound_cache_node_steps_per_s"] = cbw / 104.0
    out["threads"] = float(nb.get_num_threads())
    return out


if __name__ == "__main__":  # pragma: no cover
    import json

    print(json.dumps(run_bench(), indent=2))
