"""Box emptying (Sec. 5.2) in the BoxEmpty env: a short run of the experiment returns its JSON
schema, success means every object at rest in the tray, the tray holds the box's objects side by
side within reach, and the objects' contacts hold up to the hand's presses. The strategies' tests
are in tests/test_strategies.py, the segmentation's in tests/test_perception.py."""

import gymnasium as gym
import mujoco
import numpy as np

import mp_gym  # noqa: F401  (registers the environments)
from mp_gym.experiments import box_empty


def test_short_run_returns_the_schema():
    specs = box_empty.trial_specs(1, 0, objects=1, strategies=("vision",))
    results = [box_empty.run_trial(s) for s in specs]
    summary = box_empty.summarize(results, 0)
    assert set(summary) >= {"strategies", "seed", "paper", "headline"}
    vision = summary["strategies"]["vision"]
    assert set(vision) == {
        "runs",
        "emptied",
        "removed",
        "delivered",
        "delivered_fraction",
        "delivered_fraction_ci95",
        "mean_attempts_per_object",
        "mean_attempts_per_object_ci95",
        "attempts_by_remaining",
        "attempts_by_remaining_ci95",
        "per_seed",
    }
    assert vision["runs"] == 1 and vision["emptied"] in (0, 1)
    assert 0 <= vision["delivered"] <= vision["removed"] <= 1
    for mean_std in vision["attempts_by_remaining"].values():
        assert len(mean_std) == 2 and np.isfinite(mean_std).all()


def _rest(env, name: str, xy) -> None:
    """Set ``name`` down at ``xy`` (test setup, as a reset writes poses) and let it settle."""
    u = env.unwrapped
    pos, quat = u.world.object_pose(u.data, name)
    u.world.set_object_pose(u.data, name, (*xy, pos[2]), quat)
    mujoco.mj_forward(u.model, u.data)


def test_success_is_every_object_at_rest_in_the_tray_not_an_empty_box():
    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("can", "sponge"))
    env.reset(seed=0)
    u = env.unwrapped
    tray = u.world.tray
    _rest(env, "can", tray.centre[:2])
    _rest(env, "sponge", (0.45, 0.30))  # out of the box, on the table
    _, _, terminated, _, info = env.step({"primitive": 6})  # a release: nothing held
    assert terminated and info["in_box"] == 0
    assert not info["is_success"] and u.resting_in_tray() == ["can"]
    _rest(env, "sponge", tray.centre[:2] + (0.12, 0.0))
    _, reward, terminated, _, info = env.step({"primitive": 6})
    assert terminated and info["is_success"] and reward > 0.9  # +1 for the sponge
    env.close()


def test_the_trays_places_lie_inside_it_side_by_side_and_within_the_workspace():
    from mp_gym.envs.spaces import WORKSPACE_HIGH, WORKSPACE_LOW
    from mp_gym.strategies import tray_places
    from mp_gym.strategies.footprint import HAND_HALF_SPAN

    env = gym.make("BoxEmpty-Tombatossals-v0")
    env.reset(seed=0)
    tray = env.unwrapped.world.tray
    places = np.array(tray_places(tray))
    assert len(places) >= 5  # a box's 5 objects, each at a place of its own
    assert np.all(places >= WORKSPACE_LOW[:2]) and np.all(places <= WORKSPACE_HIGH[:2])
    # each place holds an object up to 0.22 m long along y inside the lips
    assert np.all(places[:, 1] - 0.11 >= tray.lower[1]) and np.all(
        places[:, 1] + 0.11 <= tray.upper[1]
    )
    # the open fingers at one place stay clear of a 6 cm object at the next
    gaps = np.diff(np.sort(places[:, 0]))
    assert gaps.min() >= HAND_HALF_SPAN + 0.03
    assert places[:, 0].min() - 0.03 >= tray.lower[0] and places[:, 0].max() + 0.03 <= tray.upper[0]
    env.close()


def test_a_pressed_marker_does_not_sink_through_the_box_bottom():
    """The 15 g marker's contacts are as stiff as the fingers': pressed onto the box bottom at
    40 N (a fingertip's landing press), it sinks less than 2 mm into it. With MuJoCo's default
    contact softness, the light thin cylinder went through the 10 mm bottom and stayed under
    it, in the box for ever (a blind-exploration run ended so)."""
    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("marker",))
    env.reset(seed=0)
    u = env.unwrapped
    name = u._object_names()[0]
    info = u.world.object(name)
    floor = u.world.box.lower[2]
    u.world.set_object_pose(u.data, name, (0.0, -0.09, floor + 0.009))
    mujoco.mj_forward(u.model, u.data)
    u.data.xfrc_applied[info.body_id, 2] = -40.0
    for _ in range(500):
        mujoco.mj_step(u.model, u.data)
    centre = u.world.object_pose(u.data, name)[0][2]
    assert floor + 0.009 - centre < 0.002, centre
    env.close()


def test_an_object_turning_in_place_rests_and_one_whose_centre_moves_does_not():
    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("marker", "sponge"))
    env.reset(seed=0)
    u = env.unwrapped
    adr = u.world.object("marker").qvel_adr
    u.data.qvel[adr : adr + 6] = (0, 0, 0, 0.0, 0.0, 0.3)  # spinning slowly about z
    assert u.world.at_rest(u.data, "marker")
    u.data.qvel[adr : adr + 3] = (0.0, 0.02, 0.0)  # its centre at 2 cm/s
    assert not u.world.at_rest(u.data, "marker")
    env.close()


def test_a_ball_rolling_in_the_tray_comes_to_rest_there():
    # rolling resistance (condim 6): with condim 3 a ball set rolling rolls until a lip stops it
    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("ball", "sponge"))
    env.reset(seed=0)
    u = env.unwrapped
    tray = u.world.tray
    _rest(env, "ball", (tray.centre[0] - 0.15, tray.centre[1]))
    adr = u.world.object("ball").qvel_adr
    u.data.qvel[adr : adr + 6] = (0.15, 0.0, 0.0, 0.0, 5.0, 0.0)  # rolling along +x
    settled_in = u.settle(max_time=8.0)
    assert settled_in < 8.0 and u.world.at_rest(u.data, "ball")
    assert u.in_tray() == ["ball"] and u.resting_in_tray() == ["ball"]
    env.close()


def test_the_loss_record_tells_an_object_standing_in_the_tray_from_a_lifted_one():
    from mp_gym.strategies.loop import LossRecord

    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("bottle", "sponge"))
    env.reset(seed=0)
    u = env.unwrapped
    tray = u.world.tray
    record = LossRecord(env)
    assert record.places() == {"bottle": "box", "sponge": "box"}
    _rest(env, "bottle", tray.centre[:2])  # standing upright: its centre 0.11 m up
    _rest(env, "sponge", (0.45, 0.30))
    assert record.places() == {"bottle": "tray", "sponge": "table"}
    pos, quat = u.world.object_pose(u.data, "bottle")
    u.world.set_object_pose(u.data, "bottle", (*pos[:2], 0.30), quat)
    mujoco.mj_forward(u.model, u.data)
    # still and clear of the robot above the rim: as if stacked on another object
    assert record.places()["bottle"] == "tray"
    u.data.qvel[u.world.object("bottle").qvel_adr + 2] = -0.5  # on its way down
    assert record.places()["bottle"] == "lifted"
    env.close()


def test_a_loss_is_an_object_at_rest_outside_not_one_passing_over_a_rim():
    from mp_gym.strategies.loop import LossRecord

    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("ball", "sponge"))
    env.reset(seed=0)
    u = env.unwrapped
    tray = u.world.tray
    record = LossRecord(env)
    release = {"primitive": 6}
    ball = u.world.object("ball").qvel_adr
    _rest(env, "ball", (tray.lower[0] - 0.01, tray.centre[1]))  # over the tray's rim
    u.data.qvel[ball] = 0.3  # on its way in
    _rest(env, "sponge", (0.45, 0.30))  # at rest on the table
    record(release, {})
    assert record.places() == {"ball": "table", "sponge": "table"}
    assert [loss["object"] for loss in record.lost] == ["sponge"]
    assert record.lost[0] == {"object": "sponge", "during": "release", "from": "box", "to": "table"}
    _rest(env, "ball", tray.centre[:2])  # it arrived
    record(release, {})
    assert record.finish() == record.lost and len(record.lost) == 1
    # one still moving on the table when the run ends is lost where it is then
    _rest(env, "ball", (0.45, 0.0))
    u.data.qvel[ball] = 0.3
    record(release, {})
    assert len(record.lost) == 1
    assert record.finish()[-1] == {
        "object": "ball",
        "during": "release",
        "from": "tray",
        "to": "table",
    }
    env.close()


def test_the_loss_record_sees_which_objects_touch_the_robot():
    from mp_gym.strategies.loop import LossRecord

    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("bottle", "sponge"))
    env.reset(seed=0)
    u = env.unwrapped
    record = LossRecord(env)
    assert record.touching_robot() == set()
    pad = u.robot.hand.pad_centres()["f1"]
    _, quat = u.world.object_pose(u.data, "sponge")
    u.world.set_object_pose(u.data, "sponge", pad, quat)  # overlapping a fingertip
    mujoco.mj_forward(u.model, u.data)
    assert record.touching_robot() == {"sponge"}
    env.close()


class _ScriptedArm:
    """An Arm whose steps return scripted events (the carry's logic without physics)."""

    def __init__(self, events):
        from mp_gym.strategies.actions import tray_places
        from mp_gym.world import Region

        self.places = tray_places(Region("tray", (-0.28, 0.04, 0.004), (0.28, 0.28, 0.03)))
        self.placed = 0
        self.steps = []
        self._events = list(events)

    def next_place(self):
        return self.places[self.placed % len(self.places)]

    def step(self, **action):
        self.steps.append(action["primitive"])
        event = self._events.pop(0)
        return {"event": event, "events": [event]}


def test_a_grasp_lost_on_the_way_ends_the_carry_and_leaves_the_place_free():
    from mp_gym.strategies.actions import PLACE, TRANSPORT
    from mp_gym.strategies.loop import carry_and_place

    arm = _ScriptedArm(["grasp_lost"])
    assert carry_and_place(arm, 30.0) == ["grasp_lost"]
    assert arm.steps == [TRANSPORT] and arm.placed == 0  # no set-down of an empty hand
    arm = _ScriptedArm(["success", "success"])
    carry_and_place(arm, 30.0)
    assert arm.steps == [TRANSPORT, PLACE] and arm.placed == 1
