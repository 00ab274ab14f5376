"""baselines/robot_layer_bound.py: the replay of the robot layer runs the episode's own
trajectory, leaves the robot as it was, and refuses what it cannot run with a usage error."""

import json
import sys
from pathlib import Path

import gymnasium as gym
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "baselines"))
import robot_layer_bound

from mp_gym.robot.robot import Robot


def test_the_replay_runs_the_same_trajectory_and_bounds_the_layer(tmp_path, capsys):
    out = tmp_path / "bound.json"
    assert (
        robot_layer_bound.main(["GraspRobustness-Melfa-v0", "--episodes", "1", "--json", str(out)])
        == 0
    )
    r = json.loads(out.read_text())["envs"]["GraspRobustness-Melfa-v0"]
    # a replay that drifted from the recorded ticks would end elsewhere: the bound is then void
    assert r["same_trajectories"] is True
    assert r["python_us_per_tick"] > 0.0 and r["replay_us"] > 0.0
    # the layer is what the replay saved plus its own bookkeeping; a share, not a timed bound:
    # one episode's timings on a busy machine can make it negative
    layer = r["python_us_per_tick"] - r["replayed_us_per_tick"] + r["replay_us"]
    assert r["robot_layer_us_per_tick"] == pytest.approx(layer, abs=0.03)
    assert r["robot_layer_share"] == pytest.approx(layer / r["python_us_per_tick"], abs=0.002)
    assert "same trajectories: yes" in capsys.readouterr().out


def test_the_robot_class_is_left_as_it_was():
    robot_layer_bound.bound("GraspRobustness-Melfa-v0", 1)
    env = gym.make("GraspRobustness-Melfa-v0")
    assert "step" not in vars(env.unwrapped.robot)
    assert type(env.unwrapped.robot).step is Robot.step
    env.close()


@pytest.mark.parametrize(
    ("argv", "named"),
    [(["GraspRobustness-Melfa-v0", "--episodes", "0"], "--episodes"), (["Grasp-Melfa"], "env ID")],
)
def test_a_bad_argument_is_a_usage_error_not_a_traceback(capsys, argv, named):
    with pytest.raises(SystemExit) as exit_info:
        robot_layer_bound.main(argv)
    assert exit_info.value.code == 2
    assert named in capsys.readouterr().err
