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


#: the scale the report maps the demo's lattice onto: the README's and the sample experiment's
#: (0.1 mm per a, E = 0.324 MPa) and the sample's sliding speed (mm/s)
LAB_LENGTH_MM, LAB_MODULUS_MPA, LAB_VELOCITY_MM_PER_S = 0.1, 0.324, 1e-3


def section(out_dir: str | Path) -> Any:
    """The lattice stage's part of ``report.html`` (:class:`contactlab.commands.ReportSection`):
    the stationary slide's landmarks in lattice units (static and kinetic friction named), the
    dimensionless numbers to set beside an experiment's (tau0/E*, A/R^2, mu) and why mu is large,
    what a mapping onto the lab's scale maps and what it cannot (the sliding speed), the run's
    counters apart, a caption per figure."""
    import json

    from adhesion.units import units_for
    from contactlab.commands import ReportSection, ReportTable, cell

    out = Path(out_dir)
    s = json.loads((out / "summary.json").read_text())
    run = json.loads((out / "run.json").read_text()) if (out / "run.json").is_file() else {}
    cfg = demo_config()
    u = units_for(cfg, LAB_LENGTH_MM, LAB_MODULUS_MPA)
    E_star = u.E_lattice / (1.0 - u.nu**2)  # k1/a
    R = cfg.ball.radius
    g = lambda k, d=4: cell(s.get(k), d)  # noqa: E731
    physics = ReportTable(
        "the stationary slide (lattice units: a = k1 = m = 1, time 1/gamma)",
        ["quantity", "value"],
        [
            ["kinetic shear stress tau0 = F_x/A, stationary (k1/a)", g("tau_stationary")],
            ["kinetic friction: F_x, stationary (k1 a)", g("Fx_stationary")],
            ["static friction: the stiction peak of F_x (k1 a)", g("Fx_peak")],
            ["time of the stiction peak (1/gamma)", g("Fx_peak_t")],
            ["static over kinetic friction (-)", g("stiction_ratio")],
            ["net normal force F_N, stationary (k1 a)", g("FN_stationary")],
            ["kinetic friction coefficient mu = F_x/F_N (-)", g("mu_stationary")],
            ["contact area A, stationary (a^2)", g("A_stationary")],
            ["glued area A_adh, stationary (a^2)", g("A_adh_stationary")],
            ["pull-off force (k1 a)", g("pull_off_force")],
            ["stick-slip", g("stick_slip")],
            ["stick-slip period (1/gamma)", g("stick_slip_period")],
            ["slip-wave velocity (a gamma)", g("slip_wave_velocity")],
        ],
    )
    tau, A, mu = s.get("tau_stationary"), s.get("A_stationary"), s.get("mu_stationary")
    dimless = ReportTable(
        "dimensionless numbers to compare with an experiment",
        ["quantity", "this run", "the sample experiment"],
        [
            ["tau0 / E* (-)", cell(tau / E_star if tau is not None else None, 3), "0.025 / 0.421 = 0.059"],
            ["A / R^2 (-)", cell(A / R**2 if A is not None else None, 3), "13.8 / 22^2 = 0.029"],
            ["mu (-)", cell(mu, 3), "1.52"],
        ],
        note=f"E* = E/(1 - nu^2) = {E_star:.3g} k1/a is the lattice's own ({cfg.lattice.geometry}, "
        f"{cfg.lattice.springs} springs: E = {u.E_lattice:.3g} k1/a, nu = {u.nu:.3g}); R = {R:g} a.",
    )
    v_mm_s = cfg.protocol.velocity * u.length_mm / u.time_s
    mapped = ReportTable(
        f"mapped onto the lab's scale ({LAB_LENGTH_MM:g} mm per a, E = {LAB_MODULUS_MPA:g} MPa, rubber's density)",
        ["quantity", "mapped", "the sample experiment"],
        [
            ["tau0 (MPa)", cell(tau * u.stress_MPa if tau is not None else None, 3), "0.025"],
            ["ball radius R (mm)", cell(R * u.length_mm, 3), "22"],
            ["time unit 1/gamma (s)", cell(u.time_s, 3), "-"],
            ["sliding speed (m/s)", cell(v_mm_s * 1e-3, 3), f"{LAB_VELOCITY_MM_PER_S * 1e-3:g} (1 um/s)"],
        ],
        note=f"What is mapped: lengths, forces and stresses by the length scale and the modulus; times by the "
        f"lattice's inertia (a node carries rho L^3). What cannot match: the sliding speed, {v_mm_s * 1e-3:.2g} m/s "
        f"against the experiment's 1 um/s ({v_mm_s / LAB_VELOCITY_MM_PER_S:.1g} times faster), and with it "
        "anything rate-dependent (the rubber's viscoelastic times, the ageing of the contact), and the ball, "
        f"{R * u.length_mm:.2g} mm against the lab's 22 mm. Compare tau0/E*, A/R^2 and mu instead "
        "(`contactlab curves --run DIR --length-scale L --modulus E` writes the mapping and these numbers "
        "into summary.json).",
    )
    notes = []
    if mu is not None and abs(mu) > 5:
        notes.append(
            f"Why mu = F_x/F_N reads {mu:.3g}: the net normal force is small ({s.get('FN_stationary', 0):.3g} "
            f"k1 a against F_x {s.get('Fx_stationary', 0):.3g} k1 a), because the adhesion pulls the ball in "
            "about as hard as the lattice pushes it out. mu has a pole where F_N changes sign (the lattice "
            "paper's d_c, about 1 here) and is negative below it (the default lattice at d = 0.8: F_N = -6.0 "
            "k1 a against F_x = 226 k1 a, mu = -38, mapped or not): physics, not a unit error, and no mapping "
            "changes it. tau0/E* has no pole: 0.067 there, 0.064 here, 0.059 in the sample experiment."
        )
    perf = ReportTable(
        "the run",
        ["counter", "value"],
        [
            ["lattice (nodes)", f"{cfg.lattice.nx} x {cfg.lattice.ny}"],
            ["steps", g("steps")],
            ["node-steps per second", cell(s.get("node_steps_per_s"), 3)],
            ["wall time of the run (s)", cell(run.get("wall_s"), 3)],
            ["numba compiling (s)", cell(run.get("numba_compile_s"), 3)],
        ],
        kind="performance",
    )
    captions = {
        "timeseries.png": "The lattice run over time (the lattice paper's Figs. 7 and 10): friction force F_x, normal "
        "force F_N, contact and glued area, shear stress tau = F_x/A and mu = F_x/F_N, the protocol's phases "
        "shaded (approach, hold, slide, return, pull-off); lattice units.",
        "waves.png": "Slip waves in the contact: the velocity v_x on the line through the ball against x and t "
        "(left), its space-time spectrum with the lattice's free-wave branches (middle), and the contact seen "
        "from the ball over the last 12 time units (right), where pulses of local slip would run as stripes.",
        "maps.png": "The surface around the ball late in the slide (the lattice paper's Fig. 6): (a) velocity "
        "v_x, (b) height z, (c) v_x and (d) z along the line through the ball coloured by the adhesion state "
        "and the local mu, (e) the adhesion state of each node, (f) the local mu.",
        "sequence.png": "The contact region at equal intervals of the hold and slide (Fig. 9): the height on one "
        "colour scale, the contact edge black and the glued region's edge white.",
    }
    return ReportSection([physics, dimless, mapped, perf], captions, notes)
