"""Every registered environment: the checkers, determinism, pickling, vector envs, masks,
reward terms, bad actions."""

import copy
import pickle
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import mp_gym  # noqa: F401  (registers the envs)
from mp_gym.envs import ENV_IDS
from mp_gym.envs.spaces import to_normalised
from mp_gym.wrappers import FlattenPrimitiveAction

#: The warnings gymnasium's own MuJoCo test suite ignores (unbounded observation components).
ALLOWED = (
    "observation space maximum value is infinity",
    "observation space minimum value is -infinity",
)


def test_every_task_on_every_robot_is_registered_and_reachable_by_module_prefix():
    from mp_gym import embodiments

    robots = [embodiments.env_name(n) for n in embodiments.names()]
    assert robots[:2] == ["Tombatossals", "Melfa"]  # the built-in two, then the plugins
    assert set(ENV_IDS) == {
        f"{t}-{r}-v0" for t in ("BoxEmpty", "GraspRobustness", "PushPick") for r in robots
    }
    env = gym.make("mp_gym:GraspRobustness-Melfa-v0")
    assert env.spec.max_episode_steps == 8
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_check_env(env_id):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gym.make(env_id)
        check_env(env.unwrapped, skip_render_check=True)
    bad = [str(w.message) for w in caught if not any(a in str(w.message) for a in ALLOWED)]
    assert bad == []


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_sb3_check_env_on_the_flattened_action_has_no_warning(env_id):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_check_env(FlattenPrimitiveAction(gym.make(env_id)), warn=True)
    assert [str(w.message) for w in caught] == []


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_check_env_with_rendering_through_the_flattened_action(env_id):
    env = FlattenPrimitiveAction(gym.make(env_id, render_mode="rgb_array"))
    wrapped = "is different from the unwrapped version"  # Gymnasium's note on any wrapper
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env)  # re-makes the env from env.spec in every mode of its metadata
    bad = [
        str(w.message) for w in caught if not any(a in str(w.message) for a in (*ALLOWED, wrapped))
    ]
    assert bad == []
    remade = gym.make(env.spec)
    assert isinstance(remade, FlattenPrimitiveAction) and remade.spec.id == env_id
    remade.close()
    env.close()


def test_every_wrapper_is_remade_from_its_spec():
    from mp_gym.wrappers import DiscretePrimitiveAction, VisionProposal

    box = VisionProposal(gym.make("BoxEmpty-Melfa-v0", observation_mode="blind"), seed=4)
    discrete = DiscretePrimitiveAction(gym.make("PushPick-Melfa-v0"), position_bins=7)
    for env in (box, discrete):
        remade = gym.make(env.spec)
        assert type(remade) is type(env) and remade.spec == env.spec
        assert remade.observation_space == env.observation_space
        assert remade.action_space == env.action_space
    assert gym.make(box.spec).seed == 4


def test_human_rendering_without_a_display_is_an_exception(monkeypatch):
    monkeypatch.setattr("sys.platform", "linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(gym.error.Error, match="no display"):
        gym.make("PushPick-Melfa-v0", render_mode="human").render()
    env = gym.make("PushPick-Melfa-v0", render_mode="rgb_array")
    assert env.metadata["render_modes"] == ["rgb_array"]  # what check_env re-makes it in


def _random_actions(env, n, seed):
    space = env.action_space
    space.seed(seed)
    return [space.sample() for _ in range(n)]


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_two_instances_are_deterministic_and_rewards_sum(env_id):
    a, b = gym.make(env_id), gym.make(env_id)
    obs_a, _ = a.reset(seed=3)
    obs_b, _ = b.reset(seed=3)
    np.testing.assert_array_equal(obs_a, obs_b)
    for action in _random_actions(a, 3, seed=7):
        out_a, out_b = a.step(action), b.step(action)
        np.testing.assert_array_equal(out_a[0], out_b[0])
        assert out_a[1:4] == out_b[1:4]
        assert out_a[4]["event"] == out_b[4]["event"]
        assert out_a[1] == pytest.approx(sum(out_a[4]["reward_terms"].values()))
        assert np.all(np.isfinite(out_a[0]))


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_pickled_and_deep_copied_mid_episode_an_env_continues_bitwise(env_id):
    env = gym.make(env_id).unwrapped
    env.reset(seed=5)
    actions = _random_actions(env, 6, seed=2)
    for action in actions[:3]:
        env.step(action)
    copies = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
    for action in actions[3:]:
        obs, reward, term, trunc, info = env.step(action)
        for clone in copies:
            c_obs, c_reward, c_term, c_trunc, c_info = clone.step(action)
            np.testing.assert_array_equal(obs, c_obs)
            assert (reward, term, trunc) == (c_reward, c_term, c_trunc)
            assert info["physics_steps"] == c_info["physics_steps"]
            assert info["trace"] == c_info["trace"] and info["event"] == c_info["event"]
    for clone in copies:
        np.testing.assert_array_equal(env.data.qpos, clone.data.qpos)
        np.testing.assert_array_equal(env.data.ctrl, clone.data.ctrl)


def test_async_vector_env():
    envs = gym.make_vec("GraspRobustness-Melfa-v0", num_envs=2, vectorization_mode="async")
    try:
        obs, _ = envs.reset(seed=0)
        assert obs.shape[0] == 2
        actions = {k: np.stack([v, v]) for k, v in envs.single_action_space.sample().items()}
        obs, reward, term, trunc, info = envs.step(actions)
        assert obs.shape[0] == 2 and reward.shape == (2,)
    finally:
        envs.close()


def test_a_vector_env_steps_one_env_whose_primitive_is_not_translatable():
    """Melfa cannot slide: that env's step runs no physics, the other's a move. Gymnasium merges
    each info key across the envs, so ``info["trace"]`` is a dict with the same keys in both
    (it was None for the untranslated one, and the merge failed when that env came first)."""
    envs = gym.make_vec("GraspRobustness-Melfa-v0", num_envs=2, vectorization_mode="sync")
    try:
        envs.reset(seed=0)
        action = {k: np.zeros(s.shape, s.dtype) for k, s in envs.action_space.items()}
        action["position"][:, 2] = 0.5
        for order in ([4, 0], [0, 4]):  # slide first, then move first
            action["primitive"] = np.array(order)
            _, _, _, _, info = envs.step(action)
            slide = order.index(4)
            assert info["event"][slide] == "hardware_failure"
            assert info["trace"]["physics_steps"][slide] == 0
            assert "slide" in info["trace"]["detail"][slide]
            assert info["trace"]["physics_steps"][1 - slide] > 0
    finally:
        envs.close()
    env = gym.make("GraspRobustness-Melfa-v0")
    env.reset(seed=0)
    _, _, _, _, moved = env.step({"primitive": 0, "position": np.array([0.0, 0.0, 0.5])})
    _, _, _, _, refused = env.step({"primitive": 4})
    assert refused["trace"].keys() == moved["trace"].keys()
    for key, value in moved["trace"].items():
        if value is not None and refused["trace"][key] is not None:
            assert type(refused["trace"][key]) is type(value), key


def test_action_masks_and_unsupported_primitive():
    env = gym.make("BoxEmpty-Melfa-v0")
    env.reset(seed=0)
    mask = env.unwrapped.action_masks()
    assert mask.tolist() == [True, True, True, True, False, True, True]  # no slide
    obs, reward, term, trunc, info = env.step({"primitive": 4})
    assert info["event"] == "hardware_failure" and "slide" in info["detail"]
    assert info["physics_steps"] == 0 and np.all(np.isfinite(obs))
    assert FlattenPrimitiveAction(env).action_masks().tolist() == mask.tolist()


def test_bad_actions_raise_value_errors_naming_the_space():
    env = gym.make("GraspRobustness-Tombatossals-v0")
    env.reset(seed=0)
    for bad in (
        {"primitive": 0, "position": [np.nan, 0, 0]},
        {"primitive": 0, "position": [1]},
        {"primitive": "x"},
        {"primitve": 1},
        [1, 2, 3],
    ):
        with pytest.raises(ValueError, match="action"):
            env.step(bad)
    flat = FlattenPrimitiveAction(env)
    with pytest.raises(ValueError, match="Box"):
        flat.step(np.zeros(5, np.float32))
    with pytest.raises(ValueError, match="finite"):
        flat.step(np.full(21, np.inf, np.float32))
    # out of range is clipped, not an error
    obs, *_ = env.step({"primitive": 0, "position": np.array([5.0, -5.0, 9.0]), "movement": 0})
    assert np.all(np.isfinite(obs))


def test_scripted_grasp_succeeds_on_both_robots():
    for robot in ("Tombatossals", "Melfa"):
        env = gym.make(f"GraspRobustness-{robot}-v0")
        _, info = env.reset(seed=1)
        target = np.array(info["approach"]["position"])
        steps = [
            {"primitive": 0, "position": to_normalised(target), "movement": 0, "preshape": 2},
            {"primitive": 5, "preshape": 2},
            {"primitive": 1, "position": to_normalised(target + [0, 0, 0.15]), "movement": 1},
        ]
        for action in steps:
            obs, reward, terminated, truncated, info = env.step(action)
        assert terminated and info["is_success"] and reward > 0.9, (robot, info)


#: Primitives of a random-action episode: BoxEmpty's 150 (83-312 s a robot on a 2 GHz Xeon) add no
#: kind of action the first 40 do not have.
RANDOM_EPISODE_STEPS = 40


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_a_random_action_episode_runs_to_its_end(env_id):
    limit = gym.spec(env_id).max_episode_steps
    env = gym.make(env_id, max_episode_steps=min(limit, RANDOM_EPISODE_STEPS))
    env.action_space.seed(11)
    obs, info = env.reset(seed=11)
    events, steps = set(), 0
    while True:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        steps += 1
        events.add(info["event"])
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        if terminated or truncated:
            break
    assert steps <= env.spec.max_episode_steps
    assert events <= {"success", "grasp_stable", "grasp_lost", "timeout", "hardware_failure"}
    env.close()


@pytest.mark.parametrize("env_id", ["BoxEmpty-Tombatossals-v0", "BoxEmpty-Melfa-v0"])
def test_box_emptying_lets_resting_objects_sleep_and_never_the_robot(env_id):
    import mujoco

    from mp_gym.errors import ParameterError

    sleep_flag = int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    env = gym.make(env_id).unwrapped
    assert env.sleep and env.model.opt.enableflags & sleep_flag
    env.reset(seed=0)
    for _ in range(env.robot.ticks(1.0)):  # the robot holds still for a second
        env.plant.step()
    m, d = env.model, env.data
    trees = [m.body_treeid[env.world.objects[n].body_id] for n in env.world.objects]
    assert any(d.tree_asleep[t] >= 0 for t in trees)  # an object at rest in the box sleeps
    joint = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, env.robot.spec.arm_joints[0])
    arm_body = m.jnt_bodyid[joint]  # the actuated robot is never put to sleep
    assert m.tree_sleep_policy[m.body_treeid[arm_body]] in (
        int(mujoco.mjtSleepPolicy.mjSLEEP_NEVER),
        int(mujoco.mjtSleepPolicy.mjSLEEP_AUTO_NEVER),
    )
    assert d.tree_asleep[m.body_treeid[arm_body]] < 0
    for off in (gym.make("GraspRobustness-Tombatossals-v0"), gym.make(env_id, sleep=False)):
        assert not off.unwrapped.sleep and not off.unwrapped.model.opt.enableflags & sleep_flag
    with pytest.raises(ParameterError, match="sleep = 'yes'"):
        gym.make(env_id, sleep="yes")


def test_grasp_retries_reach_the_robust_grasp_and_default_to_its_own():
    from mp_gym.controllers.robust_grasp import RobustGrasp
    from mp_gym.errors import ParameterError

    def retries(env_id, **kwargs):
        env = gym.make(env_id, **kwargs).unwrapped
        env.reset(seed=0)
        built = []
        original = env.factory._grasp

        def grab(s):
            built.append(original(s))
            return built[-1]

        env.factory._grasp = grab  # late-bound: the table calls self._grasp
        env.step({"primitive": 5, "preshape": 2})
        assert isinstance(built[0], RobustGrasp)
        return built[0].max_retries

    default = RobustGrasp.__init__.__kwdefaults__["max_retries"]
    for env_id in ("BoxEmpty-Tombatossals-v0", "GraspRobustness-Tombatossals-v0"):
        assert retries(env_id) == default
    assert retries("BoxEmpty-Tombatossals-v0", grasp_retries=1) == 1
    assert retries("PushPick-Tombatossals-v0", grasp_retries=0) == 0
    with pytest.raises(ParameterError, match="melfa factory has no such option"):
        gym.make("BoxEmpty-Melfa-v0", grasp_retries=2)
    for bad in (-1, 1.5, True, "2"):
        with pytest.raises(ParameterError, match="whole number >= 0"):
            gym.make("BoxEmpty-Tombatossals-v0", grasp_retries=bad)


@pytest.mark.parametrize(
    ("env_id", "kwargs", "message"),
    [
        ("GraspRobustness-Melfa-v0", {"approach_error": (0.05,)}, "approach_error = (0.05,)"),
        ("GraspRobustness-Melfa-v0", {"approach_error": 0.05}, "expected None or (metres"),
        ("GraspRobustness-Melfa-v0", {"approach_error": (-1, 15)}, "approach_error[0] = -1"),
        ("GraspRobustness-Melfa-v0", {"approach_error": (0.05, "x")}, "degrees per axis >= 0"),
        ("GraspRobustness-Melfa-v0", {"approach_height": float("nan")}, "approach_height = nan"),
        ("GraspRobustness-Melfa-v0", {"lift_height": -1}, "lift_height = -1: expected metres > 0"),
        ("GraspRobustness-Melfa-v0", {"primitive_cost": float("nan")}, "primitive_cost = nan"),
        ("GraspRobustness-Melfa-v0", {"primitive_cost": "a"}, "primitive_cost = 'a'"),
        ("GraspRobustness-Melfa-v0", {"object": 5}, "unknown object 5: expected one of"),
        ("GraspRobustness-Melfa-v0", {"embodiment": None}, "unknown embodiment None"),
        ("GraspRobustness-Melfa-v0", {"control_period": "a"}, "control period must be positive"),
        ("GraspRobustness-Melfa-v0", {"width": 0}, "width = 0: expected 1 to 16384 pixels"),
        ("GraspRobustness-Melfa-v0", {"width": 64.5}, "width = 64.5: expected a whole number"),
        ("GraspRobustness-Melfa-v0", {"height": 10**6}, "height = 1000000"),
        ("PushPick-Melfa-v0", {"clear_distance": 0}, "clear_distance = 0: expected metres > 0"),
        ("PushPick-Melfa-v0", {"approach_error": (0.05, -3)}, "approach_error[1] = -3"),
        ("BoxEmpty-Melfa-v0", {"objects": "can"}, "objects = 'can': expected a list"),
        ("BoxEmpty-Melfa-v0", {"objects": []}, "at least one object"),
        ("BoxEmpty-Melfa-v0", {"object_seed": -1}, "object_seed = -1: expected a whole number"),
        ("BoxEmpty-Melfa-v0", {"object_seed": "a"}, "object_seed = 'a'"),
        ("BoxEmpty-Melfa-v0", {"clearance": -0.5}, "clearance = -0.5"),
    ],
)
def test_bad_constructor_arguments_are_refused_at_make_naming_what_is_right(
    env_id, kwargs, message
):
    """Each is refused by ``gym.make`` itself, before a model is compiled or a reset drawn (they
    were accepted and failed at reset, gave NaN observations or rewards, or raised TypeErrors
    that named nothing)."""
    from mp_gym.errors import MpGymError

    with pytest.raises(MpGymError, match=re.escape(message)):
        gym.make(env_id, **kwargs)


def test_constructor_arguments_of_other_types_that_mean_the_same_are_taken():
    env = gym.make("GraspRobustness-Melfa-v0", approach_error=np.array([0.05, 15])).unwrapped
    assert env.approach_error == (0.05, 15.0)
    box = gym.make("BoxEmpty-Melfa-v0", objects=np.array(["can", "mug"]), object_seed=np.int64(3))
    assert box.unwrapped.object_kinds == ("can", "mug")
    assert all(type(name) is str for name in box.unwrapped.object_kinds)
