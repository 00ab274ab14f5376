"""The robust grasp on thin and low objects: the marker lying on the table (18 mm x 130 mm,
15 g) and a grasping pad's edge landing on a can's top."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mp_gym  # noqa: F401  (registers the environments)
from mp_gym.envs.spaces import MAX_YAW_DEG, tilt_to_normalised, to_normalised
from mp_gym.experiments import grasp_robustness

MARKER = grasp_robustness._objects().index("marker")
FIRST_TRY = ["preshape", "reorient", "alignment", "sliding_grasp", "force_adaptation", "heft"]


def _run(env, target, approach=None, hook=None):
    """Move to ``target`` (with the estimate's tilt and roll if given), grasp with the robust
    grasp (``hook`` called with it once built), lift 18 cm; returns (success, the grasp)."""
    u = env.unwrapped
    built = {}
    grasp_builder = u.factory._grasp

    def capture(state):
        built["controller"] = grasp_builder(state)
        if hook is not None:
            hook(built["controller"])
        return built["controller"]

    u.factory._grasp = capture
    move = {"primitive": 0, "position": to_normalised(target), "movement": 0, "preshape": 2}
    lift = {"primitive": 1, "movement": 1}
    if approach is not None:
        tilt = tilt_to_normalised(approach["direction"])
        yaw = np.array([approach["yaw"] / MAX_YAW_DEG])
        move.update(tilt=tilt, yaw=yaw)
        lift.update(tilt=tilt, yaw=yaw)
    env.step(move)
    env.step({"primitive": 5, "preshape": 2})
    lift["position"] = to_normalised(u.robot.arm.tcp_pose()[0] + [0.0, 0.0, 0.18])
    *_, info = env.step(lift)
    return bool(info["is_success"]), built["controller"]


def _marker_trial(trial: int, hook=None):
    """The experiment's robust trial ``trial`` on the marker (no approach error)."""
    env = gym.make("GraspRobustness-Tombatossals-v0", object="marker", grasp_controller="robust")
    try:
        _, info = env.reset(seed=MARKER * 1000 + trial)
        approach = info["approach"]
        return _run(env, np.asarray(approach["position"], dtype=float), approach, hook)
    finally:
        env.close()


#: The marker trials the two tests below read: a rate over these, never one contact rollout.
TRIALS = 20


#: one worker runs the marker's trials once (pytest-xdist's loadgroup)
pytestmark = pytest.mark.xdist_group("test_grasp_thin")


@pytest.fixture(scope="module")
def marker_trials():
    """The experiment's first ``TRIALS`` robust marker trials, each with its grasp, success and
    the wrench's F_z and the tcp height when the grasp first landed (``_close``), began to close
    (``_start_closing``) and checked its fingers (``_check_fingers``)."""
    out = []
    for trial in range(TRIALS):
        seen = {}

        def hook(grasp, seen=seen):
            def wrap(name):
                method = getattr(grasp, name)

                def watched(*args):
                    if name not in seen:  # the wrench last read (no new, noisy reading)
                        seen[name] = (grasp.force.value[2], grasp.robot.arm.tcp_pose()[0][2])
                    return method(*args)

                setattr(grasp, name, watched)

            for name in ("_close", "_start_closing", "_check_fingers"):
                wrap(name)

        ok, grasp = _marker_trial(trial, hook)
        out.append((ok, grasp, seen))
    return out


def test_the_marker_is_grasped_at_the_first_sliding_grasp(marker_trials):
    # the sliding grasp used to miss the marker (the light round marker squirted out from under
    # fingertips that rose over its top while the fingers closed); now nearly every trial closes
    # on it at the first sliding grasp and passes the heft, and most hold it through the 18 cm
    # lift that follows. Measured over trials 0-19 with MPGYM_PERTURB unset, 1, 2, 3: first
    # sliding grasp 18, 19, 19, 18 of 20; held after the lift 15, 18, 17, 18 of 20.
    first = [grasp.phase_log == FIRST_TRY for _, grasp, _ in marker_trials]
    held = [ok for ok, _, _ in marker_trials]
    logs = [grasp.phase_log for _, grasp, _ in marker_trials]
    assert sum(first) >= 14, (sum(first), logs)
    assert sum(held) >= 11, (sum(held), logs)


def test_closing_from_the_table_eases_the_landing_off_and_follows_the_fingertips_down(
    marker_trials,
):
    drops = []
    for _, grasp, seen in marker_trials:
        assert grasp._on_support  # every fingertip landed on the table first
        landing_fz, _ = seen["_close"]
        closing_fz, closing_z = seen["_start_closing"]
        _, closed_z = seen["_check_fingers"]
        # the landing pressed the tips onto the table with tens of N (measured -19 N or
        # harder); the fingers began to close only once that was eased off to the light
        # preload (within the band around it)
        assert landing_fz < -15.0, landing_fz
        assert closing_fz + grasp.support_preload > -grasp.force_z_threshold, closing_fz
        # while they closed, the tcp went down, by at most max_follow (and the band's own
        # 2 cm/s descent, a few ticks of it, where the tips were off the table)
        drop = closing_z - closed_z
        assert 0.0 < drop < grasp.max_follow + 0.006, drop
        drops.append(drop)
    # ... following the fingertips: the mean drop per 20 trials was 3.05-3.22 mm (MPGYM_PERTURB
    # unset, 1, 2, 3; sd 0.4 mm), and 2.45-2.55 mm with the follow switched off (max_follow=0)
    assert np.mean(drops) > 0.0028, drops


def test_a_grasping_pad_standing_on_the_can_top_recentres_instead_of_closing():
    # seed 4, 2 cm off the can's axis along the opposition: the thumb's inner pad lands on the
    # can's rim and the wrist feels it push back along the approach (about 22 N for 24 N on the
    # pad). Closing there left the thumb on the top and the fingers closing over it (missed);
    # the robust grasp re-centres over the contact and grasps the can around its body.
    env = gym.make("GraspRobustness-Tombatossals-v0", object="can", grasp_controller="robust")
    try:
        env.reset(seed=4)
        u = env.unwrapped
        centre, _ = u.world.object_pose(u.data, "can")
        rot = u.robot.arm.tcp_pose()[1]
        target = np.array([centre[0], centre[1], 0.12 + u.approach_height]) - 0.02 * rot[:, 0]
        ok, grasp = _run(env, target)
    finally:
        env.close()
    assert ok, grasp.phase_log
    assert grasp.phase_log[:4] == ["preshape", "reorient", "alignment", "recentre"]
    assert grasp.phase_log[-3:] == ["sliding_grasp", "force_adaptation", "heft"]
