"""The primitive action space (mp_gym.envs.spaces): a Dict action decoded into the primitive and
its typed parameters, without an env."""

import numpy as np
import pytest

from mp_gym.asm.model import State
from mp_gym.envs.spaces import (
    MAX_TILT_DEG,
    MAX_YAW_DEG,
    WORKSPACE_HIGH,
    WORKSPACE_LOW,
    action_state,
    box_entry,
    decode_action,
    primitive_action_space,
    real_array,
    to_normalised,
    to_world,
    yaw_to_normalised,
)
from mp_gym.geometry import tilted_approach
from mp_gym.vocabulary import Movement, Preshape, Primitive

SPACE = primitive_action_space()


def test_a_move_decodes_into_its_declared_parameters():
    action = {
        "primitive": 0,
        "position": np.array([-1.0, 1.0, 0.0], np.float32),
        "yaw": np.array([0.5], np.float32),
        "movement": 1,
        "preshape": 4,
    }
    primitive, params = decode_action(action, SPACE)
    assert primitive is Primitive.MOVE
    (target,) = params["path"]
    expected = (WORKSPACE_LOW[0], WORKSPACE_HIGH[1], (WORKSPACE_LOW[2] + WORKSPACE_HIGH[2]) / 2)
    np.testing.assert_allclose(target.xyz, expected)
    assert params["yaw"] == pytest.approx(0.5 * MAX_YAW_DEG)
    assert params["movement"] is Movement.GUARDED and params["hand_shape"] is Preshape.HOOK
    assert "approach" not in params  # no tilt: the primitive's default (top-down)


def test_a_tilt_becomes_the_approach_direction_and_other_primitives_ignore_what_they_lack():
    _, params = decode_action({"primitive": 1, "tilt": np.array([0.5, -1.0])}, SPACE)
    tilt = (0.5 * MAX_TILT_DEG, -1.0 * MAX_TILT_DEG)
    assert params["approach"] == tilted_approach(*tilt)
    assert params["approach"][2] < 0  # still pointing down
    primitive, params = decode_action({"primitive": 5, "position": [1.0, 1.0, 1.0]}, SPACE)
    assert primitive is Primitive.GRASP and "path" not in params and "yaw" not in params
    assert params["hand_shape"] is Preshape.OPEN  # omitted: the first choice


def test_out_of_range_entries_are_clipped_and_bad_ones_named():
    _, params = decode_action({"primitive": 0, "yaw": [7.0], "position": [9, -9, 9]}, SPACE)
    assert params["yaw"] == MAX_YAW_DEG
    corner = (WORKSPACE_HIGH[0], WORKSPACE_LOW[1], WORKSPACE_HIGH[2])
    np.testing.assert_allclose(params["path"][0].xyz, corner)
    with pytest.raises(ValueError, match=r"action\['yaw'\]"):
        decode_action({"primitive": 0, "yaw": [np.nan]}, SPACE)
    with pytest.raises(ValueError, match="unknown"):
        decode_action({"primitive": 0, "roll": [0.0]}, SPACE)
    with pytest.raises(ValueError, match="expected a dict"):
        decode_action(np.zeros(3), SPACE)


def test_decoding_on_floats_is_the_array_functions_bitwise():
    """decode_action reads the Box entries as floats: the same numbers, to the bit, as
    to_world(box_entry(...)) and box_entry(...) x the degree range, for float32, float64 and
    list entries, out-of-range ones, signed zeros and omitted ones."""
    rng = np.random.default_rng(5)
    for i in range(400):
        action = {"primitive": i % 5}
        for key, n in (("position", 3), ("yaw", 1), ("tilt", 2)):
            kind = i % 5
            value = rng.uniform(-1.5, 1.5, n)
            if kind == 1:
                value = value.astype(np.float32)
            elif kind == 2:
                value = value.tolist()
            elif kind == 3:
                value = -np.zeros(n)
            if kind != 4 or key != "yaw":
                action[key] = value
        _, params = decode_action(action, SPACE)
        world = to_world(box_entry(action, "position", (3,), SPACE))
        assert np.array(params["path"][0].xyz).tobytes() == world.tobytes()
        if "yaw" in params:
            yaw = float(box_entry(action, "yaw", (1,), SPACE)[0]) * MAX_YAW_DEG
            assert repr(params["yaw"]) == repr(yaw)
        tilt = box_entry(action, "tilt", (2,), SPACE) * MAX_TILT_DEG
        if np.any(tilt != 0.0) and i % 5 != 4:  # slide has no approach
            assert params["approach"] == tilted_approach(float(tilt[0]), float(tilt[1]))
        else:
            assert "approach" not in params


def test_action_state_is_an_asm_state_of_the_primitive():
    primitive, params = decode_action({"primitive": 6}, SPACE)
    state = action_state(primitive, params)
    assert isinstance(state, State)
    assert (state.name, state.type, dict(state.params)) == ("action", "release", params)


def test_real_array_accepts_real_numbers_and_refuses_the_rest():
    out = real_array([1, 2, 3], (3,), "x", SPACE)
    assert out.dtype == np.float64 and out.tolist() == [1.0, 2.0, 3.0]
    for bad, why in (
        ([1.0, 2.0], "shape"),
        ([True, False, True], "real numbers"),
        (["1", "2", "3"], "real numbers"),
        ([1.0, np.inf, 0.0], "finite"),
        ([[1.0], 2.0, 3.0], "real numbers"),  # ragged
    ):
        with pytest.raises(ValueError, match=why):
            real_array(bad, (3,), "x", SPACE)


def test_normalised_positions_and_yaws_invert_the_decoding():
    world = np.array([0.1, -0.05, 0.2])
    np.testing.assert_allclose(to_world(to_normalised(world)), world, atol=1e-6)
    for yaw in (-90.0, -12.5, 0.0, 33.0, 90.0):
        _, params = decode_action({"primitive": 0, "yaw": [yaw_to_normalised(yaw)]}, SPACE)
        assert params["yaw"] == pytest.approx(yaw)
    assert yaw_to_normalised(135.0) == 1.0 and yaw_to_normalised(-400.0) == -1.0
