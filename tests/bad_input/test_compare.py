"""Bad input of ``contactlab compare``: every refusal exits 2 with one line naming what is wrong,
before the output directory is touched; a valid pair of (small, made-up) runs goes through."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from refusals import assert_refused, fingerprint, run

from contactlab.rundir import RunDir


def fe_run(path: Path, indenter: str = "sphere", status: int = 0, drop: str = "", bad_column: bool = False) -> Path:
    """A made-up finished ``indent`` run: a Hertz-like F(d) and one surface profile."""
    from fem_indent import lab_sphere_config

    changes = {"geometry.indenter": indenter}
    if indenter == "cylinder":
        changes["geometry.mode"] = "plane-strain"
    if indenter == "flat":
        changes.update({"geometry.mode": "plane-strain", "geometry.indenter_half_width": 5.0})
    cfg = lab_sphere_config(changes)
    rd = RunDir(path, command="indent", argv=["indent"])
    rd.write_text("config.toml", cfg.to_toml())
    d = np.linspace(0.0, 1.0, 11)
    hist = pd.DataFrame(
        {"time_s": d * 1000, "depth_mm": d, "load": 0.5 * d**1.5, "contact_width_mm": 2 * np.sqrt(22 * d)}
    )
    if bad_column:
        hist = hist.drop(columns=["load"])
    rd.write_csv("history.csv", hist, index=False)
    x = np.linspace(0.0, 10.0, 41)
    a = np.sqrt(22.0)
    surf = pd.DataFrame(
        {
            "time_s": 1000.0,
            "x_mm": x,
            "sigma_n_MPa": 0.05 * np.sqrt(np.clip(1 - (x / a) ** 2, 0, None)),
            "u_n_mm": -np.where(x < a, 1.0 - x**2 / 44.0, 0.5 * a**2 / np.maximum(x, a) ** 2),
        }
    )
    rd.write_csv("surface.csv", surf, index=False)
    if drop:
        (path / drop).unlink()
    rd.finish(status)
    return path


def lattice_run(path: Path, status: int = 0, snapshots: bool = True, **changes: object) -> Path:
    """A made-up finished ``slide`` indentation of a 16 x 16 x 8 quarter block: a flat surface
    under the ball resting at the depth 1."""
    from adhesion import default_config
    from adhesion.hertz import indentation_overrides

    ov = indentation_overrides(32, 8, 1.0)
    ov["ball.radius"] = 20.0
    ov.update(changes)
    cfg = default_config().replace(ov)
    rd = RunDir(path, command="slide", argv=["slide"])
    rd.write_text("config.toml", cfg.to_toml())
    R = cfg.ball.radius
    ts = pd.DataFrame({"t": [0.0, 10.0], "phase": ["approach", "hold"], "X": -0.5, "Y": -0.5, "Z": [R + 0.5, R - 0.9],
                       "FN": [0.0, 1.0], "step": [0, 50]})  # fmt: skip
    rd.write_csv("timeseries.csv", ts, index=False)
    shape = (1, cfg.lattice.ny, cfg.lattice.nx)
    z = np.zeros(shape, dtype=np.float32)
    arrays = {"t": np.array([10.0]), "step": np.array([50]), "phase": np.array(["hold"])}
    for f in ("ux", "uy", "uz", "vx", "vy", "vz", "mu_local", "fx_local", "fz_local"):
        arrays[f] = z.copy()
    arrays["uz"] = np.full(shape, -0.9, dtype=np.float32)
    arrays["glued"] = np.zeros(shape, dtype=np.uint8)
    arrays["contact"] = np.zeros(shape, dtype=np.uint8)
    if not snapshots:
        arrays = {k: v[:0] for k, v in arrays.items()}
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    (path / "snapshots.npz").write_bytes(buf.getvalue())
    rd.finish(status)
    return path


@pytest.fixture
def pair(tmp_path: Path) -> tuple[Path, Path]:
    return fe_run(tmp_path / "fe"), lattice_run(tmp_path / "lat")


def _refused(capsys, tmp_path: Path, args: list, *needles: str) -> None:
    out = tmp_path / "out"
    out.mkdir(exist_ok=True)
    (out / "keep.txt").write_text("x")
    before = fingerprint(out)
    code, err = run(capsys, "compare", *args, "--out", out, "--force")
    assert_refused(code, err, *needles)
    assert fingerprint(out) == before


def test_a_valid_pair_is_compared(capsys, tmp_path: Path, pair) -> None:
    fe, lat = pair
    code, err = run(capsys, "compare", fe, lat, "--out", tmp_path / "out", "--length-scale", "0.1")
    assert code == 0, err
    frame = pd.read_csv(tmp_path / "out" / "compare.csv")
    assert list(frame.columns[:6]) == ["problem", "quantity", "x", "fe", "lattice", "reference"]
    assert set(frame["quantity"]) == {"force", "contact_radius", "pressure", "deflection"}
    assert (tmp_path / "out" / "compare.png").stat().st_size > 1000
    import json

    (s,) = json.loads((tmp_path / "out" / "summary.json").read_text()).values()
    assert s["units"]["length_mm"] == 0.1
    assert s["force_rel_error"] is not None and s["force_vs_reference"]["fe"] is not None


def test_a_pair_says_where_it_is_outside_the_linear_fes_validity(capsys, tmp_path: Path, pair) -> None:
    """The pair form marks its point as the built-ins do: a/R, the surface strain, the regime and
    the Cauchy-Born prediction in summary.json, LARGE-STRAIN and the prediction in the line."""
    import json

    from contactlab.cli import main

    fe, lat = pair
    out = tmp_path / "out"
    assert main(["compare", str(fe), str(lat), "--out", str(out), "--length-scale", "0.1"]) == 0
    (s,) = json.loads((out / "summary.json").read_text()).values()
    (p,) = s["points"]
    # put the FE's profile at the lattice's depth (its a = sqrt(22 mm) of R = 22 mm: a/R = 0.21)
    surf = pd.read_csv(fe / "surface.csv")
    surf["time_s"] = p["depth_mm"] * 1000.0
    surf.to_csv(fe / "surface.csv", index=False)
    capsys.readouterr()
    assert main(["compare", str(fe), str(lat), "--out", str(out), "--length-scale", "0.1", "--force"]) == 0
    line = capsys.readouterr().out.strip()
    (s,) = json.loads((out / "summary.json").read_text()).values()
    (p,) = s["points"]
    assert p["regime"] == "large-strain" and p["a_over_R"] == pytest.approx(0.213, abs=0.005)
    assert p["surface_strain"] > 0 and p["cauchy_born"]["path"] == "hertz-sphere"
    assert p["cauchy_born"]["predicted_centre_shortfall"] > 0 and p["cauchy_born"]["lattice_strain"] is None
    assert s["validity"]["large_strain_depths_mm"] == [p["depth_mm"]]
    assert "LARGE-STRAIN a/R 0.21" in line and "Cauchy-Born" in line and len(line.splitlines()) == 1


def test_missing_directory(capsys, tmp_path: Path, pair) -> None:
    _refused(capsys, tmp_path, [tmp_path / "nope", pair[1]], "FE_RUN", "nope", "no such directory")


def test_a_folder_that_is_not_a_run_directory(capsys, tmp_path: Path, pair) -> None:
    (tmp_path / "plain").mkdir()
    _refused(capsys, tmp_path, [pair[0], tmp_path / "plain"], "LATTICE_RUN", "not a run directory", "run.json")


def test_a_file_instead_of_a_directory(capsys, tmp_path: Path, pair) -> None:
    f = tmp_path / "f.csv"
    f.write_text("a\n1\n")
    _refused(capsys, tmp_path, [f, pair[1]], "FE_RUN", "not a directory")


@pytest.mark.parametrize("name", ["history.csv", "surface.csv", "config.toml"])
def test_an_fe_run_missing_a_file(capsys, tmp_path: Path, name: str) -> None:
    fe = fe_run(tmp_path / "fe", drop=name)
    _refused(capsys, tmp_path, [fe, lattice_run(tmp_path / "lat")], "FE_RUN", name, "missing")


def test_a_lattice_run_missing_its_snapshots(capsys, tmp_path: Path) -> None:
    lat = lattice_run(tmp_path / "lat")
    (lat / "snapshots.npz").unlink()
    _refused(capsys, tmp_path, [fe_run(tmp_path / "fe"), lat], "LATTICE_RUN", "snapshots.npz", "missing")


def test_a_lattice_run_without_a_snapshot(capsys, tmp_path: Path) -> None:
    lat = lattice_run(tmp_path / "lat", snapshots=False)
    _refused(capsys, tmp_path, [fe_run(tmp_path / "fe"), lat], "LATTICE_RUN", "no snapshot")


def test_an_fe_history_without_its_column(capsys, tmp_path: Path) -> None:
    fe = fe_run(tmp_path / "fe", bad_column=True)
    _refused(capsys, tmp_path, [fe, lattice_run(tmp_path / "lat")], "history.csv", "no column load")


def test_runs_in_the_wrong_order(capsys, tmp_path: Path, pair) -> None:
    _refused(capsys, tmp_path, [pair[1], pair[0]], "FE_RUN", "`contactlab slide` run, not `indent`")


def test_an_unfinished_run(capsys, tmp_path: Path) -> None:
    fe = fe_run(tmp_path / "fe", status=1)
    _refused(capsys, tmp_path, [fe, lattice_run(tmp_path / "lat")], "FE_RUN", "'failed'", "finished runs")


def test_a_slide_is_not_an_indentation(capsys, tmp_path: Path) -> None:
    lat = lattice_run(tmp_path / "lat", **{"protocol.slide_distance": 40.0, "lattice.symmetry": "y", "lattice.nx": 80})
    _refused(capsys, tmp_path, [fe_run(tmp_path / "fe"), lat], "LATTICE_RUN", "slides", "slide_distance = 40")


def test_a_layer_lattice(capsys, tmp_path: Path) -> None:
    lat = lattice_run(
        tmp_path / "lat",
        **{"lattice.geometry": "layer", "lattice.symmetry": "none", "lattice.nx": 40, "lattice.ny": 40},
    )
    _refused(capsys, tmp_path, [fe_run(tmp_path / "fe"), lat], "LATTICE_RUN", "lattice.geometry = 'layer'")


def test_a_cylinder_against_a_sphere(capsys, tmp_path: Path) -> None:
    fe = fe_run(tmp_path / "fe", indenter="cylinder")
    _refused(capsys, tmp_path, [fe, lattice_run(tmp_path / "lat")], "with a cylinder", "with a sphere", "not the same")


def test_a_flat_punch(capsys, tmp_path: Path) -> None:
    fe = fe_run(tmp_path / "fe", indenter="flat")
    _refused(capsys, tmp_path, [fe, lattice_run(tmp_path / "lat")], "FE_RUN", "geometry.indenter = 'flat'")


def test_one_run_only(capsys, tmp_path: Path, pair) -> None:
    _refused(capsys, tmp_path, [pair[0]], "give two runs", "got 1")


@pytest.mark.parametrize("value", ["-1", "0", "nan", "inf"])
def test_a_bad_length_scale(capsys, tmp_path: Path, pair, value: str) -> None:
    _refused(capsys, tmp_path, [*pair, "--length-scale", value], "--length-scale", "finite number > 0")


def test_a_bad_modulus(capsys, tmp_path: Path, pair) -> None:
    _refused(capsys, tmp_path, [*pair, "--modulus", "-3"], "--modulus", "finite number > 0")


def test_mapping_options_without_runs(capsys, tmp_path: Path) -> None:
    _refused(capsys, tmp_path, ["--modulus", "1"], "--length-scale and --modulus", "need FE_RUN LATTICE_RUN")


def test_problems_with_runs(capsys, tmp_path: Path, pair) -> None:
    _refused(capsys, tmp_path, [*pair, "--problems", "lab-sphere"], "--problems", "does not go with")


def test_an_unknown_problem(capsys, tmp_path: Path) -> None:
    _refused(capsys, tmp_path, ["--problems", "lab-sphere,nope"], "--problems nope", "no such problem", "lab-sphere")


def test_a_problem_that_is_not_available_yet(capsys, tmp_path: Path, monkeypatch) -> None:
    """A built-in listed without its runner (every one runs now: cylinder-block is made one here)."""
    from contactlab.compare import problems

    waiting = problems.Problem("cylinder-block", "t", None, available=False, waits_for="the lattice's cylinder")
    monkeypatch.setitem(problems.PROBLEMS, "cylinder-block", waiting)
    _refused(capsys, tmp_path, ["--problems", "cylinder-block"], "cylinder-block", "not available yet", "cylinder")
