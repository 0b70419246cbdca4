"""The run's files of arrays: checkpoint.npz (the state, the series so far, the configuration),
snapshots.npz and waves.npz (the line probe); see docs/outputs.md for their fields.

A checkpoint is checked, not trusted, before a run goes on from it (:func:`check_checkpoint`):
every field present, of its shape and dtype, in range and consistent with the run's
configuration (the one saved in it, and the run directory's config.toml) and with the other
fields (the step with the series and the snapshots, ``state_done`` with where the run stopped).
A hand-edited or damaged one raises InputError naming the file and the field, in one line.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from pathlib import Path

import numpy as np

from adhesion.ball import PHASES, protocol
from adhesion.config import schema
from adhesion.lattice import Grid
from adhesion.model import Model, SlideState, initial_state, start_position
from contactlab.config import Config
from contactlab.errors import InputError
from contactlab.rundir import atomic_path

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

    data = tomllib.loads(str(z["config_toml"]))
    _fill_defaults(data)
    return schema().from_dict(data, where=str(path))


def _fill_defaults(data: dict) -> None:
    """The keys a configuration saved before they existed lacks, as the run ran without them."""
    # written before ball.release existed, when eq. (8) glued by displacement: continue so
    data.setdefault("ball", {}).setdefault("release", "displacement")
    data["ball"].setdefault("glue_interval", data.get("run", {}).get("dt", schema().defaults().run.dt))
    data["ball"].setdefault("attach_fraction", 1.0)


class _Bad(Exception):
    """A field of a checkpoint at fault: ``field`` and what is wrong (the InputError's text)."""

    def __init__(self, field: str, why: str) -> None:
        super().__init__(f"{field} {why}")
        self.field = field


def _headers(z: np.lib.npyio.NpzFile) -> dict[str, tuple[tuple[int, ...], np.dtype]]:
    """(shape, dtype) of every array of an open .npz, read from the .npy headers (no data read)."""
    out: dict[str, tuple[tuple[int, ...], np.dtype]] = {}
    for name in z.files:
        with z.zip.open(name + ".npy") as fh:
            version = np.lib.format.read_magic(fh)
            if version == (1, 0):
                shape, _, dtype = np.lib.format.read_array_header_1_0(fh)
            elif version == (2, 0):
                shape, _, dtype = np.lib.format.read_array_header_2_0(fh)
            else:  # a later format: read it
                a = z[name]
                shape, dtype = a.shape, a.dtype
        out[name] = (tuple(int(n) for n in shape), np.dtype(dtype))
    return out


_KINDS = {
    "f": ("f", "floating-point numbers"),
    "i": ("iu", "whole numbers (an integer dtype)"),
    "b": ("b", "a boolean"),
    "flag": ("iub", "0 or 1 flags (an integer or boolean dtype)"),
    "U": ("U", "a string"),
}


class _Fields:
    """The checks of the fields of one open checkpoint (headers read once, arrays on demand)."""

    def __init__(self, z: np.lib.npyio.NpzFile) -> None:
        self.z = z
        self.heads = _headers(z)

    def has(self, name: str) -> bool:
        return name in self.heads

    def check(self, name: str, shape: tuple[int, ...], kind: str, what: str = "") -> None:
        """Raise _Bad unless ``name`` is present, of ``shape`` (-1: any length) and of dtype ``kind``."""
        if name not in self.heads:
            raise _Bad(name, "is missing")
        got, dtype = self.heads[name]
        ok = len(got) == len(shape) and all(e in (-1, g) for g, e in zip(got, shape, strict=True))
        if not ok:
            want = "(" + ", ".join("n" if e == -1 else str(e) for e in shape) + ("," if len(shape) == 1 else "") + ")"
            raise _Bad(name, f"has shape {got}, not {want}" + (f" ({what})" if what else ""))
        kinds, words = _KINDS[kind]
        if dtype.kind not in kinds:
            raise _Bad(name, f"is of dtype {dtype}, not {words}")

    def get(self, name: str) -> np.ndarray:
        return self.z[name]

    def finite(self, name: str) -> np.ndarray:
        a = self.z[name]
        bad = ~np.isfinite(a)
        if bad.any():
            at = tuple(int(i) for i in np.argwhere(bad)[0])
            raise _Bad(name, f"holds a non-finite value ({a[at]} at index {at if len(at) != 1 else at[0]})")
        return a


def _scalar(f: _Fields, name: str, kind: str) -> int | bool:
    f.check(name, (), kind)
    v = f.get(name)
    return bool(v) if kind == "b" else int(v)


def _check_state(f: _Fields, cfg: Config, finite: bool) -> tuple[int, bool, np.ndarray]:
    """The state_* fields against the lattice of ``cfg``; returns (step, done, ball)."""
    lat = cfg.lattice
    grid = Grid(lat.geometry, lat.nx, lat.ny, lat.nz if lat.geometry == "block" else 1)
    nodes = grid.size
    nz, ny, nx = grid.shape
    plane = ny * nx
    size = f"the {lat.nx} x {lat.ny}" + (f" x {lat.nz}" if lat.geometry == "block" else "") + " lattice with its halo"
    values: Callable[[str], np.ndarray] = f.finite if finite else f.get
    for name in ("state_u", "state_v"):
        f.check(name, (3, nodes), "f", f"3 x the {nodes} nodes of {size}")
        values(name)
    f.check("state_ball", (6,), "f", "the ball's x, y, z, vx, vy, vz")
    ball = values("state_ball")
    f.check("state_glue", (plane,), "flag", f"the {ny} x {nx} surface nodes of {size}")
    glue = f.get("state_glue")
    if glue.size and not np.isin(glue, (0, 1)).all():
        raise _Bad("state_glue", f"holds {glue[~np.isin(glue, (0, 1))][0]}: a node is glued (1) or not (0)")
    f.check("state_gs", (3, plane), "f", f"3 x the {ny} x {nx} surface nodes of {size}")
    values("state_gs")
    f.check("state_fball", (3,), "f", "the force on the ball, x, y, z")
    values("state_fball")
    return _scalar(f, "state_step", "i"), bool(_scalar(f, "state_done", "b")), ball


def _check_series(f: _Fields, cfg: Config, step: int, done: bool, ball: np.ndarray) -> None:
    """The series (rows, row_phase), the snapshots and the line probe against the run's steps."""
    r = cfg.run
    phases = protocol(cfg, *start_position(cfg), r.dt)
    total = phases[-1].end
    se, sn = r.sample_every, r.snapshot_every
    if not 0 <= step <= total:
        raise _Bad("state_step", f"= {step} is out of range: the run has steps 0 to {total}")

    def phase_of(s: int) -> int:  # the phase a row or snapshot at step s is labelled with
        k = max(s - 1, 0)
        ph = next((p for p in phases if p.start <= k < p.end), phases[-1])
        return PHASES.index(ph.name)

    f.check("rows", (-1, len(COLUMNS) - 1), "f", f"one row per sample, the columns {', '.join(COLUMNS)} but phase")
    rows = f.get("rows")
    n = rows.shape[0]
    f.check("row_phase", (n,), "i", f"the phase of each of the {n} rows")
    ph = f.get("row_phase")
    if n == 0:
        raise _Bad("rows", "is empty: a checkpoint's series starts with the row of step 0")
    steps = rows[:, COLUMNS.index("step") - 1]
    want = np.arange(n, dtype=float) * se
    want[-1] = min(want[-1], total)  # the last row may be at the run's end, between two samples
    if n > 1 and want[-2] >= total:
        raise _Bad("rows", f"has {n} rows: more than the run's {total} steps hold (a row every {se})")
    bad = np.flatnonzero(~(steps == want))
    if bad.size:
        i = int(bad[0])
        raise _Bad("rows", f"row {i} is at step {steps[i]:g}, not {want[i]:g} (a row every run.sample_every = {se})")
    last = int(steps[-1])
    if not last <= step < last + se:
        raise _Bad("state_step", f"= {step} does not follow the series in rows, whose last row is at step {last}")
    t = rows[:, COLUMNS.index("t")]
    if not np.allclose(t, steps * r.dt, rtol=1e-9, atol=0.0):
        i = int(np.flatnonzero(~np.isclose(t, steps * r.dt, rtol=1e-9, atol=0.0))[0])
        raise _Bad("rows", f"row {i}: t = {t[i]:g} is not its step {steps[i]:g} x run.dt = {r.dt:g}")
    want_ph = np.array([phase_of(int(s)) for s in steps])
    bad = np.flatnonzero(ph != want_ph)
    if bad.size:
        i = int(bad[0])
        got = PHASES[int(ph[i])] if 0 <= int(ph[i]) < len(PHASES) else int(ph[i])
        raise _Bad("row_phase", f"row {i} (step {steps[i]:g}) is labelled {got}, not {PHASES[want_ph[i]]}")
    if done and step != total:
        if step != last:
            raise _Bad("state_done", f"is true at step {step} of {total}: the run neither ended nor was pulled off")
        row = dict(zip([c for c in COLUMNS if c != "phase"], rows[-1], strict=True))
        pulled = (
            PHASES[int(ph[-1])] == "pull_off"
            and row["A"] == 0
            and row["A_adh"] == 0
            and ball[2] > cfg.ball.radius - cfg.protocol.indentation + 0.5
        )
        if not pulled:
            raise _Bad("state_done", f"is true at step {step} of {total}: the run neither ended nor was pulled off")
    m = step // sn + 1 if sn > 0 else 0
    f.check("snap_meta", (m, 3), "f", f"t, step, phase of the {m} snapshots up to step {step}")
    meta = f.get("snap_meta")
    want = np.arange(m, dtype=float) * sn
    if m and not (np.array_equal(meta[:, 1], want) and np.allclose(meta[:, 0], want * r.dt, rtol=1e-9, atol=0.0)):
        i = int(np.flatnonzero(~((meta[:, 1] == want) & np.isclose(meta[:, 0], want * r.dt, rtol=1e-9)))[0])
        raise _Bad("snap_meta", f"snapshot {i} is at step {meta[i, 1]:g}, t = {meta[i, 0]:g}, not {want[i]:g}")
    if m and not np.array_equal(meta[:, 2], [phase_of(int(s)) for s in want]):
        i = int(np.flatnonzero(meta[:, 2] != [phase_of(int(s)) for s in want])[0])
        raise _Bad("snap_meta", f"snapshot {i} (step {want[i]:g}) has the wrong phase {meta[i, 2]:g}")
    lat = cfg.lattice
    for fld in SNAP_FIELDS:
        name = f"snap_{fld}"
        if not f.has(name) and (m == 0 or fld in _LATER_SNAP_FIELDS):
            continue  # no snapshot yet (none written), or written before the field existed
        shape = (m, 3) if fld == "ball_xyz" else (m, lat.ny, lat.nx)
        what = f"the {m} snapshots" + ("" if fld == "ball_xyz" else f" of the {lat.ny} x {lat.nx} surface")
        f.check(name, shape, "flag" if fld in ("glued", "contact") else "f", what)
    have = [name for name in (f"probe_{p}" for p in PROBE_FIELDS) if f.has(name)]
    for name in (f"probe_{p}" for p in PROBE_FIELDS):
        if have:  # written before the probe existed: none (NaN rows); else both, one row per series row
            f.check(name, (n, lat.nx), "f", f"one row per series row ({n}) of the {lat.nx} surface nodes")


def _check_config_file(path: Path, cfg: Config) -> None:
    """The run directory's config.toml, when there is one, must be the checkpoint's configuration."""
    toml = path.parent / "config.toml"
    if not toml.is_file():
        return
    import tomllib

    where = f"--resume {path.parent}: config.toml"
    try:
        data = tomllib.loads(toml.read_text())
        _fill_defaults(data)
        saved = schema().from_dict(data, where=str(toml))
    except InputError as exc:
        raise InputError(f"{where} is not the run's configuration ({exc}); restore it from {path.name}") from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"{where} cannot be read ({exc}); restore it or remove it") from None
    a, b = saved.to_dict(), cfg.to_dict()
    if a == b:
        return
    sec, name = next(((s, k) for s in b for k in b[s] if a.get(s, {}).get(k) != b[s][k]), ("", ""))
    what = f" ({sec}.{name} = {a[sec][name]!r} there, {b[sec][name]!r} in {path.name})" if sec else ""
    raise InputError(
        f"{where} differs from the configuration saved in {path.name}{what}; a resumed run goes on with the "
        "saved one: restore config.toml, or start a new run"
    )


def check_checkpoint(path: Path, finite: bool = True) -> Config:
    """Check every field of checkpoint.npz (present, shape, dtype, range, consistent with its
    configuration, the run directory's config.toml and each other; see the module docstring) and
    return its configuration. finite: also refuse a non-finite value in the state (False leaves
    it to the run, which stops at its first step naming the node).

    Raises InputError naming the run directory, the file and the field, in one line.
    """
    if not path.exists():
        raise InputError(f"--resume {path.parent}: no checkpoint.npz there (the run wrote none)")
    try:
        with np.load(path, allow_pickle=False) as z:
            f = _Fields(z)
            f.check("config_toml", (), "U", "the run's configuration as TOML")
            try:
                cfg = _config_of(z, path)
            except InputError as exc:
                raise _Bad("config_toml", f"is not a valid configuration ({exc})") from None
            except ValueError as exc:  # tomllib.TOMLDecodeError
                raise _Bad("config_toml", f"is not TOML ({exc})") from None
            step, done, ball = _check_state(f, cfg, finite)
            _check_series(f, cfg, step, done, ball)
    except _Bad as exc:
        raise InputError(f"--resume {path.parent}: {path.name}: field {exc}") from None
    except InputError:
        raise
    except Exception as exc:  # zip, npy and TOML errors of a damaged file alike
        raise _bad_checkpoint(path, exc) from None
    _check_config_file(path, cfg)
    return cfg


def read_checkpoint_config(path: Path) -> Config:
    """The configuration of checkpoint.npz, the whole checkpoint checked first
    (:func:`check_checkpoint`: InputError naming the file, and the field at fault, when it is
    missing, empty, truncated, not a checkpoint or hand-edited)."""
    return check_checkpoint(path)


def read_checkpoint(path: Path) -> tuple[Config, dict, list[dict], list[dict], list[dict]]:
    """checkpoint.npz back: (config, state arrays, series rows, snapshots, line-probe rows).

    The probe has one row per series row; NaN rows where the checkpoint has none (one written
    before the probe existed), so it stays aligned with the series. A checkpoint without
    ``ball.release`` predates the key and resumes with ``"displacement"``, the rule it ran with;
    one without ``ball.glue_interval`` checked eq. (8) every step and goes on doing so; one without
    ``ball.attach_fraction`` glued up to f_crit (1.0) and goes on doing so. Every field is checked
    first (:func:`check_checkpoint`, a non-finite state left to the run: it stops at its first
    step naming the node); a missing, empty, truncated, foreign or hand-edited file raises
    InputError naming it and the field.
    """
    check_checkpoint(path, finite=False)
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
