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
