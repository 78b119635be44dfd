"""Library errors speak the library's language (`boxes:`); the command line adds its flags."""

import ast
import re
from pathlib import Path

import pytest

import factory_sim as fs
from factory_sim.cli import main
from factory_sim.missions.navigate import NavigationError

PACKAGE = Path(fs.__file__).resolve().parent
FLAG = re.compile(r"(^|[\s(])--[a-z]")


def _raised_texts(tree: ast.AST):
    """The literal text of every message a `raise` builds."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call):
            for arg in node.exc.args:
                for part in ast.walk(arg):
                    if isinstance(part, ast.Constant) and isinstance(part.value, str):
                        yield part.lineno, part.value


def test_no_library_module_names_a_command_line_flag_in_an_error():
    offenders = []
    for path in PACKAGE.rglob("*.py"):
        relative = path.relative_to(PACKAGE).as_posix()
        if relative.startswith("cli/"):
            continue
        for line, text in _raised_texts(ast.parse(path.read_text())):
            if FLAG.search(text):
                offenders.append(f"{relative}:{line}: {text!r}")
    assert not offenders, offenders


@pytest.mark.parametrize(("call", "name"), [
    (lambda: fs.run_round(3, "BBBBB"), "boxes"),
    (lambda: fs.run_round(3, "BBBB"), "boxes"),
    (lambda: fs.run_patrol(fs.load_scenario("thesis_gas_2.yaml")[0], fs.load_amr(),
                           sensors="perfect"), "sensors"),
    (lambda: fs.run_round(3, start="nw"), "start"),
    (lambda: fs.run_shift(agvs=0), "agvs"),
])
def test_a_library_error_names_its_parameter(call, name):
    with pytest.raises(fs.FactorySimError) as err:
        call()
    assert str(err.value).startswith(f"{name}: ")


@pytest.mark.parametrize(("argv", "said"), [
    (["round", "3", "--boxes", "BBBBB"], "factory-sim: error: --boxes: 'BBBBB' has 5 parts"),
    (["round", "3", "--boxes", "BBBB"], "factory-sim: error: --boxes: round 3 has a part of each "
                                        "type"),
    (["round", "3", "--start", "nw"], "factory-sim: error: --start: 'nw' is not a start area"),
    (["plan", "--layout", "layouts/thesis_gas_1.yaml"], "--goal: the scenario has none"),
])
def test_the_command_line_says_its_flag(argv, said, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert said in err and err.count("\n") == 1


def test_a_file_field_named_like_an_option_is_left_alone(tmp_path, capsys):
    """A layout's `robot:` key is a field of the file, not the `--robot` option."""
    layout = tmp_path / "bad.yaml"
    text = (PACKAGE.parent / "layouts" / "robot_at_factory_lite.yaml").read_text()
    layout.write_text(re.sub(r"(?m)^robot: .*$", "robot: no_such_robot.yaml", text))
    assert main(["round", "3", "--layout", str(layout)]) == 2
    err = capsys.readouterr().err
    assert "robot:" in err and "--robot:" not in err


def test_a_navigation_error_names_the_trip_end():
    scenario, source = fs.load_scenario("thesis_gas_1.yaml")
    from factory_sim.missions.navigate import navigate
    with pytest.raises(NavigationError, match=r": goal: the scenario has none"):
        navigate(scenario, fs.load_amr(), source=source)
