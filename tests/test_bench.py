"""The benchmark runs end to end on one env and writes its JSON and markdown (no timed asserts)."""

import json

from mp_gym.bench import ENV_KEYS, JSON_KEYS
from mp_gym.cli import main


def test_bench_one_env_writes_json_and_markdown(tmp_path):
    out, md = tmp_path / "bench.json", tmp_path / "BENCHMARKS.md"
    argv = [
        "bench",
        "--env",
        "GraspRobustness-Melfa-v0",
        "--repeats",
        "1",
        "--experiment",
        "",
        "--in-process",
        "--json",
        str(out),
        "--md",
        str(md),
    ]
    assert main(argv) == 0
    result = json.loads(out.read_text())
    assert set(JSON_KEYS) <= set(result)
    (env,) = result["envs"]
    assert set(ENV_KEYS) <= set(env)
    assert env["env_id"] == "GraspRobustness-Melfa-v0"
    assert env["physics_steps"] > 0 and env["ratio"] > 0.0
    assert env["primitives"]["grasp"]["count"] == 1
    # raw mj_step replayed the env's own physics bitwise: both sides of the ratio did the same work
    assert env["replay_exact"] is True and env["deterministic"] is True
    for key in ("cpu", "cores", "python", "mujoco", "date", "commit", "dirty", "command"):
        assert key in result["machine"]
    assert "GraspRobustness-Melfa-v0" in md.read_text()


def test_the_recorders_own_time_is_left_out_of_the_env_side():
    import gymnasium as gym

    from mp_gym.bench import SNAPSHOT_EVERY, _episode, _RawReplay

    class SlowRecorder(_RawReplay):
        """Reports 10 s of its own per tick: what the env side would pay if it were counted."""

        def __call__(self, plant) -> None:
            super().__call__(plant)
            self.hook_wall += 10.0

    env = gym.make("GraspRobustness-Melfa-v0")
    u = env.unwrapped
    raw = SlowRecorder(u.model, SNAPSHOT_EVERY, u.robot.physics_steps_per_tick)
    records = _episode(env, 0, raw)
    env.close()
    assert records and raw.exact
    for _, steps, wall in records:
        ticks = steps // u.robot.physics_steps_per_tick
        # the step's wall time less 10 s per tick: below zero by nearly all of it (a step
        # itself takes well under 10 s)
        assert wall < -10.0 * (ticks - 1)
