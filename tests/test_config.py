"""Behaviour of configuration loading: safe YAML with lines, and dataclass building."""

from __future__ import annotations

import textwrap
from dataclasses import dataclass, field
from typing import Literal

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from factory_sim.config import ConfigError, build, load_config, load_yaml
from factory_sim.limits import MAX_YAML_NODES


@dataclass(frozen=True)
class Place:
    name: str
    length: float = field(default=1.0, metadata={"min": 0})
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Robot:
    name: str
    kind: Literal["agv", "amr"]
    size_m: tuple[float, float]
    speed_mps: float = field(default=0.2, metadata={"gt": 0, "doc": "cruise speed"})
    battery_pct: int = field(default=100, metadata={"min": 0, "max": 100})
    wheels: tuple[int, ...] = field(default=(1, 2), metadata={"len": 2})
    note: str | None = None
    enabled: bool = True


@dataclass(frozen=True)
class Timing:
    kind: Literal["fixed", "uniform", "exponential"]
    low_s: float = 0.0
    high_s: float = 0.0

    def validate(self) -> None:
        if self.high_s < self.low_s:
            raise ValueError(f"high_s ({self.high_s}) is below low_s ({self.low_s})")


@dataclass(frozen=True)
class Layout:
    name: str
    robot: Robot
    places: tuple[Place, ...] = ()
    timings: dict[str, Timing] = field(default_factory=dict)
    lanes: tuple[tuple[float, float], ...] = ()


VALID = """\
name: test floor
robot:
  name: r1
  kind: amr
  size_m: [0.6, 0.4]
  speed_mps: 1
  note: null
places:
  - {name: in, length: 0.5}
  - name: out
    pose: [1, 2.5, -3]
timings:
  pick: {kind: uniform, low_s: 1, high_s: 2}
lanes: [[0, 0], [1.5, 2]]
"""


def write(tmp_path, text):
    path = tmp_path / "layout.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def test_valid_file_builds_expected_values(tmp_path):
    """A valid file builds nested dataclasses, tuples, dicts, nulls, defaults and int-to-float."""
    layout = load_config(Layout, write(tmp_path, VALID))
    assert layout == Layout(
        name="test floor",
        robot=Robot(name="r1", kind="amr", size_m=(0.6, 0.4), speed_mps=1.0),
        places=(Place("in", 0.5), Place("out", pose=(1.0, 2.5, -3.0))),
        timings={"pick": Timing("uniform", 1.0, 2.0)},
        lanes=((0.0, 0.0), (1.5, 2.0)),
    )
    assert type(layout.robot.speed_mps) is float


def test_tree_remembers_file_and_lines(tmp_path):
    """Loaded mappings and lists know their file, their own line and the line of each entry."""
    path = write(tmp_path, VALID)
    tree = load_yaml(path)
    assert tree.file == str(path)
    assert tree.line == 1
    assert tree.lines["robot"] == 2 and tree.lines["places"] == 8
    assert tree["robot"].line == 3 and tree["robot"].lines["speed_mps"] == 6
    assert tree["places"].lines == [9, 10]
    assert tree["places"][1].lines["pose"] == 11


def test_merge_keys_fill_in_defaults(tmp_path):
    """`<<: *anchor` supplies keys not given explicitly, keeping the anchor's line for them."""
    tree = load_yaml(write(tmp_path, """\
        base: &base {kind: agv, size_m: [1, 1]}
        robot:
          <<: *base
          name: r2
          kind: amr
        """))
    assert tree["robot"] == {"name": "r2", "kind": "amr", "size_m": [1, 1]}
    assert tree["robot"].lines["size_m"] == 1
    assert build(Robot, tree["robot"]).kind == "amr"


def test_plain_dict_builds_and_errors_say_dict():
    """Plain dicts build too; their errors say <dict> and paths start at `where`."""
    robot = build(Robot, {"name": "r", "kind": "agv", "size_m": (1, 2)})
    assert robot.size_m == (1.0, 2.0)
    with pytest.raises(ConfigError) as info:
        build(Layout, {"name": "x", "robot": {"name": "r", "kind": "agv", "size_m": [1, 2],
                                              "speed_mps": -0.2}})
    assert str(info.value) == "<dict>: robot.speed_mps: must be > 0, got -0.2"
    assert info.value.file == "<dict>" and info.value.line is None
    assert info.value.field == "robot.speed_mps"
    with pytest.raises(ConfigError, match=r"^<dict>: fleet\[2\]\.kind: 'car' is not one of"):
        build(Robot, {"name": "r", "kind": "car", "size_m": [1, 2]}, where="fleet[2]")


ROBOT = "name: r\nkind: agv\nsize_m: [1, 2]\n"
LAYOUT = "name: x\nrobot: {name: r, kind: agv, size_m: [1, 2]}\n"

BUILD_ERRORS = {
    "list-expected": (Layout, LAYOUT + "places:\n  - name: a\n  - name: b\n    pose:\n      x: 1\n",
                      "6: places[1].pose: expected a list, got a mapping"),
    "gt": (Layout, "name: x\nrobot:\n  name: r\n  kind: agv\n  size_m: [1, 2]\n"
                   "\n  speed_mps: -0.2\n",
           "7: robot.speed_mps: must be > 0, got -0.2"),
    "max": (Robot, ROBOT + "battery_pct: 101\n", "4: battery_pct: must be <= 100, got 101"),
    "min": (Place, "name: p\nlength: -1\n", "2: length: must be >= 0, got -1.0"),
    "nan-is-not-finite": (Robot, ROBOT + "speed_mps: .nan\n",
                          "4: speed_mps: must be a finite number, got nan"),
    "typo": (Layout, LAYOUT + "places:\n  - name: a\n    lenght: 2\n",
             "5: unknown key 'lenght' in places[0] (did you mean 'length'?)"),
    "unknown": (Place, "name: a\nzzz: 1\n", "2: unknown key 'zzz'"),
    "missing": (Layout, "# header\nrobot: {name: r, kind: agv, size_m: [1, 2]}\n",
                "2: missing required key 'name'"),
    "missing-nested": (Layout, "name: x\nrobot:\n  kind: agv\n  size_m: [1, 2]\n",
                       "3: missing required key 'name' in robot"),
    "literal": (Timing, "# t\n" * 8 + "kind: fast\n",
                "9: kind: 'fast' is not one of 'fixed', 'uniform', 'exponential'"),
    "validate": (Layout, LAYOUT + "timings:\n  drop:\n    kind: uniform\n"
                                  "    low_s: 3\n    high_s: 1\n",
                 "7: timings.drop: high_s (1.0) is below low_s (3.0)"),
    "bool-for-float": (Robot, ROBOT + "speed_mps: true\n",
                       "4: speed_mps: expected a number, got a boolean"),
    "bool-for-int": (Robot, ROBOT + "battery_pct: yes\n",
                     "4: battery_pct: expected an integer, got a boolean"),
    "float-for-int": (Robot, ROBOT + "battery_pct: 50.5\n",
                      "4: battery_pct: expected an integer, got a float"),
    "int-for-bool": (Robot, ROBOT + "enabled: 1\n",
                     "4: enabled: expected a boolean, got an integer"),
    "arity": (Robot, "name: r\nkind: agv\nsize_m: [1, 2, 3]\n",
              "3: size_m: expected 2 items, got 3"),
    "len": (Robot, ROBOT + "wheels: [1]\n", "4: wheels: must have 2 items, got 1"),
    "list-item-line": (Layout, LAYOUT + "lanes:\n  - [0, 0]\n  - [1, two]\n",
                       "5: lanes[1][1]: expected a number, got a string"),
    "optional": (Robot, ROBOT + "note: 3\n", "4: note: expected a string, got an integer"),
    "dict-key": (Layout, LAYOUT + "timings:\n  1: {kind: fixed}\n",
                 "4: timings: keys must be strings, got an integer 1"),
}


@pytest.mark.parametrize(("cls", "text", "expected"), BUILD_ERRORS.values(), ids=BUILD_ERRORS)
def test_build_errors_give_file_line_and_field(tmp_path, cls, text, expected):
    """Each schema violation is one line: FILE:LINE: field path: what is wrong."""
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_config(cls, path)
    assert str(info.value) == f"{path}:{expected}"
    assert info.value.file == str(path) and info.value.line == int(expected.split(":")[0])


def test_billion_laughs_is_refused(tmp_path):
    """An exponential alias expansion is refused as a ConfigError, without expanding it."""
    lines = ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 10)]
    path = write(tmp_path, "\n".join(lines) + "\n")
    with pytest.raises(ConfigError) as info:
        load_yaml(path)
    assert (f"expands to more than MAX_YAML_NODES = {MAX_YAML_NODES:,} nodes (alias bomb?)"
            in str(info.value))
    with pytest.raises(ConfigError, match="more than MAX_YAML_NODES = 50 nodes"):
        load_yaml(path, max_nodes=50)


def test_shared_aliases_within_limit_are_accepted(tmp_path):
    """Aliases are fine as long as the expanded document stays within max_nodes."""
    path = write(tmp_path, "a: &a [1, 2, 3]\nb: [*a, *a]\n")
    assert load_yaml(path)["b"] == [[1, 2, 3], [1, 2, 3]]


LOAD_ERRORS = {
    "duplicate-key": ("name: a\nrobot: {}\nname: b\n",
                      "3: duplicate key 'name' (first at line 1, again at line 3)"),
    "recursive-alias": ("name: x\nloop: &l\n  - 1\n  - *l\n",
                        "2: recursive alias: a node contains itself"),
    "syntax": ("name: x\nrobot: [1, 2\nother: 3\n",
               "3:6: while parsing a flow sequence, " + ("did not find expected ',' or ']'"
                                                          if yaml.__with_libyaml__ else
                                                          "expected ',' or ']', but got ':'")),
    "python-tag": ("name: x\nrobot: !!python/object/apply:os.system [echo hi]\n",
                   "2: unsupported YAML tag '!!python/object/apply:os.system'"),
    "bad-explicit-tag": ("name: x\nn: !!int twelve\n", "2: cannot read 'twelve' as !!int"),
    "empty": ("", " file is empty (expected a mapping)"),
    "comment-only": ("# only a comment\n", " file is empty (expected a mapping)"),
    "top-level-list": ("\n- a\n- b\n", "2: top level must be a mapping, got a list"),
    "top-level-scalar": ("just text\n", "1: top level must be a mapping, got a string"),
}


@pytest.mark.parametrize(("text", "expected"), LOAD_ERRORS.values(), ids=LOAD_ERRORS)
def test_load_refuses_bad_documents(tmp_path, text, expected):
    """Malformed or unsafe documents are refused with a one-line FILE[:LINE]: message."""
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_yaml(path)
    assert str(info.value) == f"{path}:{expected}"


def test_deep_nesting_is_refused(tmp_path):
    """Very deep nesting is refused as a ConfigError rather than exhausting the stack."""
    path = write(tmp_path, "a: " + "[" * 5000 + "]" * 5000 + "\n")
    # libyaml's own limit (1,000 levels) may speak first; either way one line, no stack overflow
    with pytest.raises(ConfigError, match=r":1:\d+: (nested deeper than 100 levels|while "
                       r"increasing flow level, exceeded maximum nesting depth)$"):
        load_yaml(path)


def test_oversize_file_is_refused(tmp_path):
    """A file above max_bytes is refused, naming the file and the limit."""
    path = write(tmp_path, "name: " + "x" * 200 + "\n")
    with pytest.raises(ConfigError) as info:
        load_yaml(path, max_bytes=100)
    assert str(info.value) == f"{path}: file is larger than the limit of 100 bytes"


def test_missing_file_and_directory_are_refused(tmp_path):
    """A missing path or a directory gives a one-line error naming the path."""
    for path in (tmp_path / "absent.yaml", tmp_path):
        with pytest.raises(ConfigError) as info:
            load_yaml(path)
        message = str(info.value)
        assert message.startswith(f"{path}: cannot read file: ") and "\n" not in message


def test_unreadable_text_is_refused(tmp_path):
    """Invalid UTF-8 and control characters are refused with their line."""
    path = tmp_path / "bad.yaml"
    path.write_bytes(b"name: x\nrobot: \xff\n")
    with pytest.raises(ConfigError, match=r"bad\.yaml:2: file is not valid UTF-8$"):
        load_yaml(path)
    path.write_bytes(b"name: x\nrobot: \x07\n")
    with pytest.raises(ConfigError, match=r"bad\.yaml:2:8: unacceptable character #x0007"):
        load_yaml(path)


SCALARS = st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=8)
FIELDS = ["name", "kind", "size_m", "speed_mps", "wheels", "lenght"]
KEYS = st.sampled_from(FIELDS) | st.text(max_size=8)


@settings(max_examples=150, deadline=None)
@given(st.dictionaries(KEYS, SCALARS | st.lists(SCALARS, max_size=3), max_size=6))
def test_arbitrary_documents_build_or_raise_config_error(tmp_path_factory, data):
    """Any JSON-like document either builds or fails with a one-line ConfigError."""
    path = tmp_path_factory.mktemp("fuzz") / "doc.yaml"
    path.write_text(yaml.safe_dump(data))
    try:
        robot = load_config(Robot, path)
    except ConfigError as err:
        assert "\n" not in str(err)
    else:
        assert isinstance(robot, Robot)
