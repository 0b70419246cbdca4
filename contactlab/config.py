"""Typed, validated configuration: one definition per key, TOML in, frozen objects out.

A :class:`Schema` is a list of :class:`Key` definitions (type, unit, default, allowed range,
one-line doc) plus cross-key checks. From it come the loaded configuration, the commented
default TOML (``contactlab config ...``) and the ``--help`` text, so a key is described once.

Errors are :class:`contactlab.errors.InputError` (exit code 2) naming the file, the key, the
value and what is allowed; an unknown key names the closest valid key.
"""

from __future__ import annotations

import difflib
import math
import tomllib
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from contactlab.errors import InputError

KINDS = ("float", "int", "bool", "str", "floats", "records")


@dataclass(frozen=True)
class Key:
    """One configuration key.

    kind: ``float``, ``int``, ``bool``, ``str`` (then ``choices`` may restrict it), ``floats``
    (a list of floats, each within the range) or ``records`` (a list of tables whose fields are
    given by ``fields``, a tuple of :class:`Key` with empty section).
    ``low``/``high`` bound numbers (inclusive unless ``low_open``/``high_open``).
    """

    section: str
    name: str
    kind: str
    default: Any
    doc: str
    unit: str = ""
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[str, ...] | None = None
    fields: tuple[Key, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"kind {self.kind!r} not in {KINDS}")

    @property
    def path(self) -> str:
        return f"{self.section}.{self.name}" if self.section else self.name

    def allowed(self) -> str:
        """What values are allowed, in words (used in messages and help)."""
        if self.kind == "bool":
            return "true or false"
        if self.kind == "str":
            return "one of " + ", ".join(repr(c) for c in self.choices) if self.choices else "a string"
        if self.kind == "records":
            inner = ", ".join(f"{f.name} ({f.allowed()})" for f in self.fields)
            return f"a list of tables with {inner}"
        lo = "-inf" if self.low is None else _fmt_num(self.low)
        hi = "inf" if self.high is None else _fmt_num(self.high)
        lb = "(" if (self.low_open or self.low is None) else "["
        hb = ")" if (self.high_open or self.high is None) else "]"
        what = {"float": "a number", "int": "an integer", "floats": "a list of numbers"}[self.kind]
        if self.low is None and self.high is None:
            return what
        return f"{what} in {lb}{lo}, {hi}{hb}"

    def coerce(self, value: Any, where: str) -> Any:
        """Return ``value`` converted to this key's type, or raise InputError."""
        bad = InputError(f"{where}: {self.path} = {value!r} is not allowed; expected {self.allowed()}")
        if self.kind == "bool":
            if isinstance(value, bool):
                return value
            raise bad
        if self.kind == "str":
            if not isinstance(value, str) or (self.choices and value not in self.choices):
                raise bad
            return value
        if self.kind == "int":
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise bad
            if isinstance(value, float) and not value.is_integer():
                raise bad
            self._check_range(int(value), bad)
            return int(value)
        if self.kind == "float":
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise bad
            self._check_range(float(value), bad)
            return float(value)
        if self.kind == "floats":
            if not isinstance(value, list | tuple):
                raise bad
            out = []
            for v in value:
                if isinstance(v, bool) or not isinstance(v, int | float):
                    raise bad
                self._check_range(float(v), bad)
                out.append(float(v))
            return tuple(out)
        # records
        if not isinstance(value, list | tuple):
            raise bad
        records = []
        by_name = {f.name: f for f in self.fields}
        for i, rec in enumerate(value):
            if not isinstance(rec, Mapping):
                raise bad
            unknown = set(rec) - set(by_name)
            if unknown:
                name = sorted(unknown)[0]
                raise InputError(
                    f"{where}: {self.path}[{i}] has unknown field {name!r}; fields are " + ", ".join(by_name)
                )
            out_rec = {}
            for f in self.fields:
                if f.name not in rec:
                    raise InputError(f"{where}: {self.path}[{i}] lacks field {f.name!r} ({f.allowed()})")
                sub = Key(
                    self.path + f"[{i}]",
                    f.name,
                    f.kind,
                    f.default,
                    f.doc,
                    f.unit,
                    f.low,
                    f.high,
                    f.low_open,
                    f.high_open,
                    f.choices,
                )
                out_rec[f.name] = sub.coerce(rec[f.name], where)
            records.append(out_rec)
        return tuple(records)

    def _check_range(self, v: float, bad: InputError) -> None:
        if not math.isfinite(v):  # a range written "(0, inf)" means every finite positive number
            raise bad
        if self.low is not None and (v < self.low or (self.low_open and v == self.low)):
            raise bad
        if self.high is not None and (v > self.high or (self.high_open and v == self.high)):
            raise bad


def _fmt_num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e15 else repr(float(x))


class Section:
    """Read-only attribute access to one section's values."""

    def __init__(self, name: str, values: Mapping[str, Any]) -> None:
        object.__setattr__(self, "_name", name)
        object.__setattr__(self, "_values", dict(values))

    def __getattr__(self, item: str) -> Any:
        try:
            return self._values[item]
        except KeyError:
            raise AttributeError(f"config section [{self._name}] has no key {item!r}") from None

    def __setattr__(self, key: str, value: Any) -> None:
        raise AttributeError("configuration objects are read-only; use Config.replace")

    def __repr__(self) -> str:
        return f"Section({self._name!r}, {self._values!r})"

    def __reduce__(self) -> tuple:  # pickled by its values (__getattr__ would loop in an empty one)
        return Section, (self._name, self._values)


class Config:
    """A resolved configuration: ``cfg.section.key``; immutable, comparable, serialisable."""

    def __init__(self, schema: Schema, values: Mapping[str, Mapping[str, Any]]) -> None:
        self.schema = schema
        self._values = {s: dict(v) for s, v in values.items()}
        for s, v in self._values.items():
            setattr(self, s, Section(s, v))

    def get(self, path: str) -> Any:
        section, name = path.split(".", 1)
        return self._values[section][name]

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Plain nested dict (tuples become lists), as it would be read back from TOML."""
        return {s: {k: _plain(v) for k, v in vals.items()} for s, vals in self._values.items()}

    def replace(self, changes: Mapping[str, Any]) -> Config:
        """A new Config with ``{"section.key": value}`` changes, validated like a file."""
        data = self.to_dict()
        for path, value in changes.items():
            key = self.schema.key(path, where="replace()")
            data[key.section][key.name] = value
        return self.schema.from_dict(data, where="replace()")

    def to_toml(self, commented: bool = True) -> str:
        return self.schema.to_toml(self, commented=commented)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Config) and other.schema is self.schema and other.to_dict() == self.to_dict()

    def __repr__(self) -> str:
        return f"Config({self.schema.name!r}, {self.to_dict()!r})"


def _plain(v: Any) -> Any:
    if isinstance(v, tuple):
        return [_plain(x) for x in v]
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    return v


Check = Callable[[Config], None]


@dataclass
class Schema:
    """All keys of one configuration, and checks that involve several keys.

    A check receives the Config and raises InputError (with ``where`` filled in by the caller:
    raise ``InputError("geometry.layer_thickness = ...")``, the file name is prefixed).
    """

    name: str
    keys: Sequence[Key]
    checks: Sequence[Check] = field(default_factory=tuple)
    title: str = ""

    def __post_init__(self) -> None:
        self._by_path = {k.path: k for k in self.keys}
        self.sections: list[str] = []
        for k in self.keys:
            if k.section not in self.sections:
                self.sections.append(k.section)

    def key(self, path: str, where: str) -> Key:
        if path in self._by_path:
            return self._by_path[path]
        close = difflib.get_close_matches(path, list(self._by_path), n=1, cutoff=0.0)
        if "." in path:
            # a misspelt key within a right section is better matched on the key part alone
            sec, name = path.split(".", 1)
            names = [k.name for k in self.keys if k.section == sec]
            near = difflib.get_close_matches(name, names, n=1, cutoff=0.5)
            if near:
                close = [f"{sec}.{near[0]}"]
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise InputError(f"{where}: unknown key {path!r}{hint} (see `contactlab config {self.name}`)")

    def defaults(self) -> Config:
        return self.from_dict({}, where="defaults")

    def from_dict(self, data: Mapping[str, Any], where: str) -> Config:
        """Validate a nested mapping (missing keys take their defaults)."""
        for sec, vals in data.items():
            if not isinstance(vals, Mapping):
                if sec in self.sections:
                    raise InputError(f"{where}: [{sec}] must be a table of keys")
                self.key(sec, where)  # raises with the closest key
            for name in vals:
                self.key(f"{sec}.{name}", where)
        values: dict[str, dict[str, Any]] = {s: {} for s in self.sections}
        for k in self.keys:
            raw = data.get(k.section, {}).get(k.name, k.default)
            values[k.section][k.name] = k.coerce(raw, where)
        cfg = Config(self, values)
        for check in self.checks:
            try:
                check(cfg)
            except InputError as exc:
                raise InputError(f"{where}: {exc}") from None
        return cfg

    def load(self, path: str | Path | None = None, overrides: Iterable[str] = ()) -> Config:
        """Defaults, then the TOML file ``path``, then ``--set section.key=value`` overrides."""
        data: dict[str, Any] = {}
        where = "defaults"
        if path is not None:
            where = str(path)
            try:
                text = Path(path).read_text(encoding="utf-8")
            except OSError as exc:
                raise InputError(f"{where}: cannot read config file ({exc.strerror})") from None
            except UnicodeDecodeError as exc:
                raise InputError(f"{where}: not a text file in UTF-8 (byte {exc.start}); is it a TOML file?") from None
            try:
                data = tomllib.loads(text)
            except tomllib.TOMLDecodeError as exc:
                raise InputError(f"{where}: not valid TOML ({exc})") from None
        for item in overrides:
            path_, value = parse_override(item)
            key = self.key(path_, where="--set")
            data.setdefault(key.section, {})
            if not isinstance(data[key.section], dict):
                data[key.section] = {}
            data[key.section][key.name] = value
        if overrides:
            where = f"{where} with --set" if path is not None else "--set"
        return self.from_dict(data, where)

    def to_toml(self, cfg: Config | None = None, commented: bool = True) -> str:
        cfg = cfg or self.defaults()
        lines: list[str] = []
        if commented:
            lines.append(f"# contactlab {self.name} configuration" + (f": {self.title}" if self.title else ""))
            lines.append("# Every key is shown with its default; edit, save, and pass the file.")
            lines.append("")
        for sec in self.sections:
            lines.append(f"[{sec}]")
            for k in (k for k in self.keys if k.section == sec):
                value = toml_value(_plain(cfg.get(k.path)))
                if commented:
                    unit = f" [{k.unit}]" if k.unit else ""
                    lines.append(f"{k.name} = {value}    # {k.doc}{unit}; {k.allowed()}")
                else:
                    lines.append(f"{k.name} = {value}")
            lines.append("")
        return "\n".join(lines)

    def help_text(self) -> str:
        """The keys as a plain-text table for ``--help`` epilogs."""
        out = [f"configuration keys ({self.name}; override with --set section.key=value):"]
        for k in self.keys:
            unit = f" [{k.unit}]" if k.unit else ""
            out.append(f"  {k.path} = {toml_value(_plain(k.default))}{unit}")
            out.append(f"      {k.doc}; {k.allowed()}")
        return "\n".join(out)


def parse_override(item: str) -> tuple[str, Any]:
    """Split ``section.key=value``; the value is read as a TOML value, else as a bare string."""
    if "=" not in item:
        raise InputError(f"--set {item!r}: expected section.key=value")
    path, raw = item.split("=", 1)
    path, raw = path.strip(), raw.strip()
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return path, value


def toml_value(v: Any) -> str:
    """Serialise a value (number, bool, string, list, inline table) as TOML."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list | tuple):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")
