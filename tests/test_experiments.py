"""The experiment runner: schema of the cross-embodiment results, worker processes, Ray."""

import json

import pytest

from mp_gym.errors import MpGymError, UnknownNameError
from mp_gym.experiments.runner import run_experiment


def test_cross_embodiment_small_run_writes_its_schema(tmp_path):
    summary, files = run_experiment(
        "cross-embodiment", trials=1, workers=2, out=tmp_path, progress=False
    )
    data = json.loads((tmp_path / "cross_embodiment.json").read_text())
    assert data["asms"] == ["asm/push_away.xml", "asm/pick_and_place.xml"]
    for robot in ("tombatossals", "melfa"):
        entry = data["embodiments"][robot]
        assert entry["runs"] == 1 and entry["success"] == 1 and entry["verified"] == 1
    assert {p.name for p in files} == {"cross_embodiment.json", "cross_embodiment.md"}
    assert summary["workers"] == 2


def test_unknown_experiment_and_bad_trials():
    with pytest.raises(UnknownNameError, match="did you mean 'box-empty'"):
        run_experiment("box-emtpy")
    with pytest.raises(MpGymError, match="at least 1"):
        run_experiment("cross-embodiment", trials=0)


def test_a_small_sweep_on_a_local_ray_instance():
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, _node_ip_address="127.0.0.1")
    try:
        summary, _ = run_experiment("cross-embodiment", trials=1, backend="ray", progress=False)
    finally:
        ray.shutdown()
    assert summary["workers"] == "ray"
    assert summary["embodiments"]["melfa"]["runs"] == 1
