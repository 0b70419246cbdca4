"""`contactlab config` and `contactlab demo`: unknown names refused by argparse in one line, only
registered demo stages offered; the shared JSON writer never writes NaN or Infinity."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from contactlab.cli import main
from contactlab.registry import demo_stages
from contactlab.rundir import write_json


@pytest.mark.parametrize(
    "argv",
    [["config", "frames"], ["config", "nonsense"], ["demo", "--only", "no-such-stage", "--out", "x"],
     ["demo", "--only", "", "--out", "x"]],
    ids=["config-frames", "config-nonsense", "demo-unregistered", "demo-empty"],
)  # fmt: skip
def test_unknown_names_are_refused_in_one_line(tmp_path, capsys, argv):
    argv = [str(tmp_path / a) if a == "x" else a for a in argv]
    with pytest.raises(SystemExit) as ex:
        main(argv)
    err = capsys.readouterr().err
    assert ex.value.code == 2
    assert "invalid choice" in err and "Traceback" not in err
    assert len([ln for ln in err.splitlines() if "error:" in ln]) == 1
    assert not (tmp_path / "x").exists()


def test_demo_offers_only_registered_stages(capsys):
    with pytest.raises(SystemExit):
        main(["demo", "--help"])
    out = capsys.readouterr().out
    offered = out.split("--only {", 1)[1].split("}", 1)[0].split(",")
    assert offered == [s.name for s in demo_stages()], "a stage offered that is not registered (or the reverse)"


def test_the_json_writer_writes_null_for_nan_and_infinity(tmp_path):
    obj = {"a": math.nan, "b": [1.0, math.inf, -math.inf], "c": np.float64("nan"), "d": np.array([2.0, np.nan])}
    obj["e"] = {"f": (np.int64(3), np.bool_(True))}
    path = write_json(tmp_path / "s.json", obj)
    text = path.read_text()
    assert "NaN" not in text and "Infinity" not in text
    assert json.loads(text) == {"a": None, "b": [1.0, None, None], "c": None, "d": [2.0, None], "e": {"f": [3, True]}}
