"""The demo's lattice stage: a short representative sliding run."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from adhesion.config import defaults as default_config
from adhesion.simulation import SLIDE


def demo_config() -> Any:
    """The demo's short run: the default layer, smaller and shorter, a ball of half the default
    radius on 70 x 56 nodes sliding 12 a. It keeps the seed's phenomena: the shear stress tau of
    the stationary slide is the default ball's within a few per cent (tau0 is a property of the
    interface, not of the load or the contact's size) and mu = Fx/FN is positive."""
    return default_config().replace(
        {
            "lattice.nx": 70,
            "lattice.ny": 56,
            "ball.radius": 40.0,
            "protocol.slide_distance": 12.0,
            "protocol.hold_time": 5.0,
            "run.snapshot_every": 1000,
            "protocol.pull_off_height": 4.0,
        }
    )


def demo(out_dir: str | Path, quiet: bool = True) -> list[Path]:
    """A short representative sliding run into ``out_dir`` (a run directory, as ``contactlab slide``
    writes it, figures on and no movie); returns the PNG figures written."""
    # the run session with tqdm: 0.1 s to import, not wanted by `import adhesion`
    from contactlab.session import execute

    cfg = demo_config().replace({"run.figures": True, "run.movie": False})
    out = Path(out_dir)
    execute(SLIDE, cfg, out, force=True, argv=["slide", "(demo)"], quiet=quiet)
    return [p for p in (out / n for n in ("timeseries.png", "waves.png", "maps.png", "sequence.png")) if p.is_file()]
