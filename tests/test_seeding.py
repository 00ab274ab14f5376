"""Seeding (mp_gym.seeding): named independent streams, and the MPGYM_PERTURB switch that moves a
run onto a nearby trajectory (objects jittered by ~0.1 mm, noise reseeded) while unset keeps
today's runs."""

from __future__ import annotations

import pickle
import subprocess
import sys
import zlib

import gymnasium as gym
import numpy as np
import pytest

import mp_gym  # noqa: F401  (registers the envs)
from mp_gym import seeding
from mp_gym.errors import MpGymError, UnknownNameError
from mp_gym.seeding import (
    ENV_VAR,
    POSE_JITTER,
    YAW_JITTER,
    PerturbationError,
    jitter_pose,
    perturbation,
    stream,
    stream_key,
)

GRASP = "GraspRobustness-Tombatossals-v0"


@pytest.fixture
def unset(monkeypatch):
    monkeypatch.delenv(ENV_VAR, raising=False)
    return monkeypatch


# -- the variable --------------------------------------------------------------------------------


@pytest.mark.parametrize(("raw", "n"), [("", None), ("  ", None), ("0", 0), ("7", 7), (" 12 ", 12)])
def test_perturbation_reads_a_non_negative_integer(monkeypatch, raw, n):
    monkeypatch.setenv(ENV_VAR, raw)
    assert perturbation() == n


def test_perturbation_unset_is_none(unset):
    assert perturbation() is None


@pytest.mark.parametrize("raw", ["-1", "1.5", "abc", "0x10", "1e3", "\u0663", "+3"])
def test_anything_else_is_an_error_naming_the_variable_and_the_rule(monkeypatch, raw):
    monkeypatch.setenv(ENV_VAR, raw)
    with pytest.raises(PerturbationError) as err:
        perturbation()
    assert ENV_VAR in str(err.value) and "non-negative integer" in str(err.value)
    assert isinstance(err.value, MpGymError)


def test_a_bad_value_stops_an_env_reset_with_that_error(monkeypatch):
    env = gym.make(GRASP)
    monkeypatch.setenv(ENV_VAR, "seven")
    with pytest.raises(PerturbationError, match=ENV_VAR):
        env.reset(seed=0)
    env.close()


# -- streams -------------------------------------------------------------------------------------


def test_a_stream_is_a_function_of_the_seed_and_the_name(unset):
    a = stream(3, "noise.ft").random(4)
    assert np.array_equal(a, stream(3, "noise.ft").random(4))
    assert np.array_equal(a, stream(np.random.SeedSequence(3), "noise.ft").random(4))
    assert not np.array_equal(a, stream(3, "noise.tactile").random(4))
    assert not np.array_equal(a, stream(4, "noise.ft").random(4))
    # a generator's seed sequence is used; the generator is not drawn from, and how much it
    # has drawn does not matter
    g = np.random.default_rng(3)
    g.random(100)
    state = g.bit_generator.state
    assert np.array_equal(a, stream(g, "noise.ft").random(4))
    assert g.bit_generator.state == state


def test_streams_are_stable_across_processes(unset):
    """The name's key is zlib.crc32, not hash() (salted per process)."""
    assert stream_key("noise.ft") == zlib.crc32(b"noise.ft") == 382763198
    code = "from mp_gym.seeding import stream; print(repr(stream(5, 'approach').random()))"
    env = {k: v for k, v in __import__("os").environ.items() if k != ENV_VAR}
    outs = {
        subprocess.run(
            [sys.executable, "-c", code],
            capture_output=True,
            text=True,
            check=True,
            env={**env, "PYTHONHASHSEED": str(h)},
        ).stdout.strip()
        for h in (1, 2)
    }
    assert outs == {repr(stream(5, "approach").random())}


def test_perturbation_reseeds_the_noise_streams_only(monkeypatch):
    monkeypatch.delenv(ENV_VAR, raising=False)
    plain = {n: stream(1, n).random(3) for n in ("noise.ft", "perturb.pose", "approach", "task")}
    for n_value in ("0", "1"):
        monkeypatch.setenv(ENV_VAR, n_value)
        mixed = {n: stream(1, n).random(3) for n in plain}
        assert not np.array_equal(mixed["noise.ft"], plain["noise.ft"])
        assert not np.array_equal(mixed["perturb.pose"], plain["perturb.pose"])
        assert np.array_equal(mixed["approach"], plain["approach"])  # the task stays the seed's
        assert np.array_equal(mixed["task"], plain["task"])
    monkeypatch.setenv(ENV_VAR, "1")
    one = stream(1, "noise.ft").random(3)
    assert np.array_equal(one, stream(1, "noise.ft", perturb=1).random(3))
    assert not np.array_equal(one, stream(1, "noise.ft", perturb=2).random(3))
    assert np.array_equal(plain["noise.ft"], stream(1, "noise.ft", perturb=None).random(3))


def test_a_bad_seed_is_an_error():
    for bad in (-1, 1.5, "3", True):
        with pytest.raises(MpGymError, match="non-negative integer"):
            seeding.seed_sequence(bad)


def test_the_jitter_moves_x_and_y_by_at_most_a_tenth_of_a_millimetre_and_keeps_z():
    rng = np.random.default_rng(0)
    quat = np.array([np.cos(0.3), 0.0, 0.0, np.sin(0.3)])
    shifts, yaws = [], []
    for _ in range(200):
        pos, q = jitter_pose((0.1, -0.2, 0.05), quat, rng)
        shifts.append(pos[:2] - (0.1, -0.2))
        assert pos[2] == 0.05 and abs(np.linalg.norm(q) - 1.0) < 1e-12
        assert q[1] == 0.0 and q[2] == 0.0  # turned about z only
        yaws.append(2 * np.arctan2(q[3], q[0]) - 0.6)
    shifts, yaws = np.abs(shifts), np.abs(yaws)
    assert shifts.max() <= POSE_JITTER and shifts.max() > 0.8 * POSE_JITTER
    assert yaws.max() <= YAW_JITTER + 1e-12 and yaws.max() > 0.8 * YAW_JITTER


# -- the env -------------------------------------------------------------------------------------


def _pose(env, name=None):
    u = env.unwrapped
    pos, quat = u.world.object_pose(u.data, name or u._object_names()[0])
    return np.concatenate([pos, quat])


#: GraspRobustness-Tombatossals-v0, reset(seed=0): the can's pose as the code before the streams
#: were split sampled it (np_random's uniform draws: the same on every machine).
TODAY_SEED0_CAN = (0.016435403, -0.027625590, 0.06, 0.128366940, 0.0, 0.0, -0.991726740)


def test_unset_a_reset_samples_the_task_as_before(unset):
    env = gym.make(GRASP)
    env.reset(seed=0)
    assert np.allclose(_pose(env), TODAY_SEED0_CAN, atol=1e-8)
    env.close()


def test_reading_a_sensor_from_outside_does_not_change_the_next_resets_sampling(unset):
    def second_episode(read: bool):
        env = gym.make(GRASP, approach_error=(0.05, 15.0))
        env.reset(seed=4)
        if read:
            sensors = env.unwrapped.robot.sensors
            for _ in range(3):
                sensors.wrench()
                sensors.tactile()
                sensors.depth_image()
        env.reset()
        u = env.unwrapped
        pose = _pose(env)
        states = {n: u.stream(n).bit_generator.state for n in ("task", "approach", "faults")}
        env.close()
        return pose, states

    (quiet, a), (read, b) = second_episode(False), second_episode(True)
    assert np.array_equal(quiet, read)
    assert a == b  # nor what the approach error or the faults draw next


def test_reading_the_sensors_from_outside_does_not_change_a_run(unset):
    # the sensors give one noisy reading per instant: a test (or a policy, or a logger) that
    # reads them between steps and at every tick leaves the run bitwise as it was
    from mp_gym.envs.spaces import to_normalised

    def rollout(read: bool):
        env = gym.make(GRASP)
        _, info = env.reset(seed=1)
        u = env.unwrapped
        target = np.asarray(info["approach"]["position"], dtype=float)
        actions = [
            {"primitive": 0, "position": to_normalised(target), "movement": 0, "preshape": 2},
            {"primitive": 5, "preshape": 2},
        ]
        if read:
            step = u.plant.step

            def reading_step():
                step()
                u.robot.sensors.wrench(), u.robot.sensors.tactile_raw()

            u.plant.step = reading_step
        for action in actions:
            env.step(action)
            if read:
                u.robot.sensors.wrench(), u.robot.sensors.tactile(), u.robot.sensors.depth_image()
        qpos = u.data.qpos.copy()
        env.close()
        return qpos

    assert np.array_equal(rollout(False), rollout(True))


def test_the_same_seed_gives_the_same_streams_and_pickling_carries_them(unset):
    env = gym.make(GRASP)
    env.reset(seed=2)
    u = env.unwrapped
    names = ("task", "approach", "faults", "perturb.pose", "robot", "noise.ft", "noise.depth")
    for name in names:
        u.stream(name).random(5)  # advance them all
    u.robot.sensors.wrench()
    copy = pickle.loads(pickle.dumps(u))
    for name in (*names, "noise.tactile"):
        assert np.array_equal(u.stream(name).random(3), copy.stream(name).random(3)), name
    env.reset(), copy.reset()
    assert np.array_equal(_pose(env), _pose(copy))
    with pytest.raises(UnknownNameError, match=r"noise\.ft"):
        u.stream("noise.fft")
    env.close()
    copy.close()


def test_perturb_moves_the_objects_by_a_tenth_of_a_millimetre_and_changes_the_noise(monkeypatch):
    def episode(n):
        if n is None:
            monkeypatch.delenv(ENV_VAR, raising=False)
        else:
            monkeypatch.setenv(ENV_VAR, str(n))
        env = gym.make(GRASP)
        env.reset(seed=0)
        pose = _pose(env)
        wrench = env.unwrapped.robot.sensors.wrench()
        env.close()
        return pose, wrench

    base, base_wrench = episode(None)
    assert np.array_equal(base, episode(None)[0])  # unset: one run per seed
    assert np.allclose(base, TODAY_SEED0_CAN, atol=1e-8)
    moved = {}
    for n in (1, 2, 3):
        pose, wrench = episode(n)
        shift = np.abs(pose[:2] - base[:2])
        assert shift.max() <= POSE_JITTER + 1e-12 and shift.max() > 0.0, shift
        assert pose[2] == base[2]
        assert not np.array_equal(wrench, base_wrench)  # the noise is reseeded
        moved[n] = pose
        assert np.array_equal(pose, episode(n)[0])  # one nearby run per (seed, N)
    assert not np.array_equal(moved[1], moved[2])


def test_perturb_jitters_the_world_of_a_session(monkeypatch):
    from mp_gym.session import make_session
    from mp_gym.world import ObjectPlacement

    def pose(n):
        if n is None:
            monkeypatch.delenv(ENV_VAR, raising=False)
        else:
            monkeypatch.setenv(ENV_VAR, str(n))
        s = make_session("melfa", objects=[ObjectPlacement("can", (0.05, 0.0))], seed=3)
        return s.info.object_pose(s.data, "can")[0]

    plain = pose(None)
    assert np.allclose(plain[:2], (0.05, 0.0), atol=1e-12)
    moved = pose(5)
    assert 0.0 < np.abs(moved[:2] - plain[:2]).max() <= POSE_JITTER
    assert moved[2] == plain[2]


def test_run_asm_unset_starts_where_the_seed_puts_the_objects(unset):
    """Unset, run_asm's world is today's: the believed pose plus the seed's pose noise."""
    from mp_gym.asm import load_asm
    from mp_gym.execution import Budget
    from mp_gym.paths import asm_dir
    from mp_gym.rollout import run_asm

    asm = load_asm(asm_dir() / "pick_and_place.xml")
    can = next(item for item in asm.environment if item.role == "object")
    start = {}

    def on_tick(context, state):
        data = context.controller.robot.data
        start.setdefault("xy", data.body(can.name).xpos[:2].copy())

    run_asm(asm, "melfa", seed=3, on_tick=on_tick, budget=Budget(max_visits=1))
    expected = np.array(can.position[:2]) + np.random.default_rng(3).uniform(-0.01, 0.01, 2)
    # one tick at rest on the table moves it by far less than the 0.1 mm jitter would
    assert np.abs(start["xy"] - expected).max() < 1e-6, start["xy"] - expected
