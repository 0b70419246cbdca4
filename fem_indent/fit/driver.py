"""One fit of an indentation record: its data window, the finite-layer fit (the FE's unit response)
and the half-space fit (Hertz / JKR, Lee-Radok) of the same data, the work of adhesion both ways,
and the FE's own run of the fitted parameters as a check.

Units mm, N (N/mm for a cylinder), s, MPa, w in N/mm (1 N/mm = 1000 J/m^2); depth > 0 below the
undeformed surface, F > 0 compressive. Times are the record's clock unless said otherwise.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from contactlab.errors import InputError
from fem_indent.fit.adhesion import w_reading
from fem_indent.fit.direct import DirectModel
from fem_indent.fit.model import Setup, fe_config, run_fe
from fem_indent.fit.record import Protocol, Record, protocol_from_depth
from fem_indent.fit.response import UnitResponse, arms_of, at_contact, fe_response, halfspace_response, predict
from fem_indent.fit.solve import Parameter, Solution, solve

#: the data window starts this fraction of the ramp before the contact (the approach's zero force
#: places the contact when its time is fitted)
LEAD_IN = 0.2
#: a fitted contact time stays within this fraction of the ramp of its first estimate
CONTACT_RANGE = 0.3


@dataclass(frozen=True)
class FitOptions:
    """What a fit chooses: ``arms`` Prony arms (0-3); the window, ``loading`` (the ramp) or
    ``hold`` (the ramp and the hold up to until_s, s; default the record's end or a curves run's
    hold end); for a record without a depth channel the approach speed_mm_s (mm/s), the
    programmed depth_mm (mm) and contact_time_s (s; None: fitted); ``adhesion``: fit w where
    frames give the contact radius (elastic only); radius_error: the relative standard deviation
    of a measured contact radius; ``check``: run the FE on the fitted parameters; max_nfev: the
    most residual evaluations of one least squares; workers: FE runs side by side where each
    residual is one (a top layer)."""

    arms: int = 0
    window: str = "hold"
    until_s: float | None = None
    speed_mm_s: float | None = None
    depth_mm: float | None = None
    contact_time_s: float | None = None
    adhesion: bool = True
    radius_error: float = 0.01
    check: bool = True
    max_nfev: int = 400
    workers: int = 2


@dataclass(frozen=True)
class Window:
    """The data a fit reads: the depth history (its contact time a first estimate when
    fit_contact), the force samples t_s (s) and force_N (N) from LEAD_IN of the ramp before the
    contact to the window's end, and the frames frame_t_s (s), radius_mm (mm) in contact."""

    protocol: Protocol
    fit_contact: bool
    t_s: np.ndarray
    force_N: np.ndarray
    frame_t_s: np.ndarray
    radius_mm: np.ndarray
    part: str

    @property
    def t_to_s(self) -> float:
        return self.protocol.end_s


def _first_contact_estimate(t: np.ndarray, F: np.ndarray, speed: float, depth: float) -> float:
    """The contact time (s) a force ramp implies: where F first exceeds 10 % of its greatest value,
    less the time Hertz needs to reach that force (d = 0.1^(2/3) of the deepest)."""
    top = float(np.max(F))
    k = int(np.flatnonzero(F >= 0.1 * top)[0])
    return float(t[k] - 0.1 ** (2.0 / 3.0) * depth / speed)


def window_of(record: Record, opts: FitOptions) -> Window:
    """The window a fit reads (InputError, one line, where the record cannot give one)."""
    src = record.source
    hold = opts.window == "hold"
    if record.depth_mm is not None:  # the depth channel decides (--speed, --depth, --contact-time unused)
        prot = protocol_from_depth(record.t_s, record.depth_mm, hold, src)
        fit_contact = False
    else:
        if opts.speed_mm_s is None or opts.depth_mm is None:
            raise InputError(
                f"{src}: no depth channel (d_mm or d); give --speed (the approach speed, mm/s) and --depth "
                f"(the programmed depth, mm), or a force log with a depth column"
            )
        if opts.contact_time_s is not None:
            t_c, fit_contact = float(opts.contact_time_s), False
        else:
            t_c, fit_contact = _first_contact_estimate(record.t_s, record.force_N, opts.speed_mm_s, opts.depth_mm), True
        prot = Protocol(t_c, float(opts.speed_mm_s), float(opts.depth_mm), 0.0)
        if hold:
            end = opts.until_s if opts.until_s is not None else record.hold_end_s
            end = float(record.t_s[-1]) if end is None else float(end)
            prot = replace(prot, hold_s=max(0.0, end - (prot.t_contact_s + prot.ramp_s)))
    if hold and opts.until_s is not None and record.depth_mm is not None:
        prot = replace(prot, hold_s=max(0.0, min(prot.hold_s, opts.until_s - prot.t_contact_s - prot.ramp_s)))
    if not hold:
        prot = replace(prot, hold_s=0.0)
    t_from = prot.t_contact_s - LEAD_IN * prot.ramp_s
    sel = (record.t_s >= t_from) & (record.t_s <= prot.end_s)
    t, F = record.t_s[sel], record.force_N[sel]
    in_contact = int(np.count_nonzero(t > prot.t_contact_s))
    if in_contact < 3 + 2 * opts.arms + 2:
        raise InputError(
            f"{src}: {in_contact} force samples in contact in the window ({t_from:g} to {prot.end_s:g} s); "
            f"a fit of {1 + 2 * opts.arms} parameters needs more"
        )
    fsel = (record.frame_t_s > prot.t_contact_s) & (record.frame_t_s <= prot.end_s) & (record.radius_mm > 0)
    return Window(
        prot, fit_contact, t, F, record.frame_t_s[fsel], record.radius_mm[fsel], "hold" if hold else "loading"
    )


@dataclass
class ModelFit:
    """One model's fit: ``finite-layer`` or ``half-space``, its solution, the protocol at the fitted
    contact time, the predicted force (N) at the window's times and radius (mm) at its frames,
    the force and radius residual RMS (N, mm), and the work of adhesion (N/mm) each frame's
    radius implies at its depth against the model's non-adhesive contact with the fitted E
    (NaN where the contact is not larger than the non-adhesive one)."""

    model: str
    solution: Solution
    protocol: Protocol
    force_N: np.ndarray
    radius_mm: np.ndarray
    rms_force_N: float
    rms_radius_mm: float
    w_readings: np.ndarray
    units: dict[str, str] = field(default_factory=dict)
    response: UnitResponse | None = None


def parameters(
    win: Window, resp: UnitResponse, opts: FitOptions, with_w: bool, top_layer: bool = False
) -> list[Parameter]:
    """The fitted parameters of a window and their start values and bounds: E (MPa; from the force
    at the window's end over the unit response there), a top layer's E_layer (MPa; from E), the
    arms (C_k in MPa, tau_k in s, spread over the hold), w (N/mm; from the JKR reading of the
    frames) and the contact time."""
    p = win.protocol
    F1 = float(np.interp(p.depth_mm, resp.curve.d, resp.curve.F))
    tail = win.force_N[win.t_s >= win.t_s[-1] - 0.05 * (p.end_s - p.t_contact_s)]
    E0 = max(float(np.mean(tail)) / F1, 1e-9)
    out = [Parameter("E", "MPa", E0, E0 * 1e-3, E0 * 1e3)]
    if top_layer:
        out.append(Parameter("E_layer", "MPa", E0, E0 * 1e-3, E0 * 1e3))
    if opts.arms:
        at_ramp = win.force_N[np.argmin(np.abs(win.t_s - (p.t_contact_s + p.ramp_s)))]
        span = p.hold_s if p.hold_s > 0 else p.ramp_s
        dt = float(np.median(np.diff(win.t_s)))
        C0 = max((float(at_ramp) / F1 - E0) / opts.arms, 0.05 * E0)
        taus = np.geomspace(span / 20.0, span / 2.0, opts.arms) if opts.arms > 1 else [span / 5.0]
        for k, tau in enumerate(taus, start=1):
            out.append(Parameter(f"C{k}", "MPa", C0, E0 * 1e-4, E0 * 1e3))
            out.append(Parameter(f"tau{k}", "s", float(tau), dt / 3.0, 30.0 * (p.end_s - p.t_contact_s)))
    if with_w:
        d_fr = p.depth_at(win.frame_t_s)
        w0 = _w_start(resp, E0, d_fr, win.radius_mm)
        out.append(Parameter("w", "N/mm", w0, w0 * 1e-5, w0 * 1e4))
    if win.fit_contact:
        r = CONTACT_RANGE * p.ramp_s
        out.append(Parameter("t_contact", "s", p.t_contact_s, p.t_contact_s - r, p.t_contact_s + r, log=False))
    return out


def _w_start(resp: UnitResponse, E: float, depth: np.ndarray, radius: np.ndarray) -> float:
    w = w_reading(resp.curve, E, depth, radius)
    w = w[np.isfinite(w) & (w > 0)]
    return float(np.median(w)) if w.size else 1e-3 * E * float(np.max(resp.curve.d))


def fit_model(
    resp: UnitResponse,
    win: Window,
    opts: FitOptions,
    on_eval: Callable[[float], None] | None = None,
    direct: DirectModel | None = None,
) -> ModelFit:
    """Least squares of one unit response against the window: forces whitened by their scatter
    (the RMS of a first pass), radii by radius_error of each; then the readings. With ``direct``
    (a top layer), every residual is the FE run of its parameter set and ``resp`` only gives the
    start values (no adhesion)."""
    with_w = opts.adhesion and win.radius_mm.size > 0 and opts.arms == 0 and resp.curve.a.any() and direct is None
    params = parameters(win, resp, opts, with_w, top_layer=direct is not None)
    sigma_a = opts.radius_error * win.radius_mm
    use_a = with_w

    def model_of(v: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
        if direct is None:
            return predict(resp, v, win.protocol, win.t_s, win.frame_t_s)
        t_c = at_contact(win.protocol, v).t_contact_s
        return direct.force(v, win.t_s, t_c), np.full(win.frame_t_s.size, np.nan)

    def make(sigma_F: float) -> Callable[[dict[str, float]], np.ndarray]:
        def residuals(v: dict[str, float]) -> np.ndarray:
            F, a = model_of(v)
            r = (F - win.force_N) / sigma_F
            return np.concatenate((r, (a - win.radius_mm) / sigma_a)) if use_a else r

        return residuals

    batch = direct.prefetch if direct is not None else None
    sigma0 = 0.01 * float(np.max(np.abs(win.force_N)))
    first = solve(make(sigma0), params, max_nfev=opts.max_nfev, on_eval=on_eval, batch=batch)
    F, _ = model_of(first.values)
    sigma_F = max(float(np.sqrt(np.mean((F - win.force_N) ** 2))), 1e-12 * sigma0)
    params = [replace(p, start=float(np.clip(first.values[p.name], p.low, p.high))) for p in params]
    sol = solve(make(sigma_F), params, max_nfev=opts.max_nfev, on_eval=on_eval, batch=batch)
    sol.nfev += first.nfev
    F, a = model_of(sol.values)
    prot = at_contact(win.protocol, sol.values)
    readings = w_reading(resp.curve, sol.values["E"], prot.depth_at(win.frame_t_s), win.radius_mm)
    if direct is not None:
        readings = np.full(win.radius_mm.size, np.nan)
    ok = np.isfinite(a)
    rms_a = float(np.sqrt(np.mean((a[ok] - win.radius_mm[ok]) ** 2))) if ok.any() else float("nan")
    model = "finite-layer" if resp.source == "fe" or direct is not None else "half-space"
    units = {p.name: p.unit for p in params}
    rms_F = float(np.sqrt(np.mean((F - win.force_N) ** 2)))
    return ModelFit(model, sol, prot, F, a, rms_F, rms_a, readings, units, None if direct is not None else resp)


@dataclass
class FitReport:
    """A whole fit: the window, the setup and options, the finite-layer and the half-space fits
    (None for a cylinder: no half-space reference under depth control in plane strain), the unit
    response's FE run, and the FE check: the FE's own run of the fitted parameters, its times
    (s, the record's clock) and force (N), and its RMS difference from the fitted curve over the
    largest force (without adhesion, which the FE does not model)."""

    window: Window
    setup: Setup
    options: FitOptions
    finite: ModelFit
    half: ModelFit | None
    unit: UnitResponse
    check_t_s: np.ndarray | None = None
    check_force_N: np.ndarray | None = None
    check_rel_rms: float | None = None
    timings: dict[str, float] = field(default_factory=dict)
    source: str = ""


#: a positive parameter whose 95 % interval spans more than this factor is not determined by the record
UNDETERMINED_SPAN = 10.0


def undetermined(fit: ModelFit) -> list[str]:
    """The positive parameters whose 95 % interval spans more than UNDETERMINED_SPAN (or is NaN)."""
    s = fit.solution
    out = []
    for k in fit.units:
        if k == "t_contact":
            continue
        lo, hi = s.low95[k], s.high95[k]
        if not (np.isfinite(lo) and np.isfinite(hi) and lo > 0 and hi / lo <= UNDETERMINED_SPAN):
            out.append(k)
    return out


def fitted_values(fit: ModelFit) -> dict[str, float]:
    """The FE's material of a fit: E and the arms (w and the contact time are not the FE's)."""
    return {k: v for k, v in fit.solution.values.items() if k not in ("w", "t_contact")}


def fe_check(setup: Setup, fit: ModelFit, unit: UnitResponse) -> tuple[np.ndarray, np.ndarray, float]:
    """Run the FE on the fitted material along the fitted depth history (what config.toml holds)
    and compare its force with the fitted model's non-adhesive force at the FE's step ends."""
    prot = fit.protocol
    run = run_fe(fe_config(setup, fitted_values(fit), replace(prot, t_contact_s=0.0)))
    t = run.t_s + prot.t_contact_s
    order = np.argsort(t)
    t, F = t[order], run.force_N[order]
    model, _ = predict(unit, fitted_values(fit), prot, t, np.zeros(0))
    rel = float(np.sqrt(np.mean((F - model) ** 2)) / max(float(np.max(np.abs(F))), 1e-300))
    return t, F, rel


def fit_record(
    record: Record,
    setup: Setup,
    opts: FitOptions,
    on_eval: Callable[[str, float], None] | None = None,
    unit: UnitResponse | None = None,
) -> FitReport:
    """Fit ``record`` (module docstring); on_eval(model, rms) after each residual evaluation; a
    precomputed ``unit`` response of ``setup`` may be passed (it must reach the window's depth)."""
    import time

    if not 0 <= opts.arms <= 3:
        raise InputError(f"--arms {opts.arms}: allowed 0 to 3 Prony arms")
    if setup.indenter != "sphere":
        opts = replace(opts, adhesion=False)  # the JKR reading is the axisymmetric energy balance
    win = window_of(record, opts)
    timings: dict[str, float] = {}

    def cb(name: str) -> Callable[[float], None] | None:
        return (lambda r: on_eval(name, r)) if on_eval is not None else None

    t0 = time.perf_counter()
    direct = None
    if setup.top_layer_mm > 0:
        if setup.indenter != "sphere":
            raise InputError("--top-layer: a top layer of its own is fitted for a sphere only")
        direct = DirectModel(setup, win.protocol, workers=opts.workers)
        unit = halfspace_response(setup, win.protocol.depth_mm)  # the start values only
    elif unit is None:
        unit = fe_response(setup, win.protocol.depth_mm, win.protocol.speed_mm_s)
    timings["unit_fe_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    finite = fit_model(unit, win, opts, cb("finite-layer"), direct=direct)
    half = None
    if setup.indenter == "sphere":
        half = fit_model(halfspace_response(setup, win.protocol.depth_mm), win, opts, cb("half-space"))
    timings["least_squares_s"] = time.perf_counter() - t0
    rep = FitReport(win, setup, opts, finite, half, unit, timings=timings, source=record.source)
    if direct is not None:
        timings["fe_runs"] = float(len(direct.cache))
    elif opts.check:
        t0 = time.perf_counter()
        rep.check_t_s, rep.check_force_N, rep.check_rel_rms = fe_check(setup, finite, unit)
        timings["fe_check_s"] = time.perf_counter() - t0
    return rep


def summary(rep: FitReport) -> dict[str, Any]:
    """fit.json's content (docs/fit.md lists every key)."""

    def one(f: ModelFit | None) -> dict[str, Any] | None:
        if f is None:
            return None
        s = f.solution
        w = f.w_readings[np.isfinite(f.w_readings)]
        return {
            "values": s.values,
            "low95": s.low95,
            "high95": s.high95,
            "rel_sd": s.rel_sd,
            "units": f.units,
            "rms_force_N": f.rms_force_N,
            "rms_radius_mm": f.rms_radius_mm,
            "nfev": s.nfev,
            "converged": s.converged,
            "message": s.message,
            "at_bound": s.at_bound,
            "undetermined": undetermined(f),
            "w_readings_N_per_mm": [float(x) for x in f.w_readings],
            "w_reading_median_N_per_mm": float(np.median(w)) if w.size else None,
            "contact_time_s": f.protocol.t_contact_s,
        }

    win, st, op = rep.window, rep.setup, rep.options
    fin, half = one(rep.finite), one(rep.half)
    effect = None
    if half is not None:
        effect = {
            f"{k}_finite_over_half_space": fin["values"][k] / half["values"][k]
            for k in fin["values"]
            if k in half["values"] and k != "t_contact"
        }
    C, tau = arms_of(rep.finite.solution.values)
    return {
        "record": rep.source,
        "window": {
            "t_from_s": float(win.t_s[0]),
            "t_to_s": float(win.t_s[-1]),
            "part": win.part,
            "contact_time_s": rep.finite.protocol.t_contact_s,
            "contact_time_fitted": win.fit_contact,
            "speed_mm_s": win.protocol.speed_mm_s,
            "depth_mm": win.protocol.depth_mm,
            "hold_s": win.protocol.hold_s,
            "n_force": int(win.t_s.size),
            "n_frames": int(win.radius_mm.size),
        },
        "setup": {
            "indenter": st.indenter,
            "radius_mm": st.radius_mm,
            "thickness_mm": st.thickness_mm,
            "base": "bonded",
            "nu": st.nu,
            "half_width_mm": st.half_width_mm,
            "refinement": st.refinement,
            "extrapolate_radius": st.extrapolate,
            "top_layer_mm": st.top_layer_mm,
            "top_nu": st.top_nu if st.top_layer_mm > 0 else None,
        },
        "method": {
            "forward": "a top layer of its own: every residual an FE run of its parameter set, the Jacobian's "
            "columns FE runs side by side"
            if st.top_layer_mm > 0
            else "one elastic FE run at E = 1 MPa (penetration control, frictionless, B-bar) and the "
            "hereditary integral F(t) = int E(t - s) dF_1(d(s)) (Lee-Radok; exact for one viscoelastic "
            "solid with a contact that does not shrink); adhesion: the JKR reading on the same curve",
            "least_squares": "scipy.optimize.least_squares (trf), positive parameters as logarithms; forces "
            "whitened by their residual RMS, radii by radius_error",
            "intervals": "95 %: x +- 1.96 sd, cov = s^2 (J^T J)^-1, exp() of it for a logarithm",
            "arms": op.arms,
            "adhesion": "w" in rep.finite.solution.values,
            "radius_error": op.radius_error,
            "unit_fe_dof": rep.unit.dof,
            "unit_fe_s": rep.unit.wall_s,
            "top_layer_mm": st.top_layer_mm,
            "direct_fe": st.top_layer_mm > 0,
        },
        "finite_layer": fin,
        "half_space": half,
        "layer_effect": effect,
        "prony": [{"C": c, "tau": t} for c, t in zip(C, tau, strict=True)],
        "fe_check_rel_rms": rep.check_rel_rms,
        "timings": rep.timings,
    }
