"""Numba kernels of the adhesive lattice: one fused force-and-integrate sweep per time step.

Modules, one job each: :mod:`~adhesion.kernels.cpu` (LLVM options, MXCSR),
:mod:`~adhesion.kernels.params` (the parameter arrays' index tables, scratch layout),
:mod:`~adhesion.kernels.noise` (the thermostat's hash), :mod:`~adhesion.kernels.integrator` (the
BAOAB update), :mod:`~adhesion.kernels.springs` (spring forces), :mod:`~adhesion.kernels.ball`
(the ball's force, gluing, the ball's step), :mod:`~adhesion.kernels.checks` (non-finite checks),
:mod:`~adhesion.kernels.sweeps` (row sweeps), :mod:`~adhesion.kernels.pairs` (two steps a sweep),
:mod:`~adhesion.kernels.halo` (periodic and mirror halos), :mod:`~adhesion.kernels.diagnostics`
(forces, energy, contact observables) and :mod:`~adhesion.kernels.run` (the time loop,
:func:`run_chunk`).

This package's face is the kernels' entry points, what the lattice's Python modules call
(:mod:`adhesion.simulate`, :mod:`adhesion.model`, :mod:`adhesion.machine`, :mod:`adhesion.lattice`,
:mod:`adhesion.bench`): the time loop :func:`run_chunk`, the diagnostics :func:`forces`,
:func:`potential_energy`, :func:`ball_contact` and :func:`surface_max_uz`, the builders of the
parameter arrays :func:`float_params` and :func:`int_params`, the indices of those arrays the
drivers set or read (``P_*``, ``I_*``) and the scratch sizes they allocate by (``CENTRAL_BAND_ROWS``,
``N_FORWARD``, ``PAIR_SLOTS``). The building blocks are not in it: a test that needs one (a halo
fill, the noise, one node's force, an index the drivers do not use) imports it from the submodule
that defines it, e.g. ``from adhesion.kernels.halo import _periodic_halo``; the submodules are the
test surface, and importing one runs this package first (so :mod:`~adhesion.kernels.cpu` first).

Layout (see :mod:`adhesion.lattice`): every field is a flat array over a padded grid of
``NZ x NY x NX`` nodes (C order, index ``n = (k*NY + j)*NX + i``) with a one-node halo on every
side that carries the boundary condition, so the stencil needs no bounds checks:

- ``kind`` (uint8): 0 absent (open side, open top), 1 fixed (fixed side, the block's fixed
  bottom layer), 2 mobile, 3 mobile and thermostatted (Langevin source), 4 periodic or mirror
  image (filled after every step by :func:`~adhesion.kernels.halo._periodic_halo` or
  :func:`~adhesion.kernels.halo._mirror_halo`).
- ``w`` (float): 1 where a node exists (kind > 0), else 0; a spring to a halo node is multiplied
  by it, so an open side has no spring, a fixed side a spring to a node that never moves.
- ``U``, ``V``: displacement from the rest position and velocity, shape ``(2, 3, N)``: two
  buffers (ping-pong) of the three components; ``cur`` says which holds the present state, so a
  failed step leaves the last good state untouched. The other buffer holds an earlier state: the
  step before after a single sweep, two steps back after a two-step one. The block kernels read
  ``U[cur]`` (and the componentwise one also ``V[cur]`` and writes ``U[nxt]``, ``V[nxt]``) as one
  flat (3 N) array, the components N apart: a stencil then needs one pointer per row of
  neighbours instead of three, and the loops keep their pointers in registers.
- ``diag`` (float): per mobile node ``k1 sum_nn w + k2 sum_nnn w`` (0 on the halo): the block's
  componentwise force is ``k1 sum_nn u + k2 sum_nnn u - diag u`` (absent nodes keep u = 0), and
  in a block sweep ``diag = 0`` marks the halo nodes between rows, which keep their state.
- ``tension`` (bands, 2, 9, (CENTRAL_BAND_ROWS + 2) NX): the central block's spring tensions,
  computed once per spring per step (:func:`~adhesion.kernels.springs._spring_row`) into two
  cache-sized tiles per band of rows, just before the force-and-update sweep of a plane needs
  them (:func:`~adhesion.kernels.springs.central_block_force`).

Block sweeps run in parallel tasks of 32 rows (one loop over a contiguous range each; the central
block in bands of CENTRAL_BAND_ROWS rows, each taken up through the planes); the layer and the
surface rows under the ball run row by row. The componentwise block without the ball in contact
steps two at a time where its state is over twice the last-level cache (temporal blocking,
:func:`~adhesion.kernels.pairs._pair_band`; ``ip[I_PAIRS]``): bands of rows take both steps up
through the planes, with the middle step in a cache-sized window of their own, so a node-step
moves half the bytes of a single sweep; the numbers are bit for bit those of single steps.

The ``layer`` geometry has ``NZ = 1`` and in-plane neighbours (4 + 4) plus a foundation spring
to the rest position; the ``block`` has 6 + 12 neighbours and ``NZ = nz + 2`` (plane 0 is the
fixed bottom layer, plane ``nz + 1`` the open halo above the surface plane ``nz``).

Units: lattice units (a = k1 = m = 1 unless given). Rest positions: x = i - 1, y = j - 1,
z = k - nz (block) or 0 (layer), so the undeformed surface is z = 0. Forces are forces on the
node; ``fball`` is the force of the substrate on the ball.

Integrator: BAOAB, see :mod:`adhesion.kernels.integrator`. The noise is a counter-based hash of
(seed, step, node, component), so a run is the same for any thread count and on resume.

No kernel compiles with fastmath ``reassoc``: with it, LLVM may associate a sum differently in
two compilations of the same code (a fresh one and the one numba loads from its cache), and a
run resumed in a new process could then leave the series of the run it continues. The row
loops count non-finite values as integers, a reduction that vectorizes without reassoc.

Variants: a first run compiles only its own lattice's kernels. :func:`run_chunk` calls the time
loop compiled for the spring model and geometry (and, for the componentwise block, with or without
the two-step sweep), a closure over those flags (:func:`adhesion.kernels.run._time_loop`): numba
prunes a branch on a constant before typing it, but types a branch on an argument whole. The
sweeps, the rows under the ball, gluing, the node force and :func:`forces` have a variant per
lattice the same way. Kernels only other kernels call have no Python wrapper
(:data:`adhesion.kernels.cpu.INNER`), and large bodies are called, not inlined by numba (numba
copies and re-types an inlined body at every call site; LLVM inlines the calls).

Every kernel is ``cache=True``. numba checks a cached kernel against the source file that defines
it only, not against those of the kernels it inlines or calls: after editing one of these
modules, delete ``adhesion/kernels/__pycache__`` so that the kernels of the others that use it
compile again. The variants of one closure share an index file in the cache, and numba saves to
it without a lock, and names each variant by a per-process counter that processes importing
alike share: :mod:`contactlab.numba_cache` adds the lock and draws the names at random
(:mod:`adhesion.kernels.cpu` installs it), else a process could run one variant's code for another.
"""

from __future__ import annotations

# cpu first: it sets LLVM's options, and must run before any kernel compiles
from adhesion.kernels import cpu  # noqa: F401  isort: skip
from adhesion.kernels.diagnostics import ball_contact, forces, potential_energy, surface_max_uz
from adhesion.kernels.params import (
    CENTRAL_BAND_ROWS,
    I_BALL,
    I_BI0,
    I_BI1,
    I_BJ0,
    I_BJ1,
    I_NSTEPS,
    I_PAIRS,
    I_PSTEP0,
    I_STEP0,
    P_DT,
    P_K1,
    P_K2,
    P_KF,
    P_VXD,
    P_VZD,
    P_XD0,
    P_YD0,
    P_ZD0,
    PAIR_SLOTS,
    float_params,
    int_params,
)
from adhesion.kernels.run import run_chunk
from adhesion.kernels.springs import N_FORWARD

__all__ = [
    "CENTRAL_BAND_ROWS",
    "I_BALL",
    "I_BI0",
    "I_BI1",
    "I_BJ0",
    "I_BJ1",
    "I_NSTEPS",
    "I_PAIRS",
    "I_PSTEP0",
    "I_STEP0",
    "N_FORWARD",
    "PAIR_SLOTS",
    "P_DT",
    "P_K1",
    "P_K2",
    "P_KF",
    "P_VXD",
    "P_VZD",
    "P_XD0",
    "P_YD0",
    "P_ZD0",
    "ball_contact",
    "float_params",
    "forces",
    "int_params",
    "potential_energy",
    "run_chunk",
    "surface_max_uz",
]
