"""Learners send garbage: NaN, inf, wrong shapes and dtypes raise a ValueError naming the expected
space before anything reaches MuJoCo; out-of-range values are clipped as documented; infeasible
parameters end the primitive with a failure event, never an exception."""

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import mp_gym
from mp_gym.rollout import run_asm
from mp_gym.wrappers import FlattenPrimitiveAction

F32 = np.float32


def physics_state(env) -> np.ndarray:
    model, data = env.unwrapped.model, env.unwrapped.data
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    return np.concatenate([state, data.ctrl])


@pytest.fixture(scope="module", params=["Tombatossals", "Melfa"])
def env(request):
    env = gym.make(f"GraspRobustness-{request.param}-v0")
    env.reset(seed=0)
    yield env
    env.close()


BAD_DICT_ACTIONS = {
    "nan position": {"primitive": 0, "position": np.array([np.nan, 0, 0], F32)},
    "inf position": {"primitive": 0, "position": [0.0, np.inf, 0.0]},
    "-inf yaw": {"primitive": 0, "yaw": np.array([-np.inf], F32)},
    "nan tilt": {"primitive": 0, "tilt": [np.nan, 0.0]},
    "nan primitive": {"primitive": np.nan},
    "inf movement": {"primitive": 0, "movement": np.inf},
    "position too short": {"primitive": 0, "position": [0.1, 0.2]},
    "position too long": {"primitive": 0, "position": np.zeros(4, F32)},
    "position 2-D": {"primitive": 0, "position": np.zeros((1, 3), F32)},
    "yaw as a scalar": {"primitive": 0, "yaw": 0.5},
    "ragged position": {"primitive": 0, "position": [[0.1], 0.2, 0.3]},
    "position of strings": {"primitive": 0, "position": ["0.1", "0.2", "0.3"]},
    "position of bools": {"primitive": 0, "position": [True, False, True]},
    "complex position": {"primitive": 0, "position": np.array([1j, 0, 0])},
    "object position": {"primitive": 0, "position": np.array([None, 1, 2], dtype=object)},
    "datetime position": {"primitive": 0, "position": np.zeros(3, "datetime64[D]")},
    "None position": {"primitive": 0, "position": None},
    "complex primitive": {"primitive": 1 + 2j},
    "string primitive": {"primitive": "grasp"},
    "bool primitive": {"primitive": True},
    "fractional primitive": {"primitive": 2.5},
    "two primitives": {"primitive": np.array([1, 2])},
    "huge int primitive": {"primitive": 10**30},
    "unknown key": {"primitive": 0, "primitve": 1},
    "unknown keys of mixed types": {1: 2, "x": 3},
    "not a mapping": [0, 0.1, 0.2, 0.3],
    "None": None,
}


@pytest.mark.parametrize("name", sorted(BAD_DICT_ACTIONS))
def test_bad_dict_actions_raise_before_mujoco(env, name, monkeypatch):
    before = physics_state(env)

    def no_physics(*_):
        raise AssertionError("a bad action reached mujoco.mj_step")

    monkeypatch.setattr(mujoco, "mj_step", no_physics)
    with pytest.raises(ValueError, match=r"action") as info:
        env.step(BAD_DICT_ACTIONS[name])
    assert "Dict(" in str(info.value) or "valid:" in str(info.value), str(info.value)
    np.testing.assert_array_equal(physics_state(env), before)


BAD_FLAT_ACTIONS = {
    "short": np.zeros(5, F32),
    "long": np.zeros(22, F32),
    "2-D": np.zeros((1, 21), F32),
    "nan": np.full(21, np.nan, F32),
    "one inf": np.concatenate([np.zeros(20, F32), [np.inf]]),
    "strings": ["0.1"] * 21,
    "bools": np.zeros(21, bool),
    "complex": np.zeros(21, complex),
    "dict": {"primitive": 0},
    "None": None,
}


@pytest.mark.parametrize("name", sorted(BAD_FLAT_ACTIONS))
def test_bad_flat_actions_raise_naming_the_box(env, name):
    flat = FlattenPrimitiveAction(env)
    before = physics_state(env)
    with pytest.raises(ValueError, match=r"Box\(-1\.0, 1\.0, \(21,\), float32\)"):
        flat.step(BAD_FLAT_ACTIONS[name])
    np.testing.assert_array_equal(physics_state(env), before)


def _same_step(env_id, a, b):
    """Two fresh envs with the same seed: stepping ``a`` in one and ``b`` in the other gives
    bitwise the same observation, reward and event."""
    one, two = gym.make(env_id), gym.make(env_id)
    one.reset(seed=4)
    two.reset(seed=4)
    out_a, out_b = one.step(a), two.step(b)
    np.testing.assert_array_equal(out_a[0], out_b[0])
    assert out_a[1] == out_b[1] and out_a[4]["event"] == out_b[4]["event"]
    assert np.all(np.isfinite(out_a[0]))
    one.close()
    two.close()
    return out_a


def test_out_of_range_box_values_are_clipped_to_the_bounds():
    far = {"primitive": 0, "position": np.array([5.0, -7.0, 1e30]), "yaw": [3.0], "movement": 0}
    clipped = {"primitive": 0, "position": np.array([1.0, -1.0, 1.0], F32), "yaw": [1.0]}
    _same_step("GraspRobustness-Melfa-v0", far, {**clipped, "movement": 0})


def test_out_of_range_discrete_values_are_clipped_and_whole_floats_accepted():
    obs, reward, *_, info = _same_step(
        "GraspRobustness-Melfa-v0", {"primitive": 99, "movement": -4}, {"primitive": 6.0}
    )
    assert info["primitive"] == "release"
    one = gym.make("GraspRobustness-Melfa-v0").unwrapped
    one.reset(seed=0)
    primitive, params = mp_gym.envs.spaces.decode_action(
        {"primitive": np.int8(-3), "movement": np.uint64(2), "preshape": 7.0}, one.action_space
    )
    assert primitive.value == "move" and params["movement"].value == "constrained"
    assert params["hand_shape"].value == "hook"


def test_infeasible_targets_end_the_primitive_with_a_failure_event(env):
    """Targets in the table: a collision, a stall, a timeout (or fingers dragged over the table
    and lifted off it: grasp_lost), reported as the step's event, then the env goes on."""
    env.reset(seed=0)
    for position, tilt in [((1, 1, -1), (1, 1)), ((-1, -1, -1), (-1, 1))]:
        action = {
            "primitive": 0,
            "position": np.array(position, F32),
            "tilt": np.array(tilt, F32),
            "movement": 2,
        }
        obs, reward, terminated, truncated, info = env.step(action)
        assert info["event"] in ("hardware_failure", "timeout", "grasp_lost"), info  # no success
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
    obs, reward, *_, info = env.step({"primitive": 0, "position": np.zeros(3, F32)})
    assert np.all(np.isfinite(obs))


UNREACHABLE = """<statemachine name="far">
  <state name="go" type="move"><path><position>2 2 2</position></path>
    <movement>free</movement></state>
  <state name="ok" type="success"/><state name="no" type="failure"/>
  <transition origin="go" destination="ok"><success/></transition>
</statemachine>"""


@pytest.mark.parametrize("embodiment", ["tombatossals", "melfa"])
def test_an_unreachable_asm_target_is_a_failure_event_not_an_exception(embodiment):
    trace = run_asm(UNREACHABLE, embodiment)
    assert trace.outcome == "failure" and trace.final_state == "no"
    step = trace.steps[0]
    assert step.event == "hardware_failure" and "unreachable" in step.detail
