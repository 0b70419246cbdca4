"""Friction landmarks of a curves table, one function per landmark, and :func:`landmarks` over them.

Per sliding phase: the stiction spike (:func:`stiction_spike`), tau0 and F_x on the stationary
plateau (:func:`plateau`, :func:`phase_landmarks`), stick-slip of F_x and of the contact area
(:func:`stick_slip`, through :mod:`contactlab.stickslip`); over the run: the reversal times
(:func:`reversals`), the pull-off force (:func:`pull_off`), A and F_N against Hertz during
indentation (:func:`hertz_comparison`) and mu from the lattice seed's eq. (11) with tau0
(:func:`mu_from_eq11`). Inputs are the columns of ``curves.csv`` (docs/outputs.md); absent
landmarks are NaN.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy.signal import find_peaks

from analysis.phases import noise_sigma, runs, smooth
from contactlab import stickslip, theory

__all__ = [
    "SLIDING",
    "plateau",
    "stiction_spike",
    "stick_slip",
    "phase_runs",
    "phase_landmarks",
    "reversals",
    "pull_off",
    "hertz_comparison",
    "mu_from_eq11",
    "adhesion_landmarks",
    "landmarks",
]

SLIDING = ("slide", "return")


def plateau(y: np.ndarray, w: int) -> tuple[float, int, int]:
    """Stationary plateau of y: (level, start, end) over the longest run near the late-phase median."""
    ok = np.isfinite(y)
    if ok.sum() < 3:
        return math.nan, 0, 0
    ys = smooth(np.where(ok, y, np.nan), w)
    n = y.size
    late = y[n // 2 :][np.isfinite(y[n // 2 :])]
    m = float(np.median(late)) if late.size else float(np.nanmedian(y))
    for _ in range(2):
        dev = np.abs(y[ok] - m)
        sig = 1.4826 * float(np.median(dev))
        band = max(3 * sig / math.sqrt(max(w, 1)) * 2.0, 0.03 * abs(m), 1e-300)
        near = np.abs(ys - m) < band
        near &= np.isfinite(ys)
        spans = runs(near)
        if not spans:
            return m, 0, n
        a, b = max(spans, key=lambda r: r[1] - r[0])
        seg = y[a:b][np.isfinite(y[a:b])]
        if seg.size:
            m = float(np.mean(seg))
    return m, int(a), int(b)


#: the ``shape`` of a stick-slip record, by the orientation :func:`contactlab.stickslip.detect_either_way` found
SHAPES = {1: "slow rise, fast drop", -1: "slow fall, fast rise"}


def stick_slip(t: np.ndarray, x: np.ndarray, either_way: bool = False) -> dict:
    """Stick-slip of one signal over a plateau (:func:`contactlab.stickslip.detect`): a sawtooth that
    rises slowly and drops fast at a regular period; ``either_way``: or falls slowly and rises
    fast (:func:`contactlab.stickslip.detect_either_way`: an F_x that follows the contact area).

    Returns the summary's record: ``detected``, ``n`` (drops found), ``period_s`` (NaN unless
    detected), ``amplitude`` (the median drop, x's units), ``interval_cv`` (std / mean of the
    intervals between drops), ``coherence``, ``asymmetry`` (:func:`contactlab.stickslip.time_asymmetry`,
    > 0 in the orientation found) and ``shape`` (``slow rise, fast drop`` or ``slow fall, fast rise``
    of x).
    """
    r, way = stickslip.detect_either_way(t, x) if either_way else (stickslip.detect(t, x), 1)
    return {
        "detected": r.is_stick_slip,
        "n": r.cycles,
        "period_s": r.period,
        "amplitude": r.amplitude,
        "interval_cv": r.interval_cv,
        "coherence": r.coherence,
        "asymmetry": r.asymmetry,
        "shape": SHAPES[way],
    }


def stiction_spike(t: np.ndarray, Fx: np.ndarray, sign: float, noise: float) -> tuple[dict, int]:
    """The stiction spike of one sliding phase: its first clear peak of sign * F_x above half the
    phase's 90th percentile, refined to the largest sample within two of it.

    Returns ({"value_N", "t_s"} (NaN without a spike), the index where the plateau search starts:
    the spike, or 0)."""
    m = t.size
    P_abs = float(np.nanpercentile(np.abs(Fx), 90)) if m else math.nan
    prom = max(5 * noise, 0.05 * P_abs)
    pk, _ = find_peaks(smooth(sign * np.nan_to_num(Fx), 3), prominence=prom)
    pk = [p for p in pk if sign * Fx[p] > 0.5 * P_abs]
    if not pk:
        return {"value_N": math.nan, "t_s": math.nan}, 0
    p = int(pk[0])
    lo, hi = max(0, p - 2), min(m, p + 3)
    p = lo + int(np.argmax(sign * np.nan_to_num(Fx[lo:hi])))
    return {"value_N": float(Fx[p]), "t_s": float(t[p])}, p


def phase_runs(phase: np.ndarray) -> list[tuple[int, int]]:
    """Half-open index ranges of the sliding phases, split where the label changes."""
    out = []
    for a, b in runs(np.isin(phase, SLIDING)):
        k = a
        for i in range(a + 1, b + 1):
            if i == b or phase[i] != phase[k]:
                out.append((k, i))
                k = i
    return out


def phase_landmarks(df: pd.DataFrame, a: int, b: int, noise: float, velocity: float | None = None) -> dict:
    """The landmarks of the sliding phase in rows [a, b) of a curves table (the summary's record).

    noise: the robust sigma of F_x over the whole log. tau0 and F_x from the plateau after the
    stiction spike; mu, A and stick-slip over the tau0 plateau. The static friction is the
    stiction peak, the kinetic friction the plateau's F_x (with their mu); the stick-slip's
    period and amplitude are F_x's where F_x shows it, else the area's period; with the sliding
    ``velocity`` (mm/s) the sliding distance and the energy dissipated per stick-slip cycle, the
    work of the friction force over one period, |F_x| v T (N mm = mJ).
    """
    t = df["t_s"].to_numpy(float)[a:b]
    Fx = df["Fx_N"].to_numpy(float)[a:b]
    FN = df["FN_N"].to_numpy(float)[a:b]
    A = df["A_mm2"].to_numpy(float)[a:b]
    tau = df["tau_MPa"].to_numpy(float)[a:b]
    m = b - a
    sign = float(np.sign(np.nanmedian(Fx))) or 1.0
    w = max(3, min(25, m // 40 * 2 + 1))
    stiction, start = stiction_spike(t, Fx, sign, noise)
    tail = tau[start:]
    tau0, pa, pb = plateau(tail, w) if tail.size >= 3 else (math.nan, 0, 0)
    pa, pb = pa + start, pb + start
    fx0, _, _ = plateau(Fx[start:], w) if m - start >= 3 else (math.nan, 0, 0)
    mu = np.abs(Fx[pa:pb]) / FN[pa:pb]
    mu = mu[np.isfinite(mu)]
    on = slice(pa, pb)
    # F_x's sawtooth either way: the classic slow rise and drop at the slip, or (an F_x = tau0 A
    # that follows the area, the sample's) a slow fall while the area shrinks and a jump at the slip
    ss_fx = stick_slip(t[on], sign * Fx[on], either_way=True)
    ss_A = stick_slip(t[on], -A[on])  # the area jumps ahead at each slip: -A is the sawtooth
    ss_A["shape"] = SHAPES[-1]  # of A itself
    return {
        "phase": str(df["phase"].iloc[a]),
        "t_start_s": float(t[0]),
        "t_end_s": float(t[-1]),
        "tau0_MPa": float(tau0),
        "plateau_t_s": [float(t[pa]), float(t[pb - 1])] if pb > pa else [math.nan, math.nan],
        "Fx_stationary_N": float(fx0),
        "mu_stationary": float(np.median(mu)) if mu.size else math.nan,
        "A_mean_mm2": float(np.nanmean(A[on])) if pb > pa else math.nan,
        "stiction_peak_N": stiction["value_N"],
        "stiction_time_s": stiction["t_s"],
        "stick_slip": bool(ss_fx["detected"] or ss_A["detected"]),
        "stick_slip_Fx": ss_fx,
        "stick_slip_A": ss_A,
        **_tribology(t, Fx, FN, stiction, fx0, mu, ss_fx, ss_A, velocity),
    }


def _tribology(t, Fx, FN, stiction: dict, fx0: float, mu: np.ndarray, ss_fx: dict, ss_A: dict,
               velocity: float | None) -> dict:  # fmt: skip
    """The names a tribologist looks for (docs/outputs.md, ``curves``' summary.json)."""
    peak, tp = stiction["value_N"], stiction["t_s"]
    mu_static = math.nan
    if math.isfinite(peak) and math.isfinite(tp):
        i = int(np.argmin(np.abs(t - tp)))
        mu_static = abs(peak) / FN[i] if FN[i] > 0 else math.nan
    source = "Fx" if ss_fx["detected"] else ("A" if ss_A["detected"] else None)
    period = (ss_fx if source == "Fx" else ss_A)["period_s"] if source else math.nan
    amplitude = ss_fx["amplitude"] if source == "Fx" else math.nan
    v = float(velocity) if velocity is not None and math.isfinite(velocity) else math.nan
    return {
        "static_friction_N": float(abs(peak)) if math.isfinite(peak) else math.nan,
        "kinetic_friction_N": float(abs(fx0)) if math.isfinite(fx0) else math.nan,
        "mu_static": float(mu_static),
        "mu_kinetic": float(np.median(mu)) if mu.size else math.nan,
        "stick_slip_seen_in": [k for k, r in (("Fx", ss_fx), ("A", ss_A)) if r["detected"]],
        "stick_slip_period_s": float(period),
        "stick_slip_amplitude_N": float(amplitude),
        "sliding_velocity_mm_per_s": v,
        "sliding_distance_mm": float(v * (t[-1] - t[0])) if t.size else math.nan,
        "stick_slip_slip_length_mm": float(v * period),
        # the drive's work over one cycle, all of it dissipated in steady sliding; N mm = 1e-3 J
        "energy_per_cycle_N_mm": float(abs(fx0) * v * period),
    }


def reversals(t: np.ndarray, phase: np.ndarray, sliding: list[tuple[int, int]]) -> list[float]:
    """The first time of every sliding phase that follows one of the other sign directly."""
    out = []
    for k in range(1, len(sliding)):
        (a0, b0), (a, _) = sliding[k - 1], sliding[k]
        if str(phase[a0]) != str(phase[a]) and b0 == a:
            out.append(float(t[a]))
    return out


def pull_off(t: np.ndarray, FN: np.ndarray, phase: np.ndarray) -> dict:
    """The most tensile normal force of the pull-off and when (``pull_off_force_N`` <= 0, 0 when
    F_N never turned adhesive; NaN without a pull-off), from a 5-sample rolling median so that
    noise does not deepen the minimum."""
    po = phase == "pull_off"
    if not po.any():
        return {"pull_off_force_N": math.nan, "pull_off_time_s": math.nan}
    fn_po = smooth(np.where(po, FN, np.nan), 5)[po]
    return {
        "pull_off_force_N": float(min(0.0, np.nanmin(fn_po))),
        "pull_off_time_s": float(t[po][int(np.nanargmin(fn_po))]),
    }


def hertz_comparison(
    df: pd.DataFrame, radius: float | None, modulus: float | None, poisson: float, depth: float | None
) -> dict:
    """During indentation: the rate and linearity of A(t), A and F_N at its end against Hertz
    (A = pi R d0, F_N from E* = E/(1 - nu^2)), R from A against the depth column d_mm, and E*
    from the end point (3 F R / (4 a^3), a = sqrt(A/pi)). Empty with fewer than 3 contact samples.
    """
    t = df["t_s"].to_numpy(float)
    FN = df["FN_N"].to_numpy(float)
    A = df["A_mm2"].to_numpy(float)
    ph = df["phase"].to_numpy(object)
    ind = np.flatnonzero(np.isin(ph, ("indentation", "approach")) & np.isfinite(A) & (A > 0))
    hz: dict = {}
    if ind.size < 3:
        return hz
    ti, Ai, Fi = t[ind], A[ind], FN[ind]
    okA = np.isfinite(Ai)
    if okA.sum() >= 3:
        slope, icpt = np.polyfit(ti[okA], Ai[okA], 1)
        pred = slope * ti[okA] + icpt
        ss = float(np.sum((Ai[okA] - Ai[okA].mean()) ** 2))
        hz["A_rate_mm2_per_s"] = float(slope)
        hz["A_linear_r2"] = float(1 - np.sum((Ai[okA] - pred) ** 2) / ss) if ss > 0 else math.nan
        hz["A_end_mm2"] = float(Ai[okA][-1])
    hz["FN_end_N"] = float(Fi[-1])
    hz["t_end_s"] = float(ti[-1])
    if "d_mm" in df.columns and np.isfinite(df["d_mm"].to_numpy(float)[ind]).sum() >= 3 and okA.sum() >= 3:
        di = df["d_mm"].to_numpy(float)[ind]
        good = okA & np.isfinite(di)
        hz["R_from_A_vs_d_mm"] = float(np.polyfit(di[good], Ai[good], 1)[0] / np.pi)
    if radius is not None and depth is not None and depth > 0:
        hz["A_hertz_mm2"] = float(theory.hertz_area(depth, radius))
        if "A_end_mm2" in hz:
            hz["A_end_over_hertz"] = hz["A_end_mm2"] / hz["A_hertz_mm2"]
        if modulus is not None:
            Es = theory.reduced_modulus(modulus, poisson)
            hz["FN_hertz_N"] = float(theory.hertz_force(depth, radius, Es))
            hz["FN_end_over_hertz"] = hz["FN_end_N"] / hz["FN_hertz_N"] if hz["FN_hertz_N"] > 0 else math.nan
    if radius is not None and "A_end_mm2" in hz and hz["A_end_mm2"] > 0 and hz["FN_end_N"] > 0:
        a_c = math.sqrt(hz["A_end_mm2"] / math.pi)
        hz["E_star_from_hertz_MPa"] = 3 * hz["FN_end_N"] * radius / (4 * a_c**3)
    return hz


#: the equilibrium separation of the surfaces for the Tabor parameter, nm (van der Waals contact:
#: 0.3-0.5 nm; the Tabor parameter scales with z0^-1)
Z0_NM = 0.4


def adhesion_landmarks(hz: dict, pull: dict, radius: float | None, modulus: float | None, poisson: float) -> dict:
    """Adhesion in the units of the field: the work of adhesion w from the loading (JKR through
    the end of indentation's A and F_N) and from the pull-off (JKR and DMT), each in J/m^2 beside
    N/mm (1 N/mm = 1000 J/m^2), the pull-off force beside the JKR and DMT predictions from the
    loading's w, and the Tabor parameter (R w^2 / (E*^2 z0^3))^(1/3) at z0 = ``Z0_NM`` nm (> 5:
    JKR applies, < 0.1: DMT). Empty without R; NaN where a quantity has nothing to go on."""
    if radius is None:
        return {}
    nan = math.nan
    out: dict = {"z0_nm": Z0_NM}
    Es = theory.reduced_modulus(modulus, poisson) if modulus else nan
    w_load = nan
    if modulus and hz.get("A_end_mm2", 0) > 0 and math.isfinite(hz.get("FN_end_N", nan)):
        a = math.sqrt(hz["A_end_mm2"] / math.pi)
        excess = 4 * Es * a**3 / (3 * radius) - hz["FN_end_N"]  # the Hertz force of that contact over the measured one
        w_load = excess**2 / (8 * math.pi * Es * a**3) if excess > 0 else 0.0
    F = pull.get("pull_off_force_N", nan)
    F = abs(F) if math.isfinite(F) else nan
    w_jkr = F / (1.5 * math.pi * radius)
    w_dmt = F / (2.0 * math.pi * radius)
    for name, w in (("loading_jkr", w_load), ("pull_off_jkr", w_jkr), ("pull_off_dmt", w_dmt)):
        out[f"w_{name}_N_per_mm"] = float(w)
        out[f"w_{name}_J_per_m2"] = float(w * 1e3)
    out["pull_off_force_N"] = -F if math.isfinite(F) else nan
    out["pull_off_jkr_predicted_N"] = float(theory.jkr_pull_off_force(radius, w_load)) if math.isfinite(w_load) else nan
    out["pull_off_dmt_predicted_N"] = float(theory.dmt_pull_off_force(radius, w_load)) if math.isfinite(w_load) else nan
    out["adhesion_hysteresis"] = w_jkr / w_load if w_load > 0 and math.isfinite(w_jkr) else nan
    w = w_load if w_load > 0 else w_jkr
    if math.isfinite(Es) and w > 0:  # SI inside: R m, w J/m^2, E* Pa, z0 m
        R_m, w_si, Es_pa, z0_m = radius * 1e-3, w * 1e3, Es * 1e6, Z0_NM * 1e-9
        out["tabor_parameter"] = float((R_m * w_si**2 / (Es_pa**2 * z0_m**3)) ** (1 / 3))
        out["tabor_from"] = "loading" if w_load > 0 else "pull-off"
    else:
        out["tabor_parameter"] = nan
    return out


def mu_from_eq11(
    tau0: float, modulus: float | None, poisson: float, radius: float | None, depth: float | None
) -> float:
    """mu = 3 pi (1 - nu^2) tau0 / (4E) sqrt(R/d0) (:func:`contactlab.theory.mu_eq11`); NaN
    without E, R, d0 or a finite tau0."""
    if modulus is None or radius is None or depth is None or not math.isfinite(tau0):
        return math.nan
    return float(theory.mu_eq11(tau0, modulus, poisson, radius, depth))


def landmarks(
    df: pd.DataFrame,
    radius: float | None = None,
    modulus: float | None = None,
    poisson: float = 0.5,
    depth: float | None = None,
    velocity: float | None = None,
) -> dict:
    """Landmarks of a curves table (columns of ``CURVES_COLUMNS``); see the module docstring.

    radius (mm), modulus E (MPa), poisson nu, depth d0 (mm): for the Hertz comparison during
    indentation and eq. (11), mu = 3 pi (1 - nu^2) tau0 / (4E) sqrt(R/d0); velocity (mm/s): the
    sliding speed, for the sliding distance and the energy per stick-slip cycle.
    Returns the summary dict (JSON-ready; NaN where a landmark is absent).
    """
    t = df["t_s"].to_numpy(float)
    Fx = df["Fx_N"].to_numpy(float)
    FN = df["FN_N"].to_numpy(float)
    A = df["A_mm2"].to_numpy(float)
    ph = df["phase"].to_numpy(object)
    n = t.size
    sliding = phase_runs(ph)
    phases_out = [phase_landmarks(df, a, b, noise_sigma(Fx), velocity) for a, b in sliding]
    summary: dict = {
        "phases": phases_out,
        "phase_names": [p["phase"] for p in phases_out],
        "tau0_MPa": [p["tau0_MPa"] for p in phases_out],
        "tau0_abs_mean_MPa": float(np.nanmean([abs(p["tau0_MPa"]) for p in phases_out])) if phases_out else math.nan,
        "stick_slip": [p["stick_slip"] for p in phases_out],
        "stiction_peak_N": phases_out[0]["stiction_peak_N"] if phases_out else math.nan,
        "stiction_time_s": phases_out[0]["stiction_time_s"] if phases_out else math.nan,
        "reversal_times_s": reversals(t, ph, sliding),
        "slide_start_s": phases_out[0]["t_start_s"] if phases_out else math.nan,
        "Fx_peak_N": float(np.nanmax(np.abs(Fx))) if n else math.nan,
        "A_max_mm2": float(np.nanmax(A)) if np.isfinite(A).any() else math.nan,
        "FN_max_N": float(np.nanmax(FN)) if n else math.nan,
    }
    summary.update(pull_off(t, FN, ph))
    summary["indentation"] = hertz_comparison(df, radius, modulus, poisson, depth)
    summary["adhesion"] = adhesion_landmarks(summary["indentation"], summary, radius, modulus, poisson)
    summary["mu_eq11"] = mu_from_eq11(summary["tau0_abs_mean_MPa"], modulus, poisson, radius, depth)
    for key in ("static_friction_N", "kinetic_friction_N", "mu_static", "mu_kinetic", "stick_slip_period_s",
                "stick_slip_amplitude_N", "energy_per_cycle_N_mm"):  # fmt: skip
        summary[key] = [p[key] for p in phases_out]
    summary["stick_slip_seen_in"] = [p["stick_slip_seen_in"] for p in phases_out]
    summary["inputs"] = {"radius_mm": radius, "modulus_MPa": modulus, "poisson": poisson, "depth_mm": depth,
                         "velocity_mm_per_s": velocity}  # fmt: skip
    return summary
