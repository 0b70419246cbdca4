"""The demo's FE stage: the seed's case, the unlayered case beside it, the layer-thickness study."""

from __future__ import annotations

from pathlib import Path

from fem_indent.config import default_config
from fem_indent.simulation import INDENT, run_indent


def demo(out_dir: Path, quiet: bool = False) -> list[Path]:
    """The seed's case (h/H = 0.02) and the unlayered case, then the layer-thickness study.

    Writes into out_dir: surface.csv, summary.csv, fields_<t>.vtu (the paper case), profiles.png
    (Figs. 4, 6, 8, 10 for h/H = 0 and 0.02 at t = 0 and 60 s), study.csv and
    study_layer-thickness.png (Figs. 5, 7, 9, 11). Returns the PNG paths.
    """
    # the run session (tqdm, 0.1 s), numba kernels, scipy and pandas (over 1 s): not wanted by `import fem_indent`
    from contactlab.session import execute
    from fem_indent.results import plot_profiles
    from fem_indent.study import write_study

    out = Path(out_dir)
    cfg = default_config()
    res = execute(INDENT, cfg, out, force=True, argv=["indent", "(demo)"], figures=False)
    flat = run_indent(cfg.replace({"geometry.layer_thickness": 0.0}))
    a = cfg.geometry.indenter_half_width
    figs = [
        plot_profiles(
            {"h/H=0": flat.surface, "h/H=0.02": res.surface},
            a,
            out / "profiles.png",
            title="Seed case: surface response at t = 0 and 60 s (Figs. 4, 6, 8, 10)",
            punch=(cfg.geometry.mode, cfg.load.force),
        )
    ]
    figs += write_study("layer-thickness", cfg, out, csv_name="study.csv", profiles=False)
    return [f for f in figs if Path(f).suffix == ".png"]
