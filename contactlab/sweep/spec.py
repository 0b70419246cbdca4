"""The sweep's SPEC file: which command, which fixed keys, which grid, what to collect.

A SPEC is TOML::

    command = "indent"            # any registered command with a configuration: "slide", "indent"
    base = "case.toml"            # optional, relative to the SPEC file
    [set]                         # keys fixed for every run
    "time.end" = 10.0             # or as tables: [set.time] end = 10.0
    [grid]                        # keys with lists of values: the Cartesian product
    "contact.mu" = [0.1, 0.3]
    "geometry.layer_thickness" = [0.0, 10.0]
    # or, instead of [grid], an explicit list of runs:
    # [[runs]]
    # "contact.mu" = 0.1
    [collect]
    keys = ["sigma_n_max_MPa"]    # summary figures to gather (default: every scalar)

Every run's configuration is resolved and validated (:meth:`~contactlab.config.Schema.load`,
the same path as ``--set``) before anything runs, so a bad key or value stops the sweep with
exit 2 naming the SPEC file, the run and the key. So do an empty ``[grid]``, a key given twice
(in ``[set]`` and in ``[grid]`` or a run, or twice in one table) and a ``[collect]`` key that the
command's summary does not hold (``Command.summary_keys``).
"""

from __future__ import annotations

import difflib
import hashlib
import itertools
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from contactlab.config import Config, Schema, toml_value
from contactlab.errors import InputError

SPEC_KEYS = {"command", "base", "set", "grid", "runs", "collect"}
COLLECT_KEYS = {"keys"}


@dataclass(frozen=True)
class Sweepable:
    """A command a sweep can run: called, it returns the command's configuration schema (so it
    stands where a schema factory does); ``summary_keys``: the figures its run's summary holds
    (``Command.summary_keys``; None: not declared, ``[collect]`` is then not checked)."""

    schema: Callable[[], Schema]
    summary_keys: tuple[str, ...] | None = None

    def __call__(self) -> Schema:
        return self.schema()


@dataclass(frozen=True)
class Point:
    """One run of the sweep.

    id: a stable hash of the command and the resolved configuration (the run's directory name);
    params: the keys that vary between runs and their values; overrides: every key the SPEC
    sets for this run (fixed and varied), as ``section.key=value`` strings for ``--set``.
    """

    id: str
    params: dict[str, Any]
    overrides: tuple[str, ...]


@dataclass(frozen=True)
class SweepSpec:
    """A parsed and validated SPEC; ``points`` are the runs in grid order."""

    source: str
    command: str
    base: Path | None
    fixed: dict[str, Any]
    varied: tuple[str, ...]
    points: tuple[Point, ...]
    collect: tuple[str, ...] | None = None
    raw: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """What ``sweep.json`` records of the SPEC: the SPEC itself and its resolved grid."""
        return {
            "source": self.source,
            "command": self.command,
            "base": str(self.base) if self.base else None,
            "set": self.fixed,
            "varied": list(self.varied),
            "collect": list(self.collect) if self.collect is not None else None,
            "points": [{"id": p.id, **p.params} for p in self.points],
            "spec": self.raw,
        }


def _dotted(table: Mapping[str, Any], where: str) -> dict[str, Any]:
    """``{"a.b": 1}`` and ``{"a": {"b": 1}}`` both become ``{"a.b": 1}`` (configuration keys are
    section.key); a key given both ways is refused (which one would win is not the user's to guess)."""
    out: dict[str, Any] = {}

    def put(key: str, value: Any) -> None:
        if key in out:
            twice = f"{toml_value(out[key])} and {toml_value(value)}"
            raise InputError(f"{where}: {key} is given twice ({twice}); keep one")
        out[key] = value

    for name, value in table.items():
        if "." in name:
            put(name, value)
        elif isinstance(value, Mapping):
            for key, v in value.items():
                put(f"{name}.{key}", v)
        else:
            raise InputError(f"{where}: {name!r} is not a configuration key (section.key)")
    return out


def _refuse_both(fixed: Mapping[str, Any], varied: Mapping[str, Any], where: str, table: str) -> None:
    """A key fixed in [set] and varied in [grid] (or set by a run) is refused, naming it: the
    varied value would silently win over the fixed one."""
    both = [k for k in varied if k in fixed]
    if both:
        k = both[0]
        raise InputError(
            f"{where}: {k} is in [set] ({toml_value(fixed[k])}) and in {table} ({toml_value(varied[k])}); "
            f"a key is either fixed for every run ([set]) or varied ({table}): keep one"
        )


def _check_collect(
    table: Mapping[str, Any], where: str, command: str, allowed: Sequence[str] | None
) -> tuple[str, ...]:
    """The ``[collect] keys``, each checked against what the command's summary holds (``allowed``;
    None: not declared, not checked), so that a misspelt one is refused before anything runs
    instead of giving an empty column after the whole sweep."""
    unknown = sorted(set(table) - COLLECT_KEYS)
    if unknown:
        raise InputError(f"{where}: [collect] {unknown[0]!r} is not a [collect] key (allowed: keys)")
    keys = table.get("keys")
    if not isinstance(keys, list) or not all(isinstance(k, str) for k in keys):
        raise InputError(f"{where}: [collect] keys must be a list of summary names")
    if allowed is None:
        return tuple(keys)
    for key in keys:
        if key not in allowed:
            close = difflib.get_close_matches(key, allowed, n=3, cutoff=0.6)
            hint = f"did you mean {' or '.join(map(repr, close))}? " if close else ""
            raise InputError(
                f"{where}: [collect] keys: {key!r} is not a figure of {command}'s summary; "
                f"{hint}it holds: {', '.join(allowed)}"
            )
    return tuple(keys)


def _grid_points(grid: Mapping[str, Any], where: str) -> list[dict[str, Any]]:
    for key, values in grid.items():
        if not isinstance(values, list):
            raise InputError(f"{where}: [grid] {key} must be a list of values, got {toml_value(values)}")
        if not values:
            raise InputError(f"{where}: [grid] {key} is an empty list: the grid has no runs")
    keys = list(grid)
    return [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*(grid[k] for k in keys))]


def point_id(command: str, cfg: Config) -> str:
    """12 hex digits of the SHA-256 of the command and its resolved configuration."""
    text = command + "\n" + cfg.to_toml(commented=False)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def parse_spec(
    data: Mapping[str, Any],
    where: str,
    schemas: Mapping[str, Any],
    root: Path | None = None,
    merge_duplicates: bool = False,
) -> SweepSpec:
    """Validate a SPEC mapping; ``schemas`` maps the sweepable command names to schema factories.

    root: the folder a relative ``base`` is read from. Two runs that resolve to one configuration
    are an error, unless ``merge_duplicates`` (they are then one run).
    """
    unknown = set(data) - SPEC_KEYS
    if unknown:
        raise InputError(f"{where}: unknown key {sorted(unknown)[0]!r} (allowed: {', '.join(sorted(SPEC_KEYS))})")
    command = data.get("command")
    if command not in schemas:
        raise InputError(f"{where}: command = {command!r}: must be one of {', '.join(map(repr, sorted(schemas)))}")
    schema = schemas[command]()
    base = None
    if data.get("base") is not None:
        if not isinstance(data["base"], str):
            raise InputError(f"{where}: base must be the path of a {command} configuration file")
        base = Path(data["base"])
        if root is not None and not base.is_absolute():
            base = root / base
        if not base.is_file():
            raise InputError(f"{where}: base = {data['base']!r}: no such file ({base})")
    for table in ("set", "grid", "collect"):
        if table in data and not isinstance(data[table], Mapping):
            raise InputError(f"{where}: {table} must be a table ([{table}])")
    fixed = _dotted(data.get("set", {}), f"{where}: [set]")
    if "grid" in data and "runs" in data:
        raise InputError(f"{where}: give either [grid] or [[runs]], not both")
    if "runs" in data:
        runs = data["runs"]
        if not isinstance(runs, list) or not runs or not all(isinstance(r, Mapping) for r in runs):
            raise InputError(f"{where}: [[runs]] must be a non-empty list of tables of keys")
        varieds = [_dotted(r, f"{where}: [[runs]] #{i + 1}") for i, r in enumerate(runs)]
        for i, run in enumerate(varieds):
            _refuse_both(fixed, run, where, f"[[runs]] #{i + 1}")
    elif "grid" in data:
        grid = _dotted(data["grid"], f"{where}: [grid]")
        if not grid:  # the product of no lists is one run of the base alone
            raise InputError(
                f"{where}: [grid] is empty: the sweep has no runs; give each varied key a list of values "
                '("section.key" = [v1, v2]), or [[runs]] tables'
            )
        _refuse_both(fixed, grid, where, "[grid]")
        varieds = _grid_points(grid, where)
    else:
        raise InputError(f"{where}: no [grid] and no [[runs]]: the sweep has no runs")
    varied = tuple(dict.fromkeys(k for v in varieds for k in v))
    collect = None
    if "collect" in data:
        allowed = getattr(schemas[command], "summary_keys", None)
        collect = _check_collect(data["collect"], where, command, allowed)
    points: list[Point] = []
    seen: dict[str, int] = {}
    for i, params in enumerate(varieds):
        values = {**fixed, **params}
        overrides = tuple(f"{k}={toml_value(v)}" for k, v in values.items())
        label = ", ".join(f"{k} = {toml_value(v)}" for k, v in params.items())
        try:
            cfg = schema.load(base, overrides)
        except InputError as exc:
            raise InputError(f"{where}: run {i + 1} ({label}): {exc}") from None
        pid = point_id(command, cfg)
        if pid in seen and merge_duplicates:
            continue
        if pid in seen:
            raise InputError(f"{where}: runs {seen[pid] + 1} and {i + 1} resolve to the same configuration ({label})")
        seen[pid] = i
        points.append(Point(pid, dict(params), overrides))
    return SweepSpec(
        source=where, command=command, base=base, fixed=fixed, varied=varied, points=tuple(points),
        collect=collect, raw=dict(data),
    )  # fmt: skip


def load_spec(path: str | Path, schemas: Mapping[str, Any]) -> SweepSpec:
    """Read and validate a SPEC file; raises InputError naming the file and the key."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read the sweep SPEC ({exc})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path}: not valid TOML ({exc})") from None
    return parse_spec(data, str(path), schemas, root=path.parent)


def sweepable(commands: Sequence[Any]) -> dict[str, Sweepable]:
    """The commands a sweep can run (``Command.sweepable``), by name: each a :class:`Sweepable`
    (its schema factory, and the summary keys it declares)."""
    found = {}
    for c in commands:
        if c.sweepable and c.schema is not None:
            keys = getattr(c, "summary_keys", None)
            found[c.name] = Sweepable(c.schema, tuple(keys) if keys is not None else None)
    return found
