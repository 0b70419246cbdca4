"""The forward model where the correspondence does not hold: a top layer of its own (elastic,
modulus E_layer) over the viscoelastic rubber. Two materials that relax differently make every
parameter set an FE run of its own, so a residual is an FE run and the Jacobian's columns are
independent FE runs, done side by side in forked children (one a core).

The FE runs in the contact's clock; a record's force at its time t is the run's at t - t_contact,
so a fitted contact time costs no run. Runs are kept by their material (E, E_layer, C_k, tau_k).
Units mm, N, s, MPa; F > 0 compressive.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace

import numpy as np

from fem_indent.fit.model import Setup, fe_config, run_fe
from fem_indent.fit.record import Protocol

#: the parameters that are the FE's material (the contact time and w are not)
MATERIAL = ("E", "E_layer", "C1", "tau1", "C2", "tau2", "C3", "tau3")


def _key(values: Mapping[str, float]) -> tuple[tuple[str, float], ...]:
    return tuple((k, float(values[k])) for k in MATERIAL if k in values)


def _one_run(setup: Setup, material: dict[str, float], protocol: Protocol) -> tuple[np.ndarray, np.ndarray]:
    run = run_fe(fe_config(setup, material, protocol))
    order = np.argsort(run.t_s, kind="stable")
    return run.t_s[order], run.force_N[order]


class DirectModel:
    """FE runs of ``setup`` (with its top layer) along ``protocol`` (its contact time is the
    record's; the FE's clock starts there), ``workers`` at a time; ``on_run`` is called after each
    run with the number done."""

    def __init__(
        self, setup: Setup, protocol: Protocol, workers: int = 2, on_run: Callable[[int], None] | None = None
    ) -> None:
        self.setup = setup
        self.protocol = replace(protocol, t_contact_s=0.0)
        self.workers = max(1, workers)
        self.on_run = on_run
        self.cache: dict[tuple[tuple[str, float], ...], tuple[np.ndarray, np.ndarray]] = {}

    def prefetch(self, sets: Sequence[Mapping[str, float]]) -> None:
        """Run the materials of ``sets`` not run yet, side by side."""
        from contactlab.errors import RunFailure
        from contactlab.forked import run_each

        todo = {}
        for v in sets:
            k = _key(v)
            if k not in self.cache:
                todo[k] = dict(k)
        jobs = [(str(i), lambda m=m: _one_run(self.setup, m, self.protocol)) for i, m in enumerate(todo.values())]
        keys = list(todo)
        for name, result, error in run_each(jobs, workers=self.workers, parallel_kernels=True):
            if error is not None:
                raise RunFailure(f"an FE run of the fit ({dict(keys[int(name)])}): {error.splitlines()[0]}")
            self.cache[keys[int(name)]] = result
            if self.on_run is not None:
                self.on_run(len(self.cache))

    def force(self, values: Mapping[str, float], t_s: np.ndarray, t_contact_s: float) -> np.ndarray:
        """The force (N) at the record's times t_s (s) of the material in ``values``, contact at
        t_contact_s (s): zero before it, linear between the FE's step ends."""
        self.prefetch([values])
        t_fe, F_fe = self.cache[_key(values)]
        tau = np.asarray(t_s, dtype=float) - t_contact_s
        return np.where(tau > 0, np.interp(tau, t_fe, F_fe), 0.0)
