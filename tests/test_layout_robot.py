"""A layout names the AGV it is drawn for: rounds and shifts drive it unless told another, and a
robot that does not fit says which one does."""

import pytest

from factory_sim.cli import main
from factory_sim.competition import run_round
from factory_sim.config import ConfigError
from factory_sim.config.shipped import agv_for_layout, load_agv, load_layout, shipped_path
from factory_sim.shift import run_shift


@pytest.mark.parametrize(("layout", "robot"), [("factory_grid.yaml", "factory_agv.yaml"),
                                               ("robot_at_factory_lite.yaml", "raf_lite_agv.yaml")])
def test_a_round_without_a_robot_drives_the_layouts_own(layout, robot):
    other = {"factory_agv.yaml": "raf_lite_agv.yaml",
             "raf_lite_agv.yaml": "factory_agv.yaml"}[robot]
    for seed in range(3):
        own = run_round(1, layout=layout, seed=seed).to_dict()
        assert own == run_round(1, layout=layout, robot=robot, seed=seed).to_dict()
        if layout == "factory_grid.yaml":    # the kit robot fits the grid's lanes, but slowly
            slow = run_round(1, layout=layout, robot=other, seed=seed).to_dict()
            assert slow != own and sum(slow["distance_m"]) < sum(own["distance_m"])


def test_a_shift_without_a_robot_drives_the_layouts_own():
    kit = run_shift(2, 0.1, 0, layout="robot_at_factory_lite.yaml").to_dict()
    assert kit == run_shift(2, 0.1, 0, layout="robot_at_factory_lite.yaml",
                            robot="raf_lite_agv.yaml").to_dict()
    assert kit["delivered"] > 0


def test_a_robot_beside_the_layout_is_found_before_a_shipped_one(tmp_path):
    layout = tmp_path / "field.yaml"
    text = shipped_path("layouts", "robot_at_factory_lite.yaml").read_text()
    layout.write_text(text.replace("robot: raf_lite_agv.yaml", "robot: slow_kit.yaml"))
    kit = shipped_path("robots", "raf_lite_agv.yaml").read_text()
    (tmp_path / "slow_kit.yaml").write_text(kit.replace("line_speed_mps: 0.2",
                                                        "line_speed_mps: 0.1"))
    cfg, source = load_layout(layout)
    assert agv_for_layout(cfg, source).line_speed_mps == 0.1
    assert agv_for_layout(cfg, source, "raf_lite_agv.yaml") == load_agv("raf_lite_agv.yaml")
    (tmp_path / "slow_kit.yaml").unlink()
    with pytest.raises(ConfigError, match=r"field\.yaml: robot: 'slow_kit\.yaml' is neither"):
        agv_for_layout(cfg, source)


def test_a_robot_too_big_for_the_field_is_told_the_fields_own(capsys):
    assert main(["shift", "--layout", "robot_at_factory_lite.yaml", "--robot",
                 "factory_agv.yaml", "--hours", "0.1"]) == 2
    err = capsys.readouterr().err
    assert "back_off_m 0.5 m" in err and "use its own AGV, raf_lite_agv.yaml" in err
    assert err.count("\n") == 1


def test_a_layout_without_a_robot_says_what_would_fit(tmp_path, capsys):
    layout = tmp_path / "field.yaml"
    text = shipped_path("layouts", "robot_at_factory_lite.yaml").read_text()
    layout.write_text(text.replace("robot: raf_lite_agv.yaml", ""))
    assert main(["shift", "--layout", str(layout), "--hours", "0.1"]) == 2
    err = capsys.readouterr().err
    assert "use a robot with a shorter back_off_m" in err and err.count("\n") == 1
