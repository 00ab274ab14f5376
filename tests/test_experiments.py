"""The experiment runner: schema of the results, provenance and intervals, several seeds, the
order of the trials, output paths checked before any work, worker processes, Ray.

Most tests run canned trials (a monkeypatched ``run_trial``): they test the runner and the
summaries, not the physics."""

import json
import os

import numpy as np
import pytest
from test_provenance import KEYS as PROVENANCE  # the list of provenance keys

from mp_gym import outputs
from mp_gym.cli import main
from mp_gym.errors import MpGymError, UnknownNameError
from mp_gym.experiments import box_empty, cross_embodiment, grasp_robustness, runner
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
        assert entry["success_ci95"] == [0.207, 1.0]  # Wilson, 1 of 1
        assert entry["per_seed"] == {"0": {"runs": 1, "success": 1, "verified": 1}}
    assert {p.name for p in files} == {
        "cross_embodiment.json",
        "cross_embodiment.md",
        "cross_embodiment.trials.jsonl",
    }
    assert summary["provenance"]["workers"] == 2
    assert set(data["provenance"]) >= PROVENANCE and data["provenance"]["seeds"] == [0]
    assert data["seeds"] == [0] and data["seed"] == 0
    assert all("wall_s" not in r for r in data["runs"])
    # one run per installed robot (the plugin's too)
    assert list(data["embodiments"]) == list(cross_embodiment.robots())
    assert len(data["timing"]["trial_wall_s"]) == len(cross_embodiment.robots())
    # one worker: the same JSON but for provenance and timing
    again, _ = run_experiment("cross-embodiment", trials=1, workers=1, progress=False)
    assert _deterministic(json.loads(json.dumps(again))) == _deterministic(data)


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
    assert summary["provenance"]["workers"] == "ray"
    assert summary["embodiments"]["melfa"]["runs"] == 1


def test_ray_workers_are_given_the_kernels_this_process_runs(monkeypatch):
    ray = pytest.importorskip("ray")
    from mp_gym.experiments.runner import _ray_map

    # an instance that runs already: its workers start from the environment it had then, as a
    # cluster's start from their own; the variables set after it reach them only with the tasks
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False, _node_ip_address="127.0.0.1")
    try:
        monkeypatch.setenv("OPENBLAS_CORETYPE", "Sandybridge")
        monkeypatch.setenv("MPGYM_NATIVE_NUMERICS", "0")
        specs = [{"name": "OPENBLAS_CORETYPE"}, {"name": "MPGYM_NATIVE_NUMERICS"}]
        results, _ = _ray_map(
            lambda spec: {"value": os.environ.get(spec["name"])}, specs, [0, 1], None, False, "env"
        )
    finally:
        ray.shutdown()
    assert [r["value"] for r in results] == ["Sandybridge", "0"]


# -- canned trials --------------------------------------------------------------------------------

#: attempts per object of each strategy in the canned box-emptying runs (a test may change them)
PER_OBJECT = {"random_blind": 6, "blind_exploration": 3, "vision": 1}
CALLS: list[dict] = []


def _deterministic(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k not in ("provenance", "timing")}


def _canned_box_trial(spec: dict) -> dict:
    CALLS.append(spec)
    rng = np.random.default_rng([spec["seed"], box_empty.STRATEGIES.index(spec["strategy"])])
    n = spec["objects"]
    levels = {
        str(k): PER_OBJECT[spec["strategy"]] + int(rng.integers(0, 2)) for k in range(n, 0, -1)
    }
    return {
        **spec,
        "object_kinds": ["can"] * n,
        "attempts": sum(levels.values()),
        "emptied": True,
        "left_in_box": 0,
        "delivered": n - int(rng.integers(0, 2)),
        "stopped": "strategy_done",
        "primitives": 10 * n,
        "slides": 0,
        "attempts_by_remaining": levels,
        "wall_s": float(rng.random()),  # not deterministic in a real run: left out of the JSON
    }


def _canned_grasp_trial(spec: dict) -> dict:
    CALLS.append(spec)
    ok = spec["condition"].startswith("robust") or (spec["seed"] + spec["trial"]) % 2 == 0
    return {**spec, "success": bool(ok), "events": [], "grasp_controller": ""}


@pytest.fixture
def canned(monkeypatch):
    CALLS.clear()
    monkeypatch.setattr(box_empty, "run_trial", _canned_box_trial)
    monkeypatch.setattr(grasp_robustness, "run_trial", _canned_grasp_trial)
    monkeypatch.setattr(grasp_robustness, "_objects", lambda: ("can", "mug"))
    yield CALLS
    CALLS.clear()


def test_box_empty_pools_seeds_with_intervals(canned, tmp_path):
    summary, files = run_experiment(
        "box-empty", trials=3, seeds=[0, 1, 2], workers=1, out=tmp_path, progress=False
    )
    assert len(canned) == 3 * 3 * 3
    assert summary["seeds"] == [0, 1, 2] and "seed" not in summary
    assert summary["provenance"]["seeds"] == [0, 1, 2]
    trials = summary["trials"]
    assert [t["experiment_seed"] for t in trials] == [0] * 9 + [1] * 9 + [2] * 9
    assert len({(t["strategy"], t["seed"]) for t in trials}) == len(trials) == 27
    assert all("wall_s" not in t for t in trials)
    for name, s in summary["strategies"].items():
        runs = [t for t in trials if t["strategy"] == name]
        counted = sum(sum(t["attempts_by_remaining"].values()) for t in runs)
        assert s["runs"] == 9 and s["emptied"] == 9 and s["removed"] == 45
        assert s["delivered"] == sum(t["delivered"] for t in runs)
        assert s["mean_attempts_per_object"] == round(counted / 45, 3)
        lo, hi = s["mean_attempts_per_object_ci95"]
        assert lo <= s["mean_attempts_per_object"] <= hi
        assert s["delivered_fraction"] == round(s["delivered"] / 45, 3)
        lo, hi = s["delivered_fraction_ci95"]
        assert lo <= s["delivered_fraction"] <= hi
        assert set(s["per_seed"]) == {"0", "1", "2"}
        assert sum(p["runs"] for p in s["per_seed"].values()) == s["runs"]
        assert sum(p["removed"] for p in s["per_seed"].values()) == s["removed"]
        assert sum(p["delivered"] for p in s["per_seed"].values()) == s["delivered"]
        assert set(s["per_seed"]["1"]) == {
            "runs",
            "emptied",
            "removed",
            "delivered",
            "mean_attempts_per_object",
        }
        assert set(s["attempts_by_remaining_ci95"]) == set(s["attempts_by_remaining"])
    assert "vision fewest (intervals disjoint)" in summary["headline"]
    assert "seeds 0,1,2" in summary["headline"]
    md = (tmp_path / "box_empty.md").read_text()
    assert (
        "| strategy | runs | emptied | removed | delivered (fraction [ci]) | attempts/object [ci] |"
        in md
    )
    assert "Per seed:" in md and " s wall, workers: 1; " in md
    assert {p.name for p in files} == {
        "box_empty.json",
        "box_empty.md",
        "box_empty.png",
        "box_empty.trials.jsonl",
    }
    saved = json.loads((tmp_path / "box_empty.json").read_text())
    assert saved["strategies"] == json.loads(json.dumps(summary["strategies"]))


def test_box_empty_headline_says_when_intervals_overlap():
    def strategies(vision_mean, vision_ci):
        def entry(mean, ci):
            return {"runs": 10, "emptied": 10, "mean_attempts_per_object": mean} | {
                "mean_attempts_per_object_ci95": ci
            }

        return {
            "random_blind": entry(17.38, [12.0, 23.0]),
            "blind_exploration": entry(4.18, [3.1, 5.6]),
            "vision": entry(vision_mean, vision_ci),
        }

    text = box_empty._headline(strategies(2.56, [2.1, 3.0]))
    assert "vision 10/10 emptied, 2.56 [2.10, 3.00] attempts/object" in text
    assert text.endswith("(vision fewest (intervals disjoint), as the paper)")
    text = box_empty._headline(strategies(2.56, [2.1, 3.4]))
    assert text.endswith("(vision's mean lowest, intervals overlap with blind exploration)")
    text = box_empty._headline(strategies(9.7, [5.0, 15.0]))
    assert text.endswith("(vision NOT fewest: blind exploration as few or fewer)")


def test_several_seeds_concatenate_single_seed_specs(canned):
    run_experiment("box-empty", trials=2, seeds=[4, 7], workers=1, progress=False)
    alone = box_empty.trial_specs(2, 4) + box_empty.trial_specs(2, 7)
    assert sorted(map(json.dumps, canned)) == sorted(map(json.dumps, alone))
    canned.clear()
    with pytest.raises(MpGymError, match="same trial"):  # seed * 1000 + run meets seed 1's
        run_experiment("box-empty", trials=1001, seeds=[0, 1], workers=1, progress=False)
    assert canned == []


def test_seed_arguments_are_checked_first(canned):
    for kwargs, message in (
        ({"seed": 1, "seeds": [0, 1]}, "not both"),
        ({"seeds": [0, 0]}, "twice"),
        ({"seeds": []}, "at least one"),
        ({"seeds": [-1]}, "non-negative"),
        ({"seeds": "0,x"}, "comma-separated"),
    ):
        with pytest.raises(MpGymError, match=message):
            run_experiment("box-empty", trials=1, workers=1, progress=False, **kwargs)
    assert canned == []
    summary, _ = run_experiment("box-empty", trials=1, seeds="3", workers=1, progress=False)
    assert summary["seeds"] == [3] and summary["seed"] == 3


def test_longest_first_results_in_spec_order(canned):
    summary, _ = run_experiment("grasp-robustness", trials=1, workers=1, progress=False)
    started = [c["condition"] for c in canned]
    assert started == ["robust"] * 2 + ["robust+error"] * 2 + ["naive"] * 2 + ["naive+error"] * 2
    assert list(summary["conditions"]) == list(grasp_robustness.CONDITIONS)
    specs = box_empty.trial_specs(1, 0)
    order = runner._schedule(box_empty, specs)
    # the longest runs per object first (box_empty._COST: blind exploration's, measured)
    assert [specs[i]["strategy"] for i in order] == ["blind_exploration", "random_blind", "vision"]
    reverse = list(range(len(specs)))[::-1]
    results, seconds = runner._pool_map(_canned_box_trial, specs, reverse, 1, False, "t")
    assert [r["strategy"] for r in results] == [s["strategy"] for s in specs]
    assert len(seconds) == len(specs)


def test_the_json_does_not_depend_on_the_workers(canned):
    one, _ = run_experiment("box-empty", trials=2, seeds=[0, 1], workers=1, progress=False)
    many, _ = run_experiment("box-empty", trials=2, seeds=[0, 1], workers=16, progress=False)
    # at most one per trial and one per core
    assert many["provenance"]["workers"] == min(12, os.cpu_count() or 1)
    assert json.dumps(_deterministic(one)) == json.dumps(_deterministic(many))
    assert one["timing"]["worker_s"] >= 0 and len(many["timing"]["trial_wall_s"]) == 12


def test_grasp_robustness_rates_carry_intervals(canned):
    summary, _ = run_experiment(
        "grasp-robustness", trials=2, seeds=[0, 1], workers=1, progress=False
    )
    naive = summary["conditions"]["naive"]
    assert naive["trials"] == 2 * 2 * 2  # objects x trials x seeds, pooled
    lo, hi = naive["ci95"]
    assert lo <= naive["rate"] <= hi
    assert set(naive["per_seed"]) == {"0", "1"}
    assert sum(p["trials"] for p in naive["per_seed"].values()) == naive["trials"]
    assert set(naive["per_object"]["can"]) == {"success", "trials", "rate", "ci95"}
    robust = summary["conditions"]["robust"]
    assert robust["success"] == robust["trials"] and robust["ci95"][1] == 1.0
    assert "robust 100 % [" in summary["headline"] and "seeds 0,1" in summary["headline"]


def test_cross_embodiment_summary_of_canned_runs():
    runs = [
        {
            "embodiment": e,
            "run": r,
            "seed": s * 1000 + r,
            "experiment_seed": s,
            "push_outcome": "success",
            "pick_outcome": "success" if r else "failure",
            "success": bool(r),
            "verified": bool(r),
        }
        for s in (0, 1)
        for e in ("tombatossals", "melfa")
        for r in range(3)
    ]
    summary = cross_embodiment.summarize(runs, [0, 1])
    melfa = summary["embodiments"]["melfa"]
    assert melfa["runs"] == 6 and melfa["success"] == 4
    assert melfa["success_ci95"] == [0.3, 0.903]  # Wilson, 4 of 6
    assert melfa["per_seed"]["1"] == {"runs": 3, "success": 2, "verified": 2}
    assert "melfa 4/6 [30, 90] %" in summary["headline"]


# -- the command line -----------------------------------------------------------------------------


def test_cli_seeds_pools_and_records_the_command(canned, tmp_path, capsys):
    out = tmp_path / "results"
    rc = main(
        ["experiment", "box-empty", "--seeds", "0,1", "--trials", "1", "--workers", "1"]
        + ["--out", str(out), "--quiet"]
    )
    assert rc == 0
    data = json.loads((out / "box_empty.json").read_text())
    assert data["seeds"] == [0, 1] and len(data["trials"]) == 6
    assert data["provenance"]["command"] == (
        f"mp-gym experiment box-empty --trials 1 --seeds 0,1 --workers 1 --out {out} --quiet"
    )
    assert "box-empty: seeds 0,1: " in capsys.readouterr().out
    canned.clear()
    argv = ["experiment", "box-empty", "--seed", "5", "--trials", "1", "--workers", "1", "--quiet"]
    assert main(argv) == 0
    assert {c["experiment_seed"] for c in canned} == {5}


def test_cli_seed_and_seeds_together_is_a_usage_error(canned, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["experiment", "box-empty", "--seed", "1", "--seeds", "0,1", "--trials", "1"])
    assert exit_.value.code == 2
    assert "not allowed with argument --seed" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_:
        main(["experiment", "box-empty", "--seeds", "0,,1"])
    assert exit_.value.code == 2
    assert canned == []


def _at_commit(monkeypatch, commit: str = "a" * 40, dirty: bool = False) -> None:
    """The provenance reads ``commit`` (``dirty``: with uncommitted changes) as the checkout's."""
    from mp_gym import provenance

    monkeypatch.setattr(provenance, "git_state", lambda path=None: (commit, dirty))


def test_a_stopped_run_resumes_from_its_journal(canned, tmp_path, monkeypatch):
    _at_commit(monkeypatch)
    kwargs = dict(trials=2, workers=1, out=tmp_path, progress=False)
    full, _ = run_experiment("box-empty", seeds=[0, 1], **kwargs)
    journal = runner.journal_path(tmp_path, "box-empty")
    lines = journal.read_text().splitlines()
    assert len(lines) == len(canned) == 12  # one line per trial, as each finished
    record = json.loads(lines[0])
    assert record["commit"] == "a" * 40 and record["dirty"] is False
    assert set(record) == {"spec", "result", "wall_s", "commit", "dirty", "cpu"}
    assert record["spec"] == canned[0] and record["result"]["attempts"] > 0
    # stopped after 5 trials, while the 6th line was being written
    journal.write_text("\n".join(lines[:5]) + "\n" + lines[5][:40])
    canned.clear()
    resumed, _ = run_experiment("box-empty", seeds=[0, 1], resume=True, **kwargs)
    assert len(canned) == 7  # only the trials not recorded
    assert _deterministic(json.loads(json.dumps(resumed))) == _deterministic(
        json.loads(json.dumps(full))
    )
    assert resumed["provenance"]["resumed"]["trials"] == 5
    assert len(resumed["timing"]["trial_wall_s"]) == 12
    assert [json.loads(x) for x in journal.read_text().splitlines()[:5]] == [
        json.loads(x) for x in lines[:5]
    ]  # the cut line dropped, the new ones after the kept
    assert len(journal.read_text().splitlines()) == 12
    # a seed more: only its trials run, the others come from the journal
    canned.clear()
    more, _ = run_experiment("box-empty", seeds=[0, 1, 2], resume=True, **kwargs)
    assert {spec["experiment_seed"] for spec in canned} == {2} and len(canned) == 6
    assert more["provenance"]["resumed"]["trials"] == 12 and more["seeds"] == [0, 1, 2]
    # without --resume a run starts over
    canned.clear()
    run_experiment("box-empty", seeds=[0], **kwargs)
    assert len(canned) == 6 and len(journal.read_text().splitlines()) == 6


def test_resume_refuses_trials_of_other_code(canned, tmp_path, monkeypatch, capsys):
    _at_commit(monkeypatch)
    kwargs = dict(trials=1, workers=1, out=tmp_path, progress=False, resume=True)
    run_experiment("box-empty", **kwargs)
    journal = runner.journal_path(tmp_path, "box-empty")
    before = journal.read_text()
    canned.clear()
    _at_commit(monkeypatch, "b" * 40)
    with pytest.raises(MpGymError, match="recorded by commit aaaaaaaaaa, this is bbbbbbbbbb"):
        run_experiment("box-empty", **kwargs)
    _at_commit(monkeypatch, "a" * 40, dirty=True)
    with pytest.raises(MpGymError, match="uncommitted changes: a journal's trials are reused"):
        run_experiment("box-empty", **kwargs)
    _at_commit(monkeypatch, None, None)
    with pytest.raises(MpGymError, match="not a git checkout"):
        run_experiment("box-empty", **kwargs)
    _at_commit(monkeypatch)
    journal.write_text("{}\n" + before)
    with pytest.raises(MpGymError, match=r"trials.jsonl:1: not a trial record"):
        run_experiment("box-empty", **kwargs)
    first, *others = before.splitlines()
    record = json.loads(first)
    record["result"].pop("attempts")  # a hand-edited result
    journal.write_text("\n".join([json.dumps(record), *others]) + "\n")
    with pytest.raises(MpGymError, match=r"records do not summarize \(KeyError: 'attempts'\)"):
        run_experiment("box-empty", **kwargs)
    journal.write_text(before)
    assert canned == [] and journal.read_text() == before  # nothing ran, nothing lost
    with pytest.raises(MpGymError, match="give --out"):
        run_experiment("box-empty", trials=1, workers=1, progress=False, resume=True)
    assert main(["experiment", "box-empty", "--trials", "1", "--resume", "--quiet"]) == 2
    assert "give --out" in capsys.readouterr().err
    rc = main(["experiment", "box-empty", "--trials", "1", "--out", str(tmp_path), "--resume"])
    assert rc == 0 and canned == []  # all recorded already


def _unwritable(monkeypatch, path):
    """Writing into ``path`` fails, as it does on a read-only file system (even for root)."""
    real = outputs.tempfile.TemporaryFile

    def temporary_file(*args, dir=None, **kwargs):
        if str(dir) == str(path):
            raise PermissionError(13, "Permission denied")
        return real(*args, dir=dir, **kwargs)

    monkeypatch.setattr(outputs.tempfile, "TemporaryFile", temporary_file)


@pytest.mark.parametrize("case", ["file", "under a file", "not writable", "json is a folder"])
def test_cli_bad_out_fails_before_any_trial(canned, tmp_path, capsys, monkeypatch, case):
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    if case == "file":
        out, why = a_file, "is a file"
    elif case == "under a file":
        out, why = a_file / "results", "which is a file"
    elif case == "not writable":
        out, why = tmp_path / "locked", "cannot write there (Permission denied)"
        out.mkdir()
        _unwritable(monkeypatch, out)
    else:
        out, why = tmp_path / "r", "is a directory"
        (out / "box_empty.json").mkdir(parents=True)
    before = sorted(tmp_path.rglob("*"))
    rc = main(["experiment", "box-empty", "--trials", "1", "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and str(out) in err and why in err, err
    assert canned == []  # nothing ran
    assert sorted(tmp_path.rglob("*")) == before  # nothing written


def test_cli_all_checks_out_for_every_experiment_first(canned, tmp_path, capsys):
    out = tmp_path / "r"
    (out / "cross_embodiment.json").mkdir(parents=True)  # the last of "all"
    assert main(["experiment", "all", "--trials", "1", "--out", str(out), "--quiet"]) == 2
    assert canned == []
    assert "cross_embodiment.json" in capsys.readouterr().err


def test_cli_all_prints_the_total_and_writes_sec5(canned, tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["experiment", "all", "--trials", "1", "--out", str(out), "--quiet"]) == 0
    sec5 = json.loads((out / "sec5.json").read_text())
    parts = {
        name: json.loads((out / f"{name.replace('-', '_')}.json").read_text())
        for name in ("grasp-robustness", "box-empty", "cross-embodiment")
    }
    assert set(sec5["experiments"]) == set(parts)
    for name, doc in parts.items():
        assert sec5["experiments"][name]["wall_s"] == doc["provenance"]["wall_s"]
    total = sum(doc["provenance"]["wall_s"] for doc in parts.values())
    assert sec5["total_wall_s"] == pytest.approx(total, abs=0.011)
    assert sec5["provenance"]["command"].startswith("mp-gym experiment all")
    assert sec5["provenance"]["wall_s"] == sec5["total_wall_s"]
    assert f"Sec. 5: {sec5['total_wall_s']} s wall in all" in capsys.readouterr().out
