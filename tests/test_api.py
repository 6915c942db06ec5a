"""The Python API (runs.api): the README's example, the same numbers as the command line, the
same run folder, and clear errors."""
import json
import re
import subprocess
import sys

import pytest

from conftest import ROOT, SHORT, SHORT_ARGS, runs
from models.parameters import ParameterError
from runs.api import UsageError, run_case


def readme_example() -> str:
    """The first python code block of the README."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    return re.search(r"```python\n(.*?)```", text, re.S).group(1)


@pytest.mark.slow
def test_readme_example_runs_and_prints_the_metric():
    code = readme_example()
    assert len(code.strip().splitlines()) < 10
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert float(result.stdout.split()[-1]) > 0.0


@pytest.mark.slow
def test_run_case_equals_the_command_line_summary(tmp_path):
    assert runs("free", "--connection", "magnetic", "--out", str(tmp_path), *SHORT_ARGS).returncode == 0
    summary = json.loads((tmp_path / "free" / "magnetic" / "summary.json").read_text())
    in_memory = run_case("free", "magnetic", **SHORT)
    assert json.loads(json.dumps(in_memory.metrics)) == summary["metrics"]
    assert in_memory.folder is None and in_memory.parameters["free_duration"] == 0.2


def test_run_case_writes_the_cli_run_folder(tmp_path):
    result = run_case("free", "ideal", params={"panel_model": "rigid"}, out=tmp_path, free_duration=0.1)
    folder = tmp_path / "free" / "ideal"
    assert result.folder == folder
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["metrics"]["camera_attitude_error_max_deg"] == result.metrics["camera_attitude_error_max_deg"]
    assert (folder / "sensors" / "camera_attitude_error.txt").is_file()
    assert {p.name for p in (folder / "plots").iterdir()} == {"spacecraft_attitude.png", "camera_attitude_error.png"}


@pytest.mark.parametrize("call, error, message", [
    (lambda: run_case("fre", "ideal"), UsageError, "unknown case 'fre'; did you mean 'free'?"),
    (lambda: run_case("free", "magnet"), UsageError, "unknown connection 'magnet'; did you mean 'magnetic'?"),
    (lambda: run_case("free", "ideal", bus_mas=1.0), ParameterError, "did you mean 'bus_mass'?"),
    (lambda: run_case("free", "magnetic", mag_sign="physical", mag_kp_radial=100.0), ParameterError,
     "allow_unstable=True"),
])
def test_bad_input_is_refused_before_running(call, error, message):
    with pytest.raises(error, match=re.escape(message)):
        call()


def test_readme_connection_example_plugs_in(monkeypatch):
    """The README's "Adding a connection" module, registered as its registry line says, runs."""
    from joints import CONNECTIONS

    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(encoding="utf-8"), re.S)
    module = next(b for b in blocks if b.startswith("# joints/spring.py"))
    namespace = {}
    exec(compile(module, "joints/spring.py", "exec"), namespace)
    monkeypatch.setitem(CONNECTIONS, "spring", namespace["CONNECTION"])
    result = run_case("free", "spring", **SHORT)
    assert 0.0 < result.metrics["camera_attitude_error_max_deg"] < 1.0
    # a bare connector's force pair is not collinear (no reaction moment: docs/model.md), so the
    # drift is that of the u x f moment, not the 1e-7 of the project's bearings
    assert result.metrics["angular_momentum_drift"] < 1e-5
