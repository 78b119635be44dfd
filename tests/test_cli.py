"""The `factory-sim round` command as a user runs it."""

import json
import subprocess
import sys

import pytest

from factory_sim.cli import main


def run(*args):
    return subprocess.run([sys.executable, "-m", "factory_sim.cli", *args], capture_output=True,
                          text=True, timeout=120)


def test_round_all_prints_a_table_with_the_thesis_times():
    """The command itself, in a process of its own, as a user runs it; the other tests run it
    in this process (the `cli` fixture)."""
    p = run("round", "all")
    assert p.returncode == 0
    assert "2:00.57" in p.stdout and "3:48.80" in p.stdout and "2:58.00" in p.stdout
    assert [line.split()[0] for line in p.stdout.splitlines()[1:4]] == ["1", "2", "3"]


def test_round_3_json_events_and_plot(cli, tmp_path):
    png, events = tmp_path / "r3.png", tmp_path / "r3.jsonl"
    p = cli("round", "3", "--boxes", "RGBB", "--agvs", "2", "--start", "ne", "--rules", "2022",
            "--json", "--plot", str(png), "--events", str(events))
    assert p.returncode == 0, p.stderr
    result = json.loads(p.stdout)
    assert result["score"] == result["max_score"] == 7 and result["boxes"] == "RGBB"
    lines = events.read_text().splitlines()
    assert len(lines) == result["events"]
    assert all(json.loads(line)["round"] == 3 for line in lines)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(("args", "needle"), [
    (["round", "4"], "'4' is not a round"),
    (["round", "3", "--boxes", "RGX"], "--boxes"),
    (["round", "3", "--agvs", "0"], "--agvs"),
    (["round", "3", "--frobnicate"], "--frobnicate"),
    (["round", "3", "--layout", "no/such/file.yaml"], "no/such/file.yaml"),
    (["round", "3", "--machine-delay", "uniform:9,1"], "--machine-delay"),
    (["round", "all", "--boxes", "BBBB"], "--boxes"),
    ([], "command"),
])
def test_bad_input_gives_one_line_and_exit_2(cli, args, needle):
    p = cli(*args)
    assert p.returncode == 2
    assert p.stdout == ""
    assert p.stderr.count("\n") == 1 and needle in p.stderr
    assert "Traceback" not in p.stderr


def test_a_hostile_layout_is_refused_in_one_line(tmp_path, capsys):
    bomb = tmp_path / "bomb.yaml"
    levels = ['a: &a ["x","x","x","x","x","x","x","x","x","x"]']
    levels += [f"{c}: &{c} [*{p},*{p},*{p},*{p},*{p},*{p},*{p},*{p},*{p},*{p}]"
               for p, c in zip("abcdefgh", "bcdefghi", strict=True)]
    bomb.write_text("\n".join(levels) + "\n")
    assert main(["round", "1", "--layout", str(bomb)]) == 2
    err = capsys.readouterr().err
    assert "bomb.yaml" in err and err.count("\n") == 1


def test_a_layout_typo_names_file_line_and_suggestion(tmp_path, capsys):
    from factory_sim.config.shipped import shipped_path
    text = shipped_path("layouts", "robot_at_factory_lite.yaml").read_text()
    bad = tmp_path / "typo.yaml"
    bad.write_text(text.replace("dock_standoff_m:", "dock_standof_m:"))
    line = next(i for i, t in enumerate(bad.read_text().splitlines(), 1)
                if t.startswith("dock_standof_m"))
    assert main(["round", "1", "--layout", str(bad)]) == 2
    err = capsys.readouterr().err
    assert f"typo.yaml:{line}:" in err and "dock_standoff_m" in err


def test_shift_reports_throughput_and_writes_a_plot(cli, tmp_path):
    png = tmp_path / "shift.png"
    p = cli("shift", "--agvs", "4", "--hours", "0.5", "--json", "--plot", str(png))
    assert p.returncode == 0, p.stderr
    result = json.loads(p.stdout)
    assert result["delivered"] > 0 and len(result["utilisation"]) == 4
    assert result["collisions"] == 0 and result["deadlocks"] == 0
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_thesis_times_only_beside_rounds_on_the_thesis_field(cli):
    p = cli("round", "3", "--layout", "layouts/factory_grid.yaml", "--robot",
            "robots/factory_agv.yaml")
    assert p.returncode == 0, p.stderr
    assert "Thesis best" not in p.stdout and "2:58.00" not in p.stdout


def test_one_agv_is_one_agv(cli):
    p = cli("shift", "--agvs", "1", "--hours", "0.1")
    assert p.returncode == 0 and p.stdout.startswith("1 AGV, ")


def test_shift_refuses_a_negative_length(cli):
    p = cli("shift", "--hours", "-1")
    assert p.returncode == 2 and "--hours" in p.stderr and "Traceback" not in p.stderr


@pytest.mark.slow
def test_round_animation_is_a_gif_with_a_frame_per_second(cli, tmp_path):
    gif = tmp_path / "r1.gif"
    p = cli("round", "1", "--agvs", "3", "--animate", str(gif))
    assert p.returncode == 0, p.stderr
    from PIL import Image
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames > 50


@pytest.mark.parametrize(("args", "needle"), [
    (["round", "1", "--seed", "-1"], "--seed"),
    (["round", "3", "--plot", "r.txt"], "must end in .png"),
    (["round", "3", "--animate", "r.png"], "must end in .gif"),
    (["round", "3", "--agvs", "100000"], "--agvs"),
    (["shift", "--hours", "inf"], "--hours"),
    (["round", "1", "--robot", "robots/thesis_amr.yaml"], "this is an AMR"),
    (["round", "1", "--layout", "layouts/thesis_planning_1.yaml"], "this is a scenario map"),
    (["plan", "--layout", "layouts/robot_at_factory_lite.yaml"], "this is a floor layout"),
    (["round", "3", "--layout", "layouts/factory_grid.yaml", "--robot", "robots/factory_agv.yaml",
      "--routes", "tables"], "back_off_m: 0.5 m"),
    (["export-routes", "--layout", "layouts/factory_grid.yaml", "--robot",
      "robots/factory_agv.yaml"], "back_off_m: 0.5 m"),
])
def test_mistakes_users_make_are_one_line(cli, args, needle):
    p = cli(*args)
    assert p.returncode == 2 and needle in p.stderr
    assert p.stderr.count("\n") == 1 and "Traceback" not in p.stderr


def test_an_events_path_that_is_a_folder_leaves_nothing_behind(cli, tmp_path):
    p = cli("round", "1", "--events", str(tmp_path))
    assert p.returncode == 2 and "is a directory" in p.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_yaml_exponent_without_a_dot_is_explained(tmp_path, capsys):
    robot = tmp_path / "agv.yaml"
    robot.write_text("name: x\nlength_m: 1e-1\n")
    assert main(["round", "1", "--robot", str(robot)]) == 2
    assert "with a dot" in capsys.readouterr().err
