"""``contactlab fit`` end to end on small meshes: its files, and bad input refused in one line
(exit 2, nothing written) or a fit that fails (exit 1, what it found kept)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd

from fem_indent.fit.halfspace import hertz_viscoelastic_force

SMALL = ["--radius", "22", "--thickness", "25", "--nu", "0.48", "--refinement", "0.5", "--steps", "12"]


def _log(path: Path, depth: bool = True, backwards: bool = False, arms: bool = False) -> Path:
    """A 1 Hz force log: contact at 20 s, 0.002 mm/s to 0.2 mm, held to 300 s (Hertz, E = 0.3 MPa,
    one Prony arm where ``arms``), 0.5 % noise."""
    t = np.arange(0.0, 300.0, 1.0)
    d = np.clip(0.002 * (t - 20.0), 0.0, 0.2)
    if backwards:
        d[60:70] -= 0.03
    C, tau = ([0.2], [30.0]) if arms else ([], [])
    F = hertz_viscoelastic_force(t, np.clip(d, 0, None), 22.0, 0.48, 0.3, C, tau) * 1.1
    F += 0.005 * F.max() * np.random.default_rng(3).standard_normal(t.size)
    cols = {"t_s": t, "FN_N": F}
    if depth:
        cols["d_mm"] = d
    pd.DataFrame(cols).to_csv(path, index=False)
    return path


def test_fit_writes_its_files_and_a_config_indent_runs(cli, tmp_path: Path) -> None:
    rec = _log(tmp_path / "log.csv")
    out = tmp_path / "fit"
    r = cli("fit", rec, *SMALL, "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    for name in ("fit.json", "fit.csv", "fit.png", "config.toml", "run.json"):
        assert (out / name).is_file(), name
    s = json.loads((out / "fit.json").read_text())
    fin, half = s["finite_layer"], s["half_space"]
    assert fin["converged"] and half["converged"]
    assert fin["low95"]["E"] < fin["values"]["E"] < fin["high95"]["E"]
    # the record is 1.1 x Hertz: the half space reads 1.1 x 0.3 MPa, the layer less (it is stiffer)
    assert abs(half["values"]["E"] / 0.33 - 1) < 0.01, half["values"]
    assert fin["values"]["E"] < half["values"]["E"]
    assert s["fe_check_rel_rms"] < 0.01
    from fem_indent.config import load_config

    cfg = load_config(str(out / "config.toml"))
    assert cfg.substrate.C_inf == fin["values"]["E"] and cfg.load.control == "penetration"
    from fem_indent.fit.outputs import section

    rows = section(out).tables[0].rows
    assert rows[0][0] == "E (MPa)" and rows[0][1].startswith(f"{fin['values']['E']:.4g}"), rows
    again = tmp_path / "indent"
    r = cli("indent", out / "config.toml", "--out", again, "--quiet")
    assert r.returncode == 0, r.stderr
    hist, fitted = pd.read_csv(again / "history.csv"), pd.read_csv(out / "fit.csv")
    t_c = s["window"]["contact_time_s"]
    want = np.interp(hist["time_s"] + t_c, fitted["t_s"], fitted["finite_layer_N"])
    assert np.abs(hist["load"] - want).max() < 0.01 * want.max(), "indent reproduces the fitted curve"


def test_bad_records_are_refused_in_one_line(cli, tmp_path: Path) -> None:
    no_depth = _log(tmp_path / "nodepth.csv", depth=False)
    back = _log(tmp_path / "back.csv", backwards=True)
    for rec, text in ((no_depth, "no depth channel"), (back, "goes backwards")):
        out = tmp_path / f"out-{rec.stem}"
        r = cli("fit", rec, *SMALL, "--out", out)
        assert r.returncode == 2, r.stderr
        assert text in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
        assert not out.exists(), "bad input leaves no directory behind"
    r = cli("fit", tmp_path / "missing.csv", *SMALL, "--out", tmp_path / "o")
    assert r.returncode == 2 and "no such file" in r.stderr


def test_a_fit_that_fails_keeps_what_it_found(cli, tmp_path: Path) -> None:
    """An elastic record fitted with two arms: an arm at a bound or no convergence, exit 1."""
    rec = _log(tmp_path / "log.csv")
    out = tmp_path / "fit"
    r = cli("fit", rec, *SMALL, "--arms", "2", "--max-nfev", "12", "--no-check", "--no-extrapolate", "--out", out)
    assert r.returncode == 1, r.stderr
    assert "at a bound" in r.stderr or "did not converge" in r.stderr, r.stderr
    s = json.loads((out / "fit.json").read_text())
    assert "tau2" in s["finite_layer"]["values"]
    assert json.loads((out / "run.json").read_text())["exit_code"] == 1


def test_the_demo_fits_the_sample_as_documented(tmp_path: Path, monkeypatch) -> None:
    """The demo's fit stage runs the documented command on the sample (README, docs/fit.md), and a
    fit that stops says why in the stage's failure, in the command's own line."""
    import shutil

    from contactlab.errors import RunFailure
    from contactlab.registry import demo_stages
    from contactlab.samples import sample_dir
    from fem_indent.fit import sample

    documented = re.sub(r"\s*\\\n\s*", " ", (Path(__file__).parents[1] / "docs" / "fit.md").read_text())
    argv = sample.sample_argv(Path("data_samples"), Path("fit-sample"))
    assert "contactlab " + " ".join(argv) in documented
    broken = tmp_path / "sample"
    shutil.copytree(sample_dir(), broken, ignore=shutil.ignore_patterns("frames"))
    (broken / "forces.csv").write_text("t_s,Fx_N\n0,0\n1,0\n")
    monkeypatch.setattr("contactlab.samples.sample_dir", lambda: broken)
    try:
        next(s for s in demo_stages() if s.name == "fit").run(tmp_path / "fit", True)
    except RunFailure as exc:
        assert str(exc).startswith("contactlab fit: error:"), exc
    else:
        raise AssertionError("a force log without a normal force must fail the stage")
