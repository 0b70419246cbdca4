"""Rigid indenter, node-to-segment contact condensed onto the contact nodes, and the friction law.

Sign conventions (all per contact node i of the top surface, half model):
- lam_n[i] >= 0 [N/mm or N] is the normal contact force (Lagrange multiplier, eqs. 13-14): it
  pushes the node down (-y) and the indenter up. Load control: sum_i lam_n[i] = P (eq. 36).
- lam_t[i] [N/mm or N] is the tangential contact force on the body, +x positive.
- delta [mm] is the indenter penetration (its displacement downward); the indenter face is at
  y = -delta + phi(x), phi the profile (0 for a flat punch). The gap (eq. 6) is
  g_i = phi(x_i) - delta - u_y,i >= 0 (the node may not pass above the face). Penetration
  control: delta = D prescribed in place of the load equation, sum_i lam_n[i] is the outcome;
  delta < 0 is an indenter lifted above the undeformed surface.
- u_t[i] = u_x,i - ref_i is the relative tangential displacement since the node came into
  contact (the rigid indenter does not move sideways, by symmetry).

Target segment: the rigid indenter face, so the node-to-segment operators C_n, C_T (eq. 25) of
a node reduce to (-e_y, +1 on delta) and e_x: the normal of the flat/curved face at a node is
taken vertical (small slopes), exact for the flat punch.

Friction (local-nonlinear law, eqs. 4-5): lam_t = -mu lam_n phi_eps(|u_t|) sign(u_t) with
phi_eps = |u_t|/eps below eps (micro-slip: tangential stiffness mu lam_n / eps, eq. 27) and 1 above
(macro-slip). eps = 0 is classical Coulomb (stick: u_t frozen while |lam_t| < mu lam_n), mu = 0 is
frictionless (lam_t = 0 exactly).

The adaptive incremental procedure (section IV) runs on the condensed equations
u_c = u_free(s) + G f_c, with G = (K^{-1})_cc the flexibility of the contact dofs and s in [0, 1]
the fraction of a step: the step's external change (load or penetration increment and the
relaxation forces of the viscoelastic substrate) is applied proportionally to s. Each increment keeps the contact
statuses fixed, solves the (bilinear in micro-slip) equations exactly by Newton iteration on the
small dense system, and is scaled back so that exactly one status change (new contact,
separation, micro- to macro-slip, macro- to micro-slip / slip to stick) happens at its end
(the search for that end: :func:`fem_indent.events.next_event`). A node whose force falls to
zero separates (receding contact when the indenter comes back up); with every node open the
indenter carries no force, which is a valid state under penetration control.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial

import numpy as np
import scipy.linalg as sla

from fem_indent.events import EVENT_REACHED, ContactNotSettled, NoConvergence, next_event

__all__ = [
    "OPEN",
    "SLIP",
    "STATE_NAMES",
    "STICK",
    "CondensedContact",
    "ContactNotSettled",
    "ContactState",
    "friction_force",
    "indenter_profile",
]

OPEN, STICK, SLIP = 0, 1, 2
STATE_NAMES = {OPEN: "open", STICK: "stick", SLIP: "slip"}

#: relative tolerance on the flat punch's half width: the node at its edge is a contact candidate
#: although mesh coordinates carry round-off
FLAT_EDGE_TOL = 1e-12
#: Newton iterations of one increment before it counts as not converged (chord and fresh ones)
MAX_NEWTON_ITERATIONS = 40
#: after this many iterations with a fresh Jacobian each, Newton is abandoned (the increment is halved)
MAX_FRESH_NEWTON = 25
#: relative size of the Newton update that counts as converged
NEWTON_TOL = 1e-12
#: below this relative update size, an update that no longer halves is the round-off floor: converged
ROUNDOFF_FLOOR = 1e-10
#: the chord iteration (kept Jacobian) goes on while each update is below this fraction of the last
CHORD_CONTRACTION = 0.1
#: scale floor [mm] of the penetration in the update size (delta = 0 at the start of a load)
DELTA_SCALE_FLOOR = 1e-12
#: guard against division by zero in scales (forces [N/mm or N], flexibilities [mm/N])
TINY = 1e-300
#: increments of one step at most: INCREMENTS_PER_EVENT per allowed event plus EXTRA_INCREMENTS
#: (an event can take a few increments: shortened ones and ones that stop short on a nonlinear path)
INCREMENTS_PER_EVENT, EXTRA_INCREMENTS = 20, 100
#: events kept in ContactState.event_log (the count in ContactState.events goes on)
EVENT_LOG_LENGTH = 10000


def indenter_profile(x: np.ndarray, kind: str, half_width: float, radius: float) -> np.ndarray:
    """Height phi(x) [mm] of the indenter face above its lowest point; inf where there is no face.

    flat: 0 on |x| <= half_width; sphere / cylinder: R - sqrt(R^2 - x^2) on |x| < R.
    """
    x = np.abs(np.asarray(x, dtype=float))
    if kind == "flat":
        return np.where(x <= half_width * (1.0 + FLAT_EDGE_TOL), 0.0, np.inf)
    with np.errstate(invalid="ignore"):
        phi = radius - np.sqrt(radius * radius - x * x)
    return np.where(x < radius, phi, np.inf)


def friction_force(u_t: np.ndarray, lam_n: np.ndarray, mu: float, eps: float) -> np.ndarray:
    """Tangential contact force of the local-nonlinear law (eqs. 4-5) for eps > 0 [N/mm or N].

    lam_t = -mu lam_n min(|u_t| / eps, 1) sign(u_t); u_t in mm, lam_n >= 0.
    """
    u_t = np.asarray(u_t, dtype=float)
    return -mu * np.asarray(lam_n, dtype=float) * np.clip(u_t / eps, -1.0, 1.0)


@dataclass
class ContactState:
    """Statuses and forces of the N contact candidate nodes (see module docstring for signs)."""

    status: np.ndarray  # (N,) OPEN / STICK / SLIP
    sign: np.ndarray  # (N,) slip direction +-1 (sign of u_t in macro-slip)
    ref: np.ndarray  # (N,) u_x at contact onset (or where stuck, eps = 0), mm
    lam_t: np.ndarray
    lam_n: np.ndarray
    delta: float
    ux: np.ndarray  # (N,) body displacements at the contact nodes, mm
    uy: np.ndarray
    events: int = 0
    event_log: list = field(default_factory=list)

    def copy(self) -> ContactState:
        return ContactState(
            self.status.copy(),
            self.sign.copy(),
            self.ref.copy(),
            self.lam_t.copy(),
            self.lam_n.copy(),
            float(self.delta),
            self.ux.copy(),
            self.uy.copy(),
            self.events,
            list(self.event_log),
        )

    @property
    def u_t(self) -> np.ndarray:
        return np.where(self.status != OPEN, self.ux - self.ref, 0.0)

    def forces(self) -> np.ndarray:
        """Contact forces on the body at the contact dofs (2N,): [lam_t..., -lam_n...]."""
        return np.concatenate((self.lam_t, -self.lam_n))


class CondensedContact:
    """The contact problem of one run on its N candidate nodes.

    phi: (N,) profile heights at the nodes [mm]; fixed_x: (N,) True where u_x is prescribed
    (symmetry axis) so there is no tangential force; mu, eps: friction; load_scale: a typical
    total contact force [N/mm or N] for the relative tolerances (force control).
    control: ``"force"`` (the control value P of :meth:`step` is the load, sum lam_n = P) or
    ``"penetration"`` (P is the prescribed delta [mm]); depth_scale [mm]: a typical penetration,
    whose force with every candidate in contact sets the tolerances' force scale (penetration
    control, from the first step's flexibility).
    """

    def __init__(
        self,
        phi: np.ndarray,
        fixed_x: np.ndarray,
        mu: float,
        eps: float,
        load_scale: float,
        max_events: int,
        control: str = "force",
        depth_scale: float = 0.0,
    ) -> None:
        if control not in ("force", "penetration"):
            raise ValueError(f"control = {control!r}: must be 'force' or 'penetration'")
        self.phi = np.asarray(phi, dtype=float)
        self.fixed_x = np.asarray(fixed_x, dtype=bool)
        self.N = self.phi.size
        self.mu = float(mu)
        self.eps = float(eps)
        self.control = control
        self.depth_scale = float(depth_scale)
        self.lam_scale: float | None = load_scale / self.N if control == "force" else None
        self.max_events = int(max_events)
        self._jac: tuple | None = None

    def initial_state(self) -> ContactState:
        """Unloaded state: nodes touching the face (phi = 0) closed and stuck, others open."""
        N = self.N
        status = np.where(self.phi <= 0.0, STICK, OPEN).astype(np.int64)
        z = np.zeros(N)
        return ContactState(status, np.ones(N), z.copy(), z.copy(), z.copy(), 0.0, z.copy(), z.copy())

    # ------------------------------------------------------------------ equations at fixed status
    def _residual(
        self, G: np.ndarray, ufree: np.ndarray, P: float, st: ContactState, z: np.ndarray, build: bool
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray, np.ndarray]:
        """Residual r(z) of the condensed equations at fixed statuses, and its Jacobian if ``build``.

        Rows: N tangential (friction law or lam_t = 0), N normal (zero gap, scaled by the contact
        stiffness, or lam_n = 0), 1 control (load: sum lam_n = P; penetration: delta = P).
        Returns (r, J, u_x, u_y).
        """
        N = self.N
        Gxx, Gxy = G[:N, :N], G[:N, N:]
        Gyx, Gyy = G[N:, :N], G[N:, N:]
        ks = self._ks
        closed = st.status != OPEN
        fric = (self.mu > 0.0) & closed & ~self.fixed_x
        stick = fric & (st.status == STICK)
        slip = fric & (st.status == SLIP)
        k = self.mu / self.eps if self.eps > 0.0 else 0.0
        lt, ln, d = z[:N], z[N : 2 * N], z[2 * N]
        ux = ufree[:N] + Gxx @ lt - Gxy @ ln
        uy = ufree[N:] + Gyx @ lt - Gyy @ ln
        r = np.empty(2 * N + 1)
        r[:N] = lt
        if self.eps > 0.0:
            ut = ux - st.ref
            r[:N][stick] = lt[stick] + k * ln[stick] * ut[stick]
        else:
            r[:N][stick] = ks * (ux[stick] - st.ref[stick])
        r[:N][slip] = lt[slip] + self.mu * st.sign[slip] * ln[slip]
        r[N : 2 * N] = np.where(closed, ks * (self.phi_c - d - uy), ln)
        r[2 * N] = ln.sum() - P if self.control == "force" else d - P
        if not build:
            return r, None, ux, uy
        idx = np.arange(N)
        J = np.zeros((2 * N + 1, 2 * N + 1))
        rs = idx[stick]
        if self.eps > 0.0:
            J[idx, idx] = 1.0
            J[np.ix_(rs, idx)] += k * ln[rs, None] * Gxx[rs]
            J[np.ix_(rs, N + idx)] -= k * ln[rs, None] * Gxy[rs]
            J[rs, N + rs] += k * ut[rs]
        else:
            nst = idx[~stick]
            J[nst, nst] = 1.0
            J[np.ix_(rs, idx)] = ks * Gxx[rs]
            J[np.ix_(rs, N + idx)] = -ks * Gxy[rs]
        J[idx[slip], N + idx[slip]] = self.mu * st.sign[slip]
        rc = idx[closed]
        J[np.ix_(N + rc, idx)] = -ks * Gyx[rc]
        J[np.ix_(N + rc, N + idx)] = ks * Gyy[rc]
        J[N + rc, 2 * N] = -ks
        ro = idx[~closed]
        J[N + ro, N + ro] = 1.0
        if self.control == "force":
            J[2 * N, N : 2 * N] = 1.0
        else:
            J[2 * N, 2 * N] = 1.0
        return r, J, ux, uy

    def _solve(
        self, G: np.ndarray, ufree: np.ndarray, P: float, st: ContactState, x0: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Solve the condensed equations for statuses ``st``; returns (z, u_x, u_y), z = [lam_t, lam_n, delta].

        The equations are linear except the micro-slip law lam_t = -(mu/eps) lam_n u_t (bilinear).
        Newton iteration with the Jacobian kept while it converges fast (a factorization is reused
        across increments and steps with the same statuses), refreshed otherwise.
        """
        N = self.N
        closed = st.status != OPEN
        stick = (self.mu > 0.0) & closed & ~self.fixed_x & (st.status == STICK)
        nonlinear = self.eps > 0.0 and bool(stick.any())
        force_scale = abs(P) if self.control == "force" else 0.0  # P is a depth under penetration control
        key = (st.status.tobytes(), st.sign.tobytes())
        z = x0.copy()
        if self._jac is None or self._jac[0] != key or self._jac[2] is not G:
            r, J, _, _ = self._residual(G, ufree, P, st, z, build=True)
            self._jac = (key, self._lu(J), G)
        else:
            r, _, _, _ = self._residual(G, ufree, P, st, z, build=False)
        prev = np.inf
        newton = False  # False: chord iterations with the kept Jacobian; True: a fresh one each time
        for it in range(MAX_NEWTON_ITERATIONS):
            dz = sla.lu_solve(self._jac[1], -r, check_finite=False)
            z += dz
            if not nonlinear:
                break
            size = np.abs(dz[: 2 * N]).max() / max(force_scale, np.abs(z[: 2 * N]).max(), TINY)
            size = max(size, abs(dz[2 * N]) / max(abs(z[2 * N]), DELTA_SCALE_FLOOR))
            if size <= NEWTON_TOL or (newton and size < ROUNDOFF_FLOOR and size > 0.5 * prev):
                break  # converged (or at the round-off floor)
            if not np.isfinite(size) or (newton and it > MAX_FRESH_NEWTON):
                raise NoConvergence()
            newton = newton or size > CHORD_CONTRACTION * prev
            prev = size
            r, J, _, _ = self._residual(G, ufree, P, st, z, build=newton)
            if newton:
                self._jac = (key, self._lu(J), G)
        else:
            raise NoConvergence()
        # rows that only say "this force is zero": make it exactly zero (not LU round-off)
        z[:N][~((self.mu > 0.0) & closed & ~self.fixed_x)] = 0.0
        z[N : 2 * N][~closed] = 0.0
        r, _, ux, uy = self._residual(G, ufree, P, st, z, build=False)
        return z, ux, uy

    def _solve_at(
        self,
        s: float,
        G: np.ndarray,
        ufree0: np.ndarray,
        du_free: np.ndarray,
        P0: float,
        dP: float,
        st: ContactState,
        x0: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`_solve` at the fraction s of a step (the step's change applied proportionally)."""
        return self._solve(G, ufree0 + s * du_free, P0 + s * dP, st, x0)

    @staticmethod
    def _lu(J: np.ndarray) -> tuple:
        try:
            lu = sla.lu_factor(J, check_finite=False)
        except (ValueError, np.linalg.LinAlgError) as exc:
            raise ContactNotSettled(f"singular contact system ({exc})") from None
        if not np.all(np.isfinite(lu[0])) or np.any(np.diag(lu[0]) == 0.0):
            raise ContactNotSettled("singular contact system (no node can carry the load)")
        return lu

    def _measures(
        self, st: ContactState, z: np.ndarray, ux: np.ndarray, uy: np.ndarray, ux_s0: np.ndarray
    ) -> np.ndarray:
        """(2N,) relative distances to the next event: >= 0 while the statuses are valid."""
        N = self.N
        lt, ln, d = z[:N], z[N : 2 * N], z[2 * N]
        closed = st.status != OPEN
        m = np.full(2 * N, np.inf)
        gap = self.phi_c - d - uy
        m[:N] = np.where(closed, ln / self.lam_scale, gap * self._ks / self.lam_scale)
        fric = (self.mu > 0.0) & closed & ~self.fixed_x
        stick = fric & (st.status == STICK)
        slip = fric & (st.status == SLIP)
        if self.eps > 0.0:
            ut = ux - st.ref
            m[N:][stick] = (self.eps - np.abs(ut[stick])) / self.eps
            m[N:][slip] = (st.sign[slip] * ut[slip] - self.eps) / self.eps
        else:
            m[N:][stick] = (self.mu * ln[stick] - np.abs(lt[stick])) / self.lam_scale
            m[N:][slip] = st.sign[slip] * (ux[slip] - ux_s0[slip]) * self._ks / self.lam_scale
        return m

    def _switch(self, st: ContactState, j: int, z: np.ndarray, ux: np.ndarray) -> str:
        """Apply the event of measure j (node j % N) to the statuses; returns its name."""
        N = self.N
        i = j % N
        if j < N:
            if st.status[i] == OPEN:
                st.status[i] = STICK
                st.ref[i] = ux[i]
                return "contact"
            st.status[i] = OPEN
            z[i] = 0.0
            z[N + i] = 0.0
            return "separation"
        if st.status[i] == STICK:
            st.status[i] = SLIP
            if self.eps > 0.0:
                st.sign[i] = 1.0 if ux[i] - st.ref[i] >= 0.0 else -1.0
            else:
                st.sign[i] = -1.0 if z[i] >= 0.0 else 1.0
            return "macro-slip"
        st.status[i] = STICK
        if self.eps == 0.0:
            st.ref[i] = ux[i]
        return "stick"

    def penetration_force_scale(self, G: np.ndarray) -> float:
        """Mean nodal force [N/mm or N] that presses every candidate node down by depth_scale
        (profile ignored) with flexibility G: the tolerances' force scale under penetration control."""
        N = self.N
        try:
            lam = np.linalg.solve(G[N:, N:], np.full(N, self.depth_scale))
        except np.linalg.LinAlgError:
            lam = np.full(N, self.depth_scale * self._ks)
        return max(float(np.abs(lam).mean()), TINY)

    # ------------------------------------------------------------------------------ one step
    def step(
        self,
        G: np.ndarray,
        state: ContactState,
        du_free: np.ndarray,
        P0: float,
        dP: float,
        t0: float = 0.0,
        dt: float = 0.0,
    ) -> ContactState:
        """Advance the contact state over one step.

        G: (2N, 2N) flexibility of the contact dofs for this step's stiffness [mm/N];
        state: the state at the start; du_free: (2N,) displacement change of the contact dofs over
        the whole step if the contact forces were held (relaxation), mm; P0, dP: the control value
        at the start and its change (the load, or the penetration [mm] under penetration control).
        t0, dt only label the events (time t0 + s dt). Returns the end state; raises
        ContactNotSettled after ``max_events`` events in the step.
        """
        N = self.N
        self._ks = 1.0 / max(float(np.mean(np.diag(G)[N:])), TINY)
        if self.lam_scale is None:
            self.lam_scale = self.penetration_force_scale(G)
        self.phi_c = np.where(np.isfinite(self.phi), self.phi, 0.0)
        st = state.copy()
        ufree0 = np.concatenate((st.ux, st.uy)) - G @ st.forces()
        z0 = np.concatenate((st.lam_t, st.lam_n, [st.delta]))
        ux0, uy0 = st.ux.copy(), st.uy.copy()
        s0 = 0.0
        n_events = 0
        n_increments = 0
        while s0 < 1.0:
            n_increments += 1
            if n_increments > INCREMENTS_PER_EVENT * self.max_events + EXTRA_INCREMENTS:
                raise ContactNotSettled(
                    f"the increments do not reach the end of the step from t = {t0:.6g} s "
                    f"(increment {n_increments}, s = {s0:.6g})"
                )
            m0 = np.maximum(self._measures(st, z0, ux0, uy0, ux0), 0.0)
            solve = partial(self._solve_at, G=G, ufree0=ufree0, du_free=du_free, P0=P0, dP=dP, st=st, x0=z0)
            measures = partial(self._measures, st, ux_s0=ux0)
            inc = next_event(solve, measures, s0, (z0, ux0, uy0), m0, t0 + s0 * dt, n_increments)
            s1, z0, ux0, uy0, target = inc.s, inc.z, inc.ux, inc.uy, inc.target
            if target >= 0 and s1 < 1.0 and abs(inc.measures[target]) <= EVENT_REACHED:
                name = self._switch(st, target, z0, ux0)
                n_events += 1
                st.events += 1
                if len(st.event_log) < EVENT_LOG_LENGTH:
                    st.event_log.append((t0 + s1 * dt, name, int(target % N)))
                if n_events > self.max_events:
                    raise ContactNotSettled(
                        f"more than {self.max_events} contact events in the step from t = {t0:.6g} s "
                        f"(increment {n_increments}, s = {s1:.6g})"
                    )
            # otherwise the increment stopped short of the event (nonlinear path) or was shortened
            # for convergence: go on from s1
            s0 = s1
        st.lam_t, st.lam_n, st.delta = z0[:N].copy(), z0[N : 2 * N].copy(), float(z0[2 * N])
        st.ux, st.uy = ux0.copy(), uy0.copy()
        return st
