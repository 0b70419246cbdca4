"""The layer rule of docs/architecture.md, checked on every import of the project's code.

core (``contactlab``'s own modules) < simulators (``adhesion``, ``fem_indent``) < ``analysis``,
``contactlab.compare``, ``contactlab.sweep`` < the app (``contactlab.cli``, ``demo``, ``report``,
``bench``, every package's ``registration``, ``commands`` and ``__main__``). An import only ever
points down or within its own package; packages of one layer do not import each other; and
``data_samples`` holds no code. Imports inside functions count as well as those at the top.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
PACKAGES = ("contactlab", "adhesion", "fem_indent", "analysis", "data_samples")
#: the app layer's modules of the core package
CORE_APP = {"contactlab.cli", "contactlab.demo", "contactlab.report", "contactlab.bench", "contactlab.__main__"}
#: modules of any package that are its registration boundary (the app layer)
BOUNDARY = ("registration", "commands", "__main__")
LAYERS = {"core": 0, "simulators": 1, "analysis": 2, "app": 3}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def unit(module: str) -> str:
    """The package a module belongs to for the rule: contactlab.compare and contactlab.sweep are
    their own; the rest of contactlab is the core."""
    parts = module.split(".")
    if parts[0] == "contactlab" and len(parts) > 1 and parts[1] in ("compare", "sweep"):
        return f"contactlab.{parts[1]}"
    return parts[0]


def layer(module: str) -> str:
    u = unit(module)
    if module in CORE_APP or (u != "contactlab" and module.split(".")[-1] in BOUNDARY):
        return "app"
    if u == "contactlab":
        return "core"
    if u in ("adhesion", "fem_indent"):
        return "simulators"
    return "analysis"


def project_imports() -> list[tuple[str, str, int]]:
    """(importing module, imported module, line) of every import of project code by project code."""
    found = []
    for pkg in PACKAGES:
        for path in sorted((REPO / pkg).rglob("*.py")):
            mod = module_name(path)
            for node in ast.walk(ast.parse(path.read_text(), str(path))):
                if isinstance(node, ast.Import):
                    names = [a.name for a in node.names]
                elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                    names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
                else:
                    continue
                for name in names:
                    if name.split(".")[0] in PACKAGES:
                        found.append((mod, name, node.lineno))
    return found


def violation(importer: str, imported: str) -> str | None:
    """Why this import breaks the rule, or None."""
    if imported.split(".")[0] == "data_samples":
        return None  # checked apart: it is data, importable for its location only
    a, b = layer(importer), layer(imported)
    if unit(importer) == unit(imported) and (b != "app" or a == "app"):
        return None
    if LAYERS[b] > LAYERS[a]:
        return f"{a} imports {b}"
    if LAYERS[b] == LAYERS[a] and a != "app" and unit(importer) != unit(imported):
        return f"two packages of the {a} layer import each other"
    return None


def test_every_import_points_down():
    bad = [
        f"{src}:{line} imports {dst} ({why})"
        for src, dst, line in project_imports()
        if (why := violation(src, dst)) is not None
    ]
    assert not bad, "imports against docs/architecture.md's layers:\n" + "\n".join(bad)


def test_data_samples_holds_no_code():
    code = [p for p in (REPO / "data_samples").rglob("*.py") if p.read_text().strip()]
    assert [p.name for p in code] == ["__init__.py"], code
    tree = ast.parse((REPO / "data_samples" / "__init__.py").read_text())
    assert all(isinstance(n, ast.Expr) for n in tree.body), "data_samples/__init__.py: a docstring only"
    users = [(src, line) for src, dst, line in project_imports() if dst.split(".")[0] == "data_samples"]
    assert not users, f"code imports data_samples (contactlab.samples.sample_dir finds it): {users}"


@pytest.mark.parametrize(
    ("importer", "imported", "bad"),
    [
        ("contactlab.config", "adhesion.config", True),  # the core imports a simulator
        ("adhesion.model", "analysis.logs", True),  # a simulator imports analysis
        ("adhesion.model", "fem_indent.mesh", True),  # two simulators
        ("analysis.curves", "contactlab.compare.runs", True),  # two packages of the third layer
        ("contactlab.sweep.engine", "contactlab.cli", True),  # the sweep imports the app
        ("contactlab.sweep.commands", "contactlab.cli", False),  # the registration boundary may
        ("contactlab.compare.runs", "adhesion.units", False),
        ("analysis.lattice_run", "adhesion.units", False),
        ("adhesion.model", "contactlab.theory", False),
        ("contactlab.cli", "contactlab.registry", False),
    ],
)
def test_the_rule_itself(importer, imported, bad):
    assert (violation(importer, imported) is not None) == bad
