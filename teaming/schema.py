"""The project-free checker: a TOML table -> a frozen dataclass, every key, type and range checked.

Nothing here knows the experiment's sections: ``parse_table`` reads one table into
one dataclass, its keys against the fields, its values against the field type
hints, and its ranges through the dataclass's own ``__post_init__``. A range is
declared once, on the field, with ``param(default, Range(...))``; ``check_fields``
(called from ``__post_init__``) enforces every declared range and words the error
``"Cls.field = value: expected ..."``, which ``parse_table`` restates with the
file, section and value as the user wrote them. Any user mistake becomes one
``ConfigError`` line.
"""

from __future__ import annotations

import dataclasses
import difflib
import enum
import math
import numbers
import re
import types
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Union


class ConfigError(Exception):
    """A user's mistake in an experiment config; ``str(error)`` is the one line to print."""


# --- ranges declared on the fields ---------------------------------------------------------------


@dataclass(frozen=True)
class Range:
    """The values a number may take: ``low <= value <= high`` (or strict with ``open_low`` / ``open_high``).

    ``high`` is also the sanity bound of quantities that size memory or loops
    (a time limit, a rate): a value past it is a typo, not a request.
    """

    low: float = -math.inf
    high: float = math.inf
    unit: str = ""
    """Unit for the message (``"s"``, ``"m"``, ``"Hz"``)."""
    what: str = "a number"
    """What the value is, for the message: ``"a duration"``, ``"a rate"``."""
    open_low: bool = False
    open_high: bool = False
    integer: bool = False

    def accepts(self, value: Any) -> bool:
        """Whether ``value`` is a finite real number (numpy's too; an integral one if ``integer``) in the range."""
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            return False
        if self.integer and not isinstance(value, numbers.Integral):
            return False
        v = float(value)
        if not math.isfinite(v):
            return False
        above = v > self.low if self.open_low else v >= self.low
        below = v < self.high if self.open_high else v <= self.high
        return above and below

    def expected(self) -> str:
        """``"a duration in (0, 3600] s"``."""
        unit = f" {self.unit}" if self.unit else ""
        if self.high == math.inf:
            if self.low == -math.inf:
                return f"{self.what}, finite"
            return f"{self.what} {'>' if self.open_low else '>='} {_number(self.low)}{unit}"
        left = "(" if self.open_low else "["
        right = ")" if self.open_high else "]"
        return f"{self.what} in {left}{_number(self.low)}, {_number(self.high)}{right}{unit}"


def _number(x: float) -> str:
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e15 else repr(float(x))


def param(default: Any, check: Range, **kwargs: Any) -> Any:
    """A dataclass field with its default and its declared range (checked by ``check_fields``)."""
    return field(default=default, metadata={"range": check}, **kwargs)


def check_fields(obj: Any) -> None:
    """ValueError ``"Cls.field = value: expected ..."`` for the first field outside its declared range."""
    for f in dataclasses.fields(obj):
        check = f.metadata.get("range")
        if check is None:
            continue
        value = getattr(obj, f.name)
        values = value if isinstance(value, tuple) else (value,)
        if not values or not all(check.accepts(v) for v in values):
            expected = check.expected() + (" each" if isinstance(value, tuple) else "")
            raise ValueError(f"{type(obj).__name__}.{f.name} = {value!r}: expected {expected}")


# --- the error line --------------------------------------------------------------------------------


def format_value(value: Any) -> str:
    """A value as it would be written in TOML: ``true``, ``"fixed"``, ``[0.1, 0.2]``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{k} = {format_value(v)}" for k, v in value.items()) + "}"
    return repr(value)


def key_label(path: tuple[str, ...]) -> str:
    """``("scene", "n_boxes")`` -> ``"[scene] n_boxes"``; ``("human", "a", "b")`` -> ``"[human.a] b"``."""
    if len(path) == 1:
        return f"[{path[0]}]"
    return f"[{'.'.join(path[:-1])}] {path[-1]}"


def suggest(word: str, choices: typing.Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``choices``, or ``""``."""
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def one_line(text: str) -> str:
    """``text`` with every run of whitespace (newlines too) as one space."""
    return " ".join(str(text).split())


@dataclass(frozen=True)
class Sources:
    """Which file (or the command line) each key came from, for the error line."""


    file: str
    overridden: frozenset[tuple[str, ...]] = frozenset()

    def of(self, path: tuple[str, ...]) -> str:
        return "command line" if path in self.overridden else self.file

    def error(self, path: tuple[str, ...], value: Any, expected: str) -> ConfigError:
        return ConfigError(one_line(f"{self.of(path)}: {key_label(path)} = {format_value(value)}: {expected}"))


# --- type checking from the field type hints ---------------------------------------------------------


class _Mismatch(Exception):
    """A value does not have the type a field's hint asks for."""


def describe(hint: Any) -> str:
    """What a value of type ``hint`` looks like in TOML, e.g. ``"a list of numbers"``."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (Union, types.UnionType):
        return " or ".join(describe(a) for a in args if a is not type(None))
    if origin is Literal:
        return "one of " + ", ".join(format_value(a) for a in args)
    if origin in (tuple, list):
        if origin is list or (len(args) == 2 and args[1] is Ellipsis):
            inner = describe(args[0]) if args else "a value"
            return f"a list of {_plural(inner)}"
        if len(set(args)) == 1:
            return f"a list of {len(args)} {_plural(describe(args[0]))}"
        return "a list [" + ", ".join(describe(a) for a in args) + "]"
    if origin in (dict, Mapping) or hint in (dict, Mapping):
        return "a table"
    return {bool: "true or false", int: "an integer", float: "a number", str: "a string",
            Path: "a path (string)"}.get(hint, "a table" if dataclasses.is_dataclass(hint)
                                         else f"a {getattr(hint, '__name__', hint)}")


def toml_type(hint: Any) -> str:
    """The type of a field as docs/config.md writes it: ``float``, ``array of 3 floats``..."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (Union, types.UnionType):
        arms = [a for a in args if a is not type(None)]
        text = " or ".join(toml_type(a) for a in arms)
        return text + " (optional)" if len(arms) < len(args) else text
    if origin is Literal:
        return "one of " + ", ".join(format_value(a) for a in args)
    if origin in (tuple, list):
        if origin is list or (len(args) == 2 and args[1] is Ellipsis):
            return f"array of {toml_type(args[0])}s" if args else "array"
        if len(set(args)) == 1:
            return f"array of {len(args)} {toml_type(args[0])}s"
        return "array [" + ", ".join(toml_type(a) for a in args) + "]"
    if origin in (dict, Mapping) or hint in (dict, Mapping) or dataclasses.is_dataclass(hint):
        return "table"
    return {bool: "bool", int: "int", float: "float", str: "string", Path: "string (path)"}.get(
        hint, getattr(hint, "__name__", str(hint)))


def _plural(description: str) -> str:
    words = {"an integer": "integers", "a number": "numbers", "a string": "strings",
             "true or false": "true/false values", "a table": "tables"}
    return words.get(description, description)


def _coerce(value: Any, hint: Any, sources: Sources, path: tuple[str, ...], base: Any) -> Any:
    """``value`` converted to the field type ``hint`` (list -> tuple, int -> float), or _Mismatch."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint is Any:
        return value
    if origin in (Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        for arm in (a for a in args if a is not type(None)):
            try:
                return _coerce(value, arm, sources, path, base)
            except _Mismatch:
                continue
        raise _Mismatch
    if origin is Literal:
        if any(value == a and type(value) is type(a) for a in args):
            return value
        raise _Mismatch
    if origin is tuple or hint is tuple:
        if not isinstance(value, (list, tuple)):
            raise _Mismatch
        if not args:
            return tuple(value)
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(v, args[0], sources, path, None) for v in value)
        if len(value) != len(args):
            raise _Mismatch
        return tuple(_coerce(v, a, sources, path, None) for v, a in zip(value, args))
    if origin is list or hint is list:
        if not isinstance(value, (list, tuple)):
            raise _Mismatch
        return [_coerce(v, args[0], sources, path, None) for v in value] if args else list(value)
    if origin in (dict, Mapping) or hint in (dict, Mapping):
        if not isinstance(value, Mapping):
            raise _Mismatch
        if len(args) == 2:
            return {str(k): _coerce(v, args[1], sources, path, None) for k, v in value.items()}
        return dict(value)
    if hint is bool:
        if isinstance(value, bool):
            return value
        raise _Mismatch
    if hint is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise _Mismatch
    if hint is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        raise _Mismatch
    if hint is str:
        if isinstance(value, str):
            return value
        raise _Mismatch
    if hint is Path:
        if isinstance(value, str):
            return Path(value)
        raise _Mismatch
    if isinstance(hint, type) and issubclass(hint, enum.Enum):
        for member in hint:
            if value == member.value or value == member.name:
                return member
        raise _Mismatch
    if dataclasses.is_dataclass(hint):
        if not isinstance(value, Mapping):
            raise _Mismatch
        return parse_table(hint, value, sources=sources, path=path, base=base)
    raise TypeError(f"teaming.config cannot check a field of type {hint!r} ({key_label(path)})")


def _field_default(f: dataclasses.Field) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return None


_ERROR_PREFIX = re.compile(r"^(?P<cls>\w+)\.(?P<path>\w+(?:\.\w+)*)")
_MISSING = object()


def _split_value(text: str) -> tuple[str, str]:
    """``"[1, 'a: b']: expected x"`` -> ``("[1, 'a: b']", "expected x")``: the first ``": "``
    outside brackets and quotes ends a repr'd value."""
    depth, quote, i = 0, "", 0
    while i < len(text):
        char = text[i]
        if quote:
            if char == "\\":
                i += 1
            elif char == quote:
                quote = ""
        elif char in "'\"":
            quote = char
        elif char in "([{":
            depth += 1
        elif char in ")]}":
            depth -= 1
        elif depth == 0 and text.startswith(": ", i):
            return text[:i], text[i + 2:]
        i += 1
    return text, ""


def parse_table(cls: type, table: Mapping[str, Any], *, sources: Sources,
                path: tuple[str, ...], base: Any = None) -> Any:
    """An instance of the dataclass ``cls`` from a TOML table, every key and type checked.

    Keys not in ``table`` keep the value of ``base`` (an instance of ``cls``)
    if given, else the dataclass default. Raises ConfigError for an unknown
    key, a wrong type, or a value the dataclass rejects.
    """
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    hints = typing.get_type_hints(cls)
    kwargs: dict[str, Any] = {}
    for key, value in table.items():
        key_path = (*path, key)
        if key not in fields:
            raise sources.error(key_path, value, "unknown key" + (
                suggest(key, fields) or f"; expected one of {', '.join(fields)}"))
        hint = hints[key]
        nested_base = getattr(base, key) if base is not None else _field_default(fields[key])
        try:
            kwargs[key] = _coerce(value, hint, sources, key_path, nested_base)
        except _Mismatch:
            hint_text = ""
            if typing.get_origin(hint) is Literal and isinstance(value, str):
                hint_text = suggest(value, [a for a in typing.get_args(hint) if isinstance(a, str)])
            raise sources.error(key_path, value, f"expected {describe(hint)}{hint_text}") from None
    try:
        return dataclasses.replace(base, **kwargs) if base is not None else cls(**kwargs)
    except ValueError as exc:
        raise reformat(exc, table, sources, path) from None
    except TypeError as exc:
        raise ConfigError(one_line(f"{sources.of(path)}: {key_label(path)}: {exc}")) from None


def reformat(exc: ValueError, table: Mapping[str, Any], sources: Sources,
              path: tuple[str, ...]) -> ConfigError:
    """A dataclass's ``"Cls.field = value: expected ..."`` (or ``"Cls.field.key: ..."``) error,
    restated with the file and the section, showing the value as the user wrote it."""
    message = one_line(str(exc.args[0]) if exc.args else str(exc))
    match = _ERROR_PREFIX.match(message)
    rest = message[match.end():] if match else ""
    if match is None or not rest.startswith((" = ", ": ")):
        return ConfigError(f"{sources.of(path)}: {key_label(path)}: {message}")
    keys = tuple(match["path"].split("."))
    value_text, rest = _split_value(rest[3:]) if rest.startswith(" = ") else (None, rest[2:])
    user_value: Any = table
    for key in keys:
        user_value = user_value.get(key, _MISSING) if isinstance(user_value, Mapping) else _MISSING
    shown = format_value(user_value) if user_value is not _MISSING else value_text
    key_path = (*path, *keys)
    where = f"{key_label(key_path)} = {shown}" if shown is not None else key_label(key_path)
    return ConfigError(f"{sources.of(key_path)}: {where}: {rest}")



def to_plain(value: Any) -> Any:
    """``value`` as plain JSON/TOML data: dataclasses -> dicts, tuples -> lists, numpy -> Python."""
    if callable(getattr(value, "as_mapping", None)):  # a config that owns its TOML form
        return to_plain(value.as_mapping())
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_plain(getattr(value, f.name)) for f in dataclasses.fields(value) if f.init}
    if isinstance(value, Mapping):
        return {str(k): to_plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_plain(v) for v in value]
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, Path):
        return str(value)
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        return to_plain(value.tolist())
    return value


