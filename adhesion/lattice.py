"""Lattice geometry, neighbour stencils, elastic constants and the stability limit.

Two geometries (lattice units a = k1 = m = 1):

- ``layer``: one square layer of ``nx x ny`` nodes in the x-y plane, each moving in 3D, with
  N1 = 4 nearest and N2 = 4 diagonal neighbours and a foundation spring ``kf`` from every node to
  its rest position (the seed's elastic foundation).
- ``block``: a simple-cubic block of ``nx x ny x nz`` mobile nodes (N1 = 6, N2 = 12) resting on a
  fixed bottom layer; the top surface (plane nz) is open and at z = 0.

Springs: ``central`` (geometrically exact central force k (|d| - l0) d/|d|) or
``componentwise`` (the seed's Hooke law on relative displacements, k (u_nb - u), which is not
rotation invariant). Sides: ``open`` (no springs to the halo), ``fixed`` (springs to halo nodes
that never move) or ``periodic``; the low-x and low-y sides may instead be mirror planes
(``lattice.symmetry``), whose halo holds the mirror image of the first column or row.

Elastic constants are those of the displacement gradient G = du/dx: the stress is
sigma_iJ = C_iJkL G_kL, with the Cauchy (virial) stress of the springs. For central springs
the tensor has the usual symmetries; the 2D square lattice gives C11 = k1 + k2,
C12 = C44 = k2 (isotropic for k2 = k1/2), the simple-cubic C11 = k1 + 2 k2, C12 = C44 = k2
(per a, isotropic for k2 = k1). For componentwise springs C_iJkL = delta_ik S_JL with
S = (1/v) sum_n (k_n/2) n n (2D: S = (k1 + 2 k2) I; 3D: S = (k1 + 4 k2) I).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from adhesion import kernels as K
from contactlab import theory

GEOMETRIES = ("layer", "block")
SPRINGS = ("componentwise", "central")
SIDES = ("open", "fixed", "periodic")

KIND_ABSENT, KIND_FIXED, KIND_MOBILE, KIND_THERMO, KIND_IMAGE = 0, 1, 2, 3, 4


def stencil(geometry: str) -> tuple[np.ndarray, np.ndarray]:
    """Neighbour rest vectors (n, 3) and which are nearest (True) or next-nearest (False)."""
    if geometry == "layer":
        vec = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (1, 1, 0), (-1, -1, 0), (1, -1, 0), (-1, 1, 0)]
    elif geometry == "block":
        vec = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
        for a in range(3):
            for b in range(a + 1, 3):
                for sa in (1, -1):
                    for sb in (1, -1):
                        v = [0, 0, 0]
                        v[a], v[b] = sa, sb
                        vec.append(tuple(v))
    else:
        raise ValueError(f"geometry {geometry!r} not in {GEOMETRIES}")
    arr = np.array(vec, dtype=float)
    nearest = np.abs(arr).sum(axis=1) == 1
    return arr, nearest


def bond_forces(d: np.ndarray, rest: np.ndarray, k: np.ndarray, springs: str) -> np.ndarray:
    """Forces (n, 3) on a node from springs with separations ``d`` (n, 3) and rest vectors ``rest``.

    The same law as :func:`adhesion.kernels.springs.spring_force` (NumPy form).
    """
    if springs == "central":
        r = np.linalg.norm(d, axis=1)
        l0 = np.linalg.norm(rest, axis=1)
        return (k * (r - l0) / r)[:, None] * d
    return k[:, None] * (d - rest)


def stress(G: np.ndarray, geometry: str, springs: str, k1: float, k2: float) -> np.ndarray:
    """Virial stress of a lattice under a homogeneous displacement gradient ``G`` (dim x dim).

    sigma_iJ = (1/(2 v)) sum_n f_i(n) d_J(n) with d = (I + G) n the deformed bond; v = 1 the
    cell volume (area in 2D). For componentwise springs the bond vector in the virial is the
    rest vector (force conjugate of G). Returns (dim, dim).
    """
    rest, nearest = stencil(geometry)
    dim = 2 if geometry == "layer" else 3
    rest = rest[:, :dim]
    k = np.where(nearest, k1, k2)
    d = rest @ (np.eye(dim) + G).T
    if springs == "central":
        f = bond_forces(np.pad(d, ((0, 0), (0, 3 - dim))), np.pad(rest, ((0, 0), (0, 3 - dim))), k, springs)[:, :dim]
        return 0.5 * (f.T @ d)
    f = k[:, None] * (d - rest)
    return 0.5 * (f.T @ rest)


def elastic_constants(geometry: str, springs: str, k1: float = 1.0, k2: float = 0.5, eps: float = 1e-5) -> np.ndarray:
    """C_iJkL (dim^4) from the stress under small homogeneous strains (central differences)."""
    dim = 2 if geometry == "layer" else 3
    C = np.zeros((dim,) * 4)
    for a in range(dim):
        for b in range(dim):
            G = np.zeros((dim, dim))
            G[a, b] = eps
            C[:, :, a, b] = (stress(G, geometry, springs, k1, k2) - stress(-G, geometry, springs, k1, k2)) / (2 * eps)
    return C


def analytic_constants(geometry: str, springs: str, k1: float = 1.0, k2: float = 0.5) -> dict[str, float]:
    """The closed forms of C11, C12, C44 per unit cell (a = 1) from the spring stencils (docs/adhesion.md)."""
    if springs == "central":
        if geometry == "layer":
            return {"C11": k1 + k2, "C12": k2, "C44": k2}
        return {"C11": k1 + 2 * k2, "C12": k2, "C44": k2}
    s = k1 + 2 * k2 if geometry == "layer" else k1 + 4 * k2
    return {"C11": s, "C12": 0.0, "C44": s}


def isotropic_moduli(geometry: str, springs: str, k1: float, k2: float) -> tuple[float, float]:
    """Young's modulus and Poisson ratio of an isotropic central lattice (3D, or 2D as plane strain).

    For an anisotropic lattice the result uses the Voigt-averaged shear modulus and is an
    estimate; the Hertz comparisons use k2 = k1 (3D), where it is exact.
    """
    c = analytic_constants(geometry, springs, k1, k2)
    c11, c12, c44 = c["C11"], c["C12"], c["C44"]
    if geometry == "block":
        lam = c12
        mu = (c11 - c12 + 3 * c44) / 5.0 if not math.isclose(c11 - c12, 2 * c44) else c44
        E = mu * (3 * lam + 2 * mu) / (lam + mu)
        nu = lam / (2 * (lam + mu))
        return E, nu
    # 2D plane strain: lam = C12, mu = C44
    lam, mu = c12, c44
    nu = lam / (2 * (lam + mu))
    E = 2 * mu * (1 + nu)
    return E, nu


def lattice_reduced_modulus(geometry: str, springs: str, k1: float, k2: float) -> float:
    """E* = E/(1 - nu^2) of the lattice substrate under a rigid ball (:func:`isotropic_moduli`), lattice units."""
    E, nu = isotropic_moduli(geometry, springs, k1, k2)
    return theory.reduced_modulus(E, nu)


def omega_max(
    geometry: str, springs: str, k1: float, k2: float, kf: float = 0.0, mass: float = 1.0, nq: int = 33
) -> float:
    """Largest normal-mode frequency of the undeformed lattice (dynamical matrix over a q grid)."""
    rest, nearest = stencil(geometry)
    k = np.where(nearest, k1, k2)
    qs = np.linspace(0, np.pi, nq)
    dim = 2 if geometry == "layer" else 3
    grids = np.meshgrid(*([qs] * dim), indexing="ij")
    q = np.stack([g.ravel() for g in grids], axis=1)
    q = np.pad(q, ((0, 0), (0, 3 - dim)))
    phase = 1.0 - np.cos(q @ rest.T)  # (nq, nb)
    if springs == "central":
        nhat = rest / np.linalg.norm(rest, axis=1)[:, None]
        outer = nhat[:, :, None] * nhat[:, None, :]
        D = np.einsum("qb,b,bij->qij", phase, k, outer) + kf * np.eye(3)
        lam = np.linalg.eigvalsh(D).max()
    else:
        lam = (phase @ k).max() + kf
    return float(math.sqrt(lam / mass))


def stability_dt(geometry: str, springs: str, k1: float, k2: float, kf: float = 0.0, mass: float = 1.0) -> float:
    """The velocity-Verlet / BAOAB stability limit dt < 2/omega_max of the lattice."""
    return 2.0 / omega_max(geometry, springs, k1, k2, kf, mass)


@dataclass(frozen=True)
class Grid:
    """Padded grid: NX = nx + 2, NY = ny + 2, NZ = 1 (layer) or nz + 2 (block)."""

    geometry: str
    nx: int
    ny: int
    nz: int

    @property
    def shape(self) -> tuple[int, int, int]:
        if self.geometry == "layer":
            return (1, self.ny + 2, self.nx + 2)
        return (self.nz + 2, self.ny + 2, self.nx + 2)

    @property
    def size(self) -> int:
        a, b, c = self.shape
        return a * b * c

    @property
    def ksurf(self) -> int:
        return 0 if self.geometry == "layer" else self.nz

    @property
    def mobile_nodes(self) -> int:
        return self.nx * self.ny * (1 if self.geometry == "layer" else self.nz)

    def rest_positions(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rest coordinates (x, y, z) of every padded node, shape ``self.shape``."""
        NZ, NY, NX = self.shape
        kk, jj, ii = np.meshgrid(np.arange(NZ), np.arange(NY), np.arange(NX), indexing="ij")
        z = (kk - self.ksurf).astype(float) if self.geometry == "block" else np.zeros(self.shape)
        return (ii - 1).astype(float), (jj - 1).astype(float), z


def node_kinds(grid: Grid, sides: str, thermostat: str, mirror_x: bool = False, mirror_y: bool = False) -> np.ndarray:
    """The ``kind`` array (uint8, padded shape): absent/fixed/mobile/thermostatted/periodic image.

    thermostat: ``boundary`` (Langevin sources on the nodes next to the sides and, for the
    block, on the layer above the fixed bottom), ``all`` or ``none``. mirror_x / mirror_y: the
    low-x / low-y halo is the mirror image of the first column / row (a symmetry plane at
    x = -1/2 / y = -1/2, kind image, filled by the kernel); the nodes next to a mirror plane are
    interior nodes of the whole, so they carry no boundary sources.
    """
    kind = np.zeros(grid.shape, dtype=np.uint8)
    side_kind = {"open": KIND_ABSENT, "fixed": KIND_FIXED, "periodic": KIND_IMAGE}[sides]
    if grid.geometry == "layer":
        inner = (0, slice(1, -1), slice(1, -1))
    else:
        inner = (slice(1, -1), slice(1, -1), slice(1, -1))
        kind[0, :, :] = KIND_FIXED  # the fixed bottom layer
    kind[:, 0, :] = side_kind
    kind[:, -1, :] = side_kind
    kind[:, :, 0] = side_kind
    kind[:, :, -1] = side_kind
    if grid.geometry == "block":
        kind[0, :, :] = KIND_FIXED
        kind[-1, :, :] = KIND_ABSENT
    kind[inner] = KIND_MOBILE
    # a mirror halo is the image of the first column/row: a mobile node there, the side's kind at its ends
    if mirror_x:
        kind[:, :, 0] = np.where(kind[:, :, 1] == KIND_MOBILE, KIND_IMAGE, kind[:, :, 1])
    if mirror_y:
        kind[:, 0, :] = np.where(kind[:, 1, :] == KIND_MOBILE, KIND_IMAGE, kind[:, 1, :])
    if thermostat == "all":
        kind[inner] = KIND_THERMO
    elif thermostat == "boundary":
        mob = kind == KIND_MOBILE
        edge = np.zeros_like(mob)
        if sides != "periodic":
            edge[:, -2, :] = True
            edge[:, :, -2] = True
            if not mirror_y:  # a mirror plane is no boundary of the whole
                edge[:, 1, :] = True
            if not mirror_x:
                edge[:, :, 1] = True
        if grid.geometry == "block":
            edge[1, :, :] = True
        elif sides == "periodic":
            edge[:] = False  # a periodic layer has no boundary: no sources
        kind[mob & edge] = KIND_THERMO
    return kind


def weights(kind: np.ndarray, dtype: type = np.float64) -> np.ndarray:
    """1 where a node exists (springs to it act), 0 where absent."""
    return (kind > 0).astype(dtype)


def diagonal_stiffness(kind: np.ndarray, geometry: str, k1: float, k2: float, dtype: type = np.float64) -> np.ndarray:
    """Per node ``k1 sum_nn w + k2 sum_nnn w`` over its existing neighbours (flat, padded grid).

    The diagonal of the componentwise stiffness: the block kernel forms the force as
    ``k1 sum_nn u + k2 sum_nnn u - diag u_n`` (absent halo nodes keep u = 0). Zero on the halo.
    """
    w = weights(kind, np.float64)
    vec, nearest = stencil(geometry)
    pad = np.pad(w, 1)
    diag = np.zeros_like(w)
    for v, nn in zip(vec.astype(int), nearest, strict=True):
        k, j, i = v[2], v[1], v[0]
        shifted = pad[1 + k : pad.shape[0] - 1 + k, 1 + j : pad.shape[1] - 1 + j, 1 + i : pad.shape[2] - 1 + i]
        diag += (k1 if nn else k2) * shifted
    diag[(kind != KIND_MOBILE) & (kind != KIND_THERMO)] = 0.0
    return diag.astype(dtype).ravel()


def flat_forces(
    grid: Grid, u: np.ndarray, kind: np.ndarray, springs: str, k1: float, k2: float, kf: float
) -> np.ndarray:
    """Spring and foundation forces (3, N) for a displacement field u (3, N) (compiled kernel)."""
    NZ, NY, NX = grid.shape
    out = np.zeros_like(u)
    w = weights(kind, u.dtype).ravel()
    K.forces(u[0], u[1], u[2], w, NX, NY, NZ, k1, k2, kf, springs == "central", grid.geometry == "block", out)
    return out


def flat_energy(grid: Grid, u: np.ndarray, kind: np.ndarray, springs: str, k1: float, k2: float, kf: float) -> float:
    """Elastic energy of a displacement field u (3, N)."""
    NZ, NY, NX = grid.shape
    return float(
        K.potential_energy(
            u[0], u[1], u[2], kind.ravel(), NX, NY, NZ, k1, k2, kf, springs == "central", grid.geometry == "block"
        )
    )
