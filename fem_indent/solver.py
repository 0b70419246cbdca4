"""The time loop of a run (seed section IV) over the model of :mod:`fem_indent.model`.

The stiffness K(dt) is factored once per step length dt (:meth:`IndentModel.factors`). A step
then costs: the relaxation forces of the Maxwell arms (numba kernel), a forward substitution, the
adaptive contact procedure on the condensed N-node problem
(:class:`fem_indent.contact.CondensedContact`, small dense solves), the change of the contact
forces added through the trailing block, one backward substitution, and the Gauss-point update of
strain and arm stresses (numba kernels). The loop over steps is Python; all per-step work is in
compiled code (numba kernels, LAPACK).

The load history (``load.control = "force"``): ``step`` applies the load at t = 0 as an
instantaneous (dt = 0) step with the instantaneous moduli; ``ramp`` raises it linearly over
``ramp_time``. Under ``load.control = "penetration"`` the indenter's penetration is prescribed
instead (``penetration_history``: ``step`` at t = 0, ``ramp`` down at ``penetration_rate`` to
``penetration`` and held, ``ramp-unload`` the ramp and back up at the same rate to
``penetration_final`` and held; the turning points are step times) and the force is the sum of
the contact multipliers. Every step end is a row of the run's history (time, penetration, force,
contact width: history.csv, docs/outputs.md). Between the step times the
strain is linear in time (eq. 19): the state at each step end satisfies the contact conditions
there exactly; within a step the events are ordered along the step's linear path, an increment
that ends at the fraction s of the step having consumed the time s dt (eq. 30's split of dt into
consumed and remaining time), while the step's modulus C_eff(dt) is kept for the whole step so
that K is factored once per dt.
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from contactlab.config import Config
from fem_indent import assembly
from fem_indent.contact import OPEN, SLIP, STICK, ContactNotSettled, ContactState
from fem_indent.material import prony_update
from fem_indent.model import IndentModel

__all__ = [
    "HISTORY_COLUMNS",
    "IndentModel",
    "RunOutput",
    "Snapshot",
    "contact_force",
    "contact_width",
    "load_at",
    "penetration_at",
    "penetration_breaks",
    "simulate",
    "summary_row",
    "surface_table",
    "time_grid",
]

#: history.csv columns (docs/outputs.md): one row per step end
HISTORY_COLUMNS = ["time_s", "depth_mm", "load", "contact_width_mm"]

STATE_LABEL = np.array(["open", "stick", "slip"])
#: relative tolerance (fraction of dt) on times: grid times closer than this are one, and an
#: output time this close below a step end is reached there (round-off of sums of dt)
TIME_TOL = 1e-9
#: floor [s] of dt in the time tolerance (so a tiny dt still merges equal times)
DT_FLOOR = 1e-12
#: an output time within this [s] of zero is the state at t = 0 (the load step applied)
T_ZERO = 1e-12


@dataclass
class Snapshot:
    """The state at one output time: time [s], indenter penetration [mm], applied load (full
    model, N/mm or N), displacements u (n_dof,) [mm], Gauss-point stresses (G, 4) [MPa], the contact
    state and the counted events so far."""

    time: float
    depth: float
    load: float
    u: np.ndarray
    stress: np.ndarray
    contact: ContactState
    events: int


@dataclass
class RunOutput:
    """What the time loop produced: snapshots at the output times, the history rows (one per
    step end, :data:`HISTORY_COLUMNS`) and timing facts."""

    model: IndentModel
    snapshots: list[Snapshot] = field(default_factory=list)
    history: list[dict[str, float]] = field(default_factory=list)
    timings: dict = field(default_factory=dict)
    steps: int = 0
    events: int = 0


def time_grid(end: float, dt: float, output_times: tuple[float, ...], breaks: tuple[float, ...] = ()) -> np.ndarray:
    """Step end times: multiples of dt up to ``end`` plus the output times, the turning points
    ``breaks`` of the history and ``end`` (s)."""
    n = int(np.floor(end / dt + TIME_TOL))
    grid = np.concatenate(
        (np.arange(n + 1) * dt, np.asarray(output_times, dtype=float), np.asarray(breaks, dtype=float), [end])
    )
    grid = np.unique(grid[(grid >= 0.0) & (grid <= end)])
    keep = np.concatenate(([True], np.diff(grid) > TIME_TOL * max(dt, DT_FLOOR)))
    return grid[keep]


def load_at(cfg: Config, t: float, model_load: float) -> float:
    """The force history at t [s] (``load.history``), as a fraction of model_load."""
    if cfg.load.history == "step":
        return model_load
    return model_load * min(t / cfg.load.ramp_time, 1.0)


def penetration_breaks(cfg: Config) -> tuple[float, ...]:
    """Turning points [s] of the penetration history: the end of the ramp down and, for
    ramp-unload, the end of the way back up."""
    ld = cfg.load
    if ld.penetration_history == "step":
        return ()
    t_down = ld.penetration / ld.penetration_rate
    if ld.penetration_history == "ramp":
        return (t_down,)
    return (t_down, t_down + (ld.penetration - ld.penetration_final) / ld.penetration_rate)


def penetration_at(cfg: Config, t: float) -> float:
    """The prescribed penetration [mm] at t [s] (``load.penetration_history``; > 0 below the
    undeformed surface)."""
    ld = cfg.load
    if ld.penetration_history == "step":
        return ld.penetration
    breaks = penetration_breaks(cfg)
    if t <= breaks[0]:
        return ld.penetration_rate * t
    if ld.penetration_history == "ramp":
        return ld.penetration
    if t <= breaks[1]:
        return ld.penetration - ld.penetration_rate * (t - breaks[0])
    return ld.penetration_final


def contact_force(snap: Snapshot, model: IndentModel) -> float:
    """Sum of the normal multipliers of a snapshot, full model (N/mm or N)."""
    total = snap.contact.lam_n.sum()
    if model.cfg.load.control == "penetration":
        return float(total) * model.full_model_factor
    return float(total * model.load_total / model.load_model)


def contact_width(model: IndentModel, status: np.ndarray) -> float:
    """Full contact width 2 x_c [mm] (plane strain) or diameter (axisymmetric) of the nodes
    in contact (status not open); 0 without contact."""
    xc = model.cx[status != OPEN]
    return 2.0 * float(xc.max()) if xc.size else 0.0


def simulate(
    cfg: Config,
    on_output: Callable[[Snapshot, IndentModel], None] | None = None,
    progress: Callable[[float], None] | None = None,
    on_step: Callable[[dict[str, float]], None] | None = None,
) -> RunOutput:
    """Run the indentation of ``cfg`` from t = 0 to ``time.end``.

    on_output(snapshot, model) is called at each output time as soon as it is reached (the
    command writes its files then, so a failure later keeps them); on_step(row) with each
    history row (:data:`HISTORY_COLUMNS`) as it is made. Raises ContactNotSettled with the time
    and increment when a step does not settle.
    """
    t_start = _time.perf_counter()
    model = IndentModel(cfg)
    out = RunOutput(model)
    gd = model.gd
    G_pts = gd.B.shape[0]
    strain = np.zeros((G_pts, 4))
    de = np.zeros((G_pts, 4))
    M = model.visco.n_arms
    h = np.zeros((M, model.sub_gp.size, 4))
    u = np.zeros(model.n_dof)
    frelax = np.zeros(model.n_dof)
    state = model.contact.initial_state()
    outputs = sorted(set(float(t) for t in cfg.time.output_times))
    penetration = cfg.load.control == "penetration"
    breaks = penetration_breaks(cfg) if penetration else ()
    grid = time_grid(cfg.time.end, cfg.time.dt, tuple(outputs), breaks)
    P = 0.0  # the control value: the modelled part's load, or the penetration [mm]

    def control_at(t: float) -> float:
        return penetration_at(cfg, t) if penetration else load_at(cfg, t, model.load_model)

    def load_now() -> float:
        """The full model's force: the applied load, or the indenter's reaction (penetration)."""
        if penetration:
            return float(state.lam_n.sum()) * model.full_model_factor
        return P * model.load_total / model.load_model

    def record(t: float) -> None:
        row = {
            "time_s": t,
            "depth_mm": float(state.delta),
            "load": load_now(),
            "contact_width_mm": contact_width(model, state.status),
        }
        out.history.append(row)
        if on_step is not None:
            on_step(row)

    def emit(t: float) -> None:
        snap = Snapshot(t, state.delta, load_now(), u.copy(), model.stress(strain, h), state.copy(), state.events)
        out.snapshots.append(snap)
        if on_output is not None:
            on_output(snap, model)

    def advance(t0: float, dt: float, P_new: float) -> None:
        nonlocal state, P
        lu, G = model.factors(dt)
        a, cb = model.visco.step_coefficients(dt)
        du_c = np.zeros(2 * model.N)
        y = None
        if M and dt > 0.0:
            frelax[:] = 0.0
            assembly.relaxation_force(gd.B, gd.w, gd.edofs, model.sub_gp, h, 1.0 - a, model.D_sub, frelax)
            y = lu.forward(frelax[model.free][model.perm])
            du_c[model.trail] = lu.trailing_solution(y)
        f_old = state.forces()
        try:
            state = model.contact.step(G, state, du_c, P, P_new - P, t0, dt)
        except ContactNotSettled as exc:
            raise ContactNotSettled(f"t = {t0:.6g} s, step {out.steps + 1}: {exc}") from None
        df = state.forces() - f_old
        if y is None:
            y = np.zeros(model.free.size)
        lu.add_trailing_force(y, df[model.trail])
        du = lu.backward(y)[model.iperm]
        du_full = model.expand(du)
        u[:] += du_full
        assembly.gauss_strain(gd.B, gd.edofs, du_full, de)
        strain[:] += de
        if M:
            prony_update(h, de[model.sub_gp], a, cb)
        P = P_new
        out.steps += 1

    t0 = _time.perf_counter()
    step_at_zero = cfg.load.penetration_history == "step" if penetration else cfg.load.history == "step"
    if step_at_zero:
        advance(0.0, 0.0, control_at(0.0))
    record(0.0)
    out_i = 0
    if outputs and abs(outputs[0]) <= T_ZERO:
        emit(0.0)
        out_i = 1
    for k in range(1, grid.size):
        ta, tb = float(grid[k - 1]), float(grid[k])
        advance(ta, tb - ta, control_at(tb))
        record(tb)
        if progress is not None:
            progress(tb)
        while out_i < len(outputs) and outputs[out_i] <= tb + TIME_TOL * cfg.time.dt:
            emit(tb)
            out_i += 1
    t_loop = _time.perf_counter() - t0
    out.events = state.events
    out.timings = dict(model.timings)
    out.timings["time_loop_s"] = t_loop - model.timings["factor_s"] - model.timings["flexibility_s"]
    out.timings["total_s"] = _time.perf_counter() - t_start
    return out


def surface_table(snap: Snapshot, model: IndentModel) -> dict[str, np.ndarray]:
    """Top-surface quantities of one snapshot (surface.csv columns of docs/outputs.md, without time_s).

    sigma_n > 0 compressive pressure, sigma_t the tangential traction on the solid (+x, away from
    the symmetry plane), u_n the vertical displacement (negative downward), u_t the relative
    tangential displacement (u_x outside the contact), state open / stick / slip.
    """
    top = model.top
    xt = model.mesh.nodes[top, 0]
    n = top.size
    st = snap.contact
    closed = st.status != OPEN
    w = model.tributary(closed)
    sig_n = np.zeros(n)
    sig_t = np.zeros(n)
    ut = snap.u[2 * top].copy()
    state = np.zeros(n, dtype=np.int64)
    idx = np.searchsorted(xt, model.cx)
    sig_n[idx] = np.where(closed, st.lam_n / w, 0.0)
    sig_t[idx] = np.where(closed, st.lam_t / w, 0.0)
    ut[idx] = np.where(closed, st.ux - st.ref, ut[idx])
    state[idx] = st.status
    return {
        "x_mm": xt,
        "sigma_n_MPa": sig_n,
        "sigma_t_MPa": sig_t,
        "u_n_mm": snap.u[2 * top + 1],
        "u_t_mm": ut,
        "state": STATE_LABEL[state],
    }


def summary_row(snap: Snapshot, model: IndentModel) -> dict[str, float]:
    """The summary.csv row (docs/outputs.md) of one snapshot (u_t_max over the nodes in contact)."""
    s = surface_table(snap, model)
    st = snap.contact
    width = contact_width(model, st.status)
    ut = np.abs(s["u_t_mm"][s["state"] != "open"])
    return {
        "time_s": snap.time,
        "depth_mm": snap.depth,
        "load": snap.load,
        "sigma_n_max_MPa": float(s["sigma_n_MPa"].max()),
        "sigma_t_max_MPa": float(np.abs(s["sigma_t_MPa"]).max()),
        "u_n_max_mm": float(np.abs(s["u_n_mm"]).max()),
        "u_t_max_mm": float(ut.max()) if ut.size else 0.0,
        "contact_width_mm": width,
        "n_stick": int(np.sum(st.status == STICK)),
        "n_slip": int(np.sum(st.status == SLIP)),
        "contact_force": contact_force(snap, model),
        "events": snap.events,
    }
