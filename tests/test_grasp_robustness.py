"""The grasp-robustness experiment (Sec. 5.1, Table 4) and the robust grasp's reactions."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np

import mp_gym  # noqa: F401  (registers the environments)
from mp_gym.envs.spaces import to_normalised
from mp_gym.experiments import grasp_robustness
from mp_gym.experiments.runner import run_experiment

CONDITIONS = ("naive", "robust", "naive+error", "robust+error")


def test_small_run_writes_the_schema(tmp_path, monkeypatch):
    objects = ("can", "juice_box")
    monkeypatch.setattr(grasp_robustness, "_objects", lambda: objects)
    summary, files = run_experiment(
        "grasp-robustness", trials=1, workers=1, seed=3, out=tmp_path, progress=False
    )
    saved = json.loads((tmp_path / "grasp_robustness.json").read_text())
    assert {p.name for p in files} == {
        "grasp_robustness.json",
        "grasp_robustness.md",
        "grasp_robustness.png",
        "grasp_robustness.trials.jsonl",
    }
    for doc in (summary, saved):
        assert set(doc["conditions"]) == set(CONDITIONS)
        for cond in CONDITIONS:
            entry = doc["conditions"][cond]
            assert entry["trials"] == len(objects)
            assert 0 <= entry["success"] <= entry["trials"]
            assert set(entry["per_object"]) == set(objects)
            assert sum(o["trials"] for o in entry["per_object"].values()) == entry["trials"]
            assert sum(o["success"] for o in entry["per_object"].values()) == entry["success"]
        assert doc["error"] == {"position_m": 0.05, "rotation_deg": 15}
        assert doc["seed"] == 3
        assert doc["paper"]["robust+error"]["success"] == 59
        assert isinstance(doc["headline"], str) and "robust" in doc["headline"]
    assert "| robust + error" not in (tmp_path / "grasp_robustness.md").read_text()
    assert "| robust+error |" in (tmp_path / "grasp_robustness.md").read_text()


def test_trial_specs_pair_the_conditions():
    specs = grasp_robustness.trial_specs(2, 5)
    assert len(specs) == 4 * 10 * 2
    seeds = {c: [s["seed"] for s in specs if s["condition"] == c] for c in CONDITIONS}
    assert len(set(seeds["naive"])) == 20
    assert all(seeds[c] == seeds["naive"] for c in CONDITIONS)


def _offset_grasp(controller: str, offset: float, seed: int = 4):
    """Top grasp of the can from a hand placed ``offset`` m off its axis along the hand's
    opposition axis; returns (success, the grasp controller)."""
    env = gym.make("GraspRobustness-Tombatossals-v0", object="can", grasp_controller=controller)
    try:
        env.reset(seed=seed)
        u = env.unwrapped
        centre, _ = u.world.object_pose(u.data, "can")
        rot = u.robot.arm.tcp_pose()[1]
        target = np.array([centre[0], centre[1], 0.12 + u.approach_height]) + offset * rot[:, 0]
        built = {}
        grasp_builder = u.factory._grasp

        def capture(state):
            built["controller"] = grasp_builder(state)
            return built["controller"]

        u.factory._grasp = capture
        env.step({"primitive": 0, "position": to_normalised(target), "movement": 0, "preshape": 2})
        env.step({"primitive": 5, "preshape": 2})
        here = u.robot.arm.tcp_pose()[0]
        *_, info = env.step(
            {"primitive": 1, "position": to_normalised(here + [0, 0, 0.18]), "movement": 1}
        )
        return bool(info["is_success"]), built["controller"]
    finally:
        env.close()


def test_alignment_recovers_a_lateral_offset_the_naive_grasp_misses():
    # seed 4, 4 cm towards f1/f2: their fingertips land on the can's top. The naive grasp closes
    # there; the robust grasp feels the one-sided fingertip contact, re-centres over it and
    # grasps the can around its body.
    naive_ok, _ = _offset_grasp("naive", 0.04, seed=4)
    robust_ok, robust = _offset_grasp("robust", 0.04, seed=4)
    assert not naive_ok
    assert robust.alignments > 0
    assert robust_ok, robust.phase_log
    assert robust.phase_log[:4] == ["preshape", "reorient", "alignment", "recentre"]
    assert robust.phase_log[-3:] == ["sliding_grasp", "force_adaptation", "heft"]


def test_stop_on_contact_ignores_the_fingertip_pads_on_the_table():
    # closing with the fingertips resting on the table: the tip pads read the support but do
    # not freeze the fingers (FingerSpec.grasp_sensors), so the hand closes on through
    env = gym.make("GraspRobustness-Tombatossals-v0", object="can", grasp_controller="naive")
    try:
        env.reset(seed=1)
        u = env.unwrapped
        u.world.set_object_pose(u.data, u._object_names()[0], (0.2, 0.15, 0.06))
        target = np.array([0.0, 0.0, 0.08])
        env.step({"primitive": 0, "position": to_normalised(target), "movement": 0, "preshape": 2})
        robot = u.robot
        for _ in range(200):  # down onto the table
            robot.arm.set_twist(np.array([0.0, 0.0, -0.03, 0.0, 0.0, 0.0]), "world")
            robot.step()
            if robot.hand.finger_forces()["thumb"] > 1.0:
                break
        robot.arm.stop()
        raw = robot.sensors.tactile_raw()
        assert raw["thumb"][4:].sum() > 1.0 and raw["thumb"][:4].sum() < 0.5  # tip pad only
        robot.hand.close()
        for _ in range(150):
            robot.step()
        assert not any(robot.hand._frozen), "a fingertip on the table froze a finger"
    finally:
        env.close()


def test_pca_roll_turns_the_opposition_across_the_narrow_side():
    from mp_gym.perception import grasp_roll_deg, principal_axes

    rng = np.random.default_rng(0)
    for angle in (0.0, 30.0, -60.0, 89.0):
        a = np.radians(angle)
        long_axis = np.array([np.cos(a), np.sin(a)])
        pts = rng.uniform(-0.07, 0.07, (400, 1)) * long_axis + rng.uniform(
            -0.02, 0.02, (400, 1)
        ) * [
            -long_axis[1],
            long_axis[0],
        ]
        minor, roundness = principal_axes(pts)
        assert roundness < 0.5
        yaw = np.radians(grasp_roll_deg(minor))
        hand_x = np.array([np.cos(yaw), -np.sin(yaw)])  # hand_rotation's x for a top grasp
        assert abs(np.dot(hand_x, long_axis)) < 0.1  # the opposition axis crosses the long side


def test_a_fingertip_on_a_side_is_not_re_centred_on_only_one_on_a_top():
    # a one-sided fingertip contact, pressed on past the probe: re-centred on only when the
    # wrist feels it push back along the approach (a top bears the press). A fingertip against a
    # side (a standing bottle's base: 41.5 N on the thumb's tip, 1.7 N at the wrist, measured in
    # a box-emptying run) is not: the re-centre towards it pressed the bottle over a wall. The
    # sensor readings are set; the decision is the controller's.
    from mp_gym.controllers.robust_grasp import RobustGrasp

    env = gym.make("GraspRobustness-Tombatossals-v0", object="can")
    try:
        env.reset(seed=0)
        u = env.unwrapped
        phases = {}
        for case, wrist_z in (("top", -30.0), ("side", -1.7)):
            grasp = RobustGrasp(u.robot, detector=u.factory.detector)
            grasp.start()
            grasp._begin_descent()
            grasp._probe = grasp.probe_ticks  # pressed on for the probe's time already
            pads = {name: (0.0, 0.0) for side in grasp.detector.sides for name in side}
            pads["thumb"] = (0.0, 41.5)
            grasp.detector.pads = lambda pads=pads: pads
            grasp.force.read = lambda z=wrist_z: np.array([0.0, 0.0, z, 0.0, 0.0, 0.0])
            grasp._centroid = lambda fingers: u.robot.arm.tcp_pose()[0] + [0.02, 0.0, -0.08]
            grasp._alignment()
            phases[case] = grasp.phase_log[-2:]
    finally:
        env.close()
    assert phases["top"] == ["alignment", "recentre"], phases
    assert phases["side"] == ["missed", "regrasp"], phases  # the next search offset instead
