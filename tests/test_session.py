"""Sessions (:mod:`mp_gym.session`): a robot at its home keyframe in a compiled world, and the one
reset back to it that the envs and ``run_asm`` share."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mp_gym.seeding import POSE_JITTER
from mp_gym.session import make_session
from mp_gym.world import ObjectPlacement


@pytest.fixture(scope="module")
def session():
    with pytest.MonkeyPatch.context() as patch:  # MPGYM_PERTURB would move the can off its pose
        patch.delenv("MPGYM_PERTURB", raising=False)
        return make_session("melfa", objects=[ObjectPlacement("can", (0.05, 0.0))], seed=0)


def _home_qpos(session) -> np.ndarray:
    key = mujoco.mj_name2id(session.model, mujoco.mjtObj.mjOBJ_KEY, session.robot.spec.home_key)
    return session.model.key_qpos[key].copy()


def test_a_new_session_stands_at_the_home_keyframe_with_its_objects(session):
    assert np.array_equal(session.data.qpos, _home_qpos(session))
    assert set(session.info.objects) == {"can"}
    assert session.factory().embodiment == "melfa"


def test_going_home_undoes_an_episode_and_the_reset_ends_with_derived_quantities(session):
    session.data.qpos[:3] += 0.1
    session.data.qvel[:] = 1.0
    session.data.time = 3.0
    session.go_home()
    assert np.array_equal(session.data.qpos, _home_qpos(session))
    assert not session.data.qvel.any() and session.data.time == 0.0

    session.info.set_object_pose(session.data, "can", (0.1, -0.05, 0.06))
    session.finish_reset()
    pos, _ = session.info.object_pose(session.data, "can")
    assert np.allclose(pos, (0.1, -0.05, 0.06))
    # derived quantities are up to date: the body sits where qpos says
    body = session.info.object("can").body_id
    assert np.allclose(session.data.xpos[body], pos)


def test_a_perturbed_reset_moves_the_objects_by_at_most_the_jitter(session):
    session.go_home()
    before, _ = session.info.object_pose(session.data, "can")
    session.go_home()
    session.finish_reset(perturb_rng=np.random.default_rng(7))
    after, _ = session.info.object_pose(session.data, "can")
    moved = after - before
    assert 0 < np.abs(moved[:2]).max() <= POSE_JITTER and moved[2] == 0
