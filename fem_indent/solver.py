"""The FE model of a run and its time loop (seed section IV).

Per step of length dt the stiffness K(dt) = K_layer + C_eff(dt) K_substrate(unit) (eq. 21) is the
same for every step of that length, so it is factored once (SuperLU, nested dissection with the
contact dofs last, :mod:`fem_indent.linalg`), and the contact flexibility G = (K^{-1})_cc comes
from the trailing block of the factors. A step then costs: the relaxation forces of the Maxwell
arms (numba kernel), a forward substitution, the adaptive contact procedure on the condensed
N-node problem (:class:`fem_indent.contact.CondensedContact`, small dense solves), the change of
the contact forces added through the trailing block, one backward substitution, and the
Gauss-point update of strain and arm stresses (numba kernels). The loop over steps is Python; all
per-step work is in compiled code (numba kernels, LAPACK).

The load history: ``step`` applies the load at t = 0 as an instantaneous (dt = 0) step with the
instantaneous moduli; ``ramp`` raises it linearly over ``ramp_time``. Between the step times the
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
import scipy.sparse as sp

from contactlab.config import Config
from fem_indent import assembly
from fem_indent.contact import OPEN, SLIP, STICK, CondensedContact, ContactNotSettled, ContactState, indenter_profile
from fem_indent.linalg import TrailingLU
from fem_indent.material import Wiechert, prony_update, unit_elasticity
from fem_indent.mesh import Mesh, layered_strip, nested_dissection

STATE_LABEL = np.array(["open", "stick", "slip"])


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


class IndentModel:
    """Mesh, materials, boundary conditions, stiffness factorizations and contact set of a config."""

    def __init__(self, cfg: Config) -> None:
        self.cfg = cfg
        g = cfg.geometry
        self.axisymmetric = g.mode == "axisymmetric"
        self.visco = Wiechert(
            cfg.substrate.C_inf,
            tuple(a["C"] for a in cfg.substrate.prony),
            tuple(a["tau"] for a in cfg.substrate.prony),
            cfg.substrate.nu,
        )
        self.load_total = cfg.load.force
        #: the force the modelled part carries: half of it in plane strain (symmetry), all of it axisymmetric
        self.load_model = self.load_total if self.axisymmetric else 0.5 * self.load_total
        focus = g.indenter_half_width if g.indenter == "flat" else self._contact_estimate()
        t = _time.perf_counter()
        self.mesh: Mesh = layered_strip(
            g.half_width, g.depth, g.layer_thickness, focus, cfg.mesh.refinement, cfg.mesh.edge_grading
        )
        self.gd = assembly.gauss_data(self.mesh, self.axisymmetric, bbar=cfg.mesh.integration == "bbar")
        self.n_dof = 2 * self.mesh.n_nodes
        mat = self.mesh.material
        self.D_layer = unit_elasticity(cfg.layer.nu)
        self.D_sub = unit_elasticity(cfg.substrate.nu)
        D = np.where((mat == 0)[:, None, None], self.D_layer[None], self.D_sub[None])
        ke = assembly.element_stiffness(self.gd, D)
        lay = (mat == 0).astype(float)[:, None, None]
        K_layer = assembly.assemble(self.gd.edofs, ke * lay * cfg.layer.E, self.n_dof)
        K_sub = assembly.assemble(self.gd.edofs, ke * (1.0 - lay), self.n_dof)
        fixed = np.zeros(self.n_dof, dtype=bool)
        fixed[2 * self.mesh.bottom] = True
        fixed[2 * self.mesh.bottom + 1] = True
        fixed[2 * self.mesh.axis] = True
        if g.right_boundary == "roller":
            fixed[2 * self.mesh.right] = True
        self.fixed = fixed
        self.free = np.flatnonzero(~fixed)
        sel = sp.csr_matrix(
            (np.ones(self.free.size), (np.arange(self.free.size), self.free)), shape=(self.free.size, self.n_dof)
        )
        self.K_layer = (sel @ K_layer @ sel.T).tocsc()
        self.K_sub = (sel @ K_sub @ sel.T).tocsc()
        self.sub_gp = np.flatnonzero(np.repeat(mat == 1, 4)).astype(np.int64)
        self.layer_gp = np.flatnonzero(np.repeat(mat == 0, 4)).astype(np.int64)
        # contact candidates: top nodes the indenter face can reach
        top = self.mesh.top
        xt = self.mesh.nodes[top, 0]
        phi = indenter_profile(xt, g.indenter, g.indenter_half_width, g.indenter_radius)
        cand = np.isfinite(phi)
        self.top = top
        self.cnodes = top[cand]
        self.cx = xt[cand]
        self.cphi = phi[cand]
        N = self.cnodes.size
        self.cdofs = np.concatenate((2 * self.cnodes, 2 * self.cnodes + 1))
        pos = np.full(self.n_dof, -1, dtype=np.int64)
        pos[self.free] = np.arange(self.free.size)
        self.cpos = pos[self.cdofs]  # -1 where prescribed
        self.contact = CondensedContact(
            self.cphi,
            self.fixed[2 * self.cnodes],
            cfg.contact.mu,
            cfg.contact.eps,
            self.load_model,
            cfg.solver.max_events,
        )
        self.N = N
        self._factors: dict[float, tuple] = {}
        self._ordering()
        # the two stiffness parts in elimination order, combined per dt in :meth:`factors`
        self._K_layer_p = self.K_layer.tocsr()[self.perm][:, self.perm].tocsc()
        self._K_sub_p = self.K_sub.tocsr()[self.perm][:, self.perm].tocsc()
        self.timings = {"assembly_s": _time.perf_counter() - t, "factor_s": 0.0, "flexibility_s": 0.0}

    def _contact_estimate(self) -> float:
        """Hertz estimate of the contact half-width for a curved indenter (mesh focus), mm."""
        g = self.cfg.geometry
        E = self.visco.C_instant / (1.0 - self.cfg.substrate.nu**2)
        R, F = g.indenter_radius, self.cfg.load.force
        b = (3.0 * F * R / (4.0 * E)) ** (1.0 / 3.0) if self.axisymmetric else np.sqrt(4.0 * F * R / (np.pi * E))
        return float(np.clip(b, 0.05 * g.half_width, 0.8 * g.half_width))

    # ---------------------------------------------------------------------------- linear algebra
    def _ordering(self) -> None:
        """Elimination order of the free dofs: nested dissection, the contact dofs last."""
        nxn, nyn = self.mesh.nx + 1, self.mesh.ny + 1
        order = nested_dissection(nxn, nyn, last=self.cnodes)
        dofs = np.stack((2 * order, 2 * order + 1), axis=1).ravel()
        pos = np.full(self.n_dof, -1, dtype=np.int64)
        pos[self.free] = np.arange(self.free.size)
        p = pos[dofs]
        self.perm = p[p >= 0]  # free-dof index eliminated k-th
        self.iperm = np.empty_like(self.perm)
        self.iperm[self.perm] = np.arange(self.perm.size)
        # the trailing block: which contact dof (index into cdofs) sits at each trailing position
        ok = np.flatnonzero(self.cpos >= 0)
        n_c = ok.size
        trailing_free = self.perm[self.perm.size - n_c :]
        where = {int(f): k for k, f in enumerate(self.cpos[ok])}
        self.trail = np.array([ok[where[int(f)]] for f in trailing_free], dtype=np.int64)

    def factors(self, dt: float) -> tuple[TrailingLU, np.ndarray]:
        """(LU, G) for steps of length dt [s] (dt = 0: the instantaneous response), cached.

        LU: :class:`fem_indent.linalg.TrailingLU` of K(dt) in elimination order (contact dofs last);
        G (2N, 2N) = (K^{-1})_cc [mm/N] in the contact-dof order [x..., y...], from the trailing
        Schur complement of the factors (no extra solves).
        """
        key = round(float(dt), 12)
        if key in self._factors:
            return self._factors[key]
        t = _time.perf_counter()
        c_eff = self.visco.effective_modulus(dt)
        lu = TrailingLU(self._K_layer_p + c_eff * self._K_sub_p, self.trail.size)
        t2 = _time.perf_counter()
        self.timings["factor_s"] += t2 - t
        G = np.zeros((2 * self.N, 2 * self.N))
        G[np.ix_(self.trail, self.trail)] = lu.flexibility()
        self.timings["flexibility_s"] += _time.perf_counter() - t2
        self.lu_nnz = lu.nnz
        self._factors[key] = (lu, G)
        return self._factors[key]

    def expand(self, u_free: np.ndarray) -> np.ndarray:
        u = np.zeros(self.n_dof)
        u[self.free] = u_free
        return u

    def contact_rhs(self, df: np.ndarray) -> np.ndarray:
        """Free-dof force vector of contact force changes df (2N,) at the contact dofs."""
        rhs = np.zeros(self.free.size)
        ok = self.cpos >= 0
        np.add.at(rhs, self.cpos[ok], df[ok])
        return rhs

    # ------------------------------------------------------------------------------- post-process
    def tributary(self, closed: np.ndarray) -> np.ndarray:
        """Surface length (plane strain, mm) or ring area (axisymmetric, mm^2) each contact node carries.

        A surface segment counts for its two end nodes when both are in contact; a node in contact
        with no closed segment beside it carries half of both its segments.
        """
        N = self.N
        xt = self.mesh.nodes[self.top, 0]
        half = 0.5 * np.diff(xt)
        left = np.concatenate(([0.0], half[: N - 1]))
        right = half[:N] if N <= half.size else np.concatenate((half, [0.0]))
        cl = closed.astype(bool)
        seg = np.concatenate((cl[:-1] & cl[1:], [False]))  # segment i .. i+1 closed
        lo = np.where(np.concatenate(([False], seg[:-1])), left, 0.0)
        hi = np.where(seg, right, 0.0)
        iso = (lo + hi) == 0.0
        lo = np.where(iso, left, lo)
        hi = np.where(iso, right, hi)
        x = self.cx
        if self.axisymmetric:
            # consistent ring weights: int N_i 2 pi r dr over the counted segments (exact for uniform p)
            return np.pi / 3.0 * (2.0 * lo * (3.0 * x - 2.0 * lo) + 2.0 * hi * (3.0 * x + 2.0 * hi))
        return lo + hi

    def stress(self, strain: np.ndarray, h: np.ndarray) -> np.ndarray:
        """Gauss-point stresses (G, 4) [MPa] from strains (G, 4) and arm stresses (M, P, 4)."""
        s = np.empty_like(strain)
        s[self.layer_gp] = self.cfg.layer.E * strain[self.layer_gp] @ self.D_layer.T
        arm = h.sum(axis=0) if h.shape[0] else 0.0
        s[self.sub_gp] = (self.visco.C_inf * strain[self.sub_gp] + arm) @ self.D_sub.T
        return s


@dataclass
class RunOutput:
    """What the time loop produced: snapshots at the output times and timing facts."""

    model: IndentModel
    snapshots: list[Snapshot] = field(default_factory=list)
    timings: dict = field(default_factory=dict)
    steps: int = 0
    events: int = 0


def time_grid(end: float, dt: float, output_times: tuple[float, ...]) -> np.ndarray:
    """Step end times: multiples of dt up to ``end`` plus the output times and ``end`` (s)."""
    n = int(np.floor(end / dt + 1e-9))
    grid = np.concatenate((np.arange(n + 1) * dt, np.asarray(output_times, dtype=float), [end]))
    grid = np.unique(grid[(grid >= 0.0) & (grid <= end)])
    keep = np.concatenate(([True], np.diff(grid) > 1e-9 * max(dt, 1e-12)))
    return grid[keep]


def load_at(cfg: Config, t: float, model_load: float) -> float:
    if cfg.load.history == "step":
        return model_load
    return model_load * min(t / cfg.load.ramp_time, 1.0)


def simulate(
    cfg: Config,
    on_output: Callable[[Snapshot, IndentModel], None] | None = None,
    progress: Callable[[float], None] | None = None,
) -> RunOutput:
    """Run the indentation of ``cfg`` from t = 0 to ``time.end``.

    on_output(snapshot, model) is called at each output time as soon as it is reached (the
    command writes its files then, so a failure later keeps them). Raises ContactNotSettled with
    the time and increment when a step does not settle.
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
    grid = time_grid(cfg.time.end, cfg.time.dt, tuple(outputs))
    P = 0.0

    def emit(t: float) -> None:
        snap = Snapshot(
            t,
            state.delta,
            P * model.load_total / model.load_model,
            u.copy(),
            model.stress(strain, h),
            state.copy(),
            state.events,
        )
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
    if cfg.load.history == "step":
        advance(0.0, 0.0, model.load_model)
    out_i = 0
    if outputs and abs(outputs[0]) <= 1e-12:
        emit(0.0)
        out_i = 1
    for k in range(1, grid.size):
        ta, tb = float(grid[k - 1]), float(grid[k])
        advance(ta, tb - ta, load_at(cfg, tb, model.load_model))
        if progress is not None:
            progress(tb)
        while out_i < len(outputs) and outputs[out_i] <= tb + 1e-9 * cfg.time.dt:
            emit(tb)
            out_i += 1
    t_loop = _time.perf_counter() - t0
    out.events = state.events
    out.timings = dict(model.timings)
    out.timings["time_loop_s"] = t_loop - model.timings["factor_s"] - model.timings["flexibility_s"]
    out.timings["total_s"] = _time.perf_counter() - t_start
    return out


def surface_table(snap: Snapshot, model: IndentModel) -> dict[str, np.ndarray]:
    """Top-surface quantities of one snapshot (CONTRACT surface.csv columns, without time_s).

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
    """CONTRACT summary.csv row of one snapshot (u_t_max over the nodes in contact)."""
    s = surface_table(snap, model)
    st = snap.contact
    closed = st.status != OPEN
    xc = model.cx[closed]
    width = 2.0 * float(xc.max()) if xc.size else 0.0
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
        "contact_force": float(st.lam_n.sum() * model.load_total / model.load_model),
        "events": snap.events,
    }
