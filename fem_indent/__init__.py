"""fem_indent: frictional indentation of an elastically layered viscoelastic solid (FE seed, sections II-V).

Public API::

    from fem_indent import default_config, run_indent
    cfg = default_config().replace({"contact.mu": 0.5})   # or load_config("case.toml", ["time.end=30"])
    res = run_indent(cfg)           # IndentResult
    res.summary                     # dict: summary.csv's last row and the run's facts
    res.tables["summary"]          # DataFrame, one row per output time (summary.csv columns, docs/outputs.md)
    res.surface                     # DataFrame, top-surface profiles (surface.csv columns, docs/outputs.md)
    res.history                     # DataFrame, one row per step end: time_s, depth_mm, load, contact_width_mm
    res.save("run-dir")             # config.toml, run.json, surface.csv, summary.csv, history.csv, fields_<t>.vtu,
                                    # surface.png

    import contactlab
    res = contactlab.execute(INDENT, cfg, "run-dir")  # the run directory exactly as `contactlab indent` writes it

    cfg = lab_sphere_config()       # the lab's sphere into rubber under penetration control

Heavy modules (numba kernels, scipy, matplotlib) are imported on first use, so importing the
package (and ``contactlab --help``) stays fast.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from fem_indent.cases import lab_sphere_config
from fem_indent.config import SCHEMA, IndentConfig, default_config, load_config, schema
from fem_indent.demo import demo
from fem_indent.result import IndentResult
from fem_indent.simulation import INDENT, run_indent

if TYPE_CHECKING:
    from fem_indent.study import run_study

__all__ = [
    "INDENT",
    "SCHEMA",
    "IndentConfig",
    "IndentResult",
    "default_config",
    "demo",
    "lab_sphere_config",
    "load_config",
    "run_indent",
    "run_study",
    "schema",
]


def __getattr__(name: str) -> Any:
    """``run_study`` on first use: :mod:`fem_indent.study` imports pandas (0.6 s), which
    ``contactlab --help`` and every command that does not need it would wait for."""
    if name == "run_study":
        # pandas: 0.5 s to import, not wanted by `import fem_indent`
        from fem_indent.study import run_study

        return run_study
    raise AttributeError(f"module 'fem_indent' has no attribute {name!r}")
