"""Fixtures shared by the test modules."""

import socket
import threading

import mp_gym.numerics  # noqa: F401  (first: pins the CPU-chosen kernels before NumPy loads)

import pytest


@pytest.fixture
def listener():
    """A loopback TCP server that records every connection made to it."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen()
    server.settimeout(0.1)
    hits: list = []
    stop = threading.Event()

    def accept():
        while not stop.is_set():
            try:
                conn, _ = server.accept()
            except (TimeoutError, OSError):
                continue
            hits.append(conn.recv(200))
            conn.close()

    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.getsockname()[1]}", hits
    stop.set()
    thread.join(2)
    server.close()


@pytest.fixture
def speaker_at_wall():
    """A BoxEmpty env whose one object, a speaker, lies flat 1 mm from the box's -y wall (no
    grasp fits beside it), settled; yields the env, its reset observation and info."""
    import gymnasium as gym
    import mujoco

    import mp_gym  # noqa: F401  (registers the environments)

    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("speaker",))
    obs, info = env.reset(seed=0)
    u = env.unwrapped
    box = u.world.box
    name = u._object_names()[0]
    u.world.set_object_pose(u.data, name, (0.04, box.lower[1] + 0.028, box.lower[2] + 0.0175))
    mujoco.mj_forward(u.model, u.data)
    for _ in range(250):
        mujoco.mj_step(u.model, u.data)
    yield env, obs, info
    env.close()
