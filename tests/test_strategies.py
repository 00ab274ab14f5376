"""Box-emptying strategies (mp_gym.strategies): the vision and blind strategies' choices, the hand
footprint they read, and the pick and place loop's attempts and slides in the BoxEmpty env."""

from types import SimpleNamespace

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from test_perception import BOX, slab

import mp_gym  # noqa: F401  (registers the environments)
from mp_gym.perception import HeightMap, box_segments, point_cloud
from mp_gym.strategies import (
    TRANSIT_Z,
    Approach,
    Arm,
    BlindExploration,
    Outcome,
    RandomBlind,
    Vision,
    attempt,
    empty_box,
    slide,
)
from mp_gym.strategies.footprint import (
    FINGER_REACH,
    HAND_HALF_SPAN,
    HAND_HALF_WIDTH,
    SLIDE_STOP,
    WALL_CLEARANCE,
    WALL_DRAG,
    clear_of_walls,
    fingers_clear,
    open_hand_bounds,
    slide_off_walls,
    wall_drag,
)


def test_vision_does_not_repeat_a_failed_grasp():
    """After a grasp that did not lift, the same object is approached differently: turned 90
    degrees where its length fits between the pads, else moved along its length."""
    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("juice_box",))
    env.reset(seed=0)
    arm = Arm(env)
    vision = Vision(np.random.default_rng(0))
    first = vision.next_approach(arm)
    (segment,) = vision.last_segments
    assert segment.length < 0.086  # 64 mm long (its sides seen too): it fits turned
    vision.feedback(first, Outcome(touched=True, lifted=False))
    turned = vision.next_approach(arm)
    assert abs(((turned.yaw - first.yaw) % 180.0) - 90.0) < 10.0  # each view's noise: a few deg
    vision.feedback(turned, Outcome(touched=True, lifted=False))
    moved = vision.next_approach(arm)
    assert min((moved.yaw - first.yaw) % 180.0, (first.yaw - moved.yaw) % 180.0) < 10.0
    shift = np.hypot(moved.position[0] - first.position[0], moved.position[1] - first.position[1])
    assert shift > 0.01
    env.close()


def test_vision_prefers_a_segment_the_open_hand_fits():
    """A long object lying along a wall, too close to it for the open fingers on its near side,
    is left for later while another object can be grasped clear of the walls; alone, it is
    dragged off the wall (the palm cannot reach its top)."""
    box = BOX
    by_wall = slab((0.105, -0.09), (0.009, 0.06), 0.03)  # 18 mm x 12 cm, 16 mm from the wall
    centre = slab((-0.03, -0.09), (0.03, 0.02), 0.05)
    (segment,) = box_segments(by_wall, box)
    assert clear_of_walls(segment, box)[1] is False
    for seed in range(12):
        approach = Vision(np.random.default_rng(seed)).choose(np.vstack([by_wall, centre]), box)
        x, y, _ = approach.position
        assert np.hypot(x + 0.03, y + 0.09) < 0.02, (seed, approach)
        a = np.radians(approach.yaw)
        for sign in (1, -1):  # both finger sides' outer faces inside the walls
            tip = np.array([x, y]) + sign * HAND_HALF_SPAN * np.array([np.cos(a), np.sin(a)])
            assert box.contains((*tip, 0.05), xy_only=True)
    alone = Vision(np.random.default_rng(0)).choose(by_wall, box)
    assert alone.mode == "slide" and alone.yaw == 0.0, alone
    assert np.isclose(alone.slide_to[0] - alone.position[0], -WALL_DRAG)  # off the +x wall


def test_closing_on_the_empty_bottom_is_not_touching_an_object():
    """A bottom sweep where no object lies: the fingers curl onto the bottom and stop there,
    which is no object (the blind exploration ends only when its probes touch nothing)."""
    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("can",))
    env.reset(seed=0)
    u = env.unwrapped
    can = u.world.object_pose(u.data, u._object_names()[0])[0]
    x = -0.05 if can[0] > 0 else 0.05  # the other half of the box
    arm = Arm(env)
    arm.move((x, -0.09, TRANSIT_Z), 0.0)
    z = arm.descend_until_contact((x, -0.09), u.world.box.lower[2], 0.0)
    assert z is not None and z < u.world.box.lower[2] + FINGER_REACH + 0.012  # the bottom
    outcome = attempt(arm, Approach((x, -0.09, z), 0.0, mode="here", always_counts=False))
    assert not outcome.touched and not outcome.lifted
    assert u.in_box()  # the can is still there
    env.close()


def test_vision_feels_for_what_the_camera_cannot_see():
    """A marker lying against the wall nearest the head camera is hidden behind that wall: the
    cloud shows no segment, and the vision strategy feels the box before calling it empty."""
    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("marker",))
    env.reset(seed=0)
    u = env.unwrapped
    info = u.world.object(u._object_names()[0])
    box = u.world.box
    lying = [box.lower[0] + 0.013, -0.09, box.lower[2] + 0.0095, np.sqrt(0.5), 0, 0, np.sqrt(0.5)]
    u.data.qpos[info.qpos_adr : info.qpos_adr + 7] = lying  # along the -x wall, 13 mm from it
    u.data.qvel[info.qvel_adr : info.qvel_adr + 6] = 0.0
    mujoco.mj_forward(u.model, u.data)
    for _ in range(250):
        mujoco.mj_step(u.model, u.data)
    arm = Arm(env)
    arm.view()
    assert box_segments(point_cloud(u.robot), box) == []  # the wall hides it
    approach = Vision(np.random.default_rng(0), feel_hidden=False).next_approach(arm)
    assert approach is None  # the camera alone would call the box empty
    approach = Vision(np.random.default_rng(0)).next_approach(arm)
    # the probes find it (or push it, rolling, into the camera's view)
    marker = u.world.object_pose(u.data, info.name)[0]
    assert approach is not None, "the box was called empty with the marker in it"
    # over the 13 cm marker (its centre, or an end the probe touched)
    assert np.hypot(*(np.asarray(approach.position[:2]) - marker[:2])) < 0.1
    env.close()


def test_hand_footprint_constants_cover_the_model():
    """The strategies' wall checks read the open hand's footprint from constants: they must
    cover every collision geom of the open hand below its base (a finger's proximal link 1 mm
    wider than the constant landed on the wall's rim at the raster's edge)."""
    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("can",))
    env.reset(seed=0)
    u = env.unwrapped
    arm = Arm(env)
    arm.move((0.0, -0.09, TRANSIT_Z), 0.0)  # open, opposition axis along world x
    m, d = u.model, u.data
    tcp = arm.tcp()
    hand = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "hand")
    extent = np.zeros(2)
    for g in range(m.ngeom):
        body = int(m.geom_bodyid[g])
        while body not in (0, hand):
            body = int(m.body_parentid[body])
        if body != hand or (m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0):
            continue
        centre, half = m.geom_aabb[g][:3], m.geom_aabb[g][3:]
        corners = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)])
        world = (corners * half + centre) @ d.geom_xmat[g].reshape(3, 3).T + d.geom_xpos[g]
        if world[:, 2].min() > tcp[2] + 0.099:  # the hand's base (10 cm up) clears the walls
            continue
        extent = np.maximum(extent, np.abs(world[:, :2] - tcp[:2]).max(axis=0))
    env.close()
    assert extent[0] <= HAND_HALF_SPAN + 1e-3 and extent[0] > HAND_HALF_SPAN - 0.005, extent
    assert extent[1] <= HAND_HALF_WIDTH + 1e-3 and extent[1] > HAND_HALF_WIDTH - 0.005, extent


def test_blind_exploration_of_an_empty_box_ends_after_one_pass():
    """Over an empty box every probe of the raster lands on the bottom and every sweep meets
    nothing: the strategy calls the box empty after one pass, without a counted attempt (probes
    at the raster's edge used to land on the wall's rim and read as objects)."""
    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("can",), max_episode_steps=10**5)
    env.reset(seed=0)
    u = env.unwrapped
    u.world.set_object_pose(u.data, u._object_names()[0], (0.5, 0.5, 0.05))  # out of the box
    mujoco.mj_forward(u.model, u.data)
    strategy = BlindExploration(np.random.default_rng(0))
    result = empty_box(env, strategy, max_attempts=20)
    env.close()
    assert result["stopped"] == "strategy_done" and result["attempts"] == 0, result
    # a probe is 3 primitives and its sweep 4: one pass, nothing retried
    assert result["primitives"] <= 7 * len(strategy._grid), result


def test_a_descend_approach_grasps_at_its_roll():
    """A bottle lying along x is grasped only across it: a top grasp that moves down to contact
    at roll 90 must descend, grasp and lift at that roll (the descent and the lift used to turn
    the hand back to roll 0, so random blind grasps all had roll 0).

    A rate over seeds (the sensor noise differs): measured 43 of 50 lifted at roll 90 (seeds
    0-19 unset, 0-9 with MPGYM_PERTURB=1, 10-19 with 2 and 3), 0 of 10 at roll 0; with the
    two-speed place descent 64 of 100 (seeds 0-59 unset, 0-19 with 1 and 7; the code before it
    74 of 100 on the same seeds, not a separable difference). At 3 of 10 a trajectory-to-
    trajectory spread of that rate fails it about once in 150 runs; roll 0 never passes."""

    def lifted(seed: int) -> bool:
        env = gym.make("BoxEmpty-Tombatossals-v0", objects=("bottle",), max_episode_steps=10**5)
        env.reset(seed=seed)
        u = env.unwrapped
        s = np.sqrt(0.5)
        bottle = u._object_names()[0]
        u.world.set_object_pose(u.data, bottle, (-0.02, -0.10, 0.038), (s, 0.0, s, 0.0))
        mujoco.mj_forward(u.model, u.data)
        arm = Arm(env)
        outcome = attempt(arm, Approach((-0.02, -0.10, TRANSIT_Z), 90.0, mode="descend"))
        env.close()
        return outcome.lifted and not u.in_box()

    wins = [lifted(seed) for seed in range(10)]
    assert sum(wins) >= 3, wins


def test_the_strategies_roll_is_the_hands_roll_seen_from_above():
    """A strategy's roll is the opposition axis's angle from world x, counter-clockwise seen
    from above (as the segments measure it); the env's yaw turns the hand about its approach
    axis, which points down. Mixing the two mirrored every grasp not at 0 or 90 degrees."""
    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("can",))
    env.reset(seed=0)
    u = env.unwrapped
    arm = Arm(env)
    for roll in (30.0, -60.0):
        arm.move((0.0, -0.09, TRANSIT_Z), roll)
        pads = u.robot.hand.pad_centres()
        axis = pads["f1"] + pads["f2"] - 2 * pads["thumb"]
        angle = np.degrees(np.arctan2(axis[1], axis[0]))
        assert abs((angle - roll + 90) % 180 - 90) < 5, (roll, angle)
    env.close()


def test_vision_grasps_a_slab_lying_at_any_yaw():
    """A speaker lying flat at 30 and 148 degrees: the segment's narrow axis gives the roll, and
    the grasp across it lifts the speaker (with the roll mirrored, both failed)."""
    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("speaker",), max_episode_steps=10**5)
    u = env.unwrapped
    for angle in (30.0, 148.0):
        env.reset(seed=0)
        half = np.radians(angle) / 2
        speaker = u._object_names()[0]
        u.world.set_object_pose(
            u.data, speaker, (0.0, -0.09, 0.0275), (np.cos(half), 0.0, 0.0, np.sin(half))
        )
        mujoco.mj_forward(u.model, u.data)
        arm = Arm(env)
        arm.view()
        approach = Vision(np.random.default_rng(0)).choose(point_cloud(u.robot), u.world.box)
        outcome = attempt(arm, approach)
        assert outcome.lifted and not u.in_box(), (angle, approach, outcome)
    env.close()


class _ProbeArm:
    """The few Arm calls the blind exploration makes, over a box whose every probe lands
    ``contact`` m above the bottom (no physics)."""

    def __init__(self, contact: float) -> None:
        box = BOX
        sensors = SimpleNamespace(tactile=dict)
        self.u = SimpleNamespace(
            world=SimpleNamespace(box=box), robot=SimpleNamespace(sensors=sensors)
        )
        self._z = box.lower[2] + FINGER_REACH + contact
        self._xy = (0.0, 0.0)

    def move(self, xyz, yaw=None, movement=0, preshape=2):
        self._xy = tuple(xyz[:2])

    def descend_until_contact(self, xy, floor_z, yaw):
        self._xy = tuple(xy)
        return self._z

    def tcp(self):
        return np.array([*self._xy, self._z])


def test_blind_exploration_says_when_it_gave_up():
    """Touches that never lead to a lift end the exploration after ``give_up`` of them, and it
    says so (the run's ``stopped`` is then ``strategy_gave_up``, not ``strategy_done``); a pass
    that touches nothing ends without giving up."""
    for contact, gave_up in ((0.03, True), (0.0, False)):
        strategy = BlindExploration(np.random.default_rng(0), give_up=10)
        arm = _ProbeArm(contact)
        for _ in range(200):
            approach = strategy.next_approach(arm)
            if approach is None:
                break
            strategy.feedback(approach, Outcome(touched=contact > 0, lifted=False))
        assert approach is None and strategy.gave_up is gave_up, (contact, strategy.gave_up)


def test_slide_off_walls_plans_a_press_the_hook_fits():
    """A slab lying flat against a wall is slid off it: pressed where the hook's footprint keeps
    clear of the wall's rim and still lies on the slab, moved so far that its grasp fits; a
    slab clear of the walls is not slid, nor is a marker too close to press."""
    box = BOX
    (speaker,) = box_segments(slab((0.04, -0.162), (0.07, 0.027), 0.045), box)
    assert clear_of_walls(speaker, box)[1] is False
    (press, target, roll) = slide_off_walls(speaker, box)
    assert roll == 0.0  # the hand's long side along the -y wall
    assert press[1] - HAND_HALF_WIDTH - WALL_CLEARANCE >= box.lower[1] - 1e-9
    assert press[1] <= -0.162 + 0.027 - 0.005 + 1e-9  # on the slab
    moved = type(speaker)(
        speaker.centroid + np.array([*np.subtract(target, press), 0.0]),
        speaker.top,
        speaker.yaw,
        speaker.width,
        speaker.count,
        speaker.length,
    )
    assert clear_of_walls(moved, box)[1] is True
    (centred,) = box_segments(slab((0.0, -0.09), (0.07, 0.027), 0.045), box)
    assert slide_off_walls(centred, box) is None
    (marker,) = box_segments(slab((0.0, -0.176), (0.065, 0.009), 0.028), box)
    assert slide_off_walls(marker, box) is None


def test_the_slide_moves_a_slab_off_the_wall(speaker_at_wall):
    """The slide primitive with the hook on a speaker lying flat against the -y wall moves it
    off the wall (contact friction, the palm pressing within the force band), and the vision
    strategy then grasps it where it could not before."""
    env, _, _ = speaker_at_wall
    u = env.unwrapped
    name = u._object_names()[0]
    box = u.world.box
    before = u.world.object_pose(u.data, name)[0]
    arm = Arm(env)
    vision = Vision(np.random.default_rng(0))
    approach = vision.next_approach(arm)
    assert approach.mode == "slide", approach
    (segment,) = vision.last_segments
    assert not clear_of_walls(segment, box)[1]
    outcome = slide(arm, approach)
    after = u.world.object_pose(u.data, name)[0]
    assert outcome.touched and not outcome.lifted
    assert after[1] - before[1] > 0.03, (before, after)  # 3 cm or more off the wall
    grasp = vision.next_approach(arm)
    assert grasp.mode == "above"
    (segment,) = vision.last_segments
    assert clear_of_walls(segment, box)[1]  # its grasp now fits beside the wall


@pytest.mark.parametrize("gap", [0.025, 0.03])
def test_a_drag_that_jams_an_object_against_a_wall_stops_before_it_winds_up(gap):
    """Random blind's wall drag from the +y wall, its leading fingers pushing the 0.5 kg weight
    (lying along x, ``gap`` m from the -y wall) into that wall: the slide stops once the wrist
    feels the jam, not after pressing on (189 N on the code before) until the hook slipped and
    flung the object out of the box as it rose (random blind seed 0 runs 2 and 4)."""
    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("weight",))
    env.reset(seed=0)
    u = env.unwrapped
    box = u.world.box
    name = u._object_names()[0]
    u.world.set_object_pose(u.data, name, (0.04, box.lower[1] + gap, box.lower[2] + 0.02))
    mujoco.mj_forward(u.model, u.data)
    for _ in range(250):
        mujoco.mj_step(u.model, u.data)
    press, target, roll = wall_drag((0.04, box.upper[1] - 0.01), box)
    peak = 0.0
    step = u.robot.step

    def watched(*args, **kwargs):
        nonlocal peak
        step(*args, **kwargs)
        f = u.data.sensor("wrist_force").data
        peak = max(peak, float(np.hypot(f[0], f[1])))

    u.robot.step = watched
    outcome = slide(Arm(env), Approach((*press, 0.03), roll, mode="slide", slide_to=target))
    after = u.world.object_pose(u.data, name)[0]
    env.close()
    assert outcome.events == ["hardware_failure"], outcome  # the slide gave up: blocked
    assert peak < 60.0, peak
    assert box.contains(after, 0.0, xy_only=True), after


def test_vision_prefers_a_segment_whose_fingers_land_on_the_bottom():
    """A slab whose open fingers would land on a taller neighbour's top is left for later
    while others have free space beside them down to the bottom: the height map of the cloud
    tells where the fingers would land."""
    box = BOX
    floor = slab((0.0, -0.09), (0.13, 0.10), 0.01)
    free = slab((-0.05, -0.09), (0.015, 0.04), 0.04)  # 3 cm x 8 cm, fingers close along x
    hemmed = slab((0.05, -0.09), (0.015, 0.04), 0.04)
    neighbour = slab((0.05 + 0.06, -0.09), (0.008, 0.04), 0.07)  # where a finger goes
    cloud = np.vstack([floor, free, hemmed, neighbour])
    segments = {round(float(s.centroid[0]), 2): s for s in box_segments(cloud, box)}
    heights = HeightMap(cloud, box)
    assert fingers_clear(heights, segments[-0.05], segments[-0.05].centroid[:2], box)
    assert not fingers_clear(heights, segments[0.05], segments[0.05].centroid[:2], box)
    for seed in range(8):
        approach = Vision(np.random.default_rng(seed)).choose(cloud, box)
        assert abs(approach.position[0] - 0.05) > 0.03, (seed, approach)  # never the hemmed one
    alone = np.vstack([floor, hemmed, neighbour[neighbour[:, 1] > 10]])  # no neighbour
    (segment,) = box_segments(alone, box)
    assert fingers_clear(HeightMap(alone, box), segment, segment.centroid[:2], box)


def test_blind_exploration_slides_a_touched_object_off_the_wall():
    """An object touched so near a wall that the grasp, kept inside the walls, would land 2 cm
    or more off the contact is slid off the wall by as much (twice at most per raster spot);
    a tall one, or one the grasp reaches, is grasped where it is."""
    box = BOX
    blind = BlindExploration(np.random.default_rng(0))
    lo, hi = open_hand_bounds(box, 90.0)  # the retry turned 90 degrees: fingers towards the wall
    contact = (0.0, -0.15)  # 4 cm from the -y wall
    grasp = (0.0, float(np.clip(contact[1], lo[1], hi[1])))
    press, target, roll = blind._slide_plan(box, contact, grasp, top=0.045)
    assert roll == 0.0 and press[1] >= box.lower[1] + HAND_HALF_WIDTH + WALL_CLEARANCE - 1e-9
    assert target[1] - press[1] >= grasp[1] - contact[1] + SLIDE_STOP - 1e-9  # off the wall
    assert blind._slide_plan(box, contact, grasp, top=0.10) is None  # tall: it would tip
    assert blind._slide_plan(box, (0.0, -0.09), (0.0, -0.09), top=0.045) is None  # reached
    blind._slides[blind._here] = 2
    assert blind._slide_plan(box, contact, grasp, top=0.045) is None  # slid twice here


def test_the_open_hand_bounds_keep_the_turned_footprint_inside_the_walls():
    """At any roll, the open hand's footprint (a HAND_HALF_SPAN x HAND_HALF_WIDTH rectangle
    turned by the roll) centred anywhere in the bounds stays WALL_CLEARANCE inside the walls,
    and at a bound's edge it touches that clearance."""
    box = BOX
    corners = np.array(
        [[sx * HAND_HALF_SPAN, sy * HAND_HALF_WIDTH] for sx in (-1, 1) for sy in (-1, 1)]
    )
    for roll in (-90.0, -60.0, -45.0, -10.0, 0.0, 30.0, 45.0, 89.0):
        a = np.radians(roll)
        turned = corners @ np.array([[np.cos(a), np.sin(a)], [-np.sin(a), np.cos(a)]])
        lo, hi = open_hand_bounds(box, roll)
        inner_lo = np.asarray(box.lower[:2]) + WALL_CLEARANCE
        inner_hi = np.asarray(box.upper[:2]) - WALL_CLEARANCE
        for centre in (lo, hi, (lo + hi) / 2):
            feet = turned + centre
            assert np.all(feet >= inner_lo - 1e-9) and np.all(feet <= inner_hi + 1e-9), roll
        assert np.isclose((turned + lo).min(axis=0), inner_lo).all(), roll


def test_a_wall_drag_presses_beside_the_nearest_wall_and_moves_away_from_it():
    """The drag's hand lies across the wall nearest the point (roll 0 for the x walls, 90 for
    the y walls), as near it as the open hand fits, and moves WALL_DRAG straight away from it."""
    box = BOX
    lower, upper = np.asarray(box.lower[:2]), np.asarray(box.upper[:2])
    middle = (lower + upper) / 2
    for point, axis, sign in (
        ((upper[0] - 0.009, middle[1] - 0.02), 0, -1.0),
        ((lower[0] + 0.009, middle[1]), 0, 1.0),
        ((middle[0] + 0.03, upper[1] - 0.009), 1, -1.0),
        ((middle[0], lower[1] + 0.009), 1, 1.0),
    ):
        press, target, roll = wall_drag(point, box)
        assert roll == (0.0 if axis == 0 else 90.0)
        lo, hi = open_hand_bounds(box, roll)
        assert np.all(np.asarray(press) >= lo - 1e-9) and np.all(np.asarray(press) <= hi + 1e-9)
        edge = hi if sign < 0 else lo
        assert np.isclose(press[axis], edge[axis])  # as near the wall as the hand fits
        assert np.isclose(press[1 - axis], np.clip(point[1 - axis], lo[1 - axis], hi[1 - axis]))
        move = np.subtract(target, press)
        assert np.isclose(move[axis], sign * WALL_DRAG) and move[1 - axis] == 0.0


def test_vision_drags_a_marker_off_the_wall_it_cannot_grasp_beside():
    """A marker against a wall has no grasp the open hand fits beside and no top the palm
    reaches: vision drags it off the wall (a slide from where the hand fits, away from it)."""
    box = BOX
    floor = slab((0.0, -0.09), (0.13, 0.10), 0.01)
    marker = slab((0.0, -0.176), (0.065, 0.009), 0.028)
    (segment,) = box_segments(marker, box)
    assert slide_off_walls(segment, box) is None
    approach = Vision(np.random.default_rng(0)).choose(np.vstack([floor, marker]), box)
    assert approach.mode == "slide" and approach.yaw == 90.0, approach
    assert np.isclose(approach.slide_to[1] - approach.position[1], WALL_DRAG)  # off the -y wall


class _StirArm:
    """The Arm calls the random blind strategy makes: a box with an object in it, always."""

    def __init__(self) -> None:
        self.u = SimpleNamespace(world=SimpleNamespace(box=BOX), in_box=lambda: ["marker"])


def test_random_blind_grasps_where_the_hand_fits_and_stirs_the_walls_when_nothing_lifts():
    """Its grasps are drawn where the open hand fits inside the walls at the drawn roll; each
    time ``stir_after`` more grasps in a row have lifted nothing, ``drags`` drags at a random
    wall follow; a lift starts the count again."""
    strategy = RandomBlind(np.random.default_rng(0), stir_after=3, drags=2)
    arm = _StirArm()
    kinds, walls = [], set()
    for k in range(60):
        approach = strategy.next_approach(arm)
        if approach.mode == "slide":
            kinds.append("drag")
            axis = 0 if approach.yaw == 0.0 else 1  # the hand across the wall it drags from
            move = np.subtract(approach.slide_to, approach.position[:2])
            assert np.isclose(abs(move[axis]), WALL_DRAG) and move[1 - axis] == 0.0, approach
            walls.add((axis, float(np.sign(move[axis]))))
        else:
            kinds.append("grasp")
            lo, hi = open_hand_bounds(BOX, approach.yaw)
            assert np.all(np.asarray(approach.position[:2]) >= lo - 1e-9), approach
            assert np.all(np.asarray(approach.position[:2]) <= hi + 1e-9), approach
        strategy.feedback(approach, Outcome(touched=False, lifted=k == 27))
    burst = ["grasp"] * 3 + ["drag"] * 2
    assert kinds[:25] == burst * 5
    assert kinds[25:28] == ["grasp"] * 3  # the 28th lifts, two grasps into a count
    assert kinds[28:33] == burst  # the count starts again

    assert len(walls) == 4  # each of the four walls


def test_drags_move_a_marker_lying_against_each_wall_off_it():
    """An 18 mm marker lying along a wall, where no top grasp reaches it, is moved off that
    wall by three drags (measured: 4 to 7 cm; asserted: 2 cm, beyond which the open pads
    reach it)."""
    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("marker",))
    along_y, along_x = (0.7017, -0.0865, 0.0865, -0.7019), (1.0, 0.0, 0.0, 0.0)
    for pos, quat, axis in (
        ((0.1184, -0.10, 0.019), along_y, 0),
        ((-0.1184, -0.08, 0.019), along_y, 0),
        ((0.02, 0.001, 0.019), along_x, 1),
        ((-0.03, -0.181, 0.019), along_x, 1),
    ):
        env.reset(seed=0)
        u = env.unwrapped
        box = u.world.box
        u.world.set_object_pose(u.data, "marker", pos, quat)
        mujoco.mj_forward(u.model, u.data)
        u.settle()
        start = u.world.object_pose(u.data, "marker")[0]
        arm = Arm(env)
        for _ in range(3):
            press, target, roll = wall_drag(start[:2], box)
            top = box.lower[2] + 0.02
            outcome = slide(arm, Approach((*press, top), roll, mode="slide", slide_to=target))
            assert outcome.touched
        end = u.world.object_pose(u.data, "marker")[0]
        assert abs(end[axis] - start[axis]) > 0.02, (pos, start, end)
        assert box.contains(end, xy_only=True) and end[2] < box.lower[2] + 0.02  # still lying
    env.close()


@pytest.mark.parametrize("x", [-0.065, -0.03])
def test_blind_exploration_feels_a_marker_lying_along_a_wall_the_raster_leaves_unreached(x):
    """At the raster's roll the open fingers' lowest links stay 2.3 cm off the y walls: an 18 mm
    marker lying along one was never touched, and blind exploration called the box empty with
    it inside (seed 1 run 3, seed 2 run 2). The probe-only rows along those walls, the hand
    turned 90 degrees, land a finger on it: a probe-only pass finds it and drags it off."""
    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("marker",))
    env.reset(seed=0)
    u = env.unwrapped
    box = u.world.box
    u.world.set_object_pose(u.data, "marker", (x, box.upper[1] - 0.0116, 0.019), (1, 0, 0, 0))
    mujoco.mj_forward(u.model, u.data)
    u.settle()
    marker = u.world.object_pose(u.data, "marker")[0]
    strategy = BlindExploration(np.random.default_rng(0), sweep_bottom=False)
    approach = strategy.next_approach(Arm(env))
    env.close()
    assert approach is not None, "the box was called empty with the marker along its wall"
    assert approach.mode == "slide" and approach.slide_to[1] < approach.position[1]  # off it
    assert abs(approach.position[0] - marker[0]) < 0.07  # along the 13 cm marker


def test_slides_blocked_at_one_place_may_try_again_once_an_object_is_lifted():
    """The slides at one place are bounded (a drag that moves nothing is not repeated for ever),
    but what blocked them may have been another object: once one is lifted out they may try
    again (vision's seed 1 run 1 spent its four drags at a marker while a can stood under the
    hook's far fingers, then grasped at the marker in vain until the attempt bound)."""
    box = BOX
    floor = slab((0.0, -0.09), (0.13, 0.10), 0.01)
    cloud = np.vstack([floor, slab((0.0, -0.176), (0.065, 0.009), 0.028)])
    vision = Vision(np.random.default_rng(0))
    modes = [vision.choose(cloud, box).mode for _ in range(5)]
    assert modes == ["slide"] * 4 + ["above"], modes  # four drags at one place, then a grasp
    lifted = Approach((0.05, -0.09, 0.1), 0.0, source="cluster")
    vision.feedback(lifted, Outcome(touched=True, lifted=True))
    assert vision.choose(cloud, box).mode == "slide"

    blind = BlindExploration(np.random.default_rng(0))
    contact, grasp = (0.0, -0.176), (0.0, -0.11)  # a marker along the -y wall, a drag's case
    for _ in range(4):
        assert blind._slide_plan(box, contact, grasp, top=0.03) is not None
        blind._slides[blind._here] = blind._slides.get(blind._here, 0) + 1
    assert blind._slide_plan(box, contact, grasp, top=0.03) is None
    blind.feedback(
        Approach((0.0, -0.11, 0.1), 0.0, source="object_contact"),
        Outcome(touched=True, lifted=True),
    )
    assert blind._slide_plan(box, contact, grasp, top=0.03) is not None


def test_the_experiments_env_for_a_strategy_retries_its_grasps_as_it_declares():
    from mp_gym.experiments import box_empty
    from mp_gym.strategies import STRATEGIES

    declared = {name: cls.grasp_retries for name, cls in STRATEGIES.items()}
    assert declared == {"random_blind": 2, "blind_exploration": 1, "vision": None}
    spec = box_empty.trial_specs(1, 0, objects=1)
    for s in spec:
        env, strategy, _ = box_empty.trial_setup(s)
        assert type(strategy).name == s["strategy"]
        assert env.unwrapped.factory.grasp_retries == declared[s["strategy"]]
        env.close()
    env = box_empty.make_env("blind_exploration", ("marker",), grasp_retries=None)
    assert env.unwrapped.factory.grasp_retries is None  # the caller's word wins
    env.close()
