"""Penetration control (``load.control = "penetration"``): receding contact, the loop energy of a
viscoelastic substrate, agreement with force control, and B-bar near incompressibility.

All cases are axisymmetric on a large elastic cylinder (radius and depth 4000 mm, bottom bonded,
edge grading 0.35) unless said otherwise; the force is read from history.csv's rows
(``IndentResult.history``: one row per step end).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq

from contactlab.theory import hertz_force, reduced_modulus
from fem_indent import default_config, run_indent

E, NU = 2404.0, 0.33
R_SPHERE = 2000.0
A_PUNCH = 200.0


def big_cylinder(**changes):
    base = {
        "geometry.mode": "axisymmetric",
        "geometry.half_width": 4000.0,
        "geometry.depth": 4000.0,
        "geometry.layer_thickness": 0.0,
        "substrate.C_inf": E,
        "substrate.nu": NU,
        "substrate.prony": [],
        "contact.mu": 0.0,
        "load.control": "penetration",
        "time.output_times": [0.0],
        "mesh.edge_grading": 0.35,
    }
    base.update(changes)
    return default_config().replace(base)


def sphere(**changes):
    return big_cylinder(**{"geometry.indenter": "sphere", "geometry.indenter_radius": R_SPHERE, **changes})


def test_elastic_frictionless_unloading_retraces_loading_and_lifts_off():
    """Down to 20 mm at 1 mm/s and back up to -1 mm (the indenter ends 1 mm above the undeformed
    surface): the contact grows node by node on the way down and recedes node by node on the way
    up; an elastic frictionless solution depends on the depth alone, so the force at each depth
    is the same both ways (1e-6 relative). Lifted clear, the force and the contact width are 0."""
    res = run_indent(
        sphere(
            **{
                "load.penetration_history": "ramp-unload",
                "load.penetration": 20.0,
                "load.penetration_rate": 1.0,
                "load.penetration_final": -1.0,
                "time.end": 42.0,
                "time.dt": 0.5,
            }
        )
    )
    h = res.history
    down = h[h["time_s"] <= 20.0 + 1e-9]
    up = h[(h["time_s"] >= 20.0 - 1e-9) & (h["time_s"] <= 40.0 + 1e-9)].iloc[::-1]
    assert len(down) == len(up) == 41
    assert np.allclose(down["depth_mm"].to_numpy(), up["depth_mm"].to_numpy(), rtol=0, atol=1e-12)
    f_down, f_up = down["load"].to_numpy()[1:], up["load"].to_numpy()[1:]
    err = np.abs(f_up / f_down - 1.0).max()
    assert err < 1e-6, f"unloading force differs from loading by {err:.2e} (relative)"
    assert np.array_equal(down["contact_width_mm"].to_numpy(), up["contact_width_mm"].to_numpy())
    assert h["contact_width_mm"].max() > 0.0 and res.events > 20
    lifted = h[h["depth_mm"] < 0.0]
    assert len(lifted) >= 3
    assert (lifted["load"] == 0.0).all() and (lifted["contact_width_mm"] == 0.0).all()
    last = res.summary_table.iloc[-1]
    assert last["load"] == 0.0 and last["contact_width_mm"] == 0.0 and last["contact_force"] == 0.0


def test_sls_loop_energy_of_a_flat_punch_matches_the_correspondence_principle():
    """Flat punch (radius a = 200 mm) on a standard linear solid, C(t) = C_inf + C1 exp(-t/tau),
    driven down at the rate r to the depth D and back up at r (t_p = D/r).

    Derivation. The contact covers the punch face (every node shares the rigid depth) until the
    punch lets go, so the problem is linear with a fixed contact set; with the same relaxation
    function for every component (one Poisson's ratio) the correspondence principle gives the
    force F(t) = k sigma(t), k the elastic stiffness at unit modulus (F = k E d for an elastic
    solid) and sigma(t) = int_0^t C(t - s) d'(s) ds. For d' = r on (0, t_p) and -r after:
        sigma(t) = r (C_inf t + C1 tau (1 - e^{-t/tau})),                               t <= t_p,
        sigma(t) = C_inf (D - r (t - t_p)) + C1 r tau (2 e^{-(t - t_p)/tau} - e^{-t/tau} - 1), t > t_p.
    At t = 2 t_p the arm term is -C1 r tau (1 - e^{-t_p/tau})^2 < 0, so sigma falls to zero at
    some t_s in (t_p, 2 t_p): the punch separates there (receding contact, all nodes at once) and
    carries nothing after (the surface recovers with the retardation time tau (C_inf + C1)/C_inf,
    more slowly than the punch rises: dF/dt < 0 at t_s gives r > d(t_s) / that time). The energy
    dissipated in the loop is
        W = int F dd = k r (int_0^{t_p} sigma dt - int_{t_p}^{t_s} sigma dt),
    evaluated by quadrature of the closed form, t_s by root finding. k is the FE's own elastic
    stiffness of the same mesh (the check is on the viscoelastic loop; the stiffness of the
    4000 mm cylinder is 5 % above Boussinesq's half-space 2 a / (1 - nu^2) at a / H = 0.05).
    The FE loop is the trapezoidal rule over the history rows. Tolerance 2 % (measured 1e-4).
    """
    C_inf, C1, tau = 1000.0, 3000.0, 5.0
    D, r = 1.0, 0.2
    tp = D / r
    flat = {"load.penetration": D, "load.penetration_rate": r}
    elastic = run_indent(big_cylinder(**flat, **{"substrate.C_inf": 1.0, "load.penetration_history": "step"}))
    k = elastic.history["load"].iloc[-1] / D
    res = run_indent(
        big_cylinder(
            **flat,
            **{
                "substrate.C_inf": C_inf,
                "substrate.prony": [{"C": C1, "tau": tau}],
                "load.penetration_history": "ramp-unload",
                "time.end": 2.0 * tp + 1.0,
                "time.dt": 0.05,
            },
        )
    )

    def sigma(t: float) -> float:
        if t <= tp:
            return r * (C_inf * t + C1 * tau * (1.0 - np.exp(-t / tau)))
        return C_inf * (D - r * (t - tp)) + C1 * r * tau * (2.0 * np.exp(-(t - tp) / tau) - np.exp(-t / tau) - 1.0)

    t_s = brentq(sigma, tp, 2.0 * tp, xtol=1e-14)
    up = quad(sigma, 0.0, tp, epsabs=0.0, epsrel=1e-13)[0]
    down = quad(sigma, tp, t_s, epsabs=0.0, epsrel=1e-13)[0]
    W = k * r * (up - down)
    h = res.history
    W_fe = np.trapezoid(h["load"].to_numpy(), h["depth_mm"].to_numpy())
    assert abs(W_fe / W - 1.0) < 0.02, f"loop energy {W_fe:.6g} vs SLS {W:.6g} N mm"
    # the punch lets go at t_s (within a step) and stays lifted: no force, no contact width
    after = h[h["time_s"] > t_s + 0.05]
    before = h[(h["time_s"] > tp) & (h["time_s"] < t_s - 0.05)]
    assert (after["load"] == 0.0).all() and (after["contact_width_mm"] == 0.0).all()
    assert (before["load"] > 0.0).all() and (before["contact_width_mm"] == 2.0 * A_PUNCH).all()


def test_penetration_control_at_a_force_controlled_depth_gives_that_force():
    """Independent cross-check of the two controls: the depth a force-controlled step reached,
    prescribed as a penetration step, gives back the applied load (the seed's case at t = 0:
    layered, frictional micro-slip, a path-independent state; and a frictionless sphere whose
    contact grows by events)."""
    seed = default_config().replace({"time.end": 0.0, "time.output_times": [0.0]})
    sph = sphere(**{"load.control": "force", "load.force": 1.0e6, "time.end": 0.0})
    for cfg in (seed, sph):
        forced = run_indent(cfg).summary_table.iloc[0]
        pen = run_indent(
            cfg.replace(
                {
                    "load.control": "penetration",
                    "load.penetration_history": "step",
                    "load.penetration": float(forced["depth_mm"]),
                }
            )
        ).summary_table.iloc[0]
        assert abs(pen["load"] / forced["load"] - 1.0) < 1e-8, (pen["load"], forced["load"])
        assert pen["contact_force"] == pen["load"]
        assert pen["contact_width_mm"] == forced["contact_width_mm"]
        assert abs(pen["sigma_n_max_MPa"] / forced["sigma_n_max_MPa"] - 1.0) < 1e-7


def test_bbar_follows_hertz_near_incompressibility_where_q4_is_too_stiff():
    """Sphere (R = 2000 mm) pressed to 1 mm into the large cylinder (contact radius 45 mm, 1 % of
    the cylinder) with nu = 0.49: B-bar gives Hertz's F = (4/3) E* R^(1/2) d^(3/2) within 2 %
    (measured +0.5 %); full 2 x 2 Gauss Q4 locks in volume and is stiffer than B-bar by more than
    3 % (measured 5.7 %; 0.7 % at nu = 0.33)."""
    nu, D = 0.49, 1.0
    F_hertz = float(hertz_force(D, R_SPHERE, reduced_modulus(E, nu)))

    def force(integration: str) -> float:
        cfg = sphere(
            **{
                "substrate.nu": nu,
                "mesh.integration": integration,
                "load.penetration_history": "step",
                "load.penetration": D,
                "time.end": 0.0,
            }
        )
        return float(run_indent(cfg).history["load"].iloc[-1])

    bbar, q4 = force("bbar"), force("full")
    assert abs(bbar / F_hertz - 1.0) < 0.02, f"B-bar {bbar:.6g} N vs Hertz {F_hertz:.6g} N"
    assert q4 / bbar > 1.03, f"Q4 {q4:.6g} N should lock (stiffer than B-bar {bbar:.6g} N)"
