"""The FE model of one run: mesh, materials, boundary conditions, stiffness parts, contact set.

Each part comes from a builder function of the config (pure where the part is data):
:func:`build_material`, :func:`mesh_focus` and :func:`build_mesh`, :func:`fixed_dofs`,
:func:`assemble_stiffness`, :func:`contact_candidates`, :func:`elimination_order` and
:func:`build_contact`. :class:`IndentModel` puts them together and owns the one piece of state,
the cache of stiffness factorizations per step length (:meth:`IndentModel.factors`).

Per step of length dt the stiffness K(dt) = K_layer + C_eff(dt) K_substrate(unit) (eq. 21) is the
same for every step of that length, so it is factored once (SuperLU, nested dissection with the
contact dofs last, :mod:`fem_indent.linalg`), and the contact flexibility G = (K^{-1})_cc comes
from the trailing block of the factors.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from contactlab.config import Config
from fem_indent import assembly
from fem_indent.contact import CondensedContact, indenter_profile
from fem_indent.linalg import TrailingLU
from fem_indent.material import Wiechert, unit_elasticity
from fem_indent.mesh import Mesh, layered_strip, nested_dissection

#: bounds of the Hertz contact estimate that focuses the mesh of a curved indenter, as fractions
#: of the model half width: the grading needs a focus inside the model and away from its side
FOCUS_MIN, FOCUS_MAX = 0.05, 0.8
#: decimals of dt [s] in the key of the factorization cache: step lengths that differ only by the
#: round-off of the time grid share one factorization
DT_KEY_DECIMALS = 12


@dataclass(frozen=True)
class ContactCandidates:
    """The top-surface nodes the indenter face can reach: node indices, x [mm], profile phi [mm]."""

    nodes: np.ndarray
    x: np.ndarray
    phi: np.ndarray


@dataclass(frozen=True)
class EliminationOrder:
    """Elimination order of the free dofs, the contact dofs last.

    perm: free-dof index eliminated k-th; iperm: its inverse; trail: which contact dof (index
    into the contact-dof order [x..., y...]) sits at each trailing position.
    """

    perm: np.ndarray
    iperm: np.ndarray
    trail: np.ndarray


def build_material(cfg: Config) -> Wiechert:
    """The Wiechert substrate of ``cfg.substrate`` (C_inf, Prony arms, nu)."""
    sub = cfg.substrate
    return Wiechert(sub.C_inf, tuple(a["C"] for a in sub.prony), tuple(a["tau"] for a in sub.prony), sub.nu)


def mesh_focus(cfg: Config, visco: Wiechert) -> float:
    """x [mm] the mesh grades towards: the flat punch's edge, or the Hertz estimate of the contact
    half-width (radius, axisymmetric) of a curved indenter on the instantaneous substrate (force
    control) or at the largest penetration D, sqrt(R D) (penetration control)."""
    g = cfg.geometry
    if g.indenter == "flat":
        return g.indenter_half_width
    if cfg.load.control == "penetration":
        b = np.sqrt(g.indenter_radius * cfg.load.penetration)
        return float(np.clip(b, FOCUS_MIN * g.half_width, FOCUS_MAX * g.half_width))
    E = visco.C_instant / (1.0 - cfg.substrate.nu**2)
    R, F = g.indenter_radius, cfg.load.force
    b = (3.0 * F * R / (4.0 * E)) ** (1.0 / 3.0) if g.mode == "axisymmetric" else np.sqrt(4.0 * F * R / (np.pi * E))
    return float(np.clip(b, FOCUS_MIN * g.half_width, FOCUS_MAX * g.half_width))


def build_mesh(cfg: Config, focus: float) -> Mesh:
    """The layered strip of ``cfg.geometry`` graded towards ``focus`` [mm]."""
    g = cfg.geometry
    return layered_strip(g.half_width, g.depth, g.layer_thickness, focus, cfg.mesh.refinement, cfg.mesh.edge_grading)


def fixed_dofs(mesh: Mesh, right_boundary: str) -> np.ndarray:
    """(n_dof,) True where the displacement is prescribed (zero): the bottom fully, u_x on the
    symmetry plane / axis, and u_x on the side with a ``roller`` right boundary."""
    fixed = np.zeros(2 * mesh.n_nodes, dtype=bool)
    fixed[2 * mesh.bottom] = True
    fixed[2 * mesh.bottom + 1] = True
    fixed[2 * mesh.axis] = True
    if right_boundary == "roller":
        fixed[2 * mesh.right] = True
    return fixed


def assemble_stiffness(
    mesh: Mesh, gd: assembly.GaussData, layer_E: float, D_layer: np.ndarray, D_sub: np.ndarray, free: np.ndarray
) -> tuple[sp.csc_matrix, sp.csc_matrix]:
    """The stiffness of the layer (modulus layer_E [MPa]) and of the substrate at unit modulus, on
    the free dofs (free-dof order) [N/mm]; D_layer, D_sub: unit elasticity matrices (4, 4)."""
    n_dof = 2 * mesh.n_nodes
    mat = mesh.material
    D = np.where((mat == 0)[:, None, None], D_layer[None], D_sub[None])
    ke = assembly.element_stiffness(gd, D)
    lay = (mat == 0).astype(float)[:, None, None]
    K_layer = assembly.assemble(gd.edofs, ke * lay * layer_E, n_dof)
    K_sub = assembly.assemble(gd.edofs, ke * (1.0 - lay), n_dof)
    sel = sp.csr_matrix((np.ones(free.size), (np.arange(free.size), free)), shape=(free.size, n_dof))
    return (sel @ K_layer @ sel.T).tocsc(), (sel @ K_sub @ sel.T).tocsc()


def contact_candidates(mesh: Mesh, cfg: Config) -> ContactCandidates:
    """The top nodes where the indenter profile of ``cfg.geometry`` is defined (finite phi)."""
    g = cfg.geometry
    xt = mesh.nodes[mesh.top, 0]
    phi = indenter_profile(xt, g.indenter, g.indenter_half_width, g.indenter_radius)
    cand = np.isfinite(phi)
    return ContactCandidates(mesh.top[cand], xt[cand], phi[cand])


def free_positions(free: np.ndarray, n_dof: int) -> np.ndarray:
    """(n_dof,) index of each dof among the free dofs, -1 where prescribed."""
    pos = np.full(n_dof, -1, dtype=np.int64)
    pos[free] = np.arange(free.size)
    return pos


def elimination_order(mesh: Mesh, cnodes: np.ndarray, free: np.ndarray, cpos: np.ndarray) -> EliminationOrder:
    """Nested dissection of the free dofs with the contact nodes last; cpos: free-dof position of
    each contact dof (-1 where prescribed)."""
    order = nested_dissection(mesh.nx + 1, mesh.ny + 1, last=cnodes)
    dofs = np.stack((2 * order, 2 * order + 1), axis=1).ravel()
    p = free_positions(free, 2 * mesh.n_nodes)[dofs]
    perm = p[p >= 0]
    iperm = np.empty_like(perm)
    iperm[perm] = np.arange(perm.size)
    ok = np.flatnonzero(cpos >= 0)
    trailing_free = perm[perm.size - ok.size :]
    where = {int(f): k for k, f in enumerate(cpos[ok])}
    trail = np.array([ok[where[int(f)]] for f in trailing_free], dtype=np.int64)
    return EliminationOrder(perm, iperm, trail)


def build_contact(cfg: Config, cand: ContactCandidates, fixed: np.ndarray, load_model: float) -> CondensedContact:
    """The condensed contact problem on the candidates; no tangential force where u_x is fixed.

    load_model [N/mm or N]: the force the modelled part carries (force control); under
    penetration control the tolerances scale with ``load.penetration`` instead."""
    c = cfg.contact
    if cfg.load.control == "penetration":
        return CondensedContact(
            cand.phi,
            fixed[2 * cand.nodes],
            c.mu,
            c.eps,
            0.0,
            cfg.solver.max_events,
            control="penetration",
            depth_scale=cfg.load.penetration,
        )
    return CondensedContact(cand.phi, fixed[2 * cand.nodes], c.mu, c.eps, load_model, cfg.solver.max_events)


class IndentModel:
    """Mesh, materials, boundary conditions, stiffness factorizations and contact set of a config."""

    def __init__(self, cfg: Config) -> None:
        self.cfg = cfg
        self.axisymmetric = cfg.geometry.mode == "axisymmetric"
        self.visco = build_material(cfg)
        self.load_total = cfg.load.force
        #: the force the modelled part carries: half of it in plane strain (symmetry), all of it axisymmetric
        self.load_model = self.load_total if self.axisymmetric else 0.5 * self.load_total
        #: full-model force over the modelled part's force (2 in plane strain: the half model)
        self.full_model_factor = 1.0 if self.axisymmetric else 2.0
        focus = mesh_focus(cfg, self.visco)
        t = _time.perf_counter()
        self.mesh: Mesh = build_mesh(cfg, focus)
        self.gd = assembly.gauss_data(self.mesh, self.axisymmetric, bbar=cfg.mesh.integration == "bbar")
        self.n_dof = 2 * self.mesh.n_nodes
        self.D_layer = unit_elasticity(cfg.layer.nu)
        self.D_sub = unit_elasticity(cfg.substrate.nu)
        self.fixed = fixed_dofs(self.mesh, cfg.geometry.right_boundary)
        self.free = np.flatnonzero(~self.fixed)
        self.K_layer, self.K_sub = assemble_stiffness(
            self.mesh, self.gd, cfg.layer.E, self.D_layer, self.D_sub, self.free
        )
        mat = self.mesh.material
        self.sub_gp = np.flatnonzero(np.repeat(mat == 1, 4)).astype(np.int64)
        self.layer_gp = np.flatnonzero(np.repeat(mat == 0, 4)).astype(np.int64)
        cand = contact_candidates(self.mesh, cfg)
        self.top = self.mesh.top
        self.cnodes, self.cx, self.cphi = cand.nodes, cand.x, cand.phi
        self.N = self.cnodes.size
        self.cdofs = np.concatenate((2 * self.cnodes, 2 * self.cnodes + 1))
        self.cpos = free_positions(self.free, self.n_dof)[self.cdofs]  # -1 where prescribed
        self.contact = build_contact(cfg, cand, self.fixed, self.load_model)
        self._factors: dict[float, tuple] = {}
        order = elimination_order(self.mesh, self.cnodes, self.free, self.cpos)
        self.perm, self.iperm, self.trail = order.perm, order.iperm, order.trail
        # the two stiffness parts in elimination order, combined per dt in :meth:`factors`
        self._K_layer_p = self.K_layer.tocsr()[self.perm][:, self.perm].tocsc()
        self._K_sub_p = self.K_sub.tocsr()[self.perm][:, self.perm].tocsc()
        self.timings = {"assembly_s": _time.perf_counter() - t, "factor_s": 0.0, "flexibility_s": 0.0}

    # ---------------------------------------------------------------------------- linear algebra
    def factors(self, dt: float) -> tuple[TrailingLU, np.ndarray]:
        """(LU, G) for steps of length dt [s] (dt = 0: the instantaneous response), cached.

        LU: :class:`fem_indent.linalg.TrailingLU` of K(dt) in elimination order (contact dofs last);
        G (2N, 2N) = (K^{-1})_cc [mm/N] in the contact-dof order [x..., y...], from the trailing
        Schur complement of the factors (no extra solves).
        """
        key = round(float(dt), DT_KEY_DECIMALS)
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
        """(n_dof,) displacements [mm] from the free-dof values (zero where prescribed)."""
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
