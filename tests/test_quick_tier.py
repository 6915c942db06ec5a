"""The quick tier's check in conftest.py: a test not marked slow fails when it starts a Python
subprocess, integrates more than QUICK_STEP_BUDGET steps in all or builds a panel, and says
which rule and how to fix it; a slow test may do all three."""
import pytest

from conftest import ROOT

# Each rule broken, steps added up over a test's solves and its forked workers, and a slow test
# and one just within the budget that pass.
INNER_TESTS = '''
import exudyn as exu
import pytest
from exudyn.itemInterface import MassPoint, NodePoint

from conftest import QUICK_STEP_BUDGET, runs


def integrate(steps):
    """A free mass point, `steps` steps of Exudyn's implicit solver."""
    system = exu.SystemContainer()
    mbs = system.AddSystem()
    mbs.AddObject(MassPoint(mass=1.0, nodeNumber=mbs.AddNode(NodePoint(initialVelocities=[1.0, 0.0, 0.0]))))
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.timeIntegration.numberOfSteps = steps
    settings.timeIntegration.endTime = steps * 1e-3
    settings.timeIntegration.verboseMode = 0
    settings.solution.file.write = False
    assert exu.SolveDynamic(mbs, settings)


def test_command_line():
    runs("list")


def test_within_budget():
    integrate(QUICK_STEP_BUDGET)


def test_over_budget_in_two_solves():
    integrate(QUICK_STEP_BUDGET // 2)
    integrate(QUICK_STEP_BUDGET - QUICK_STEP_BUDGET // 2 + 1)


def test_over_budget_in_a_forked_worker():
    import multiprocessing

    with multiprocessing.get_context("fork").Pool(1) as pool:
        pool.map(integrate, [QUICK_STEP_BUDGET + 1])


def test_panel_build():
    from models import panel, parameters

    panel._build_fem(parameters.resolve({"panel_mesh_size": 0.5, "panel_mode_count": 2}))


@pytest.mark.slow
def test_slow_over_budget():
    integrate(QUICK_STEP_BUDGET + 1)
'''


@pytest.mark.slow
def test_quick_tier_rules_fail_unmarked_tests_and_say_why(pytester, monkeypatch):
    from conftest import QUICK_STEP_BUDGET

    monkeypatch.setenv("PYTHONPATH", str(ROOT))   # this checkout's models, runs and joints
    pytester.makeconftest((ROOT / "tests" / "conftest.py").read_text(encoding="utf-8"))
    pytester.makeini("[pytest]\nmarkers = slow: slow\n")
    pytester.makepyfile(test_inner=INNER_TESTS)
    result = pytester.runpytest_subprocess()

    result.assert_outcomes(passed=2, failed=4)
    result.stdout.fnmatch_lines([
        "*_ test_command_line _*",
        "*rule (a) a quick test starts no Python subprocess: it ran * -m runs list. Mark it @pytest.mark.slow*",
        "*_ test_over_budget_in_two_solves _*",
        f"*rule (b) *QUICK_STEP_BUDGET = {QUICK_STEP_BUDGET} *: it integrated {QUICK_STEP_BUDGET + 1}. Mark it*",
        "*_ test_over_budget_in_a_forked_worker _*",
        f"*rule (b) *: it integrated {QUICK_STEP_BUDGET + 1}. Mark it*",
        "*_ test_panel_build _*",
        "*rule (c) a quick test builds no panel FE model: *panel_mesh_size = 0.5 m*. Mark it @pytest.mark.slow*",
    ])
