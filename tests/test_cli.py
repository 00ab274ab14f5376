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
