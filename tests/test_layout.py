"""The project's layout rules (DEVELOPERS.md): paper numbers live once, in models/parameters.py;
physics is importable without Exudyn; every connection module has the same interface."""
import ast
import math
import subprocess
import sys
import tokenize
from pathlib import Path

import pytest

from joints import CONNECTIONS

ROOT = Path(__file__).resolve().parents[1]
SOURCES = [p for folder in ("models", "joints", "runs") for p in (ROOT / folder).glob("*.py")]
# Table 1, Table 2 and Sec. 4.2 numbers (SI-converted where parameters.py converts them)
PAPER_NUMBERS = [2000.0, 41.4, 1000.0, 800.0, 600.0, 7.77, 124.21, 131.97, 2.2, 339.44e3, 183.8e3,
                 456.57, 455.151, 750.0, 0.33, 0.65, 0.1e-3]


def numeric_literals(path: Path) -> set[float]:
    """Values of the number literals in a Python file (comments and docstrings do not count)."""
    with path.open("rb") as source:
        literals = [token.string for token in tokenize.tokenize(source.readline) if token.type == tokenize.NUMBER]
    return {float(ast.literal_eval(literal)) for literal in literals if not literal.endswith(("j", "J"))}


@pytest.mark.parametrize("number", PAPER_NUMBERS)
def test_paper_numbers_live_only_in_parameters(number):
    homes = [p.relative_to(ROOT).as_posix() for p in SOURCES
             if any(math.isclose(number, value, rel_tol=1e-12) for value in numeric_literals(p))]
    assert homes == ["models/parameters.py"]


def test_physics_imports_without_exudyn():
    code = ("import sys; sys.modules['exudyn'] = None\n"
            "import models.parameters, models.geometry, models.momentum, joints.magnetic\n")
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


@pytest.mark.parametrize("name", list(CONNECTIONS))
def test_connection_interface(name):
    module = CONNECTIONS[name]
    assert callable(module.attach) and module.__doc__
