"""Experiment TOML -> the modules' own frozen config dataclasses, strictly checked.

Every section of an experiment file maps onto one dataclass owned by its
module (``[tracker]`` -> ``teaming.sim.tracker.TrackerConfig``...). This file
only loads and checks: keys against the dataclass fields, types against the
field type hints, and ranges by the dataclasses' own ``__post_init__``. Any
user mistake becomes one ``ConfigError`` line naming the file, the key, the
value and what was expected. The reference of every key is docs/config.md.
"""

from __future__ import annotations

import dataclasses
import difflib
import enum
import importlib
import re
import tomllib
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, Union

if TYPE_CHECKING:
    from teaming.episode import EpisodeConfig
    from teaming.population import PopulationConfig
    from teaming.metrics import MetricsConfig
    from teaming.schedulers.base import PredictorConfig
    from teaming.schedulers.motion import MotionConfig
    from teaming.schedulers.plan import PlanConfig
    from teaming.schedulers.policy import PolicyConfig
    from teaming.schedulers.policy_fast import FastPolicyConfig
    from teaming.sim.robot import RobotConfig
    from teaming.sim.tracker import TrackerConfig
    from teaming.sim.world import SceneConfig
    from teaming.study import StudyConfig
    from teaming.task import TaskConfig
    from teaming.teleop.methods import AssistConfig
    from teaming.teleop.operator import OperatorConfig
    from teaming.teleop.scene import TeleopConfig

SECTIONS: dict[str, str] = {
    "study": "teaming.study:StudyConfig",
    "scene": "teaming.sim.world:SceneConfig",
    "robot": "teaming.sim.robot:RobotConfig",
    "motion": "teaming.schedulers.motion:MotionConfig",
    "tracker": "teaming.sim.tracker:TrackerConfig",
    "task": "teaming.task:TaskConfig",
    "human": "teaming.population:PopulationConfig",
    "predictor": "teaming.schedulers.base:PredictorConfig",
    "policy": "teaming.schedulers.policy:PolicyConfig",
    "policy_fast": "teaming.schedulers.policy_fast:FastPolicyConfig",
    "plan": "teaming.schedulers.plan:PlanConfig",
    "metrics": "teaming.metrics:MetricsConfig",
    "episode": "teaming.episode:EpisodeConfig",
    "teleop": "teaming.teleop.scene:TeleopConfig",
    "operator": "teaming.teleop.operator:OperatorConfig",
    "assist": "teaming.teleop.methods:AssistConfig",
}
"""TOML section -> "module:ClassName" of its dataclass, imported only when needed."""

ROBOT_ALIASES: dict[str, str] = {"transit_speed_mps": "motion", "planning_time_s": "motion"}
"""Keys accepted under [robot] that belong to another section's dataclass ([motion])."""

DEFAULT_EXPERIMENT = "gift_wrap.toml"
"""The bundled experiment run when no file is given."""


class ConfigError(Exception):
    """A user's mistake in an experiment config; ``str(error)`` is the one line to print."""


def section_class(section: str) -> type:
    """The dataclass of a TOML section (imported on first use)."""
    module, _, name = SECTIONS[section].partition(":")
    return getattr(importlib.import_module(module), name)


def _default_section(section: str) -> Any:
    if section == "human":
        from teaming.population import population_config

        return population_config(section_class("study")().population)
    return section_class(section)()


def _section_field(section: str) -> Any:
    return field(default_factory=lambda: _default_section(section))


@dataclass(frozen=True)
class ExperimentConfig:
    """A whole experiment: one frozen config per section (defaults: the paper's study)."""

    study: StudyConfig = _section_field("study")
    scene: SceneConfig = _section_field("scene")
    robot: RobotConfig = _section_field("robot")
    motion: MotionConfig = _section_field("motion")
    tracker: TrackerConfig = _section_field("tracker")
    task: TaskConfig = _section_field("task")
    human: PopulationConfig = _section_field("human")
    predictor: PredictorConfig = _section_field("predictor")
    policy: PolicyConfig = _section_field("policy")
    policy_fast: FastPolicyConfig = _section_field("policy_fast")
    plan: PlanConfig = _section_field("plan")
    metrics: MetricsConfig = _section_field("metrics")
    episode: EpisodeConfig = _section_field("episode")
    teleop: TeleopConfig = _section_field("teleop")
    operator: OperatorConfig = _section_field("operator")
    assist: AssistConfig = _section_field("assist")


# --- formatting -----------------------------------------------------------------------------------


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


def _label(path: tuple[str, ...]) -> str:
    """``("scene", "n_boxes")`` -> ``"[scene] n_boxes"``; ``("human", "a", "b")`` -> ``"[human.a] b"``."""
    if len(path) == 1:
        return f"[{path[0]}]"
    return f"[{'.'.join(path[:-1])}] {path[-1]}"


def _suggest(word: str, choices: typing.Iterable[str]) -> str:
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


@dataclass(frozen=True)
class _Sources:
    """Which file (or the command line) each key came from, for the error line."""

    file: str
    overridden: frozenset[tuple[str, ...]] = frozenset()

    def of(self, path: tuple[str, ...]) -> str:
        return "command line" if path in self.overridden else self.file

    def error(self, path: tuple[str, ...], value: Any, expected: str) -> ConfigError:
        return ConfigError(_one_line(f"{self.of(path)}: {_label(path)} = {format_value(value)}: {expected}"))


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


def _coerce(value: Any, hint: Any, sources: _Sources, path: tuple[str, ...], base: Any) -> Any:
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
    raise TypeError(f"teaming.config cannot check a field of type {hint!r} ({_label(path)})")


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


def parse_table(cls: type, table: Mapping[str, Any], *, sources: _Sources,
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
                _suggest(key, fields) or f"; expected one of {', '.join(fields)}"))
        hint = hints[key]
        nested_base = getattr(base, key) if base is not None else _field_default(fields[key])
        try:
            kwargs[key] = _coerce(value, hint, sources, key_path, nested_base)
        except _Mismatch:
            hint_text = ""
            if typing.get_origin(hint) is Literal and isinstance(value, str):
                hint_text = _suggest(value, [a for a in typing.get_args(hint) if isinstance(a, str)])
            raise sources.error(key_path, value, f"expected {describe(hint)}{hint_text}") from None
    try:
        return dataclasses.replace(base, **kwargs) if base is not None else cls(**kwargs)
    except ValueError as exc:
        raise _reformat(exc, table, sources, path) from None
    except TypeError as exc:
        raise ConfigError(_one_line(f"{sources.of(path)}: {_label(path)}: {exc}")) from None


def _reformat(exc: ValueError, table: Mapping[str, Any], sources: _Sources,
              path: tuple[str, ...]) -> ConfigError:
    """A dataclass's ``"Cls.field = value: expected ..."`` (or ``"Cls.field.key: ..."``) error,
    restated with the file and the section, showing the value as the user wrote it."""
    message = _one_line(str(exc.args[0]) if exc.args else str(exc))
    match = _ERROR_PREFIX.match(message)
    rest = message[match.end():] if match else ""
    if match is None or not rest.startswith((" = ", ": ")):
        return ConfigError(f"{sources.of(path)}: {_label(path)}: {message}")
    keys = tuple(match["path"].split("."))
    value_text, rest = _split_value(rest[3:]) if rest.startswith(" = ") else (None, rest[2:])
    user_value: Any = table
    for key in keys:
        user_value = user_value.get(key, _MISSING) if isinstance(user_value, Mapping) else _MISSING
    shown = format_value(user_value) if user_value is not _MISSING else value_text
    key_path = (*path, *keys)
    where = f"{_label(key_path)} = {shown}" if shown is not None else _label(key_path)
    return ConfigError(f"{sources.of(key_path)}: {where}: {rest}")


# --- experiments ------------------------------------------------------------------------------------


def _conditions_registered(study: Any, table: Mapping[str, Any], sources: _Sources) -> None:
    from teaming.scenarios import scenario

    record = scenario(study.scenario)
    names = record.condition_names()
    kind = record.condition_kind
    for condition in study.conditions:
        if condition not in names:
            shown = table.get("conditions", list(study.conditions))
            raise sources.error(("study", "conditions"), shown,
                                f"{condition!r} is not a registered {kind}{_suggest(condition, names)}; "
                                f"expected names from {', '.join(names)}")


def _population_base(study: Any, sources: _Sources) -> Any:
    """The named population ``[study] population`` that the [human] section starts from."""
    from teaming.population import population_config

    try:
        return population_config(study.population)
    except (KeyError, ValueError) as exc:
        message = _one_line(str(exc.args[0]) if exc.args else str(exc))
        raise sources.error(("study", "population"), study.population, message) from None


def _parse_section(section: str, table: Mapping[str, Any], sources: _Sources, study: Any) -> Any:
    """One section's config. A class with ``from_mapping`` (the [human] population) reads
    its own table, starting from the named population; the others go through parse_table."""
    cls = section_class(section)
    if not hasattr(cls, "from_mapping"):
        return parse_table(cls, table, sources=sources, path=(section,))
    base = _population_base(study, sources) if section == "human" else cls()
    try:
        return cls.from_mapping(table, base=base)
    except ValueError as exc:
        raise _reformat(exc, table, sources, (section,)) from None


def _move_robot_aliases(data: dict[str, Any], sources: _Sources) -> tuple[dict[str, Any], _Sources]:
    """Move [robot] transit_speed_mps / planning_time_s to [motion], where MotionConfig holds them."""
    robot = data.get("robot")
    if not isinstance(robot, Mapping):
        return data, sources
    robot_fields = {f.name for f in dataclasses.fields(section_class("robot"))}
    moved = {k: v for k, v in robot.items() if k in ROBOT_ALIASES and k not in robot_fields}
    if not moved:
        return data, sources
    data = dict(data)
    data["robot"] = {k: v for k, v in robot.items() if k not in moved}
    overridden = set(sources.overridden)
    for key, value in moved.items():
        target = ROBOT_ALIASES[key]
        section = dict(data.get(target) or {})
        if key in section:
            raise sources.error(("robot", key), value,
                                f"given in both [robot] and [{target}]; keep one")
        section[key] = value
        data[target] = section
        if ("robot", key) in overridden:
            overridden.add((target, key))
    return data, _Sources(sources.file, frozenset(overridden))


def experiment_from_dict(data: Mapping[str, Any], *, source: str = "<config>",
                         overridden: frozenset[tuple[str, ...]] = frozenset()) -> ExperimentConfig:
    """An ExperimentConfig from nested ``{section: {key: value}}`` (a parsed TOML file,
    or a manifest's resolved config); ConfigError names ``source`` for any mistake."""
    sources = _Sources(source, overridden)
    for section, table in data.items():
        if section not in SECTIONS:
            owner = [s for s in SECTIONS if not isinstance(table, Mapping)
                     and section in {f.name for f in dataclasses.fields(section_class(s))}]
            if owner:
                raise ConfigError(_one_line(
                    f"{sources.of((section,))}: {section} = {format_value(table)}: keys belong in "
                    f"a section; did you mean [{owner[0]}] {section}?"))
            raise ConfigError(f"{sources.of((section,))}: [{section}]: unknown section"
                              + (_suggest(section, SECTIONS) or f"; expected {', '.join(SECTIONS)}"))
        if not isinstance(table, Mapping):
            raise sources.error((section,), table, "expected a table (a [section] of keys)")
    data, sources = _move_robot_aliases(dict(data), sources)

    study_table = data.get("study", {})
    study = parse_table(section_class("study"), study_table, sources=sources, path=("study",))
    from teaming.scenarios import scenario

    record = scenario(study.scenario)
    if record.all_conditions_by_default and "conditions" not in study_table:
        # e.g. a teleoperation study without a conditions line runs every method of its scenario.
        study = dataclasses.replace(study, conditions=record.condition_names())
    _conditions_registered(study, study_table, sources)
    configs: dict[str, Any] = {"study": study}
    for section in SECTIONS:
        if section != "study":
            configs[section] = _parse_section(section, data.get(section, {}), sources, study)
    _check_across_sections(configs, data, sources)
    return ExperimentConfig(**configs)


def _default_body() -> Any:
    from teaming.sim.human_body import HumanBodyConfig

    return HumanBodyConfig()  # what World uses: the body is not an experiment section


def _check_across_sections(configs: Mapping[str, Any], data: Mapping[str, Any],
                           sources: _Sources) -> None:
    """Checks that join two sections, run here so that they fail before any trial:
    the control rate ([episode], its one owner) makes a whole number of physics steps,
    the tracker is no faster than the control loop, and the robot and the seated
    person (at the default body) reach every box."""
    from teaming.sim.world import check_scene, substeps_per_tick

    try:
        check_scene(configs["scene"], configs["robot"], _default_body())
    except ValueError as exc:
        raise _reformat(exc, data.get("scene", {}), sources, ("scene",)) from None

    control_hz, physics_hz = configs["episode"].control_hz, configs["scene"].physics_hz
    try:
        substeps_per_tick(physics_hz, control_hz)
    except ValueError as exc:
        if "physics_hz" in data.get("scene", {}) and "control_hz" not in data.get("episode", {}):
            raise sources.error(("scene", "physics_hz"), data["scene"]["physics_hz"],
                                f"expected a whole multiple of [episode] control_hz = {format_value(control_hz)} "
                                "(physics steps per control period)") from None
        raise _reformat(exc, data.get("episode", {}), sources, ("episode",)) from None
    try:
        configs["tracker"].validate_against(control_hz)
    except ValueError as exc:
        raise _reformat(exc, data.get("tracker", {}), sources, ("tracker",)) from None


def _override_paths(overrides: Mapping[str, Any], prefix: tuple[str, ...] = ()) -> set[tuple[str, ...]]:
    paths = set()
    for key, value in overrides.items():
        if isinstance(value, Mapping) and value:
            paths |= _override_paths(value, (*prefix, key))
        else:
            paths.add((*prefix, key))
    return paths


def _merge(data: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    merged = dict(data)
    for key, value in overrides.items():
        if isinstance(value, Mapping) and isinstance(merged.get(key), Mapping):
            merged[key] = _merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def default_experiment_path() -> Path:
    """The bundled ``gift_wrap.toml`` (the paper's study), installed or in a checkout."""
    from teaming.assets import experiments_dir

    return experiments_dir() / DEFAULT_EXPERIMENT


def load_experiment(path: Path | None = None,
                    overrides: Mapping[str, Mapping[str, Any]] | None = None) -> ExperimentConfig:
    """The experiment in the TOML file ``path`` (None: the bundled gift_wrap.toml), with
    ``overrides`` (``{"study": {"participants": 2}}``, from the command line) on top.

    ``[study] name`` defaults to the file's stem. Raises FileNotFoundError if the
    file is missing and ConfigError (one line) for every mistake in it.
    """
    path = Path(path) if path is not None else default_experiment_path()
    label = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(_one_line(f"{label}: cannot read the file: {exc}")) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(_one_line(f"{label}: not valid TOML: {exc}")) from None
    if not data:
        raise ConfigError(f"{label}: the file sets nothing (it is empty or only comments); expected "
                          "at least a [study] section, or no CONFIG for the paper's study")
    study = data.get("study")
    if isinstance(study, Mapping) and "name" not in study:
        data["study"] = {"name": path.stem, **study}
    elif "study" not in data:
        data["study"] = {"name": path.stem}
    overrides = overrides or {}
    return experiment_from_dict(_merge(data, overrides), source=label,
                                overridden=frozenset(_override_paths(overrides)))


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


def experiment_to_dict(config: Any) -> dict[str, Any]:
    """The resolved config as ``{section: {key: value}}`` of plain Python values
    (what manifest.json records); ``experiment_from_dict`` of it gives an equal config."""
    return to_plain(config)


def section_keys(section: str) -> list[tuple[str, str, Any]]:
    """``(key, type as written in docs/config.md, default)`` for every key of a section."""
    cls = section_class(section)
    hints = typing.get_type_hints(cls)
    default = to_plain(_default_section(section))
    own_form = hasattr(cls, "from_mapping")
    return [(f.name, "value or spread" if own_form else toml_type(hints[f.name]),
             default[f.name]) for f in dataclasses.fields(cls) if f.init]
