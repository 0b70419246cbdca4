"""The run's files of arrays: checkpoint.npz (the state, the series so far, the configuration),
snapshots.npz and waves.npz (the line probe); see docs/outputs.md for their fields."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from adhesion.ball import PHASES
from adhesion.model import Model, SlideState, initial_state
from contactlab.config import Config
from contactlab.errors import InputError

COLUMNS = ("t", "phase", "X", "Y", "Z", "Fx", "Fy", "FN", "A", "A_adh", "tau", "mu", "Xd", "Zd", "step")
SNAP_FIELDS = (
    "ux",
    "uy",
    "uz",
    "vx",
    "vy",
    "vz",
    "glued",
    "contact",
    "mu_local",
    "fx_local",
    "fz_local",
    "pz",
    "ball_xyz",
)
#: snapshot fields a checkpoint written before they existed lacks, and how to make them up
_LATER_SNAP_FIELDS = ("pz", "ball_xyz")
PROBE_FIELDS = ("vx", "vz")


def probe_arrays(rows: list[dict], probes: list[dict], nx: int) -> dict[str, np.ndarray]:
    """The line probe as arrays: t (n,), phase (n,) str, step (n,), x (nx,), vx, vz (n, nx) float32.

    One probe row per time-series row (sign: vx > 0 along +x, the sliding direction; vz > 0 up).
    """
    n = len(rows)
    d: dict[str, np.ndarray] = {
        "t": np.array([r["t"] for r in rows], dtype=float),
        "phase": np.array([r["phase"] for r in rows], dtype=str),
        "step": np.array([r["step"] for r in rows], dtype=np.int64),
        "x": np.arange(nx, dtype=float),
    }
    for f in PROBE_FIELDS:
        d[f] = np.stack([p[f] for p in probes]).astype(np.float32) if probes else np.zeros((0, nx), np.float32)
        if d[f].shape != (n, nx):
            raise ValueError(f"line probe {f}: {d[f].shape} rows for {n} time-series rows of {nx} nodes")
    return d


def probe_npz_bytes(probe_d: dict[str, np.ndarray]) -> bytes:
    """waves.npz: the line probe (see :func:`probe_arrays`), compressed."""
    buf = io.BytesIO()
    np.savez_compressed(buf, **probe_d)
    return buf.getvalue()


def snapshots_npz_bytes(snaps: list[dict]) -> bytes:
    buf = io.BytesIO()
    d = {
        "t": np.array([s["t"] for s in snaps]),
        "step": np.array([s["step"] for s in snaps]),
        "phase": np.array([s["phase"] for s in snaps]),
    }
    for f in SNAP_FIELDS:
        if snaps:
            d[f] = np.stack([s[f] for s in snaps])
    np.savez_compressed(buf, **d)
    return buf.getvalue()


def state_arrays(state: SlideState) -> dict[str, np.ndarray]:
    u, v = state.present()
    return {
        "u": u,
        "v": v,
        "ball": state.ball,
        "glue": state.glue,
        "gs": state.gs,
        "fball": state.fball,
        "step": np.array(state.step),
        "done": np.array(state.done),
    }


def state_from_arrays(model: Model, d: dict[str, np.ndarray]) -> SlideState:
    st = initial_state(model)
    st.U[0] = d["u"]
    st.V[0] = d["v"]
    st.cur = 0
    st.ball[:] = d["ball"]
    st.glue[:] = d["glue"]
    st.gs[:] = d["gs"]
    st.fball[:] = d["fball"]
    st.step = int(d["step"])
    st.done = bool(d["done"])
    return st


def write_checkpoint(
    path: Path, model: Model, state: SlideState, rows: list[dict], snaps: list[dict], probes: list[dict] | None = None
) -> None:
    """checkpoint.npz: the state, the series so far, the snapshots so far, the line probe and the config."""
    from contactlab.rundir import atomic_path

    arrs = {f"state_{k}": v for k, v in state_arrays(state).items()}
    arrs["config_toml"] = np.array(model.cfg.to_toml(commented=False))
    arrs["rows"] = np.array([[r[c] for c in COLUMNS if c != "phase"] for r in rows], dtype=float).reshape(
        len(rows), len(COLUMNS) - 1
    )
    arrs["row_phase"] = np.array([PHASES.index(r["phase"]) for r in rows], dtype=np.int8)
    arrs["snap_meta"] = np.array([[s["t"], s["step"], PHASES.index(s["phase"])] for s in snaps], dtype=float).reshape(
        len(snaps), 3
    )
    for f in SNAP_FIELDS:
        if snaps:
            arrs[f"snap_{f}"] = np.stack([s[f] for s in snaps])
    if probes:
        for f in PROBE_FIELDS:
            arrs[f"probe_{f}"] = np.stack([p[f] for p in probes]).reshape(len(probes), model.grid.nx)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrs)


def _bad_checkpoint(path: Path, exc: BaseException) -> InputError:
    why = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
    return InputError(f"--resume {path.parent}: {path.name} cannot be read, truncated or not a checkpoint ({why})")


def _config_of(z, path: Path) -> Config:
    """The configuration saved in an open checkpoint (older checkpoints get the rules they ran with)."""
    import tomllib

    from adhesion.config import schema

    data = tomllib.loads(str(z["config_toml"]))
    # written before ball.release existed, when eq. (8) glued by displacement: continue so
    data.setdefault("ball", {}).setdefault("release", "displacement")
    data["ball"].setdefault("glue_interval", data.get("run", {}).get("dt", schema().defaults().run.dt))
    data["ball"].setdefault("attach_fraction", 1.0)
    return schema().from_dict(data, where=str(path))


def read_checkpoint_config(path: Path) -> Config:
    """Only the configuration of checkpoint.npz (InputError naming the file when it is missing,
    empty, truncated or not a checkpoint)."""
    if not path.exists():
        raise InputError(f"--resume {path.parent}: no checkpoint.npz there (the run wrote none)")
    try:
        with np.load(path, allow_pickle=False) as z:
            return _config_of(z, path)
    except InputError:
        raise
    except Exception as exc:  # zip, npy and TOML errors of a damaged file alike
        raise _bad_checkpoint(path, exc) from None


def read_checkpoint(path: Path) -> tuple[Config, dict, list[dict], list[dict], list[dict]]:
    """checkpoint.npz back: (config, state arrays, series rows, snapshots, line-probe rows).

    The probe has one row per series row; NaN rows where the checkpoint has none (one written
    before the probe existed), so it stays aligned with the series. A checkpoint without
    ``ball.release`` predates the key and resumes with ``"displacement"``, the rule it ran with;
    one without ``ball.glue_interval`` checked eq. (8) every step and goes on doing so; one without
    ``ball.attach_fraction`` glued up to f_crit (1.0) and goes on doing so. A missing, empty,
    truncated or foreign file raises InputError naming it.
    """
    if not path.exists():
        raise InputError(f"--resume {path.parent}: no checkpoint.npz there (the run wrote none)")
    try:
        return _read(path)
    except InputError:
        raise
    except Exception as exc:  # zip, npy and TOML errors of a damaged file alike
        raise _bad_checkpoint(path, exc) from None


def _read(path: Path) -> tuple[Config, dict, list[dict], list[dict], list[dict]]:
    with np.load(path, allow_pickle=False) as z:
        cfg = _config_of(z, path)
        st = {k[6:]: z[k] for k in z.files if k.startswith("state_")}
        names = [c for c in COLUMNS if c != "phase"]
        rows = []
        for vals, ph in zip(z["rows"], z["row_phase"], strict=True):
            r = dict(zip(names, (float(x) for x in vals), strict=True))
            r["step"] = int(r["step"])
            r["phase"] = PHASES[int(ph)]
            rows.append({c: r[c] for c in COLUMNS})
        snaps = []
        for i, meta in enumerate(z["snap_meta"]):
            s = {"t": float(meta[0]), "step": int(meta[1]), "phase": PHASES[int(meta[2])]}
            for f in SNAP_FIELDS:
                if f"snap_{f}" in z.files or f not in _LATER_SNAP_FIELDS:
                    s[f] = z[f"snap_{f}"][i]
            # written before pz and ball_xyz: pz is fz_local over a^2 (a = 1); the centre is unknown
            s.setdefault("pz", s["fz_local"])
            s.setdefault("ball_xyz", np.full(3, np.nan))
            snaps.append(s)
        nrows, nx = len(rows), cfg.lattice.nx
        arr = {f: z[f"probe_{f}"] for f in PROBE_FIELDS if f"probe_{f}" in z.files}
        if len(arr) == len(PROBE_FIELDS) and all(a.shape == (nrows, nx) for a in arr.values()):
            probes = [{f: arr[f][i] for f in PROBE_FIELDS} for i in range(nrows)]
        else:
            nan = np.full(nx, np.nan, dtype=np.float32)
            probes = [{f: nan for f in PROBE_FIELDS} for _ in range(nrows)]
    return cfg, st, rows, snaps, probes
