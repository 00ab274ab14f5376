"""mp_gym.provenance: what a result records about where it came from, and that it never fails
for want of git or of a checkout."""

import shutil
import subprocess
import sys

import pytest

from mp_gym import provenance as prov
from mp_gym.errors import MpGymError

KEYS = {
    "commit",
    "dirty",
    "command",
    "cpu",
    "python",
    "mujoco",
    "numpy",
    "numerics",
    "seeds",
    "workers",
    "wall_s",
    "perturb",
}


def test_the_keys_and_the_values_given(monkeypatch):
    monkeypatch.delenv("MPGYM_PERTURB", raising=False)
    p = prov.provenance(seeds=[0, 1, 2], workers=2, wall_s=12.345, command="mp-gym x")
    assert set(p) == KEYS
    assert p["seeds"] == [0, 1, 2] and p["workers"] == 2 and p["wall_s"] == 12.35
    assert p["command"] == "mp-gym x" and p["perturb"] is None
    import mujoco
    import numpy

    assert p["mujoco"] == mujoco.__version__ and p["numpy"] == numpy.__version__
    assert p["python"].count(".") == 2 and p["cpu"]
    assert p["commit"] is None or (len(p["commit"]) == 40 and isinstance(p["dirty"], bool))


def test_perturb_and_the_default_command(monkeypatch):
    monkeypatch.setenv("MPGYM_PERTURB", "7")
    monkeypatch.setattr(sys, "argv", ["mp-gym", "experiment", "box-empty"])
    p = prov.provenance()
    assert p["perturb"] == 7
    assert p["command"] == "mp-gym experiment box-empty"
    assert p["seeds"] is None and p["wall_s"] is None
    monkeypatch.setenv("MPGYM_PERTURB", " ")
    assert prov.provenance()["perturb"] is None  # empty: no perturbation
    monkeypatch.setenv("MPGYM_PERTURB", "lots")
    with pytest.raises(MpGymError, match="MPGYM_PERTURB"):  # the same refusal as a run's
        prov.provenance()


def test_no_git_no_commit(monkeypatch):
    def missing(*args, **kwargs):
        raise FileNotFoundError("git")

    monkeypatch.setattr(prov.subprocess, "run", missing)
    assert prov.git_state() == (None, None)
    p = prov.provenance()
    assert p["commit"] is None and p["dirty"] is None


def test_not_a_checkout(tmp_path):
    assert prov.git_state(tmp_path) == (None, None)
    (tmp_path / "inner").mkdir()
    assert prov.git_state(tmp_path / "inner") == (None, None)


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git")
def test_commit_and_dirty_of_a_checkout(tmp_path):
    def git(*args):
        subprocess.run(
            ["git", "-c", "user.name=t", "-c", "user.email=t@t", *args],
            cwd=tmp_path,
            check=True,
            capture_output=True,
        )

    git("init", "-q")
    (tmp_path / "a.txt").write_text("a\n")
    git("add", "a.txt")
    git("commit", "-q", "-m", "a")
    commit, dirty = prov.git_state(tmp_path)
    assert commit is not None and len(commit) == 40 and dirty is False
    (tmp_path / "untracked.txt").write_text("not tracked: not dirty\n")
    assert prov.git_state(tmp_path) == (commit, False)
    (tmp_path / "a.txt").write_text("changed\n")
    assert prov.git_state(tmp_path) == (commit, True)
    # a folder inside a checkout is not that checkout (an installed package in a venv is not)
    (tmp_path / "sub").mkdir()
    assert prov.git_state(tmp_path / "sub") == (None, None)


def test_cpu_falls_back_to_platform(monkeypatch):
    class NoCpuinfo:
        def __init__(self, *args):
            pass

        def read_text(self):
            raise OSError("no /proc")

    monkeypatch.setattr(prov, "Path", NoCpuinfo)
    monkeypatch.setattr(prov.platform, "processor", lambda: "")
    monkeypatch.setattr(prov.platform, "machine", lambda: "x86_64")
    assert prov.cpu_model() == "x86_64"
