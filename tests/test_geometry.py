"""The one roll convention (mp_gym.geometry): a planner's counter-clockwise roll seen from above
and the env's yaw about the downward approach axis."""

import numpy as np
import pytest

from mp_gym.controllers.base import _cross, hand_rotation
from mp_gym.geometry import env_yaw_deg, roll_ccw_deg, tilted_approach, wrap_roll_deg

ANGLES = (-179.0, -90.0, -60.0, -0.5, 0.0, 12.25, 30.0, 89.9, 90.0, 135.0, 270.0)


def test_roll_and_env_yaw_round_trip():
    for angle in ANGLES:
        assert roll_ccw_deg(env_yaw_deg(angle)) == angle
        assert env_yaw_deg(roll_ccw_deg(angle)) == angle


def test_a_roll_of_30_degrees_is_the_env_yaw_of_minus_30():
    assert env_yaw_deg(30.0) == -30.0 and roll_ccw_deg(-30.0) == 30.0


@pytest.mark.parametrize("roll", [30.0, -60.0, 0.0, 89.0])
def test_the_env_yaw_of_a_roll_turns_the_top_down_hand_to_that_roll(roll):
    """The controllers' hand frame at the env's yaw: its x (the opposition axis) lies at the roll
    counter-clockwise from world x, seen from above."""
    x = hand_rotation((0.0, 0.0, -1.0), env_yaw_deg(roll), np.eye(3))[:, 0]
    assert np.degrees(np.arctan2(x[1], x[0])) == pytest.approx(roll)


def test_the_hand_frame_cross_product_is_numpys_bitwise():
    """hand_rotation's own cross product: np.cross's products and differences, to the bit."""
    rng = np.random.default_rng(3)
    for a, b in rng.normal(size=(2000, 2, 3)) * np.array([[1.0], [1e-3]]):
        assert _cross(a, b).tobytes() == np.cross(a, b).tobytes()
    assert _cross([0.0, 0.0, -1.0], [0.0, 1.0, 0.0]).tolist() == [1.0, -0.0, -0.0]


@pytest.mark.parametrize("approach", [None, (0.0, 0.0, -1.0), (0.3, -0.2, -0.9), (1.0, 0.0, 0.0)])
@pytest.mark.parametrize("yaw", [None, -30.0, 75.0])
def test_the_hand_frame_is_a_rotation_pointing_along_the_approach(approach, yaw):
    current = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    rot = hand_rotation(approach, yaw, current)
    np.testing.assert_allclose(rot.T @ rot, np.eye(3), atol=1e-12)
    assert np.linalg.det(rot) == pytest.approx(1.0)
    z = np.asarray(approach if approach is not None else (0.0, 0.0, -1.0))
    np.testing.assert_allclose(rot[:, 2], z / np.linalg.norm(z), atol=1e-12)


def test_wrap_roll_keeps_the_axis_and_lands_in_minus_90_to_90():
    for angle in (*ANGLES, -90.0 - 1e-9, 1e6 + 0.3):
        wrapped = wrap_roll_deg(angle)
        assert -90.0 <= wrapped < 90.0, (angle, wrapped)
        turns = (angle - wrapped) / 180.0
        assert turns == pytest.approx(round(turns), abs=1e-9)  # the same axis
        assert wrap_roll_deg(wrapped) == wrapped
    assert wrap_roll_deg(90.0) == -90.0 and wrap_roll_deg(135.0) == -45.0


def test_tilted_approach_turns_the_top_down_direction():
    assert tilted_approach(0.0, 0.0) == (0.0, 0.0, -1.0)
    x_tilted = tilted_approach(30.0, 0.0)
    assert x_tilted == pytest.approx((0.0, 0.5, -np.sqrt(3) / 2))
    for tilt in ((30.0, 0.0), (0.0, -20.0), (12.0, 25.0)):
        assert np.linalg.norm(tilted_approach(*tilt)) == pytest.approx(1.0)
    assert tilted_approach(0.0, 30.0)[0] == pytest.approx(-0.5)  # about y: towards -x
