"""analysis.curves: reading force and area logs, column errors, merging, phases, lattice runs."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from analysis.curves import CURVES_COLUMNS, analyse_curves, compute_curves, merge_forces_area, parse_columns
from analysis.synthetic import Protocol, synthetic_experiment
from contactlab.errors import InputError

PROTO = Protocol(indentation=60, hold=20, slide=400, ret=400, pull_off=60, rest=10)


@pytest.fixture
def experiment(tmp_path):
    log, area, truth = synthetic_experiment(PROTO, tau0=0.05, noise=0.02, seed=3)
    f, a = tmp_path / "forces.csv", tmp_path / "area.csv"
    log.to_csv(f, index=False)
    area.assign(ok=True).to_csv(a, index=False)
    return f, a, truth


def test_curves_columns_and_values(experiment):
    f, a, truth = experiment
    res = analyse_curves(f, a, radius=100.0, modulus=1.0, poisson=0.5, depth=0.5)
    c = res.curves
    assert list(c.columns) == CURVES_COLUMNS
    m = c["A_mm2"] > 0
    assert np.allclose(c.loc[m, "p_MPa"], c.loc[m, "FN_N"] / c.loc[m, "A_mm2"])
    assert np.allclose(c.loc[m, "tau_MPa"], c.loc[m, "Fx_N"] / c.loc[m, "A_mm2"])
    ok = c["mu"].notna()
    assert np.allclose(c.loc[ok, "mu"], c.loc[ok, "Fx_N"].abs() / c.loc[ok, "FN_N"])
    assert c.loc[~m, "tau_MPa"].isna().all()
    assert set(c["phase"]) == {"none", "indentation", "hold", "slide", "return", "pull_off"}
    s = res.summary
    for key in ("tau0_MPa", "stiction_peak_N", "stiction_time_s", "reversal_times_s", "stick_slip", "mu_eq11"):
        assert key in s


def test_missing_and_misnamed_columns_list_what_was_found(tmp_path, experiment):
    f, a, _ = experiment
    bad = pd.read_csv(f).rename(columns={"Fx_N": "Force X"})
    bad.to_csv(tmp_path / "bad.csv", index=False)
    with pytest.raises(InputError) as e:
        analyse_curves(tmp_path / "bad.csv", a)
    msg = str(e.value)
    assert "Fx_N" in msg and "columns found: t_s, Force X, Fy_N, Fz_N" in msg
    res = analyse_curves(tmp_path / "bad.csv", a, columns=parse_columns("Fx=Force X"))
    assert np.isfinite(res.summary["tau0_MPa"][0])
    pd.DataFrame({"time": [0, 1], "area": [1, 2]}).to_csv(tmp_path / "a2.csv", index=False)
    with pytest.raises(InputError, match="columns found: time, area"):
        analyse_curves(f, tmp_path / "a2.csv")
    with pytest.raises(InputError, match="unknown key"):
        parse_columns("X=foo")
    with pytest.raises(InputError, match="no such file"):
        analyse_curves(tmp_path / "none.csv", a)


def test_timestamps_and_sign(tmp_path, experiment):
    f, a, _ = experiment
    log = pd.read_csv(f)
    t0 = pd.Timestamp("2024-05-01 10:00:00")
    log.insert(0, "Time", (t0 + pd.to_timedelta(log["t_s"], unit="s")).astype(str))
    log = log.drop(columns=["t_s"]).assign(Load=-log["Fz_N"]).drop(columns=["Fz_N"])
    log.to_csv(tmp_path / "ts.csv", index=False)
    res = analyse_curves(tmp_path / "ts.csv", a, columns={"t": "Time", "Fz": "Load"}, fz_sign=-1.0)
    ref = analyse_curves(f, a)
    assert np.allclose(res.curves["FN_N"], ref.curves["FN_N"])
    assert res.summary["tau0_MPa"] == pytest.approx(ref.summary["tau0_MPa"])


def test_merge_asof_skips_bad_frames_and_far_samples():
    forces = pd.DataFrame({"t_s": np.arange(10.0), "Fx_N": 0.0, "Fy_N": 0.0, "FN_N": 1.0})
    area = pd.DataFrame({"t_s": [0.1, 1.0, 2.05, 3.0], "area_mm2": [1.0, 2.0, np.nan, 4.0]})
    m = merge_forces_area(forces, area, tolerance=0.5)
    got = m["A_mm2"].to_numpy()
    assert got[0] == 1.0 and got[1] == 2.0 and got[3] == 4.0
    assert np.isnan(got[2]), "a bad frame's NaN area is dropped, not carried, and no other sample is near enough"
    assert m["A_mm2"].iloc[5:].isna().all(), "no area further than the tolerance"


def test_lattice_run_directory(tmp_path):
    """A `slide` run directory (lattice units) gives the same landmarks from its own phases."""
    log, area, truth = synthetic_experiment(PROTO, tau0=0.05, seed=5)
    ph = np.asarray(truth["phase"], dtype=object)
    ph = np.where(ph == "indentation", "approach", ph)
    ts = pd.DataFrame(
        {
            "t": log["t_s"], "phase": ph, "X": 0.0, "Y": 0.0, "Z": -truth["depth_mm"], "Fx": log["Fx_N"],
            "Fy": 0.0, "FN": log["Fz_N"], "A": area["area_mm2"], "A_adh": 0.0,
            "tau": log["Fx_N"] / area["area_mm2"], "mu": log["Fx_N"] / log["Fz_N"],
        }
    )  # fmt: skip
    run = tmp_path / "run"
    run.mkdir()
    ts.to_csv(run / "timeseries.csv", index=False)
    (run / "config.toml").write_text("[ball]\nradius = 100.0\n[protocol]\nindentation = 0.5\n")
    res = analyse_curves(run=run, modulus=1.0, poisson=0.5)
    s = res.summary
    assert s["phase_names"] == ["slide", "return"]
    assert s["tau0_MPa"][0] == pytest.approx(0.05, rel=0.02)
    assert s["reversal_times_s"] == [truth["reversal_times_s"][0]]
    assert s["inputs"]["radius_mm"] == 100.0 and s["inputs"]["depth_mm"] == 0.5
    assert np.isfinite(s["mu_eq11"]) and "lattice" in s["units"]
    with pytest.raises(InputError, match="timeseries.csv"):
        analyse_curves(run=tmp_path)


def test_a_lattice_run_names_its_units_or_maps_onto_physical_ones(tmp_path, capsys):
    """curves --run: without a mapping the files name the lattice units; with --length-scale L and
    --modulus E every figure is the lattice's times its scale (adhesion.units.Units)."""
    from adhesion.config import schema
    from adhesion.units import units_for
    from contactlab.cli import main

    log, area, truth = synthetic_experiment(PROTO, tau0=0.05, seed=5)
    ph = np.where(np.asarray(truth["phase"], dtype=object) == "indentation", "approach", truth["phase"])
    ts = pd.DataFrame({"t": log["t_s"], "phase": ph, "Fx": log["Fx_N"], "FN": log["Fz_N"], "A": area["area_mm2"]})
    run = tmp_path / "run"
    run.mkdir()
    ts.to_csv(run / "timeseries.csv", index=False)
    lattice = '[lattice]\ngeometry = "block"\nsprings = "central"\nnz = 20\nk2 = 1.0\n'
    (run / "config.toml").write_text("[ball]\nradius = 10.0\n" + lattice)
    assert main(["curves", "--run", str(run), "--out", str(tmp_path / "lat"), "--quiet"]) == 0
    lat = pd.read_csv(tmp_path / "lat" / "curves.csv")
    assert list(lat.columns[:7]) == ["t", "Fx_k1a", "Fy_k1a", "FN_k1a", "A_a2", "p_k1_per_a", "tau_k1_per_a"]
    s_lat = json.loads((tmp_path / "lat" / "summary.json").read_text())
    assert "tau0_k1_per_a" in s_lat and "tau0_MPa" not in s_lat and "k1 a" in s_lat["units"]
    assert "tau0_k1_per_a" in s_lat["phases"][0] and "t_start_t" in s_lat["phases"][0]

    args = ["curves", "--run", str(run), "--length-scale", "0.1", "--modulus", "0.324", "--quiet"]
    assert main([*args, "--out", str(tmp_path / "si")]) == 0
    si = pd.read_csv(tmp_path / "si" / "curves.csv")
    s_si = json.loads((tmp_path / "si" / "summary.json").read_text())
    u = units_for(schema().load(run / "config.toml"), 0.1, 0.324)
    assert u.E_lattice == pytest.approx(2.5) and u.nu == pytest.approx(0.25)  # the isotropic central block
    np.testing.assert_allclose(si["t_s"], lat["t"] * u.time_s)
    np.testing.assert_allclose(si["Fx_N"], lat["Fx_k1a"] * u.force_N)
    np.testing.assert_allclose(si["A_mm2"], lat["A_a2"] * 0.01)
    np.testing.assert_allclose(s_si["tau0_MPa"], np.asarray(s_lat["tau0_k1_per_a"]) * u.stress_MPa, rtol=1e-9)
    assert s_si["inputs"]["radius_mm"] == pytest.approx(1.0)
    assert s_si["lattice_units"]["length_mm"] == 0.1 and "0.1 mm per a" in s_si["units"]

    capsys.readouterr()
    assert main(["curves", "--run", str(run), "--length-scale", "0.1", "--out", str(tmp_path / "x")]) == 2
    assert "--modulus" in capsys.readouterr().err


def test_compute_curves_needs_a_normal_force():
    with pytest.raises(InputError, match="FN_N or Fz_N"):
        compute_curves(pd.DataFrame({"t_s": [0.0], "Fx_N": [0.0]}), None)


def test_cli_curves_outputs_and_exit_codes(tmp_path, experiment, capsys):
    from contactlab.cli import main

    f, a, _ = experiment
    out = tmp_path / "out"
    code = main(["curves", "--forces", str(f), "--area", str(a), "--radius", "100", "--modulus", "1",
                 "--depth", "0.5", "--out", str(out), "--quiet"])  # fmt: skip
    assert code == 0
    for name in ("curves.csv", "summary.json", "curves.png", "zoom.png", "run.json"):
        assert (out / name).is_file(), name
    assert list(pd.read_csv(out / "curves.csv").columns) == CURVES_COLUMNS
    bad = pd.read_csv(f).rename(columns={"Fz_N": "Fz"})
    bad.to_csv(tmp_path / "bad.csv", index=False)
    code = main(["curves", "--forces", str(tmp_path / "bad.csv"), "--area", str(a), "--out", str(tmp_path / "o2")])
    err = capsys.readouterr().err
    assert code == 2
    assert "Fz_N" in err and "columns found: t_s, Fx_N, Fy_N, Fz" in err
    code = main(["curves", "--forces", str(f), "--out", str(tmp_path / "o3")])
    assert code == 2, "one --area per --forces"
    two = tmp_path / "two"
    code = main(["curves", "--forces", str(f), "--area", str(a), "--forces", str(f), "--area", str(a),
                 "--label", "run A", "--label", "run B", "--out", str(two), "--quiet"])  # fmt: skip
    assert code == 0 and set(pd.read_csv(two / "curves.csv")["run"]) == {"run A", "run B"}


def test_cli_frames_then_curves_with_snapshots(tmp_path):
    import json

    from analysis.synthetic import write_experiment
    from contactlab.cli import main

    proto = Protocol(indentation=40, hold=20, slide=240, ret=240, pull_off=40, rest=20)
    truth = write_experiment(tmp_path / "exp", shape=(120, 160), px_per_mm=4.0, frame_interval=10.0, protocol=proto,
                             tau0=0.04, jumps=0.05)  # fmt: skip
    fo, co = tmp_path / "fo", tmp_path / "co"
    assert main(["frames", str(tmp_path / "exp" / "frames"), "--px-per-mm", "4", "--interval", "10",
                 "--changes-every", "1", "--out", str(fo), "--quiet"]) == 0  # fmt: skip
    args = ["curves", "--forces", str(tmp_path / "exp" / "forces.csv"), "--area", str(fo / "area.csv"),
            "--changes", str(fo), "--zoom", "100,200", "--time-unit", "min", "--out", str(co), "--quiet"]  # fmt: skip
    assert main(args) == 0
    s = json.loads((co / "summary.json").read_text())
    assert abs(s["reversal_times_s"][0] - truth["reversal_times_s"][0]) <= 5
    assert (co / "zoom.png").is_file() and (co / "curves.png").is_file()
