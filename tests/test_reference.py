"""The observation reference (docs/observations.md, mp_gym.reference) matches the real spaces."""

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import mp_gym  # noqa: F401  (registers the envs)
from mp_gym import embodiments, reference
from mp_gym.envs import ENV_IDS

ROOT = Path(__file__).resolve().parents[1]


def test_the_committed_reference_is_the_generated_one():
    committed = (ROOT / "docs" / "observations.md").read_text()
    assert committed == reference.markdown(), (
        "docs/observations.md is stale: .venv/bin/python -m mp_gym.reference > docs/observations.md"
    )


def _slices(entries):
    out, i = {}, 0
    for e in entries:
        out[e.name] = slice(i, i + e.size)
        i += e.size
    return out, i


@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.parametrize("mode", ["state", "blind", "depth"])
def test_each_entry_is_where_the_reference_says(env_id, mode):
    robot = gym.spec(env_id).kwargs["embodiment"]
    if mode == "depth" and "depth_camera" not in embodiments.module(robot).SPEC.capabilities:
        pytest.skip(f"{robot} has no depth camera")
    env = gym.make(env_id, observation_mode=mode)
    obs, _ = env.reset(seed=1)
    u = env.unwrapped
    at, n = _slices(u.observation_entries())
    flat = obs["proprio"] if mode == "depth" else obs
    assert flat.shape == (n,)
    pos, rot = u.robot.arm.tcp_pose()
    np.testing.assert_allclose(flat[at["tcp_position"]], pos)
    np.testing.assert_allclose(flat[at["hand_z_axis"]], rot[:, 2])
    np.testing.assert_allclose(flat[at["arm_joints"]], u.robot.arm.joint_positions())
    assert flat[at["last_event"]][-1] == 1.0  # none after a reset
    assert flat[at["time"]][0] == u.data.time
    if "approach_position" in at:  # GraspRobustness: the perceived approach
        np.testing.assert_allclose(flat[at["approach_position"]], u.approach["position"])
        assert flat[at["approach_yaw"]][0] == u.approach["yaw"]
    objects = [k for k in at if k.startswith("object.")]
    assert bool(objects) == (mode == "state")
    for name in u._object_names() if mode == "state" else ():
        true_pos, true_quat = u.world.object_pose(u.data, name)
        np.testing.assert_allclose(flat[at[f"object.{name}.position"]], true_pos)
        np.testing.assert_allclose(flat[at[f"object.{name}.quaternion"]], true_quat)
    env.close()
