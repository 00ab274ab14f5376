import os
import subprocess
import sys

import pytest

from mp_gym.cli import main
from mp_gym.paths import library_asms


@pytest.mark.parametrize("path", library_asms(), ids=lambda p: p.name)
def test_check_library(path, capsys):
    assert main(["check", str(path)]) == 0
    assert "ok" in capsys.readouterr().out


def test_check_invalid_prints_file_line_element_reason(tmp_path, capsys):
    bad = tmp_path / "bad.xml"
    bad.write_text('<statemachine name="t">\n<state name="a" type="grap"/>\n</statemachine>')
    assert main(["check", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"{bad}:2: state: unknown state type 'grap'")
    assert "Traceback" not in err


def test_check_missing_file_and_unknown_embodiment(tmp_path, capsys):
    assert main(["check", str(tmp_path / "none.xml")]) == 2
    assert "cannot read the file" in capsys.readouterr().err
    assert main(["check", str(library_asms()[0]), "--embodiment", "r2d2"]) == 2
    assert "unknown embodiment 'r2d2'" in capsys.readouterr().err


def test_list_names_the_vocabulary(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for word in (
        "move",
        "slide",
        "grasp_stable",
        "hardware_failure",
        "tombatossals",
        "melfa",
        "grasp_lift.xml",
    ):
        assert word in out


def test_console_script_never_prints_a_traceback(tmp_path):
    bad = tmp_path / "bad.xml"
    bad.write_bytes(b'<!DOCTYPE x [<!ENTITY a "b">]><statemachine name="&a;"/>')
    result = subprocess.run(
        [sys.executable, "-m", "mp_gym.cli", "check", str(bad)], capture_output=True, text=True
    )
    assert result.returncode == 2
    assert result.stderr.startswith(f"{bad}:1:") and "Traceback" not in result.stderr


def test_run_exit_codes_and_json_error_kinds(tmp_path, capsys):
    import json

    from mp_gym.paths import asm_dir

    bad = tmp_path / "dtd.xml"
    bad.write_text('<!DOCTYPE x><statemachine name="a"/>')
    assert main(["run", str(bad), "--embodiment", "melfa", "--json"]) == 2
    assert json.loads(capsys.readouterr().out)["error"]["kind"] == "parse"
    slide = str(asm_dir() / "slide_flat.xml")
    assert main(["run", slide, "--embodiment", "melfa", "--json"]) == 2
    error = json.loads(capsys.readouterr().out)["error"]
    assert error["kind"] == "translation" and "slide_object" in error["message"]
    grasp = str(asm_dir() / "grasp_lift.xml")
    assert main(["run", grasp, "--embodiment", "tombatossals", "--set", "x=1"]) == 2
    assert "expected PARAM=x,y,z" in capsys.readouterr().err
    assert main(["run", grasp, "--embodiment", "tombatossals", "--scene", "nowhere"]) == 2
    assert "unknown scene 'nowhere'" in capsys.readouterr().err
    assert main(["run", grasp, "--embodiment", "tombatossals", "--json"]) == 0
    trace = json.loads(capsys.readouterr().out)
    assert trace["outcome"] == "success" and trace["steps"][2]["controller"].endswith("grasp")


def test_version_is_the_installed_distributions(capsys):
    from importlib.metadata import version

    import mp_gym

    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out.strip() == f"mp-gym {mp_gym.__version__}"
    assert mp_gym.__version__ == version("mp-gym")  # pyproject.toml and the package agree


def _no_work(monkeypatch):
    """Any trial or rollout is a test failure: the input checks must come first."""

    def refuse(*args, **kwargs):
        raise AssertionError("work started before the input was checked")

    monkeypatch.setattr("mp_gym.experiments.grasp_robustness.run_trial", refuse)
    monkeypatch.setattr("mp_gym.experiments.box_empty.run_trial", refuse)
    monkeypatch.setattr("mp_gym.rollout.run_asm", refuse)


def _bad_inputs(tmp_path):
    from mp_gym.paths import asm_dir

    plan = str(asm_dir() / "pick_and_place.xml")
    afile = tmp_path / "afile"
    afile.write_text("x")
    fifo = tmp_path / "plan.xml"
    os.mkfifo(fifo)
    experiment = ["experiment", "grasp-robustness", "--trials", "1"]
    run = ["run", plan, "--embodiment", "melfa"]
    return {
        "out is a file": ([*experiment, "--out", str(afile)], "is a file"),
        "out under a file": ([*experiment, "--out", str(afile / "sub")], "which is a file"),
        "out unwritable": ([*experiment, "--out", "/proc/mp_gym_out"], "cannot write there"),
        "negative seed": ([*experiment, "--seed", "-1"], "non-negative"),
        "empty embodiment": (["check", plan, "--embodiment", ""], "unknown embodiment ''"),
        "video unwritable": ([*run, "--video", "/proc/mp_gym.mp4"], "cannot write there"),
        "video as text": ([*run, "--video", str(tmp_path / "v.txt")], "unknown file type '.txt'"),
        "video no suffix": ([*run, "--video", str(tmp_path / "v")], "(no suffix)"),
        "video under a file": ([*run, "--video", str(afile / "v.mp4")], "which is a file"),
        "record as text": (
            [*run, "--record", str(tmp_path / "r.txt")],
            "valid: a path ending .npz",
        ),
        "set twice": ([*run, "--set", "place=0,0,0", "--set", "place=0,0,1"], "given twice"),
        "set too far": (["check", plan, "--set", "place=1e5,0,0"], "within +-1000 m"),
        "plan is a fifo": (["check", str(fifo)], "not a regular file"),
        "plan is a folder": (["check", str(tmp_path)], "a directory"),
        "robot for box-empty": (
            ["experiment", "box-empty", "--embodiment", "melfa"],
            "--embodiment applies to grasp-robustness only",
        ),
        "unknown robot": ([*experiment, "--embodiment", "melfo"], "did you mean 'melfa'"),
    }


@pytest.mark.parametrize(
    "case",
    [
        "out is a file",
        "out under a file",
        "out unwritable",
        "negative seed",
        "empty embodiment",
        "video unwritable",
        "video as text",
        "video no suffix",
        "video under a file",
        "record as text",
        "set twice",
        "set too far",
        "plan is a fifo",
        "plan is a folder",
        "robot for box-empty",
        "unknown robot",
    ],
)
def test_bad_paths_seeds_names_and_files_are_one_line_exit_2_before_any_work(
    case, tmp_path, monkeypatch, capsys
):
    _no_work(monkeypatch)
    argv, says = _bad_inputs(tmp_path)[case]
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own usage errors
        code = exc.code
    err = capsys.readouterr().err.strip()
    assert code == 2 and says in err
    assert len(err.splitlines()) == 1 or err.splitlines()[0].startswith("usage:")
    assert "Traceback" not in err


def test_check_names_the_line_of_a_state_the_robot_cannot_translate(capsys):
    from mp_gym.paths import asm_dir

    slide = asm_dir() / "slide_flat.xml"
    line = next(i for i, t in enumerate(slide.read_text().splitlines(), 1) if "slide_object" in t)
    assert main(["check", str(slide), "--embodiment", "melfa"]) == 2
    assert capsys.readouterr().err.startswith(f"{slide}:{line}: state 'slide_object': ")
    assert main(["run", str(slide), "--embodiment", "melfa"]) == 2
    assert capsys.readouterr().err.startswith(f"{slide}:{line}: translation error: ")


def test_two_runs_with_one_seed_differ_only_in_their_timing(capsys):
    import json

    from mp_gym.paths import asm_dir

    plan = str(asm_dir() / "grasp_lift.xml")
    traces = []
    for _ in range(2):
        assert main(["run", plan, "--embodiment", "melfa", "--seed", "4", "--json"]) in (0, 1)
        trace = json.loads(capsys.readouterr().out)
        assert set(trace["timing"]) == {"wall_time", "step_wall_times"}
        trace.pop("timing")
        traces.append(trace)
    assert traces[0] == traces[1]


def test_workers_are_capped_at_the_cores_and_the_trials():
    from mp_gym.experiments.runner import run_experiment

    summary, _ = run_experiment("cross-embodiment", trials=1, workers=48, progress=False)
    assert summary["provenance"]["workers"] <= min(os.cpu_count() or 1, 2)


def test_experiment_refuses_fewer_than_one_worker(tmp_path, capsys):
    """0 or -2 workers are a mistake, not a request for 1: refused before any trial runs."""
    for workers in ("0", "-2"):
        argv = ["experiment", "cross-embodiment", "--trials", "1", "--workers", workers]
        assert main([*argv, "--out", str(tmp_path / workers)]) == 2
        assert f"--workers must be at least 1, got {workers}" in capsys.readouterr().err
        assert not list((tmp_path / workers).glob("*.json"))


def test_run_names_an_invalid_plans_line_once(tmp_path, capsys):
    bad = tmp_path / "bad.xml"
    bad.write_text('<statemachine name="t">\n<state name="a" type="grap"/>\n</statemachine>')
    assert main(["run", str(bad), "--embodiment", "melfa"]) == 2
    err = capsys.readouterr().err
    assert err.count(f"{bad}:2:") == 1 and "unknown state type 'grap'" in err


def test_experiment_strategies_names_what_is_wrong(capsys):
    """``--strategies`` selects box-empty's strategies; an unknown one, or another experiment,
    is refused before any trial runs, naming what would be right."""
    from mp_gym.experiments import box_empty

    assert main(["experiment", "box-empty", "--strategies", "vision,telepathy"]) == 2
    assert "unknown telepathy; valid: random_blind, blind_exploration, vision" in (
        capsys.readouterr().err
    )
    assert main(["experiment", "grasp-robustness", "--strategies", "vision"]) == 2
    assert "applies to box-empty only" in capsys.readouterr().err
    specs = box_empty.trial_specs(2, 1, strategies=("vision",))
    full = [s for s in box_empty.trial_specs(2, 1) if s["strategy"] == "vision"]
    assert specs == full  # a strategy's trials are the same whether run alone or with the others
