"""Reuse of finished runs and stored results: only when the physics parameters, the code that
computes them and the library versions match; parameters that do not affect results (replay,
tooling) do not count."""
import inspect
import json
import shutil
from pathlib import Path
from types import SimpleNamespace

import pytest

from models.parameters import PARAMETERS, resolve
from runs import api
from runs.core import outputs

CASE = SimpleNamespace(name="free", description="d", paper_reference="r")
RESULT = SimpleNamespace(simulated_time_s=1.0, wall_time_s=0.5, solver={}, metrics={"m": 1.0})


@pytest.fixture
def finished(tmp_path):
    params = resolve()
    outputs.write_summary(tmp_path, CASE, "ideal", params, RESULT)
    return tmp_path, params


def test_summary_records_the_run_key_and_versions(finished):
    folder, params = finished
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["run_key"] == outputs.run_key(params)
    assert len(summary["run_key"]["code_sha256"]) == 64
    assert set(summary["versions"]) >= {"satellite-bearings", "exudyn", "numpy", "scipy", "ngsolve",
                                        "netgen-mesher", "python"}


def test_same_parameters_reuse_and_physics_changes_do_not(finished):
    folder, params = finished
    assert outputs.finished_with(folder, params)
    assert not outputs.finished_with(folder, resolve({"restitution": 0.8}))


@pytest.mark.parametrize("name", [n for n, p in PARAMETERS.items() if not p.affects_results])
def test_parameters_that_do_not_affect_results_do_not_force_a_rerun(finished, name):
    folder, params = finished
    assert outputs.finished_with(folder, resolve({name: 2 * PARAMETERS[name].value}))


def test_changed_model_code_forces_a_rerun(finished, monkeypatch):
    folder, params = finished
    monkeypatch.setattr(outputs, "code_hash", lambda: "0" * 64)
    assert not outputs.finished_with(folder, params)


def test_sensor_sampling_is_not_output_only():
    """The metrics are taken from the sampled sensors (a maximum over samples), so output_period
    changes results; the solution file's period only changes what replay shows."""
    assert PARAMETERS["output_period"].affects_results and not PARAMETERS["solution_write_period"].affects_results


def computations() -> dict:
    """Per stored result, the functions that compute it."""
    from runs.analysis import stability_review
    from runs.core import run_summary, simulate, stability_record
    from runs.sweeps import engine, ensemble, studies

    return {"summary.json": [simulate.run, run_summary.summary_metrics, outputs.write_summary],
            "table.csv": [engine.evaluate, ensemble.draw, studies.sweep_of],
            "ensemble.json": [ensemble.statistics],
            "stability.json": [stability_review.analyse, stability_record.review]}


@pytest.mark.parametrize("record", list(computations()))
def test_editing_a_module_that_computes_a_stored_result_changes_the_key(record, tmp_path):
    """The module of each function that computes the result is one of the hashed sources, and in
    a copy of them an edit of that module changes the hash."""
    for source in outputs.result_sources(outputs.ROOT):
        copy = tmp_path / source.relative_to(outputs.ROOT)
        copy.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(source, copy)
    assert outputs.source_hash(tmp_path) == outputs.code_hash()
    for function in computations()[record]:
        module = Path(inspect.getsourcefile(function)).resolve()
        assert module in outputs.result_sources(outputs.ROOT), f"{function.__qualname__} of {record}"
        copy = tmp_path / module.relative_to(outputs.ROOT)
        original = copy.read_bytes()
        copy.write_bytes(original + b"# edited\n")
        assert outputs.source_hash(tmp_path) != outputs.code_hash()
        copy.write_bytes(original)


def test_the_paper_job_does_not_reuse_runs_made_by_other_code(tmp_path, monkeypatch):
    """reproduce_paper reuses its finished runs; once the code hash differs it reuses none and
    refuses to replace them without overwrite, and reruns them all with it (the runs are recorded,
    not simulated; no report is built)."""
    ran = []

    def record(runs, params, out, *args):
        ran.append(len(runs))
        for case, connection in runs:
            folder = outputs.run_folder(out, case, connection)
            folder.mkdir(parents=True, exist_ok=True)
            outputs.write_summary(folder, SimpleNamespace(**{**vars(CASE), "name": case}), connection, params, RESULT)

    monkeypatch.setattr(api, "_run_paper", record)
    monkeypatch.setattr(api, "build_report", lambda out, *args, **kwargs: Path(out) / "REPORT.md")
    for _ in range(2):
        api.reproduce_paper(tmp_path)
    assert len(ran) == 1 and ran[0] > 0             # the second job reused every run
    monkeypatch.setattr(outputs, "code_hash", lambda: "0" * 64)
    with pytest.raises(outputs.OutputError, match="--overwrite"):
        api.reproduce_paper(tmp_path)
    api.reproduce_paper(tmp_path, overwrite=True)
    assert ran == [ran[0], ran[0]]


def test_the_studies_do_not_reuse_a_stability_review_made_by_other_code(tmp_path, monkeypatch):
    """run_studies reuses stability.json; once the code hash differs it does not, and refuses to
    replace it without overwrite (its analysis and plots are stubbed; no sweeps or ensembles; no
    report is built)."""
    from runs.core import stability_record
    from runs.report import stability as review
    from runs.sweeps import studies

    analysed = []

    def analyse(params):
        analysed.append(1)
        return {"controllers": {}}, None

    monkeypatch.setattr(stability_record, "review", analyse)
    monkeypatch.setattr(review, "plot_review", lambda *args: None)
    monkeypatch.setattr(studies, "STUDIES", ())
    monkeypatch.setattr(studies, "ENSEMBLES", ())
    monkeypatch.setattr(studies, "LAUNCH_ENSEMBLES", ())
    monkeypatch.setattr(api, "build_report", lambda out, *args, **kwargs: Path(out) / "REPORT.md")
    monkeypatch.setattr(api, "design", lambda *args, **kwargs: {"cpu_seconds": 0.0})  # the design phase
    monkeypatch.setattr(api.os, "cpu_count", lambda: 1)    # the review in this process, where it is counted
    for _ in range(2):
        api.run_studies(tmp_path)
    assert len(analysed) == 1                       # the second reused it
    monkeypatch.setattr(outputs, "code_hash", lambda: "0" * 64)
    with pytest.raises(outputs.OutputError, match="--overwrite"):
        api.run_studies(tmp_path)
    api.run_studies(tmp_path, overwrite=True)
    record = json.loads((tmp_path / review.FOLDER / review.RECORD).read_text())
    assert len(analysed) == 2 and record["run_key"]["code_sha256"] == "0" * 64
