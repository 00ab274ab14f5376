"""baselines/grasp_timing.py: its what-ifs are checked, applied to the grasps it watches only,
and its phase clock accounts for the grasp state's simulated time."""

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import mp_gym  # noqa: F401  (registers the envs)
from mp_gym.controllers.robust_grasp import RobustGrasp
from mp_gym.embodiments import tombatossals
from mp_gym.envs.spaces import MAX_YAW_DEG, tilt_to_normalised, to_normalised

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "baselines"))
import grasp_timing


def test_a_what_if_names_a_tuning_of_the_grasp_or_a_speed_of_the_hand():
    sets = grasp_timing.parse_sets(
        ["grasp.REPOSITION_SPEED=0.2", "grasp.release_time=0.75", "hand.closing_speed=1.5"]
    )
    assert sets == {
        "grasp": {"REPOSITION_SPEED": 0.2, "release_time": 0.75},
        "hand": {"closing_speed": 1.5},
    }
    for bad, named in [
        ("grasp.REPOSITON_SPEED=0.2", "no tuning 'REPOSITON_SPEED'"),
        ("hand.spread=1", "closing_speed, open_speed"),
        ("grasp.release_time=fast", "not a number"),
        ("arm.speed=1", "grasp.NAME=VALUE"),
    ]:
        with pytest.raises(ValueError, match=named):
            grasp_timing.parse_sets([bad])


def test_the_budget_counterfactual_caps_each_grasp_and_counts_only_what_held_by_then():
    rows = [
        {"seconds": 4.0, "held": True},
        {"seconds": 20.0, "held": True},
        {"seconds": 24.0, "held": False},
    ]
    assert grasp_timing._per_held(rows, 24) == pytest.approx(48.0 / 2)
    assert grasp_timing._per_held(rows, 12) == pytest.approx((4.0 + 12.0 + 12.0) / 1)
    assert grasp_timing._per_held(rows, 3) is None  # nothing held by then


@pytest.mark.parametrize(
    ("argv", "named"), [(["--set", "x"], "--set"), (["--runs", "0"], "--runs")]
)
def test_a_bad_argument_is_a_usage_error_not_a_traceback(capsys, argv, named):
    with pytest.raises(SystemExit) as stop:
        grasp_timing.main(argv)
    assert stop.value.code == 2
    assert named in capsys.readouterr().err


def test_its_phase_clock_is_the_grasp_state_clock_and_the_what_if_stays_in_the_recorder():
    env = gym.make("GraspRobustness-Tombatossals-v0", object="mug", approach_error=(0.05, 15))
    _, info = env.reset(seed=1)
    approach = info["approach"]
    env.step(
        {
            "primitive": 0,
            "position": to_normalised(np.asarray(approach["position"])),
            "movement": 0,
            "preshape": 2,
            "tilt": tilt_to_normalised(approach["direction"]),
            "yaw": np.array([approach["yaw"] / MAX_YAW_DEG]),
        }
    )
    what_if = grasp_timing.parse_sets(["grasp.REPOSITION_SPEED=0.25"])
    with grasp_timing.Recorder(what_if) as recorder:
        *_, info = env.step({"primitive": 5, "preshape": 2})
        built = [g["controller"] for g in recorder.grasps]
    rows = recorder.close()
    env.close()
    assert len(rows) == 1 and built[0].REPOSITION_SPEED == 0.25
    assert RobustGrasp.REPOSITION_SPEED != 0.25  # the class keeps its tuning
    assert tombatossals.Factory._grasp is recorder._original  # unwrapped on the way out
    # the grasp state ran until its controller ended: its simulated time is the phases' (a
    # transition fires on the tick the controller completes; one tick of slack)
    state_s = info["physics_steps"] * env.unwrapped.model.opt.timestep
    period = env.unwrapped.robot.control_period
    assert state_s - period - 1e-9 <= rows[0]["seconds"] <= state_s + 1e-9
    assert rows[0]["phases"]["preshape"] > 0 and rows[0]["phases"]["alignment"] > 0
    assert isinstance(rows[0]["held"], bool)
