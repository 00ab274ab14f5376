"""Determinism and soak: the same seed and actions give bitwise the same run, a seeded reset
forgets everything that ran before, long runs do not grow memory or leak file descriptors, and
vector envs leave no process behind.

The default run keeps each check short; ``pytest -m slow`` runs the long versions (1,000 steps,
1,000 episodes, 1,000 make / render / close cycles) and prints their figures.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import time

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import mp_gym  # noqa: F401  (registers the envs)
from mp_gym.faults import FaultInjection
from mp_gym.paths import library_asms
from mp_gym.rollout import run_asm

ROBOTS = ("Tombatossals", "Melfa")
STATE = mujoco.mjtState.mjSTATE_INTEGRATION


def rss_kb() -> int:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS")


def integration_state(env) -> np.ndarray:
    model, data = env.unwrapped.model, env.unwrapped.data
    state = np.empty(mujoco.mj_stateSize(model, STATE))
    mujoco.mj_getState(model, data, state, STATE)
    return state


def assert_same(a, b, where: str = "") -> None:
    """Bitwise equality of nested dicts, sequences, arrays and numbers."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), where
        for key in a:
            assert_same(a[key], b[key], f"{where}.{key}")
    elif isinstance(a, list | tuple):
        assert isinstance(b, list | tuple) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same(x, y, f"{where}[{i}]")
    elif isinstance(a, np.ndarray | np.generic | float):
        np.testing.assert_array_equal(a, b, err_msg=where)
    else:
        assert a == b, (where, a, b)


def lockstep(env_id: str, steps: int, *, seed: int = 0, faults=None) -> int:
    """Two envs stepped with the same actions: bitwise-equal observations, rewards, events and
    infos at every step (resets included). Returns the number of resets."""

    def make():
        env = gym.make(env_id)
        return FaultInjection(env, faults) if faults is not None else env

    a, b = make(), make()
    space = a.action_space
    space.seed(seed)
    resets = 0
    obs_a, info_a = a.reset(seed=seed)
    obs_b, info_b = b.reset(seed=seed)
    for step in range(steps):
        np.testing.assert_array_equal(obs_a, obs_b, err_msg=f"step {step}")
        action = space.sample()
        obs_a, reward_a, term_a, trunc_a, info_a = a.step(action)
        obs_b, reward_b, term_b, trunc_b, info_b = b.step(action)
        assert (reward_a, term_a, trunc_a) == (reward_b, term_b, trunc_b), step
        assert_same(info_a, info_b, f"step {step} info")
        assert np.all(np.isfinite(obs_a)) and np.isfinite(reward_a)
        if term_a or trunc_a:
            resets += 1
            obs_a, _ = a.reset()
            obs_b, _ = b.reset()
    np.testing.assert_array_equal(integration_state(a), integration_state(b))
    a.close()
    b.close()
    return resets


def asm_fingerprint(path, embodiment: str, seed: int, faults=None) -> tuple:
    """The trace (less wall times) and a hash of the physics state at every tick of a run."""
    digest = hashlib.sha256()

    def on_tick(context, state):
        data = context.plant.robot.data
        digest.update(data.qpos.tobytes())
        digest.update(data.qvel.tobytes())
        digest.update(data.ctrl.tobytes())

    trace = run_asm(path, embodiment, seed=seed, on_tick=on_tick, faults=faults)
    record = trace.to_dict()
    record.pop("timing")  # the wall times: all that may differ between two such runs
    return record, digest.hexdigest()


# -- determinism ----------------------------------------------------------------------------------


@pytest.mark.parametrize("robot", ROBOTS)
def test_same_seed_same_actions_bitwise_short(robot):
    lockstep(f"GraspRobustness-{robot}-v0", 10, seed=3)


def test_same_seed_same_actions_bitwise_under_faults():
    lockstep("GraspRobustness-Melfa-v0", 6, seed=5, faults="hard")


def test_whole_asm_runs_repeat_bitwise():
    path = next(p for p in library_asms() if p.name == "grasp_lift.xml")
    for faults in (None, "medium"):
        first = asm_fingerprint(path, "melfa", seed=4, faults=faults)
        assert first == asm_fingerprint(path, "melfa", seed=4, faults=faults)
    assert first != asm_fingerprint(path, "melfa", seed=5, faults="medium")


@pytest.mark.slow
@pytest.mark.parametrize("robot", ROBOTS)
def test_same_seed_same_actions_bitwise_1000_steps(robot):
    t0 = time.perf_counter()
    resets = lockstep(f"GraspRobustness-{robot}-v0", 1000, seed=11)
    print(f"\n{robot}: 1,000 lockstep steps, {resets} resets, {time.perf_counter() - t0:.0f} s")


@pytest.mark.slow
def test_whole_asm_runs_repeat_bitwise_every_library_asm():
    runs = 0
    for path in library_asms():
        for embodiment in ("tombatossals", "melfa"):
            for seed, faults in ((0, None), (1, "easy"), (2, "hard")):
                first = asm_fingerprint(path, embodiment, seed, faults)
                assert first == asm_fingerprint(path, embodiment, seed, faults), (path, seed)
                runs += 2
    print(f"\n{runs} whole ASM runs, pairwise bitwise equal")


# -- a seeded reset forgets the past --------------------------------------------------------------


@pytest.mark.parametrize("robot", ROBOTS)
def test_seeded_reset_restores_the_state_whatever_ran_before(robot, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo's warning log
    env_id = f"GraspRobustness-{robot}-v0"
    fresh = gym.make(env_id)
    reference_obs, _ = fresh.reset(seed=9)
    reference = integration_state(fresh)
    used = FaultInjection(gym.make(env_id), "diverge")  # a blow-up 1 s in, then anything
    used.reset(seed=1)
    used.action_space.seed(0)
    for _ in range(4):
        used.step(used.action_space.sample())
    used.injector.uninstall()  # as a reset of the wrapper does first
    used.unwrapped.data.qfrc_applied[:] = 3.0  # user inputs a step might leave behind
    used.unwrapped.data.xfrc_applied[:] = 1.0
    obs, _ = used.env.reset(seed=9)
    np.testing.assert_array_equal(obs, reference_obs)
    np.testing.assert_array_equal(integration_state(used), reference)
    action = {"primitive": 0, "position": np.array([0.1, 0.2, 0.5], np.float32), "movement": 1}
    out_used, out_fresh = used.env.step(action), fresh.step(action)
    np.testing.assert_array_equal(out_used[0], out_fresh[0])
    assert out_used[4]["event"] == out_fresh[4]["event"]


# -- soak: memory, file descriptors, processes ----------------------------------------------------


def episodes(env, n: int, seed: int) -> None:
    for i in range(n):
        _, info = env.reset(seed=seed + i)
        env.step({"primitive": 5, "preshape": 2})  # a grasp on nothing: a short episode


@pytest.mark.slow
def test_1000_episodes_grow_memory_by_less_than_50_mb():
    env = FaultInjection(gym.make("GraspRobustness-Melfa-v0"), "easy")
    episodes(env, 50, seed=0)  # warm-up: caches, allocator pools
    before = rss_kb()
    t0 = time.perf_counter()
    episodes(env, 1000, seed=1000)
    growth = rss_kb() - before
    print(
        f"\n1,000 episodes: RSS {before / 1024:.1f} MB -> {(before + growth) / 1024:.1f} MB "
        f"(+{growth / 1024:.1f} MB), {time.perf_counter() - t0:.0f} s"
    )
    assert growth < 50 * 1024
    env.close()


_RENDER_CYCLES = r"""
import os, sys
import gymnasium as gym
import mp_gym

def fds():
    return len(os.listdir("/proc/self/fd"))

n = int(sys.argv[1])
try:
    env = gym.make("GraspRobustness-Melfa-v0", render_mode="rgb_array", width=64, height=48)
    env.reset(seed=0)
    env.render()
    env.close()
except Exception as exc:  # no OpenGL here
    print("nogl", type(exc).__name__, exc)
    sys.exit(0)
for _ in range(int(sys.argv[2])):  # warm-up
    env = gym.make("GraspRobustness-Melfa-v0", render_mode="rgb_array", width=64, height=48)
    env.reset(seed=0)
    env.render()
    env.close()
before = fds()
for i in range(n):
    env = gym.make("GraspRobustness-Melfa-v0", render_mode="rgb_array", width=64, height=48)
    env.reset(seed=i)
    frame = env.render()
    assert frame.shape == (48, 64, 3)
    env.close()
print("fds", before, fds())
"""


def _render_cycles(n: int, warm_up: int) -> tuple[int, int]:
    env = dict(os.environ, MUJOCO_GL="egl", PYOPENGL_PLATFORM="egl")
    out = subprocess.run(
        [sys.executable, "-c", _RENDER_CYCLES, str(n), str(warm_up)],
        capture_output=True,
        text=True,
        env=env,
        timeout=1800,
        check=True,
    ).stdout.split()
    if out[0] == "nogl":
        pytest.skip(f"no EGL rendering here: {' '.join(out[1:])}")
    return int(out[1]), int(out[2])


def test_make_render_close_cycles_keep_file_descriptors_short():
    """Software EGL takes about a second per renderer here: three cycles by default."""
    before, after = _render_cycles(3, warm_up=1)
    assert after <= before


@pytest.mark.slow
def test_1000_make_render_close_cycles_leak_no_file_descriptors():
    t0 = time.perf_counter()
    before, after = _render_cycles(1000, warm_up=5)
    print(f"\n1,000 make/render/close: fds {before} -> {after}, {time.perf_counter() - t0:.0f} s")
    assert after <= before


def _children() -> set[int]:
    pids = set()
    for task in os.listdir("/proc/self/task"):
        try:
            with open(f"/proc/self/task/{task}/children") as handle:
                pids.update(int(p) for p in handle.read().split())
        except FileNotFoundError:
            continue
    return pids


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as handle:
            return handle.read().split(") ")[1][0] != "Z"
    except FileNotFoundError:
        return False


def test_async_vector_envs_leave_no_orphan_processes():
    before = _children()
    envs = gym.make_vec("GraspRobustness-Melfa-v0", num_envs=2, vectorization_mode="async")
    workers = [p.pid for p in envs.processes]
    assert len(workers) == 2 and all(_alive(pid) for pid in workers)
    envs.reset(seed=0)
    actions = {k: np.stack([v, v]) for k, v in envs.single_action_space.sample().items()}
    envs.step(actions)
    envs.close()
    deadline = time.monotonic() + 30
    while any(_alive(pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(pid) for pid in workers)
    assert _children() - before == set()
