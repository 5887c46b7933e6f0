"""Every config section declares its ranges on its fields, and refuses a value past each upper bound.

One idiom (``teaming.schema``): ``param(default, Range(...))`` on the field, ``check_fields`` in
``__post_init__``. These tests go over every section the loader knows (core, scheduler-declared,
scenario-declared), so a new section or key is covered without editing this file.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from pathlib import Path
from typing import Any, Union

import pytest

from teaming.config import ConfigError, experiment_from_dict, section_class, sections
from teaming.human.population import ParticipantParams
from teaming.schema import Range

REPO = Path(__file__).resolve().parents[1]

UNRANGED: dict[tuple[str, str], str] = {
    ("EpisodeConfig", "stall_after_s"): "inf is a valid value (never stall); checked by hand as > 0",
    ("ParticipantParams", "tie_offset_m"): "a point (x, y, z): three finite numbers, checked as a whole",
    ("ParticipantParams", "mind_change_window_fraction"): "a window: two fractions, first <= last",
}
"""Numeric fields without a declared Range, each with the reason."""


def _section_classes() -> list[tuple[str, type]]:
    out = [(name, section_class(name)) for name in sections()]
    # [human] holds spreads; the traits' ranges are declared on the participant's fields.
    return [(name, ParticipantParams if name == "human" else cls) for name, cls in out]


SECTIONS = _section_classes()


def _is_numeric(hint: Any) -> bool:
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint in (int, float):
        return True
    if origin in (Union, types.UnionType):
        return any(_is_numeric(a) for a in args if a is not type(None))
    if origin is tuple:
        return bool(args) and all(_is_numeric(a) for a in args if a is not Ellipsis)
    return False


def _numeric_fields(cls: type) -> list[dataclasses.Field]:
    hints = typing.get_type_hints(cls)
    return [f for f in dataclasses.fields(cls) if f.init and _is_numeric(hints[f.name])]


@pytest.mark.parametrize("section, cls", SECTIONS, ids=[name for name, _ in SECTIONS])
def test_every_numeric_field_declares_a_range_or_is_allowed(section, cls):
    assert _numeric_fields(cls), f"[{section}] has no numeric field: is it the right class?"
    for f in _numeric_fields(cls):
        declared = isinstance(f.metadata.get("range"), Range)
        allowed = (cls.__name__, f.name) in UNRANGED
        assert declared != allowed, (
            f"[{section}] {f.name}: " + ("declares a Range and is also allow-listed" if declared
                                         else "no Range declared (param(default, Range(...))) and not in UNRANGED"))


def test_the_allow_list_names_real_fields():
    classes = {cls.__name__: cls for _, cls in SECTIONS}
    for cls_name, field_name in UNRANGED:
        assert field_name in {f.name for f in dataclasses.fields(classes[cls_name])}


def _bounded() -> list[tuple[str, str, Range, Any]]:
    out = []
    for section, cls in SECTIONS:
        for f in dataclasses.fields(cls):
            check = f.metadata.get("range")
            if check is None or check.high == math.inf:
                continue
            past = check.high + 1 if check.integer else check.high + max(1.0, abs(check.high))
            default = f.default
            value = tuple(past for _ in default) if isinstance(default, tuple) else past
            out.append((section, f.name, check, value))
    return out


BOUNDED = _bounded()


def _bound_text(check: Range) -> str:
    return check.expected().split(", ")[-1].split("]")[0].split(")")[0]


@pytest.mark.parametrize("section, key, check, value", BOUNDED, ids=[f"{s}.{k}" for s, k, _, _ in BOUNDED])
def test_a_value_past_the_upper_bound_is_one_line_naming_key_and_bound(section, key, check, value):
    data: dict[str, Any] = {section: {key: value}}
    if section in ("teleop", "operator", "assist"):
        data["study"] = {"scenario": "teleop_feeding"}
    with pytest.raises(ConfigError) as caught:
        experiment_from_dict(data, source="exp.toml")
    line = str(caught.value)
    assert "\n" not in line
    assert line.startswith(f"exp.toml: [{section}] {key} = "), line
    assert f"expected {check.expected()}" in line, line
    assert _bound_text(check) in line, line


def test_the_bounds_of_the_loop_and_memory_keys_are_declared():
    """The keys whose size drives loops or memory have a finite upper bound (issue 15)."""
    wanted = {("scene", "n_boxes"), ("scene", "physics_hz"), ("tracker", "rate_hz"), ("tracker", "latency_s"),
              ("tracker", "dropout_max_s"), ("tracker", "lost_after_s"), ("episode", "control_hz"),
              ("episode", "time_limit_s"), ("teleop", "control_hz"), ("teleop", "time_limit_s"),
              ("teleop", "repetitions_grasping"), ("teleop", "repetitions_feeding"),
              ("study", "participants"), ("study", "seed"), ("motion", "planning_time_s"),
              ("motion", "settle_s"), ("metrics", "min_idle_bout_s")}
    assert wanted <= {(s, k) for s, k, _, _ in BOUNDED}


def _docs_ranges() -> dict[tuple[str, str], str]:
    rows = {}
    for line in (REPO / "docs" / "config.md").read_text().splitlines():
        cells = [c.strip() for c in line.split("|")]
        if len(cells) > 7 and cells[1].startswith("`[") and cells[2].startswith("`"):
            rows[(cells[1].strip("`[]"), cells[2].strip("`"))] = cells[6]
    return rows


@pytest.mark.parametrize("section, key, check, value", BOUNDED, ids=[f"{s}.{k}" for s, k, _, _ in BOUNDED])
def test_docs_config_states_each_upper_bound(section, key, check, value):
    ranges = _docs_ranges()
    assert (section, key) in ranges, f"docs/config.md lacks [{section}] {key}"
    assert _bound_text(check) in ranges[(section, key)], (
        f"docs/config.md's range of [{section}] {key} is {ranges[(section, key)]!r}; expected it to say "
        f"{check.expected()!r}")
