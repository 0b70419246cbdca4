"""adhesion: a mass-spring Langevin lattice slid on by an adhesive rigid ball (lattice seed, section 2.2).

Public API::

    from adhesion import SLIDE, schema, default_config, run_slide, mu_infinity, demo
    cfg = default_config().replace({"protocol.indentation": 0.5})
    res = run_slide(cfg)                # SlideResult, in memory
    res.timeseries                      # DataFrame: t, phase, X, Y, Z, Fx, Fy, FN, A, A_adh, tau, mu, ...
    res.summary["mu_stationary"]        # = mu_infinity(res.timeseries)
    res.save("out/")                    # config.toml, run.json, timeseries.csv, snapshots.npz, waves.npz, ...
    res.probe["vx"]                     # (rows, nx) surface v_x on the central line y = (ny-1)/2

    import contactlab
    res = contactlab.execute(SLIDE, cfg, "out/")   # the run directory exactly as `contactlab slide` writes it

Lattice units a = k1 = m = 1, time 1/gamma; see :mod:`adhesion.config` for every key.
"""

from __future__ import annotations

from adhesion.config import defaults as default_config
from adhesion.config import schema
from adhesion.demo import demo, demo_config
from adhesion.result import SlideResult, mu_infinity, slide_result
from adhesion.simulation import SLIDE, run_slide

__all__ = [
    "SLIDE",
    "SlideResult",
    "default_config",
    "demo",
    "demo_config",
    "mu_infinity",
    "run_slide",
    "schema",
    "slide_result",
]
