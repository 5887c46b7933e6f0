"""Strict config loading: keys, types and ranges checked, one-line errors, and the round trip."""

from __future__ import annotations

import dataclasses
import pickle
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from teaming import config as config_module
from teaming import schema as schema_module
from teaming.config import (
    sections,
    ConfigError,
    ExperimentConfig,
    experiment_from_dict,
    experiment_to_dict,
    format_value,
    load_experiment,
    parse_table,
    section_class,
)

REPO = Path(__file__).resolve().parents[1]


# --- the generic machinery on small dataclasses of our own -------------------------------------------


@dataclass(frozen=True)
class Inner:
    mean_s: float = 1.0
    sd_s: float = 0.2

    def __post_init__(self) -> None:
        if self.sd_s < 0:
            raise ValueError(f"Inner.sd_s = {self.sd_s!r}: expected an SD >= 0 s")


@dataclass(frozen=True)
class Toy:
    count: int = 3
    speed_mps: float = 0.5
    enabled: bool = True
    label: str = "a"
    weights: tuple[float, ...] = (1.0, 2.0)
    position_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    mode: Literal["fast", "slow"] = "fast"
    limit_s: float | None = None
    reach: Inner = field(default_factory=Inner)

    def __post_init__(self) -> None:
        if not self.speed_mps > 0:
            raise ValueError(f"Toy.speed_mps = {self.speed_mps!r}: expected a speed > 0 m/s")
        if self.count > 10 and self.mode == "slow":
            raise ValueError(f"Toy.mode = {self.mode!r}: expected 'fast' when count > 10")


SOURCES = schema_module.Sources("exp.toml")


def toy(table, base=None, sources=SOURCES) -> Toy:
    return parse_table(Toy, table, sources=sources, path=("toy",), base=base)


def error_of(table, **kwargs) -> str:
    with pytest.raises(ConfigError) as info:
        toy(table, **kwargs)
    message = str(info.value)
    assert "\n" not in message
    return message


def test_an_empty_table_gives_the_defaults():
    assert toy({}) == Toy()


def test_values_are_converted_to_the_field_types():
    value = toy({"speed_mps": 1, "weights": [1, 2.5], "position_m": [0, 1, 2], "limit_s": 3,
                 "reach": {"mean_s": 2}})
    assert value == Toy(speed_mps=1.0, weights=(1.0, 2.5), position_m=(0.0, 1.0, 2.0), limit_s=3.0,
                        reach=Inner(mean_s=2.0))
    assert type(value.speed_mps) is float and type(value.weights[0]) is float
    assert isinstance(value.weights, tuple)


def test_keys_not_given_keep_the_base_values():
    base = Toy(count=7, reach=Inner(mean_s=5.0, sd_s=1.0))
    value = toy({"label": "b", "reach": {"sd_s": 0.5}}, base=base)
    assert value == Toy(count=7, label="b", reach=Inner(mean_s=5.0, sd_s=0.5))


@pytest.mark.parametrize("key, value, expected", [
    ("count", 2.5, "expected an integer"),
    ("count", True, "expected an integer"),
    ("enabled", 1, "expected true or false"),
    ("speed_mps", "fast", "expected a number"),
    ("speed_mps", False, "expected a number"),
    ("label", 3, "expected a string"),
    ("weights", 1.0, "expected a list of numbers"),
    ("weights", [1.0, "x"], "expected a list of numbers"),
    ("position_m", [0.0, 1.0], "expected a list of 3 numbers"),
    ("mode", "medium", "expected one of \"fast\", \"slow\""),
    ("limit_s", "never", "expected a number"),
    ("reach", 1.0, "expected a table"),
], ids=lambda v: str(v))
def test_a_wrong_type_names_file_key_value_and_expectation(key, value, expected):
    message = error_of({key: value})
    assert message.startswith(f"exp.toml: [toy] {key} = {format_value(value)}: {expected}")


def test_a_misspelt_key_gets_a_close_match():
    message = error_of({"speed_mp": 0.2})
    assert message == "exp.toml: [toy] speed_mp = 0.2: unknown key (did you mean 'speed_mps'?)"


def test_an_unknown_key_without_close_match_lists_the_keys():
    message = error_of({"zzz": 1})
    assert message.startswith("exp.toml: [toy] zzz = 1: unknown key; expected one of count, speed_mps")


def test_a_misspelt_literal_gets_a_close_match():
    assert error_of({"mode": "slwo"}).endswith("(did you mean 'slow'?)")


def test_an_unknown_key_in_a_nested_table_names_the_nested_path():
    assert error_of({"reach": {"mean": 1.0}}) == (
        "exp.toml: [toy.reach] mean = 1.0: unknown key (did you mean 'mean_s'?)")


def test_a_range_error_of_the_dataclass_is_restated_with_file_and_section():
    assert error_of({"speed_mps": -1}) == "exp.toml: [toy] speed_mps = -1: expected a speed > 0 m/s"
    assert error_of({"reach": {"sd_s": -0.1}}) == (
        "exp.toml: [toy.reach] sd_s = -0.1: expected an SD >= 0 s")


def test_a_cross_field_error_names_the_field_the_dataclass_names():
    assert error_of({"count": 11, "mode": "slow"}) == (
        "exp.toml: [toy] mode = \"slow\": expected 'fast' when count > 10")


def test_command_line_values_are_blamed_on_the_command_line():
    sources = schema_module.Sources("exp.toml", frozenset({("toy", "speed_mps")}))
    assert error_of({"speed_mps": 0, "count": 1}, sources=sources).startswith(
        "command line: [toy] speed_mps = 0:")
    assert error_of({"count": "x"}, sources=sources).startswith("exp.toml: [toy] count")


@settings(derandomize=True, max_examples=60)
@given(st.builds(
    Toy,
    count=st.integers(-5, 10),
    speed_mps=st.floats(1e-6, 1e6),
    enabled=st.booleans(),
    label=st.text(max_size=8),
    weights=st.lists(st.floats(-1e9, 1e9), max_size=4).map(tuple),
    position_m=st.tuples(st.floats(-10, 10), st.floats(-10, 10), st.floats(-10, 10)),
    mode=st.sampled_from(["fast", "slow"]),
    limit_s=st.none() | st.floats(0, 100),
    reach=st.builds(Inner, mean_s=st.floats(0, 10), sd_s=st.floats(0, 1)),
))
def test_plain_data_of_a_config_parses_back_to_an_equal_config(value):
    plain = schema_module.to_plain(value)
    if plain["limit_s"] is None:
        del plain["limit_s"]  # TOML has no null: an absent key keeps the default None
    assert toy(plain) == value


@pytest.mark.parametrize("value, text", [
    (True, "true"), ("a\"b", '"a\\"b"'), ([1, "x"], '[1, "x"]'), ((0.5,), "[0.5]"), ({"a": 1}, "{a = 1}"),
])
def test_values_are_shown_as_toml(value, text):
    assert format_value(value) == text


# --- the real experiment sections -------------------------------------------------------------------------


def write(tmp_path: Path, text: str, name: str = "exp.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def load_error(path: Path, overrides=None) -> str:
    with pytest.raises(ConfigError) as info:
        load_experiment(path, overrides)
    message = str(info.value)
    assert "\n" not in message
    return message


@pytest.mark.parametrize("section", list(sections()))
def test_every_section_maps_to_a_frozen_dataclass_with_defaults(section):
    cls = section_class(section)
    assert dataclasses.is_dataclass(cls) and cls.__dataclass_params__.frozen
    assert section in ExperimentConfig().as_mapping()
    config_module.section_keys(section)  # every field type is one the loader can check


def test_sections_are_exactly_the_experiment_fields():
    assert list(ExperimentConfig().as_mapping()) == list(sections())


@pytest.mark.parametrize("text", ["", "# only a comment\n\n   \n"], ids=["empty", "comments"])
def test_a_file_that_sets_nothing_is_refused_in_one_line(tmp_path, text):
    path = write(tmp_path, text, "nothing.toml")
    with pytest.raises(ConfigError) as caught:
        load_experiment(path)
    assert str(caught.value).startswith(f"{path}: the file sets nothing")
    assert "\n" not in str(caught.value)


def test_a_study_section_alone_gives_the_defaults_named_after_the_file(tmp_path):
    loaded = load_experiment(write(tmp_path, "[study]\n", "my_study.toml"))
    assert loaded == dataclasses.replace(ExperimentConfig(),
                                         study=dataclasses.replace(ExperimentConfig().study,
                                                                   name="my_study"))


def test_the_default_experiment_is_the_bundled_gift_wrap_file():
    loaded = load_experiment(None)
    assert loaded.study.name == "gift_wrap" and loaded.study.participants == 26
    assert loaded.study.conditions == ("fixed", "plan", "policy")
    assert loaded == load_experiment(REPO / "experiments" / "gift_wrap.toml")


def test_values_reach_their_dataclasses(tmp_path):
    path = write(tmp_path, """
[study]
participants = 4
seed = 11
conditions = ["policy", "fixed"]
[scene]
n_boxes = 6
box_spacing_m = 0.22
[tracker]
noise_m = 0.02
[metrics]
collision_threshold_m = 0.1
""")
    loaded = load_experiment(path)
    assert loaded.study.participants == 4 and loaded.study.seed == 11
    assert loaded.study.conditions == ("policy", "fixed")
    assert loaded.scene.n_boxes == 6
    assert loaded.tracker.noise_m == 0.02
    assert loaded.metrics.collision_threshold_m == 0.1
    assert loaded.robot == section_class("robot")()


@pytest.mark.parametrize("key", ["transit_speed_mps", "planning_time_s"])
def test_a_key_in_the_wrong_section_names_its_one_owner(tmp_path, key):
    message = load_error(write(tmp_path, f"[robot]\n{key} = 0.4\n"))
    assert message == f"{tmp_path / 'exp.toml'}: [robot] {key} = 0.4: unknown key in [robot]; it belongs in [motion]"


def test_overrides_win_over_the_file_and_are_blamed_on_the_command_line(tmp_path):
    path = write(tmp_path, "[study]\nparticipants = 4\n")
    assert load_experiment(path, {"study": {"participants": 2}}).study.participants == 2
    assert load_error(path, {"study": {"participants": 0}}).startswith(
        "command line: [study] participants = 0: expected")


@pytest.mark.parametrize("text, message", [
    ("[scen]\nn_boxes = 4\n", "[scen]: unknown section (did you mean 'scene'?)"),
    ("[scene]\nn_box = 4\n", "[scene] n_box = 4: unknown key (did you mean 'n_boxes'?)"),
    ("[scene]\nn_boxes = 4.5\n", "[scene] n_boxes = 4.5: expected an integer"),
    ("[study]\nparticipants = true\n", "[study] participants = true: expected an integer"),
    ("[study]\nparticipants = 0\n", "[study] participants = 0: expected a count in [1, 100000] people"),
    ("[tracker]\nrate_hz = \"fast\"\n", "[tracker] rate_hz = \"fast\": expected a number"),
    ("[study]\nconditions = [\"fixd\", \"plan\"]\n",
     "[study] conditions = [\"fixd\", \"plan\"]: 'fixd' is not a registered scheduler (did you mean 'fixed'?)"),
    ("participants = 3\n", "participants = 3: keys belong in a section; did you mean [study] participants?"),
    ("scene = 3\n", "[scene] = 3: expected a table"),
    ("[scene\n", "not valid TOML"),
], ids=["section", "key", "int", "bool-for-int", "range", "float", "scheduler", "no-section",
        "not-a-table", "toml"])
def test_user_mistakes_are_one_line_naming_file_key_value(tmp_path, text, message):
    path = write(tmp_path, text)
    error = load_error(path)
    assert error.startswith(f"{path}: ")
    assert message in error


@pytest.mark.parametrize("text, message", [
    ("[episode]\ncontrol_hz = 60.0\n",
     "[episode] control_hz = 60.0: expected a rate that makes the control period a whole number of physics steps"),
    ("[episode]\ncontrol_hz = 25\n",
     "[tracker] rate_hz = 30.0: expected a rate at most the control rate 25.0 Hz"),
    ("[scene]\nphysics_hz = 240\n",
     "[scene] physics_hz = 240: expected a whole multiple of [episode] control_hz = 50.0"),
    ("[scene]\ncontrol_hz = 50\n", "[scene] control_hz = 50: unknown key"),  # the episode owns the rate
    ("[scene]\nn_boxes = 6\n", "[scene] n_boxes = 6: box 5's stamp-down target"),  # a box beyond the arm's reach
], ids=["control-period-not-whole-steps", "tracker-faster-than-control", "physics-not-a-multiple", "scene-control-hz-is-no-key", "out-of-reach"])
def test_checks_across_sections_fail_at_load(tmp_path, text, message):
    assert message in load_error(write(tmp_path, text))


@pytest.mark.parametrize("text, message", [
    ("[human]\ntie_duration_s = { mean = -1.0 }\n",
     "[human] tie_duration_s = {mean = -1.0}: Spread.mean = -1.0: expected low <= mean <= high"),
    ("[human]\ntie_duraton_s = 3\n",
     "[human] tie_duraton_s = 3: unknown participant parameter (did you mean 'tie_duration_s'?)"),
    ("[human.tie_duration_s]\nmaen = 3\n", "[human.tie_duration_s] maen = 3: unknown key (did you mean 'mean'?)"),
    ("[human]\ntie_duration_s = \"slow\"\n", "[human] tie_duration_s = \"slow\": expected a duration > 0 s"),
], ids=["spread-range", "trait", "spread-key", "trait-type"])
def test_human_mistakes_name_the_trait(tmp_path, text, message):
    error = load_error(write(tmp_path, text))
    assert error.startswith(f"{tmp_path / 'exp.toml'}: ") and message in error


def test_human_changes_apply_on_top_of_the_named_population(tmp_path):
    from teaming.human.population import POPULATIONS

    loaded = load_experiment(write(tmp_path, """
[study]
population = "hurried"
[human]
tie_duration_s = { mean = 10.0 }
start_delay_s = 0.4
"""))
    hurried = POPULATIONS["hurried"]
    assert loaded.human.tie_duration_s == dataclasses.replace(hurried.tie_duration_s, mean=10.0)
    assert loaded.human.start_delay_s.dist == "fixed" and loaded.human.start_delay_s.value == 0.4
    assert loaded.human.switch_prob == hurried.switch_prob
    assert experiment_from_dict(experiment_to_dict(loaded)) == loaded


@pytest.mark.parametrize("text, value, rest", [
    ("[1, 'a: b']: expected x", "[1, 'a: b']", "expected x"),
    ("{'sd': -1.0}: Spread.sd = -1.0: expected y", "{'sd': -1.0}", "Spread.sd = -1.0: expected y"),
    ("'it\\'s: odd': expected z", "'it\\'s: odd'", "expected z"),
    ("no separator", "no separator", ""),
])
def test_a_repr_value_ends_at_the_first_separator_outside_brackets(text, value, rest):
    assert schema_module._split_value(text) == (value, rest)


def test_an_unknown_population_is_refused(tmp_path):
    error = load_error(write(tmp_path, "[study]\npopulation = \"hurryed\"\n"))
    assert error.startswith(f"{tmp_path / 'exp.toml'}: [study] population = \"hurryed\":")


def test_a_missing_file_is_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_experiment(tmp_path / "absent.toml")


def test_the_resolved_dict_loads_back_to_an_equal_config():
    loaded = load_experiment(None)
    plain = experiment_to_dict(loaded)
    assert set(plain) == set(sections())
    assert experiment_from_dict(plain) == loaded


def test_the_resolved_dict_is_plain_json_data():
    import json

    plain = experiment_to_dict(load_experiment(None))
    assert json.loads(json.dumps(plain)) == plain
    assert plain["study"]["conditions"] == ["fixed", "plan", "policy"]


def test_experiment_configs_pickle():
    loaded = load_experiment(None)
    assert pickle.loads(pickle.dumps(loaded)) == loaded


# --- docs/config.md is the one reference of every key --------------------------------------------------


def documented_keys() -> dict[tuple[str, str], list[str]]:
    rows = {}
    for line in (REPO / "docs" / "config.md").read_text().splitlines():
        match = re.match(r"^\|\s*`\[(\w+)\]`\s*\|\s*`(\w+)`\s*\|(.*)\|\s*$", line)
        if match:
            rows[(match[1], match[2])] = [cell.strip() for cell in match[3].split("|")]
    return rows


@pytest.mark.parametrize("section", list(sections()))
def test_docs_list_every_key_with_its_type_and_default(section):
    rows = documented_keys()
    for key, type_text, default in config_module.section_keys(section):
        assert (section, key) in rows, f"docs/config.md lacks [{section}] {key}"
        documented_type, documented_default = rows[(section, key)][:2]
        assert documented_type == type_text, f"[{section}] {key}"
        assert documented_default == f"`{format_value(default)}`", f"[{section}] {key}"


def test_docs_list_no_key_that_does_not_exist():
    known = {(s, k) for s in sections() for k, _, _ in config_module.section_keys(s)}
    assert set(documented_keys()) - known == set()


def test_a_teleop_study_without_conditions_runs_every_method_of_its_scenario(tmp_path):
    path = tmp_path / "feeding.toml"
    path.write_text('[study]\nscenario = "teleop_feeding"\nparticipants = 2\n')
    config = load_experiment(path)
    assert set(config.study.conditions) == {"direct", "blend", "policy", "autonomy"}
    # a teaming study keeps the paper's three
    assert load_experiment(None).study.conditions == ("fixed", "plan", "policy")
