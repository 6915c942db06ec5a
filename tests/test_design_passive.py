"""The ball and clearance designs (runs.design.ball, runs.design.clearance) against closed forms,
and the reuse of a stored design (runs.design.record.reusable)."""
import json
import math

import numpy as np
import pytest

from joints.ball_law import BallPair, pair_stiffness
from models.parameters import BALL_CATALOGUE_PRELOAD_CLASSES, BALL_PRELOAD_CLASSES, DEG, parse_toml, resolve
from runs.core.cases import CASES
from runs.design import ball, clearance, passive, record, search
from runs.design import requirement as rq
from runs.sweeps.ensemble import DEFAULT_RELATIVE

ARCSEC = math.pi / 180.0 / 3600.0


def requirement(connection, text=None):
    variables = record.VARIABLE_BOUNDS[connection](resolve({}))
    return rq.default(list(CASES), connection, variables) if text is None else \
        rq.parse(text, "test", list(CASES), connection, variables)


@pytest.mark.parametrize("preload", [BALL_PRELOAD_CLASSES["light"], BALL_PRELOAD_CLASSES["heavy"]])
def test_ball_supports_carry_the_closed_form_radial_stiffness(preload):
    """K_r = Z k_n cos²α0 of the pair (each bearing's Z balls give Z/2 of cos²ψ),
    k_n = 1.5 K^(2/3) Q^(1/3), Q = F_p / (Z sin α0)."""
    params = {**resolve({}), "ball_preload": preload}
    balls = BallPair(params).balls
    load = preload / (balls.count * math.sin(balls.angle))
    k_n = 1.5 * balls.stiffness ** (2.0 / 3.0) * load ** (1.0 / 3.0)
    closed = balls.count * k_n * math.cos(balls.angle) ** 2
    assert sum(k for _, k, _ in ball.bearings(params)) == pytest.approx(closed, rel=1e-2)


def test_ball_tilt_mode_against_the_closed_form():
    """At rest the forward tilt mode is sqrt(K_tilt / J) with J the camera's transverse inertia
    about the bearing centre (J_t + m a²; the radial mode, 10x higher, hardly couples): 2 %."""
    params = resolve({})
    tilt = pair_stiffness(BallPair(params), params["bearing_span"])[3, 3]
    arm = params["camera_centroid"][2] - params["bearing_center_z"]
    inertia = params["camera_inertia"][0] + params["camera_mass"] * arm**2
    assert ball.tilt_mode_hz(params, 0.0) == pytest.approx(math.sqrt(tilt / inertia) / (2.0 * math.pi), rel=2e-2)


def test_ball_design_sees_the_ball_pass_resonance_at_4_rev_s():
    """A scan range up to 4 rev/s reaches BPFI = Z/2 f (1 + D cos α0 / d_m) = 47 Hz, a few per
    cent below the tilt mode (docs/ball-bearing.md)."""
    params = resolve({})
    found = ball.resonance(params, (0.5, 4.0))
    r = params["ball_diameter"] * math.cos(params["ball_contact_angle"]) / params["ball_pitch_diameter"]
    assert found["scan_rev_s"] == pytest.approx(4.0)
    assert found["bpfi_hz"] == pytest.approx(0.5 * params["ball_count"] * 4.0 * (1.0 + r), rel=1e-9)
    assert found["separation"] < 0.1 < ball.resonance(params, (0.5, 2.0))["separation"]   # 7 % and 53 %


def test_ball_search_is_deterministic_and_within_the_catalogue():
    """Same result twice (nothing is drawn); every angle is searched within its own preload classes."""
    params, req = resolve({}), requirement("ball")
    rates = record.scan_rates(req, params)
    first, second = (ball.search_design(params, rates, req) for _ in range(2))
    assert first["best"]["gains"] == second["best"]["gains"]
    assert first["evaluations"] == second["evaluations"]
    angles = {round(p["gains"]["ball_contact_angle"] / DEG, 9) for _, p in first["archive"]}
    assert angles == set(BALL_CATALOGUE_PRELOAD_CLASSES)
    for _, prediction in first["archive"]:
        classes = BALL_CATALOGUE_PRELOAD_CLASSES[round(prediction["gains"]["ball_contact_angle"] / DEG, 9)]
        assert min(classes.values()) <= prediction["gains"]["ball_preload"] <= max(classes.values())


def test_ball_search_picks_the_better_angle():
    """The angle is a design variable: preload bounds above the 15° classes (at most 500 N)
    leave only the 25° pair, whose best candidate is within them."""
    params = resolve({})
    req = requirement("ball", "ape_max_arcsec = 10.0\n[bounds]\nball_preload = [600.0, 700.0]")
    found = ball.search_design(params, record.scan_rates(req, params), req)
    assert set(found["preload_bounds_by_angle_deg"]) == {25.0}
    assert found["best"]["gains"]["ball_contact_angle"] == pytest.approx(25.0 * DEG)
    assert 600.0 <= found["best"]["gains"]["ball_preload"] <= 700.0


def test_ball_design_toml_gives_back_both_settings():
    """design.toml (loadable with --params) holds the design's contact angle and preload exactly."""
    settings = {"ball_contact_angle": 25.0 * DEG, "ball_preload": 612.5}
    text = record.design_toml({"connection": "ball", "feasible": True, "design": settings})
    assert parse_toml(text, "design.toml") == settings


def test_ball_stiffness_at_the_catalogue_angles_is_the_catalogue_rigidity():
    """The pair law's axial stiffness at each angle's light class is SNFA's rigidity Ra (p. 106,
    4.6 daN/µm at 15°; p. 107, 12.0 daN/µm at 25°) within 3 %: p. 107 is the 25° table."""
    for angle, rigidity in ((15.0, 46e6), (25.0, 120e6)):
        params = resolve({"ball_contact_angle": angle * DEG,
                          "ball_preload": BALL_CATALOGUE_PRELOAD_CLASSES[angle]["light"]})
        axial = pair_stiffness(BallPair(params), params["bearing_span"])[2, 2]
        assert axial == pytest.approx(rigidity, rel=3e-2)


def test_ball_bounds_outside_the_catalogue_are_refused():
    with pytest.raises(rq.RequirementError, match="physical range"):
        requirement("ball", "ape_max_arcsec = 1.0\n[bounds]\nball_preload = [10.0, 100.0]")


def test_clearance_bound_is_the_tilt_limit_closed_form():
    """c = L tan(θ) / 2 for the tightest pointing line (the default's jitter, 0.516″)."""
    params, req = resolve({}), requirement("clearance")
    found = clearance.search_clearance(params, req)
    closed = 0.5 * params["bearing_span"] * math.tan(req.lines["jitter_rms_arcsec"].value * ARCSEC)
    assert found["tilt_limit_binding_line"] == "jitter_rms_arcsec"
    assert found["allowed"] == pytest.approx(closed, rel=1e-12)
    assert 0.999 * closed <= found["clearance"] < closed
    values = search.line_values(clearance.predict(params, found["clearance"], record.scan_rates(req, params)), req)
    assert search.verdict(values)["feasible"]


def test_clearance_bounds_above_the_tilt_limit_are_infeasible_with_the_binding_line():
    params = resolve({})
    req = requirement("clearance", "ape_max_arcsec = 10.0\nrpe_max_arcsec = 1.0\n[bounds]\n"
                                   "clearance_radial = [1e-5, 1e-4]")
    found = clearance.search_clearance(params, req)
    assert found["clearance"] == 1e-5
    judged = search.verdict(search.line_values(clearance.predict(params, found["clearance"],
                                                                 record.scan_rates(req, params)), req))
    assert not judged["feasible"] and judged["binding_line"] == "rpe_max_arcsec"
    assert judged["binding_value"] == pytest.approx(math.degrees(math.atan(2e-5 / params["bearing_span"])) * 3600.0)


def test_a_stored_design_is_reused_only_with_its_parameters_requirement_and_code(tmp_path, monkeypatch):
    params, req = resolve({}), requirement("clearance")
    folder = record.folder(tmp_path, "clearance")
    folder.mkdir(parents=True)
    (folder / "design.json").write_text(json.dumps({"run_key": record._jsonable(record.design_key("clearance", params,
                                                                                                  req))}))
    assert record.reusable(tmp_path, "clearance", params, req)
    assert not record.reusable(tmp_path, "ball", params, req)
    assert not record.reusable(tmp_path, "clearance", {**params, "clearance_radial": 2e-4}, req)
    assert not record.reusable(tmp_path, "clearance", params, requirement("clearance", "ape_max_arcsec = 5.0"))
    monkeypatch.setattr(record, "design_code_hash", lambda: "0" * 64)
    assert not record.reusable(tmp_path, "clearance", params, req)


def test_the_studies_design_phase_recomputes_a_stale_design(tmp_path, monkeypatch):
    """run_studies' designs: a matching design.json is reused, one of other parameters (which
    every design's key holds) is designed again; the job's shares hold every design once."""
    from runs import api

    designed = []

    def fake_design(connection, requirement, out, params, **kwargs):
        designed.append(connection)
        folder = record.folder(out, connection)
        folder.mkdir(parents=True, exist_ok=True)
        key = record.design_key(connection, params, record.load_requirement(connection, params))
        (folder / "design.json").write_text(json.dumps({"run_key": record._jsonable(key)}))
        return {"cpu_seconds": 0.0}

    monkeypatch.setattr(api, "design", fake_design)
    params = resolve({})
    api._review_or_design(tmp_path, params, False, record.CONNECTIONS, None)
    api._review_or_design(tmp_path, params, False, record.CONNECTIONS, None)
    assert designed == list(record.CONNECTIONS)
    api._review_or_design(tmp_path, {**params, "ball_preload": 250.0}, False, record.CONNECTIONS, None)
    assert designed == [*record.CONNECTIONS, *record.CONNECTIONS]
    # the job's two shares hold the stability review and every design, each once
    shares = [name for share in api.REVIEW_AND_DESIGN_SHARES for name in share]
    assert sorted(shares) == sorted(("stability", *record.CONNECTIONS))


def test_the_review_and_design_shares_run_side_by_side(tmp_path, monkeypatch):
    """With two cores the job's review and designs run as two processes (forked, so they see
    this test's stubs), each design's ensembles on one core; a share's refusal reaches the
    caller as itself and stops the other share instead of waiting for it."""
    import multiprocessing
    import os
    import time

    from runs import api

    # each share's first item waits for the other's: only two processes at once get past it
    both_running = multiprocessing.get_context("fork").Barrier(2, timeout=60)

    def mark(name, workers):
        if name in ("magnetic", "stability"):
            both_running.wait()
        (tmp_path / f"{name}.{os.getpid()}.{workers}").write_text("")

    def fake_design(connection, requirement, out, params, **kwargs):
        mark(connection, kwargs["workers"])
        return {"cpu_seconds": 0.0}

    monkeypatch.setattr(api.os, "cpu_count", lambda: 2)
    monkeypatch.setattr(api, "design", fake_design)
    monkeypatch.setattr(api, "stability", lambda out, params, **kwargs: mark("stability", 1))
    api._review_and_designs(tmp_path, resolve({}), overwrite=True)
    marks = {name: (pid, workers) for name, pid, workers in (p.name.split(".") for p in tmp_path.iterdir())}
    assert sorted(marks) == sorted(("stability", *record.CONNECTIONS))
    processes = {pid for pid, _ in marks.values()}
    assert len(processes) == 2 and str(os.getpid()) not in processes
    pids = [{marks[name][0] for name in share} for share in api.REVIEW_AND_DESIGN_SHARES]
    assert [len(pid) for pid in pids] == [1, 1] and pids[0] != pids[1]     # a share is one process
    assert {workers for _, workers in marks.values()} == {"1"}

    def refused(connection, *args, **kwargs):
        raise api.UsageError(f"{connection}: refused")

    # the magnetic share refuses at once; the other, still at its review, is stopped, not awaited
    monkeypatch.setattr(api, "design", refused)
    monkeypatch.setattr(api, "stability", lambda out, params, **kwargs: time.sleep(300))
    started = time.perf_counter()
    with pytest.raises(api.UsageError, match="magnetic: refused"):
        api._review_and_designs(tmp_path / "again", resolve({}), overwrite=True)
    assert time.perf_counter() - started < 60.0
    assert not multiprocessing.active_children()


@pytest.mark.slow
def test_clearance_design_runs_reach_the_tilt_limit(tmp_path):
    """The designed and the paper's clearance flown in ensembles of short scans (4 samples
    here): each line read at the confidence quantile; the APE within 10 % of its tilt limit
    atan(2c/L) (the journal crosses its clearance; contact adds a little)."""
    params = resolve({})
    result = record.run("clearance", params, None, requirement("clearance"), samples=4, workers=1)
    for label, settings in (("best", result["design"]), ("paper", result["paper"])):
        limit = math.degrees(math.atan(2.0 * settings["clearance_radial"] / params["bearing_span"])) * 3600.0
        assert result["verified"][label]["scan"]["ensemble"]["ape_max_arcsec"] == pytest.approx(limit, rel=0.1)
        assert result["ensemble"]["runs"][label]["scan"]["lines"]["ape_max_arcsec"]["count"] == 4
    assert result["tilt_limit"]["binding_line"] == result["binding_line"] == "jitter_rms_arcsec"
    assert result["run_key"] == record._jsonable(record.design_key("clearance", params, requirement("clearance")))


@pytest.mark.slow
def test_ball_design_is_flown_and_its_form_errors_show_only_in_the_runs():
    """The prediction holds the unbalance's tilt (M / K_tilt, a tenth of an arcsec); the runs
    add the races' waviness, which no preload resists: the simulated jitter is several times it.
    The pair is not chaotic: its screen's spread stays within 100 times the perturbation, so
    the one run stands for the distribution."""
    params = resolve({})
    result = record.run("ball", params, None, requirement("ball"), workers=1)
    predicted = result["predicted"]["cases"]["scan"]["jitter_rms_arcsec"]
    simulated = result["verified"]["best"]["scan"]["run"]["jitter_rms_arcsec"]
    assert predicted < 0.2 and simulated > 3.0 * predicted
    assert result["verifications"] == 1                       # the design is the catalogue's preload: flown once
    screened = result["ensemble"]["screen"]
    assert not result["ensemble"]["chaotic"] and screened["samples"] == 4
    assert 0.0 < screened["spread_max"] <= 100.0 * DEFAULT_RELATIVE


@pytest.mark.parametrize("connection, text, binding, kind", [
    ("ball", "ape_max_arcsec = 1e-6", "ape_max_arcsec", "run"),
    # the clearance has no lower bound but zero: only the force line, which no clearance changes, is impossible
    ("clearance", "ape_max_arcsec = 10.0\nbearing_force_1x_max_n = 1e-3", "bearing_force_1x_max_n", "ensemble"),
])
def test_an_impossible_requirement_is_a_result_with_its_binding_line(monkeypatch, connection, text, binding, kind):
    """Infeasible, the binding line named at the best value reached (the runs stubbed: the
    verdict is the linear model's; the ball's one run, the clearance's ensemble)."""
    from runs.design import verify
    from runs.sweeps import engine

    flown = []

    def run(case, connection, overrides):
        flown.append(case)
        return {"status": "ok", "wall_time_s": 0.0, "pointing_ape_max_arcsec": 1.0}

    monkeypatch.setattr(verify, "evaluate", run)     # the passive designs' one runs
    monkeypatch.setattr(engine, "evaluate", run)     # their ensembles' samples
    params = resolve({})
    result = record.run(connection, params, None, requirement(connection, text), samples=2, workers=1)
    assert not result["feasible"] and not result["verified_feasible"]
    assert result["binding_line"] == binding and result["binding_bound"] < result["binding_value"]
    assert result["binding_value"] == result["lines"][binding]["value"]
    assert flown and result["side_by_side"]["ape_max_arcsec"]["scan"]["simulated"] == {kind: 1.0}


def test_the_confidence_quantile_is_the_linear_order_statistic():
    """32 samples 1..32 (shuffled, one sample failed beside them): the value not exceeded with
    probability P is 1 + 31 P between the order statistics (numpy's linear quantile): 30.45 at
    0.95, 16.5 at 0.5; the failed sample counts nowhere."""
    values = list(np.random.default_rng(0).permutation(np.arange(1.0, 33.0)))
    samples = [{"ape_max_arcsec": v} for v in values] + [None]
    for confidence, expected in ((0.95, 30.45), (0.5, 16.5)):
        line = passive.line_statistics(samples, confidence)["ape_max_arcsec"]
        assert line["quantile"] == pytest.approx(expected, rel=1e-12)
        assert line["quantile"] == pytest.approx(np.quantile(values, confidence), rel=1e-12)
        assert (line["count"], line["median"], line["min"], line["max"]) == (32, 16.5, 1.0, 32.0)
        assert line["values"] == [*values, None]


def _stubbed_engine(monkeypatch):
    """The ensembles' samples stubbed: each line a known function of the sample's drawn initial
    camera spin (uniform within ±δ about its nominal value), so its values spread as a chaotic
    run's would; returns {clearance: [each sample's jitter]} as the stub returned them."""
    from runs.sweeps import engine

    params = resolve({})
    nominal = params["camera_initial_spin_rate"]
    delta = DEFAULT_RELATIVE * float(np.linalg.norm(params["bus_initial_angular_velocity"]))
    returned = {}

    def run(case, connection, overrides):
        u = (overrides["camera_initial_spin_rate"] - nominal) / delta          # in (-1, 1)
        jitter = 0.4 + 0.2 * u * u
        returned.setdefault(overrides["clearance_radial"], []).append(jitter)
        return {"status": "ok", "wall_time_s": 0.0, "pointing_ape_max_arcsec": 2.0 * jitter,
                "pointing_rpe_max_arcsec": 1.5 * jitter, "pointing_rpe_rms_arcsec": jitter,
                "bearing_force_1x_n": 0.4}

    monkeypatch.setattr(engine, "evaluate", run)
    return returned


def test_the_clearance_design_reads_its_lines_from_the_ensemble(monkeypatch):
    """Each pointing line of the design and of the paper's clearance is the confidence quantile
    of what the ensemble's samples returned; the record keeps samples, seed, median and quantile."""
    returned = _stubbed_engine(monkeypatch)
    params, req = resolve({}), requirement("clearance")
    result = record.design_clearance(params, req, samples=8, workers=1)
    assert result["ensemble"]["chaotic"] and result["ensemble"]["samples"] == 8
    assert result["ensemble"]["seed"] == req.seed and result["ensemble"]["confidence"] == 0.95
    for label in ("best", "paper"):
        jitter = returned[result[{"best": "design", "paper": "paper"}[label]]["clearance_radial"]]
        assert len(jitter) == 8 and np.ptp(jitter) > 0.01
        lines = result["ensemble"]["runs"][label]["scan"]["lines"]
        assert lines["jitter_rms_arcsec"]["quantile"] == pytest.approx(np.quantile(jitter, 0.95), rel=1e-12)
        assert lines["jitter_rms_arcsec"]["median"] == pytest.approx(np.median(jitter), rel=1e-12)
        assert lines["ape_max_arcsec"]["quantile"] == pytest.approx(2.0 * np.quantile(jitter, 0.95), rel=1e-12)
    table = result["side_by_side"]
    assert table["jitter_rms_arcsec"]["scan"]["simulated"] == {
        "ensemble": pytest.approx(np.quantile(returned[result["design"]["clearance_radial"]], 0.95), rel=1e-12)}
    assert result["verified_feasible"] == (np.quantile(returned[result["design"]["clearance_radial"]], 0.95) <= 0.516)


def test_a_higher_confidence_reads_a_higher_quantile_of_the_same_ensemble(monkeypatch):
    """The same seed gives the same samples; at confidence 0.99 every line reads a value at or
    above the 0.5 one (strictly for a line that spreads), and the verdict follows it: the
    stubbed jitter's median (0.4 + 0.2/3 on average) is below 0.516 and its 0.99 quantile above."""
    returned = _stubbed_engine(monkeypatch)
    params = resolve({})
    read = {}
    for confidence in (0.5, 0.99):
        req = requirement("clearance", f"jitter_rms_arcsec = 0.516\nape_max_arcsec = 10.0\nconfidence = {confidence}")
        result = record.design_clearance(params, req, samples=16, workers=1)
        read[confidence] = result
    values = returned[read[0.5]["design"]["clearance_radial"]]
    assert values[:16] == values[16:]                                           # the same seed, the same samples
    low, high = (read[c]["ensemble"]["runs"]["best"]["scan"]["lines"] for c in (0.5, 0.99))
    for name in ("ape_max_arcsec", "rpe_max_arcsec", "jitter_rms_arcsec"):
        assert high[name]["quantile"] > low[name]["quantile"]
    assert high["bearing_force_1x_max_n"]["quantile"] == low["bearing_force_1x_max_n"]["quantile"] == 0.4
    assert low["jitter_rms_arcsec"]["quantile"] < 0.516 < high["jitter_rms_arcsec"]["quantile"]
    assert read[0.5]["side_by_side"]["jitter_rms_arcsec"]["scan"]["met"]
    assert not read[0.99]["side_by_side"]["jitter_rms_arcsec"]["scan"]["met"]


def test_the_same_seed_gives_the_same_ensemble():
    """Two real ensembles (the free case's first 10 ms with the clearance bearing, rigid panel,
    2 samples) with the same seed agree to the last digit, their perturbations drawn anew."""
    params = resolve({"panel_model": "rigid", "free_duration": 0.01})
    first, again = (passive.ensembles("clearance", params, 0.01, [({}, "free")], 2, 5, windows=1, workers=1)
                    ["results"][0] for _ in range(2))
    assert first["status"] == {"ok": 2} and first["seeds"] == again["seeds"]
    one, two = (passive.line_statistics(passive.sample_lines(r), 0.95) for r in (first, again))
    assert one == two
    rms = one["camera_attitude_error_rms_arcsec"]["values"]
    assert len(rms) == 2 and rms[0] != rms[1]                  # each sample its own perturbation


@pytest.mark.slow
def test_the_magnetic_design_is_screened_and_not_chaotic():
    """The magnetic bearing has no contact: the design's determinism screen (DETERMINISM_SAMPLES
    perturbed short scans with the digital controller that flies, its sensor noise seeded alike)
    spreads every line by the perturbation's order, so the one run stands for the distribution."""
    from runs.sweeps.studies import DETERMINISM_SAMPLES

    params = resolve({"panel_model": "rigid"})
    req = requirement("magnetic")
    gains = {name: params[name] for name in search.VARIABLES}
    one = passive.simulate("scan", "magnetic", {**gains, "mag_controller": "digital"}, params, req.rpe_window_s)
    stated = record.magnetic_ensemble(params, req, {"best": gains}, {"best": {"scan": {"digital": one}}}, workers=1)
    screened = stated["screen"]
    assert not stated["chaotic"] and stated["samples"] == 1 and screened["samples"] == DETERMINISM_SAMPLES
    assert 0.0 < screened["spread_max"] <= 100.0 * DEFAULT_RELATIVE
    assert stated["statement"].startswith("not chaotic")


@pytest.mark.parametrize("connection", ["ball", "clearance"])
def test_a_design_with_nothing_to_perturb_is_refused_before_any_run(monkeypatch, connection):
    """The default perturbation of the camera's spin is 1e-6 of the bus's initial rate: with the
    bus at rest there is none, and the design says so in one line before it flies anything."""
    from runs.design import verify
    from runs.sweeps import engine
    from runs.sweeps.spec import SweepError

    def run(*args):
        raise AssertionError("a run was started")

    monkeypatch.setattr(verify, "evaluate", run)
    monkeypatch.setattr(engine, "evaluate", run)
    params = resolve({"bus_initial_angular_velocity": (0.0, 0.0, 0.0)})
    with pytest.raises(SweepError, match="bus_initial_angular_velocity") as refused:
        record.run(connection, params, None, requirement(connection), samples=2, workers=1)
    assert "\n" not in str(refused.value)
