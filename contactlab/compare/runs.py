"""An FE run directory and a lattice run directory read into common curves (FE units: mm, N, MPa).

:func:`read_fe_run` / :func:`read_lattice_run` read and check one directory; bad input is an
:class:`~contactlab.errors.InputError` (exit 2) of one line naming the directory and what is
wrong: not a directory, no ``run.json`` (not a run directory), a run of another command, an
unfinished run, a missing file or column. :func:`check_same_problem` refuses two runs of
different problems (another indenter, a lattice that slides, a layer lattice, a flat punch).

:func:`fe_curves` and :func:`lattice_curves` give :class:`Curves`: F(d) and a(d), and the
surface profiles p(r), u_z(r) at some depths. The FE's curves come from ``history.csv`` (every
increment of the loading branch) and ``surface.csv`` (each output time); the lattice's from its
last snapshot of the approach or hold (:mod:`contactlab.compare.field`), the relaxed state of an
indentation, mapped to physical units by :class:`adhesion.units.Units`.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from contactlab.errors import InputError
from fem_indent.profile import edge_radius

FE_FILES = ("config.toml", "history.csv", "surface.csv")
LATTICE_FILES = ("config.toml", "timeseries.csv", "snapshots.npz")
HISTORY_COLUMNS = ("time_s", "depth_mm", "load", "contact_width_mm")
SURFACE_COLUMNS = ("time_s", "x_mm", "sigma_n_MPa", "u_n_mm")
TIMESERIES_COLUMNS = ("step", "X", "Y", "Z", "FN")
SNAPSHOT_FIELDS = ("t", "step", "phase", "ux", "uy", "uz", "glued", "fz_local")


@dataclass
class FERun:
    """An ``indent`` run directory: its configuration, history and surface tables, run.json."""

    path: Path
    config: Any
    history: pd.DataFrame
    surface: pd.DataFrame
    info: dict

    @property
    def indenter(self) -> str:
        return str(self.config.geometry.indenter)


@dataclass
class LatticeRun:
    """A ``slide`` run directory: configuration, time series, the snapshot it is compared at."""

    path: Path
    config: Any
    timeseries: pd.DataFrame
    snapshot: dict[str, np.ndarray]
    info: dict

    @property
    def indenter(self) -> str:
        from contactlab.compare.field import ball_shape

        return ball_shape(self.config)


@dataclass
class Profile:
    """A surface profile at one depth: r (mm, from the axis), p (MPa, > 0 compressive), u_z (mm,
    < 0 down); count: lattice nodes per bin (None for the FE's nodes)."""

    depth_mm: float
    r_mm: np.ndarray
    pressure_MPa: np.ndarray
    deflection_mm: np.ndarray
    count: np.ndarray | None = None


@dataclass
class Curves:
    """F(d) (N; N/mm for a cylinder), a(d) (mm) and profiles; extra: what else was measured."""

    source: str
    indenter: str
    depth_mm: np.ndarray
    force_N: np.ndarray
    radius_mm: np.ndarray
    profiles: list[Profile]
    extra: dict[str, Any] = field(default_factory=dict)


def _run_json(path: Path, role: str) -> dict:
    if not path.exists():
        raise InputError(f"{role} {path}: no such directory")
    if not path.is_dir():
        raise InputError(f"{role} {path}: not a directory (give a run directory)")
    rj = path / "run.json"
    if not rj.is_file():
        raise InputError(f"{role} {path}: not a run directory (no run.json)")
    try:
        info = json.loads(rj.read_text())
    except (OSError, ValueError) as exc:
        raise InputError(f"{role} {path}: run.json cannot be read ({exc})") from None
    if not isinstance(info, dict):
        raise InputError(f"{role} {path}: run.json is not a JSON object")
    return info


def _check_run(path: Path, role: str, command: str, files: tuple[str, ...]) -> dict:
    info = _run_json(path, role)
    cmd = info.get("command")
    if cmd != command:
        other = {"indent": "the FE (`indent`) run first", "slide": "the lattice (`slide`) run second"}[command]
        raise InputError(f"{role} {path}: a `contactlab {cmd}` run, not `{command}`; give {other}")
    status = info.get("status")
    if status != "ok":
        raise InputError(f"{role} {path}: run.json says the run is {status!r}; compare takes finished runs")
    for name in files:
        if not (path / name).is_file():
            raise InputError(f"{role} {path}: {name} missing (an incomplete `{command}` run?)")
    return info


def _csv(path: Path, role: str, columns: tuple[str, ...]) -> pd.DataFrame:
    try:
        df = pd.read_csv(path)
    except (OSError, ValueError) as exc:
        raise InputError(f"{role} {path}: cannot be read as CSV ({exc})") from None
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise InputError(f"{role} {path}: no column {', '.join(missing)} (needs {', '.join(columns)})")
    if df.empty:
        raise InputError(f"{role} {path}: no rows")
    return df


def read_fe_run(path: str | Path, role: str = "FE_RUN") -> FERun:
    """An ``indent`` run directory, checked (see the module docstring)."""
    from fem_indent.config import schema

    p = Path(path)
    info = _check_run(p, role, "indent", FE_FILES)
    cfg = schema().load(p / "config.toml")
    hist = _csv(p / "history.csv", role, HISTORY_COLUMNS)
    surf = _csv(p / "surface.csv", role, SURFACE_COLUMNS)
    return FERun(p, cfg, hist, surf, info)


def read_lattice_run(path: str | Path, role: str = "LATTICE_RUN") -> LatticeRun:
    """A ``slide`` run directory, checked; the snapshot is the last one of the approach or hold."""
    from adhesion.config import schema

    p = Path(path)
    info = _check_run(p, role, "slide", LATTICE_FILES)
    cfg = schema().load(p / "config.toml")
    ts = _csv(p / "timeseries.csv", role, TIMESERIES_COLUMNS)
    try:
        with np.load(p / "snapshots.npz") as z:
            arrays = {k: z[k] for k in z.files}
    except (OSError, ValueError, EOFError) as exc:
        raise InputError(f"{role} {p / 'snapshots.npz'}: cannot be read ({exc})") from None
    missing = [k for k in SNAPSHOT_FIELDS if k not in arrays]
    if "step" in arrays and len(arrays["step"]) == 0:
        raise InputError(f"{role} {p}: snapshots.npz holds no snapshot (run.snapshot_every = 0?)")
    if missing:
        raise InputError(f"{role} {p / 'snapshots.npz'}: no field {', '.join(missing)}")
    phases = [str(v) for v in arrays["phase"]]
    at_rest = [i for i, ph in enumerate(phases) if ph in ("approach", "hold")]
    if not at_rest:
        raise InputError(f"{role} {p}: no snapshot in the approach or hold (phases {sorted(set(phases))})")
    k = max(at_rest, key=lambda i: int(arrays["step"][i]))
    snap = {f: arrays[f][k] for f in SNAPSHOT_FIELDS}
    return LatticeRun(p, cfg, ts, snap, info)


def check_same_problem(fe: FERun, lat: LatticeRun) -> None:
    """Refuse an FE run and a lattice run of different problems (InputError naming both)."""
    g = fe.config.geometry
    if g.indenter not in ("sphere", "cylinder"):
        raise InputError(f"FE_RUN {fe.path}: geometry.indenter = {g.indenter!r}; compare takes a sphere or a cylinder")
    lc = lat.config
    if lc.lattice.geometry != "block":
        raise InputError(
            f"LATTICE_RUN {lat.path}: lattice.geometry = {lc.lattice.geometry!r}; compare takes a block "
            "(an elastic solid on a fixed base, like the FE's)"
        )
    if lc.protocol.slide_distance > 0:
        raise InputError(
            f"LATTICE_RUN {lat.path}: the ball slides (protocol.slide_distance = {lc.protocol.slide_distance:g}); "
            "compare takes an indentation (slide_distance = 0)"
        )
    if lat.indenter != fe.indenter:
        raise InputError(
            f"FE_RUN {fe.path} indents with a {fe.indenter}, LATTICE_RUN {lat.path} with a {lat.indenter}: "
            "not the same problem"
        )
    if fe.history["depth_mm"].max() <= 0:
        raise InputError(f"FE_RUN {fe.path}: the indenter never goes below the surface (history.csv depth_mm <= 0)")


def fe_modulus(cfg: Any) -> tuple[float, float]:
    """(E, nu) of the FE solid the indenter touches: the top layer's, or the substrate's
    equilibrium modulus C_inf where there is no layer (MPa)."""
    g = cfg.geometry
    if g.layer_thickness > 0:
        return float(cfg.layer.E), float(cfg.layer.nu)
    return float(cfg.substrate.C_inf), float(cfg.substrate.nu)


def _loading(hist: pd.DataFrame) -> pd.DataFrame:
    """The loading branch: the rows up to the first greatest depth."""
    d = hist["depth_mm"].to_numpy(dtype=float)
    return hist.iloc[: int(np.argmax(d)) + 1]


def fe_curves(run: FERun) -> Curves:
    """F(d), a(d) on the loading branch and a profile at every output time below the surface.

    a(d) from history.csv is the outermost contact node's radius (contact_width / 2; a profile's
    radius is finer, :func:`fe_profile_radius`); for a plane-strain run the force is per mm of
    the full model and a the half width.
    """
    hist = _loading(run.history)
    d = hist["depth_mm"].to_numpy(dtype=float)
    a = hist["contact_width_mm"].to_numpy(dtype=float) / 2.0
    surf = run.surface
    full = run.history
    profiles = []
    for t, g in surf.groupby("time_s", sort=True):
        depth = float(np.interp(float(t), full["time_s"].to_numpy(dtype=float), full["depth_mm"].to_numpy(dtype=float)))
        if depth <= 0:
            continue
        g = g.sort_values("x_mm")
        profiles.append(
            Profile(depth, g["x_mm"].to_numpy(float), g["sigma_n_MPa"].to_numpy(float), g["u_n_mm"].to_numpy(float))
        )
    E, nu = fe_modulus(run.config)
    extra = {
        "E_MPa": E,
        "nu": nu,
        "radius_mm": float(run.config.geometry.indenter_radius),
        "thickness_mm": float(run.config.geometry.depth),
        "dof": run.info.get("dof"),
        "wall_s": run.info.get("wall_s"),
    }
    return Curves("fe", run.indenter, d, hist["load"].to_numpy(dtype=float), a, profiles, extra)


def fe_profile_radius(profile: Profile) -> float:
    """The contact radius of an FE profile (mm, :func:`fem_indent.profile.edge_radius`)."""
    return edge_radius(profile.r_mm, profile.pressure_MPa)


def lattice_curves(run: LatticeRun, units: Any) -> Curves:
    """The lattice's relaxed state (its last approach/hold snapshot) in the FE's units.

    d is the ball's penetration below the undeformed surface, R - Z plus the gap of the node
    nearest the axis (the repulsive wall keeps the nodes that far from the sphere); F the sum of
    the nodes' normal forces (the whole lattice's); a from the loaded nodes
    (:func:`contactlab.compare.field.contact_radius`); p(r), u_z(r) binned one spacing wide about the axis.
    ``extra`` also holds what :mod:`contactlab.compare.validity` needs: the springs, whether the
    contact is glued (full stick), the surface layer's lateral strain under the axis
    (:func:`surface_lateral_strain`) and the strain of the cell below it (:func:`centre_cell_strain`).
    """
    from contactlab.compare.field import binned, contact_radius, surface_field

    ts = run.timeseries
    step = int(run.snapshot["step"])
    steps = ts["step"].to_numpy()
    i = int(np.argmin(np.abs(steps - step)))
    if steps[i] != step:
        raise InputError(f"LATTICE_RUN {run.path}: timeseries.csv has no row at the snapshot's step {step}")
    X, Y, Z = (float(ts[c].iloc[i]) for c in ("X", "Y", "Z"))
    cfg = run.config
    fld = surface_field(cfg, run.snapshot, (X, Y, Z))
    centre = np.unravel_index(int(np.argmin(fld.coord)), fld.coord.shape)
    d = cfg.ball.radius - Z + float(fld.gap[centre])
    shape = run.indenter
    a = contact_radius(fld, shape)
    F = fld.force
    if shape == "cylinder":  # force per length of the whole lattice
        rows = fld.pressure.shape[0] * (2 if fld.images >= 2 else 1)
        F, force_unit = F / rows, units.stiffness_N_per_mm
    else:
        force_unit = units.force_N
    L, S = units.length_mm, units.stress_MPa
    bp = binned(fld.coord, fld.pressure, 1.0)
    bu = binned(fld.coord, fld.uz, 1.0)
    prof = Profile(d * L, bp.centre * L, bp.value * S, np.interp(bp.centre, bu.centre, bu.value) * L, bp.count)
    lat = cfg.lattice
    stick = bool(np.asarray(run.snapshot.get("glued", np.zeros(1))).any())
    extra = {
        "d_a": d,
        "contact_radius_a": a,
        "springs": {"springs": str(lat.springs), "k1": float(lat.k1), "k2": float(lat.k2)},
        "stick": stick,
        "surface_strain_lateral": surface_lateral_strain(run.snapshot, (X, Y), shape, a),
        "centre_cell_strain": centre_cell_strain(run, (X, Y), shape, a),
        "force_timeseries_N": float(ts["FN"].iloc[i]) * force_unit,
        "size": {"nx": lat.nx, "ny": lat.ny, "nz": lat.nz, "symmetry": lat.symmetry},
        "nodes": int(lat.nx * lat.ny * lat.nz),
        "ball_radius_a": float(cfg.ball.radius),
        "wall_s": run.info.get("wall_s"),
        "units": units.to_dict(),
    }
    if not math.isfinite(F):
        raise InputError(f"LATTICE_RUN {run.path}: the snapshot's forces are not finite")
    return Curves("lattice", shape, np.array([d * L]), np.array([F * force_unit]), np.array([a * L]), [prof], extra)


def _fit_radius(a: float) -> float:
    """Nodes within this distance of the axis (a) give the strain under it: 0.3 of the contact
    radius, at least 2.5 spacings."""
    return max(2.5, 0.3 * a)


def _lateral_fit(ux: np.ndarray, uy: np.ndarray, axis: tuple[float, float], shape: str, a: float) -> float | None:
    """The lateral strain at the axis of one layer's in-plane displacements (ny, nx) (a): u_x =
    e dx + c dx r^2 and u_y = e dy + c dy r^2 fitted over the nodes within :func:`_fit_radius`
    (a sphere; r the rest distance from the axis), u_x = e dx + c dx^3 (a cylinder along y)."""
    ny, nx = ux.shape
    j, i = np.mgrid[0:ny, 0:nx].astype(float)
    dx, dy = i - axis[0], j - axis[1]
    r = np.abs(dx) if shape == "cylinder" else np.hypot(dx, dy)
    m = r <= _fit_radius(a)
    if m.sum() < 3:
        return None
    if shape == "cylinder":
        A = np.stack([dx[m], dx[m] ** 3], axis=1)
        b = ux[m]
    else:
        A = np.concatenate([np.stack([dx[m], dx[m] * r[m] ** 2], 1), np.stack([dy[m], dy[m] * r[m] ** 2], 1)])
        b = np.concatenate([ux[m], uy[m]])
    coef = np.linalg.lstsq(A, b, rcond=None)[0]
    return float(coef[0])


def surface_lateral_strain(
    snap: dict[str, np.ndarray], axis: tuple[float, float], shape: str, a: float
) -> float | None:
    """The surface layer's lateral strain e_rr (e_xx under a cylinder) at the indenter's axis, from
    the snapshot's ux, uy (dimensionless, < 0 contracting; :func:`_lateral_fit`); ``a`` the contact
    radius (a)."""
    ux = np.asarray(snap["ux"], dtype=float).reshape(np.shape(snap["uz"])[-2:])
    uy = np.asarray(snap.get("uy", np.zeros_like(ux)), dtype=float).reshape(ux.shape)
    return _lateral_fit(ux, uy, axis, shape, a)


def centre_cell_strain(run: LatticeRun, axis: tuple[float, float], shape: str, a: float) -> dict[str, float] | None:
    """The strain (xx, yy, zz; dimensionless, < 0 compressive) of the cell under the axis between the
    surface layer and the one below, from the run's final state (``checkpoint.npz``'s ``state_u``)
    where that is the compared snapshot's step; None otherwise (no checkpoint, another step, a run
    with no layer below). zz: the mean of u_z(surface) - u_z(below) over the nodes within one
    spacing of the axis (at least the nearest); xx, yy: the two layers' lateral fits averaged (yy = 0
    under a cylinder, periodic along y)."""
    ck = run.path / "checkpoint.npz"
    lat = run.config.lattice
    if not ck.is_file() or lat.nz < 2:
        return None
    try:
        with np.load(ck) as z:
            if int(z["state_step"]) != int(run.snapshot["step"]):
                return None
            u = np.asarray(z["state_u"], dtype=float)
    except (OSError, ValueError, KeyError, EOFError):
        return None
    nx, ny, nz = int(lat.nx), int(lat.ny), int(lat.nz)
    if u.shape != (3, (nz + 2) * (ny + 2) * (nx + 2)):
        return None
    u = u.reshape(3, nz + 2, ny + 2, nx + 2)[:, :, 1:-1, 1:-1]
    top, below = u[:, nz], u[:, nz - 1]
    j, i = np.mgrid[0:ny, 0:nx].astype(float)
    dx, dy = i - axis[0], j - axis[1]
    r = np.abs(dx) if shape == "cylinder" else np.hypot(dx, dy)
    near = r <= max(1.0, float(r.min()))
    ezz = float(np.mean(top[2][near] - below[2][near]))
    lateral = [_lateral_fit(layer[0], layer[1], axis, shape, a) for layer in (top, below)]
    if any(e is None for e in lateral):
        return None
    exx = 0.5 * (lateral[0] + lateral[1])
    return {"xx": exx, "yy": 0.0 if shape == "cylinder" else exx, "zz": ezz}
