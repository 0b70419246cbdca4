"""The physical model behind the bundled sample experiment (units: mm, N, s, MPa).

A rough steel ball (R = 22 mm) is pressed into soft rubber (E = 0.324 MPa, nu = 0.48) at
v = 1 um/s to depth d0, held, slid 5 mm in +x, slid back, and pulled off, as in section 2.1 of
the lattice seed. The contact radius follows JKR with a weak work of adhesion while loading
and a stronger one while unloading (the adhesion hysteresis the seed reports); under
displacement control the contact is lost at the JKR fixed-grips instability. During sliding
the friction force comes from :func:`analysis.synthetic.force_log`: an elastic-plastic element
capped at tau0 * A(t), with a higher strength before the first slip (the stiction spike); the
tangential load shrinks the area a little, and a small sawtooth in A gives stick-slip. Everything the analysis
should recover (tau0, phase times, the true area) is returned with the data.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from analysis.synthetic import force_log
from contactlab.theory import jkr_depth, jkr_force, jkr_pull_off_radius, mu_eq11, reduced_modulus


@dataclass(frozen=True)
class SampleExperiment:
    """Parameters of the sample experiment (mm, N, s, MPa; w in N/mm)."""

    radius: float = 22.0
    modulus: float = 0.324
    poisson: float = 0.48
    depth: float = 0.2  # d0
    velocity: float = 1e-3  # mm/s
    slide_distance: float = 5.0
    gap_before_contact: float = 0.05  # mm of approach before the ball touches
    hold_time: float = 100.0
    w_loading: float = 2e-5  # 0.02 J/m^2
    w_unloading: float = 5e-4  # 0.5 J/m^2
    tau0: float = 0.025  # MPa, stationary shear stress
    stiction: float = 0.35  # the shear strength before the first slip is tau0 (1 + stiction)
    stiction_decay: float = 120.0  # s, relaxation of the strength onto tau0 after the first slip
    shear_rise: float = 150.0  # s for the elastic tangential load to reach tau0 A (the shear stiffness)
    area_loss: float = 0.12  # fractional area reduction under tangential load
    shrink_time: float = 300.0  # s, time constant of that reduction
    stick_slip_period: float = 400.0  # s
    stick_slip_area: float = 0.03  # area jump at each slip, fraction of A
    force_noise: float = 2e-3  # N, standard deviation
    after_pull_off: float = 200.0  # s recorded after the contact is lost
    seed: int = 7

    @property
    def E_star(self) -> float:
        return reduced_modulus(self.modulus, self.poisson)


def _jkr_radius_at_depth(d: float, R: float, E_star: float, w: float, a_min: float) -> float:
    """Contact radius on the stable (fixed-grips) JKR branch at depth d; 0 if below it."""
    if jkr_depth(a_min, R, E_star, w) > d:
        return 0.0
    return brentq(lambda a: float(jkr_depth(a, R, E_star, w)) - d, a_min, 10 * np.sqrt(R * max(d, 0.0)) + 10.0)


def simulate(p: SampleExperiment | None = None) -> tuple[pd.DataFrame, dict]:
    """The experiment every second: true depth, position, contact radius, area and forces.

    Returns a DataFrame with ``t_s, phase, d_mm, x_mm, a_mm, area_mm2, Fx_N, Fy_N, Fz_N``
    (forces with the log's noise; Fz > 0 compressive, Fx > 0 resists sliding in +x) and the truth dict.
    """
    p = p or SampleExperiment()
    v, R, Es = p.velocity, p.radius, p.E_star
    t_contact = p.gap_before_contact / v
    t_indent_end = t_contact + p.depth / v
    t_slide = t_indent_end + p.hold_time
    t_return = t_slide + p.slide_distance / v
    t_pull = t_return + p.slide_distance / v
    a_lost = jkr_pull_off_radius(R, Es, p.w_unloading, control="displacement")
    d_lost = float(jkr_depth(a_lost, R, Es, p.w_unloading))
    t_lost = t_pull + (p.depth - d_lost) / v
    t = np.arange(0.0, np.ceil(t_lost + p.after_pull_off) + 1.0)

    d = np.where(t < t_contact, -(t_contact - t) * v, np.minimum((t - t_contact) * v, p.depth))
    d = np.where(t >= t_pull, p.depth - (t - t_pull) * v, d)
    x = np.clip((t - t_slide) * v, 0.0, p.slide_distance)
    x = np.where(t >= t_return, np.clip(p.slide_distance - (t - t_return) * v, 0.0, None), x)
    phase = np.select(
        [t < t_contact, t < t_indent_end, t < t_slide, t < t_return, t < t_pull],
        ["approach", "indentation", "hold", "slide", "return"],
        "pull_off",
    )

    a_loading_min = jkr_pull_off_radius(R, Es, p.w_loading, control="displacement")
    a = np.array([_jkr_radius_at_depth(di, R, Es, p.w_loading, a_loading_min) if di > 0 else 0.0 for di in d])
    a0 = _jkr_radius_at_depth(p.depth, R, Es, p.w_loading, a_loading_min)
    a[t >= t_indent_end] = a0
    fn = np.where(a > 0, jkr_force(a, R, Es, p.w_loading), 0.0)
    area = np.pi * a**2

    # sliding: tangential load shrinks the contact; steady sliding shows a stick-slip sawtooth
    sliding = (t >= t_slide) & (t < t_pull)
    s = np.where(t >= t_return, t - t_return, t - t_slide)
    shrink = 1.0 - p.area_loss * (1.0 - np.exp(-s / p.shrink_time))
    saw = 0.5 - np.mod(s, p.stick_slip_period) / p.stick_slip_period  # a jump up at each slip
    area = np.where(sliding, area * shrink * (1.0 + p.stick_slip_area * saw), area)
    fn = np.where(sliding, fn * (1.0 - 0.3 * (1.0 - shrink)), fn)

    # pull-off: the contact stays pinned until the unloading JKR branch (stronger w) takes over
    pull = t >= t_pull
    a_pinned = np.sqrt(area[np.searchsorted(t, t_pull) - 1] / np.pi)
    for i in np.flatnonzero(pull):
        a_jkr = _jkr_radius_at_depth(d[i], R, Es, p.w_unloading, a_lost) if d[i] >= d_lost else 0.0
        a[i] = min(a_pinned, a_jkr)
    area = np.where(pull, np.pi * a**2, area)
    fn = np.where(pull, np.where(a > 0, jkr_force(a, R, Es, p.w_unloading), 0.0), fn)

    log, forces_truth = force_log(
        t,
        area,
        fn,
        phase,
        p.tau0,
        stiction=p.stiction,
        stiction_decay=p.stiction_decay,
        shear_rate=p.tau0 * np.pi * a0**2 / p.shear_rise,
        noise=p.force_noise,
        seed=p.seed,
    )
    frame = pd.DataFrame(
        {
            "t_s": t,
            "phase": phase,
            "d_mm": d,
            "x_mm": x,
            "a_mm": np.sqrt(area / np.pi),
            "area_mm2": area,
            "Fx_N": log["Fx_N"].to_numpy(),
            "Fy_N": log["Fy_N"].to_numpy(),
            "Fz_N": log["Fz_N"].to_numpy(),
        }
    )
    truth = {
        **forces_truth,
        "parameters": asdict(p),
        "E_star_MPa": Es,
        "tau0_MPa": {"slide": p.tau0, "return": p.tau0},
        "phase_start_s": {
            "indentation": t_contact,
            "hold": t_indent_end,
            "slide": t_slide,
            "return": t_return,
            "pull_off": t_pull,
        },
        "contact_lost_s": t_lost,
        "pull_off_force_N": float(fn.min()),  # the most tensile F_N: -3/2 pi w R on the JKR branch
        "force_at_contact_loss_N": float(jkr_force(a_lost, R, Es, p.w_unloading)),
        "stick_slip_period_s": p.stick_slip_period,
        "mu_eq11": float(mu_eq11(p.tau0, p.modulus, p.poisson, R, p.depth)),
    }
    return frame, truth
