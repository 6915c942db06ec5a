"""The project's layout rules: paper numbers live once, in models/parameters.py; physics is
importable without Exudyn; every registered connection fulfils the Connection contract; imports
go one way (nothing imports the command line); no text points outside the repository."""
import ast
import inspect
import math
import subprocess
import sys
import tokenize
from pathlib import Path

import pytest

from joints import CONNECTIONS
from joints.connection import Connection
from models.parameters import PARAMETERS, resolve

ROOT = Path(__file__).resolve().parents[1]
SOURCES = [p for folder in ("models", "joints", "runs") for p in (ROOT / folder).rglob("*.py")]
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


@pytest.mark.slow
def test_physics_imports_without_exudyn():
    code = ("import sys; sys.modules['exudyn'] = None\n"
            "import models.parameters, models.geometry, models.momentum, models.maneuvers, joints.magnetic, "
            "joints.amb, joints.clearance, models.hooks, runs.analysis.pointing, runs.analysis.spectra, "
            "runs.analysis.stability, runs.analysis.campbell\n")
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


@pytest.mark.parametrize("name", list(CONNECTIONS))
def test_connections_fulfil_the_contract(name):
    """Registered under their own name, with a summary, an attach function that takes the
    contract's arguments, force-law values that models.parameters knows, problem checks that
    accept the default parameters, and a curve colour of its own (the comparison plots)."""
    connection = CONNECTIONS[name]
    assert isinstance(connection, Connection) and connection.name == name and connection.summary
    inspect.signature(connection.attach).bind("mbs", "bodies", "params", sensor_dir=None)   # TypeError if not
    others = [c.style.get("color") for c in CONNECTIONS.values() if c is not connection]
    assert connection.style.get("color") and connection.style["color"] not in others
    assert set(connection.force_laws) <= set(PARAMETERS["force_law"].choices)
    assert connection.parameter_problems(resolve()) == []
    assert connection.stability_problems(resolve()) == []


def test_nothing_imports_the_command_line():
    importers = [p.relative_to(ROOT).as_posix() for p in SOURCES if p.name not in ("cli.py", "__main__.py")
                 and any(isinstance(node, (ast.Import, ast.ImportFrom)) and "runs.cli" in ast.unparse(node)
                         for node in ast.walk(ast.parse(p.read_text(encoding="utf-8"))))]
    assert importers == []


def test_no_text_points_outside_the_repository():
    words = ("MODEL" + "-NOTES", "../" + "shared", "DEVELOPERS" + ".md")    # not spelt out: this file is read too
    texts = [p for p in ROOT.rglob("*") if p.is_file() and p.suffix in (".py", ".md", ".toml", ".txt")
             and not any(part in (".git", ".venv", "results") or part.endswith(".egg-info")
                         for part in p.relative_to(ROOT).parts)]
    outside = [p.relative_to(ROOT).as_posix() for p in texts
               if any(word in p.read_text(encoding="utf-8", errors="replace") for word in words)]
    assert outside == []
