"""The project's layout rules (DEVELOPERS.md): paper numbers live once, in models/parameters.py;
physics is importable without Exudyn; every connection module has the same interface."""
import re
import subprocess
import sys
from pathlib import Path

import pytest

from joints import CONNECTIONS

ROOT = Path(__file__).resolve().parents[1]
SOURCES = [p for folder in ("models", "joints", "runs") for p in (ROOT / folder).glob("*.py")]
# Table 1, Table 2 and Sec. 4.2 numbers as printed (SI-converted where parameters.py converts them)
PAPER_NUMBERS = ["2000.0", "41.4", "1000.0, 800.0, 600.0", "7.77", "124.21", "131.97", "2.2",
                 "339.44", "183.8", "456.57", "455.151", "750.0", "800.0", "0.33", "0.65"]


@pytest.mark.parametrize("number", PAPER_NUMBERS)
def test_paper_numbers_live_only_in_parameters(number):
    pattern = re.compile(rf"(?<![\d.]){re.escape(number)}(?![\d])")
    homes = [p.relative_to(ROOT).as_posix() for p in SOURCES if pattern.search(p.read_text())]
    assert homes == ["models/parameters.py"]


def test_physics_imports_without_exudyn():
    code = ("import sys; sys.modules['exudyn'] = None\n"
            "import models.parameters, models.geometry, models.momentum, joints.magnetic\n")
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


@pytest.mark.parametrize("name", list(CONNECTIONS))
def test_connection_interface(name):
    module = CONNECTIONS[name]
    assert callable(module.attach) and callable(module.summarize) and module.__doc__
