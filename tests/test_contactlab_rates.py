"""contactlab.rates: the rates this machine measured, kept between runs, and the line a long run
prints before it starts."""

from __future__ import annotations

import json

from contactlab import rates


def test_a_rate_is_kept_and_read_back(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert rates.measured("layer-componentwise:1e4") is None
    rates.remember("layer-componentwise:1e4", 2.5e7)
    rates.remember("block-central:1e5", 6e7)
    assert rates.measured("layer-componentwise:1e4") == 2.5e7
    assert json.loads((tmp_path / "contactlab" / "rates.json").read_text())["block-central:1e5"] == 6e7


def test_a_damaged_or_unwritable_cache_is_no_error(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    (tmp_path / "contactlab").mkdir()
    (tmp_path / "contactlab" / "rates.json").write_text("{not json")
    assert rates.measured("x") is None
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "file"))
    (tmp_path / "file").write_text("a file where the folder should be")
    rates.remember("x", 1.0)  # nothing raised
    assert rates.measured("x") is None


def test_only_a_long_run_announces_itself():
    assert rates.estimate_line("slide", 1e8, "node-steps", 1e7, True) is None  # 10 s
    line = rates.estimate_line("slide", 1.43e9, "node-steps", 2.4e7, True)
    assert line is not None and "about 60 s" in line and "measured on this machine" in line
    assert "typical" in rates.estimate_line("slide", 1e12, "node-steps", 1e8, False)
    assert rates.duration(40) == "40 s" and rates.duration(3 * 3600) == "3.0 h"


def test_the_slides_size_is_its_node_steps():
    from adhesion.commands import slide_work
    from adhesion.config import protocol_time, schema

    cfg = schema().defaults()
    work, key = slide_work(cfg)
    assert work == cfg.lattice.nx * cfg.lattice.ny * protocol_time(cfg) / cfg.run.dt
    assert key == "layer-componentwise:1e4"


def test_the_indents_size_is_its_dof_steps():
    from fem_indent.commands import FACTOR_STEPS, TYPICAL_RATE, indent_work
    from fem_indent.config import DOF_AT_REFINEMENT_1, schema

    cfg = schema().defaults()
    work, key = indent_work(cfg)
    assert work == DOF_AT_REFINEMENT_1 * (cfg.time.end / cfg.time.dt + 1 + FACTOR_STEPS)
    assert key == "indent:1e3"
    assert rates.estimate_line("indent", work, "dof-steps", TYPICAL_RATE, False) is None  # about 1 s
    refined, key8 = indent_work(cfg.replace({"mesh.refinement": 8}))
    line = rates.estimate_line("indent", refined, "dof-steps", TYPICAL_RATE, False)
    assert key8 == "indent:1e5" and line is not None and "about 33 s" in line  # measured: 33 s


def test_a_long_indent_says_its_estimate_first(tmp_path, monkeypatch, capsys):
    from contactlab.cli import main

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr("fem_indent.commands.TYPICAL_RATE", 1.0e3)  # as if this machine were slow
    code = main(["indent", "--out", str(tmp_path / "run"), "--quiet", "--set", "time.end=2", "--set", "time.dt=1",
                 "--set", "time.output_times=[2.0]"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 0 and "indent: about" in err and "dof-steps" in err and "typical rate" in err
