"""The reproduction report: REPORT.md with the paper-versus-model table, the findings and the
figures, built from finished run folders `<out>/<case>/<connection>/` (no simulation here)."""
from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

from models.paper_results import COLLISION_WINDOW_S, PAPER_RESULTS, POLYNOMIAL_COLLISIONS_FIRST_20_S
from models.parameters import PARAMETERS, resolve
from runs.report import (design, plots, pointing_report, scan, side_by_side, stability, studies, survivability, thermal,
                         touchdown)
from runs.core.cases import CASES, run_parameters
from runs.core.outputs import move_into_place, run_folder
from runs.report.numbers import number

REPORT = "REPORT.md"
FACTOR = 3.0   # a reproduced number within this factor of the paper's counts as matching

# Why a number is off, where it is: the parameter that drives it and what would match.
EXPLANATIONS = {
    ("polynomial", "clearance", "jitter_amplitude_deg"):
        "our jitter is taken after the maneuver (t > 30 s, half the peak-to-peak tilt), where the "
        "journal rattles inside the clearance; the paper's 0.04 deg is read from the collisions "
        "during the maneuver. It is driven by restitution and the drive (docs/interpretations.md, 7): with the "
        "rigid prescription the journal keeps bouncing, a soft attitude control would let it settle.",
    ("flywheel", "clearance", "jitter_amplitude_deg"):
        "as stated, Eq. (14) gives 0.044 N m at 33 Hz, which moves the 2000 kg bus by ~1e-7 deg: "
        "the journal never touches the bearing (contact_events 0), so there is no 0.01 deg "
        "vibration (docs/interpretations.md, 9). The initial state drives it: see the flywheel_spin variant.",
    ("flywheel", "clearance", "dominant_frequency_hz"):
        "no contact happens, so there is no impact-driven vibration; the tilt's dominant frequency "
        "is the panel's first bending mode coupled with the bus (0.37 Hz with the default panel; "
        "it goes with panel_youngs_modulus and panel_density, and disappears with panel_model = rigid).",
    ("flywheel", "magnetic", "camera_attitude_error_max_deg"):
        "as stated the torque is far too small for 4e-3 deg (docs/interpretations.md, 9); the flywheel_spin "
        "variant, which starts with the free case's spin, rings down from the same order as the "
        "paper: the paper's curve probably contains that transient.",
    ("flywheel", "magnetic", "camera_attitude_error_final_deg"):
        "as for the maximum: the disturbance as stated is too small; see flywheel_spin.",
}


def _load(out: Path):
    summaries = {}
    for case in CASES:
        for folder in sorted((out / case).glob("*/summary.json")):
            summaries[(case, folder.parent.name)] = json.loads(folder.read_text())
    return summaries


def comparison_rows(summaries, ensembles=None):
    """(case, connection, metric, paper, ours, ratio, source, ensemble statistics or None) for
    every published number; the flywheel numbers are compared with both flywheel cases (as
    stated, and with initial spin). Where the case's ensemble shows the metric chaotic, ours is
    the ensemble's median."""
    rows = []
    for result in PAPER_RESULTS:
        cases = ("flywheel", "flywheel_spin") if result.case == "flywheel" else (result.case,)
        for case in cases:
            summary = summaries.get((case, result.connection))
            statistics = pointing_report.metric_of(ensembles or {}, case, result.connection, result.metric)
            ours = summary["metrics"].get(result.metric) if summary else None
            if pointing_report.is_chaotic(statistics):
                ours = statistics["median"]
            ratio = ours / result.value if ours is not None else None
            rows.append((case, result.connection, result.metric, result.value, ours, ratio, result, statistics))
    return rows


SIDE_BY_SIDE = scan.CONNECTIONS


def side_by_side_lines(summaries, ensembles=None) -> list[str]:
    """The paper's quantities with the four connections side by side, ours (the paper has no
    ball-bearing numbers); a chaotic one as its ensemble's distribution. None without a ball run."""
    quantities = []
    for result in PAPER_RESULTS:
        for case in (("flywheel", "flywheel_spin") if result.case == "flywheel" else (result.case,)):
            if (case, result.metric, result.unit) not in quantities:
                quantities.append((case, result.metric, result.unit))
    if not any((case, "ball") in summaries for case, _, _ in quantities):
        return []
    lines = ["The four connections side by side in the paper's cases: ours only (the paper has no ball-bearing "
             "numbers; `ball` is the preloaded ball-bearing pair, docs/ball-bearing.md).", "",
             "| case | quantity | " + " | ".join(SIDE_BY_SIDE) + " |", "|---|---|" + "---|" * len(SIDE_BY_SIDE)]
    for case, metric, unit in quantities:
        cells = [pointing_report.shown(ensembles or {}, case, c, (summaries.get((case, c)) or {}).get("metrics"),
                                       metric) for c in SIDE_BY_SIDE]
        lines.append(f"| {case} | {metric} [{unit}] | " + " | ".join(cells) + " |")
    return lines + [""]


def _within(ratio) -> bool:
    return ratio is not None and 1 / FACTOR <= ratio <= FACTOR


def findings(summaries, out: Path, ensembles=None) -> list[str]:
    lines = []
    for case in ("sinusoidal", "polynomial"):
        mechanical, magnetic = summaries.get((case, "clearance")), summaries.get((case, "magnetic"))
        if mechanical and magnetic:
            ratio = (mechanical["metrics"]["camera_attitude_error_max_deg"]
                     / magnetic["metrics"]["camera_attitude_error_max_deg"])
            verdict = "holds" if ratio >= 100 else "does not hold"
            lines.append(f"- {case}: the mechanical bearing's largest camera error is {ratio:.0f}x the "
                         f"magnetic bearing's (paper: orders of magnitude) -- {verdict}.")
        ball = summaries.get((case, "ball"))
        if ball and magnetic:
            error = ball["metrics"]["camera_attitude_error_max_deg"]
            ratio = error / magnetic["metrics"]["camera_attitude_error_max_deg"]
            lines.append(f"- {case}: the preloaded ball-bearing pair's largest camera error is {number(error)} deg, "
                         + (f"{1 / ratio:.0f}x less than" if ratio < 1 else f"{ratio:.0f}x") + " the magnetic "
                         "bearing's (ours only: the flight-like mechanical bearing against the paper's comparison).")
    ensembles = ensembles or {}
    polynomial = summaries.get(("polynomial", "clearance"))
    if polynomial:
        counted = [pointing_report.metric_of(ensembles, "polynomial", "clearance", name)
                   for name in (f"contact_episodes_first_{COLLISION_WINDOW_S:g}s", "contact_events_total")]
        if all(pointing_report.is_chaotic(c) for c in counted):    # the ensemble's counts, not one sample
            shown = [pointing_report.distribution(c) for c in counted]
            visible = counted[0]["q05"] > 0
        else:
            shown = [polynomial["metrics"][f"contact_episodes_first_{COLLISION_WINDOW_S:g}s"],
                     polynomial["metrics"]["contact_events_total"]]
            visible = shown[0] > 0
        gap = polynomial["parameters"]["contact_separation_gap"]
        lines.append(f"- polynomial, mechanical: {shown[0]} separate contact episodes in the first "
                     f"{COLLISION_WINDOW_S:g} s ({shown[1]} contact events over the run, each a contact closing "
                     f"after it opened by at least {gap * 1e6:g} µm); the paper sees "
                     f"{POLYNOMIAL_COLLISIONS_FIRST_20_S} collisions in its curve -- "
                     f"collisions are {'visible' if visible else 'not visible'}.")
    for case in ("flywheel", "flywheel_spin"):
        mechanical, magnetic = summaries.get((case, "clearance")), summaries.get((case, "magnetic"))
        if mechanical and magnetic:
            m, c = magnetic["metrics"], mechanical["metrics"]
            jitter, onsets = (pointing_report.shown(ensembles, case, "clearance", c, name)
                              for name in ("jitter_peak_to_peak_deg", "contact_events_total"))
            lines.append(f"- {case}: magnetic error {m['camera_attitude_error_max_deg']:.2e} deg falling to "
                         f"{m['camera_attitude_error_final_deg']:.2e} deg; mechanical jitter {jitter} deg peak to "
                         f"peak with {onsets} contact onsets.")
    return lines


def clearance_step_lines(summaries) -> list[str]:
    """Which clearance runs set the step after an accepted one from their contacts
    (contact_step_fraction > 0 in the run, runs.core.cases.run_parameters) and which keep
    Exudyn's adaptive step, and how many steps per contact period each allows: the report's
    numbers stay within their step-convergence bands."""
    runs = {case: run_parameters(CASES[case], resolve(summary["parameters"]))
            for (case, connection), summary in summaries.items() if connection == "clearance"}
    if not runs:
        return []
    fractions = {case: params["contact_step_fraction"] for case, params in runs.items()}
    by_contacts = ", ".join(f"{case} {fraction:g}" for case, fraction in fractions.items() if fraction > 0) or "none"
    adaptive = ", ".join(case for case, fraction in fractions.items() if fraction == 0) or "none"
    periods = {}
    for case, params in runs.items():
        periods.setdefault(params["contact_steps_per_period"], []).append(case)
    per_period = "; ".join(f"{steps:g} in {', '.join(cases)}" for steps, cases in sorted(periods.items()))
    return [f"Steps of the clearance runs in lasting contact: after an accepted step the next is a fraction "
            f"(`contact_step_fraction`) of what the contacts allow in {by_contacts}; Exudyn's adaptive step in "
            f"{adaptive}. The contacts allow steps per period of their vibration (`contact_steps_per_period`): "
            f"{per_period}. A case steps so where every number this report prints from its clearance runs stays "
            "within its step-convergence band (the convergence tables of docs/speed.md, the step after an "
            "accepted one and steps per period in lasting contact): against the default steps these numbers "
            "move only within that band.", ""]


def _figures(summaries, out: Path, figures: Path, params) -> list[tuple[str, str]]:
    """Write the figures (side by side, runs.report.side_by_side); returns (file name, caption) pairs."""
    calls, made = [], []

    def folders(case):
        return {c: run_folder(out, case, c) for (k, c) in summaries if k == case}

    if runs := folders("free"):
        calls.append((plots.spacecraft_attitude, (runs, figures / "fig06_free_spacecraft_attitude.png",
                                                  "Free-floating satellite (Sec. 4.2, Fig. 6)")))
        made.append(("fig06_free_spacecraft_attitude.png",
                     "Fig. 6: spacecraft attitude angles and angular velocities, free-floating case."))
    calls.append((plots.maneuver_profiles, (params, figures / "fig07_09_maneuver_profiles.png")))
    made.append(("fig07_09_maneuver_profiles.png", "Figs. 7 and 9: the two maneuver profiles."))
    for case, figure in (("sinusoidal", "08"), ("polynomial", "10"), ("flywheel", "11"), ("flywheel_spin", "11")):
        if runs := folders(case):
            name = f"fig{figure}_{case}_camera_attitude_error.png"
            calls.append((plots.camera_attitude_error, (runs, figures / name, f"{case}: camera attitude error")))
            made.append((name, f"Fig. {int(figure)}: camera attitude error relative to the bus, {case} case."))
    for case in ("flywheel", "flywheel_spin"):
        if runs := folders(case):
            name = f"fig11_{case}_spectrum.png"
            calls.append((plots.tilt_spectrum, (runs, figures / name, f"{case}: spectrum of the camera tilt after 1 s",
                                                CASES[case].quiet_from(params))))
            made.append((name, f"Spectrum of the camera tilt, {case} case."))
    side_by_side.draw(calls)
    return made


def build(out: Path, params, command: str, stills=()) -> Path:
    """Write `out`/REPORT.md and `out`/figures/ from the finished runs under `out`; `stills`:
    (file name, caption) of renders already in `out`/figures/ (runs.tools.replay.report_stills)."""
    summaries = _load(out)
    ensembles = pointing_report.load_ensembles(out)
    figures = out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    made = _figures(summaries, out, figures, params) + list(stills)
    rows = comparison_rows(summaries, ensembles)
    changed = [f"`{name} = {value!r}`" for name, value in params.items() if value != PARAMETERS[name].value]
    lines = [
        "# Reproduction of Bai, Deng & Pan, Aerospace 2025, 12, 497",
        "",
        f"Generated by `{command}`; every run's parameters and versions are in its `summary.json`.",
        f"Parameters changed from the defaults: {', '.join(changed) or 'none'}.",
        "",
        "## The paper's numbers and ours",
        "",
        f"Ratio = ours / paper; within a factor of {FACTOR:g} counts as reproduced. `flywheel_spin` is "
        "the variant (docs/interpretations.md, 9) of the flywheel case, compared with the same published numbers. "
        "Where the case's ensemble (see *Ensembles*) shows a quantity chaotic, ours is the ensemble's median "
        "and the last column gives its 5-95 % range and where the paper's number falls; a deterministic one "
        "is the single run's number, with the ensemble's spread.",
        "",
        "| case | connection | quantity | paper | ours | ratio | | over the ensemble |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for case, connection, metric, paper, ours, ratio, result, statistics in rows:
        mark = "yes" if _within(ratio) else "**no**"
        lines.append(f"| {case} | {connection} | {metric} [{result.unit}] | {number(paper)} | "
                     f"{number(ours)} | {number(ratio)} | {mark} | "
                     f"{pointing_report.ensemble_cell(statistics, paper)} |")
    misses = [(case, connection, metric) for case, connection, metric, _, _, ratio, _, _ in rows
              if case != "flywheel_spin" and not _within(ratio)]
    lines += ["", *side_by_side_lines(summaries, ensembles)]
    lines += ["## Findings", "", *findings(summaries, out, ensembles), ""]
    if misses:
        lines += ["## Where we differ, and why", ""]
        lines += [f"- {case}/{connection}, {metric}: "
                  f"{EXPLANATIONS.get((case, connection, metric), 'not analysed yet.')}"
                  for case, connection, metric in misses]
        lines.append("")
    lines += pointing_report.pointing_lines(summaries, ensembles, out, figures, params)
    lines += pointing_report.ensemble_lines(ensembles, out, figures)
    lines += studies.report_lines(out, figures)
    lines += stability.report_lines(out, figures)
    lines += design.report_lines(out, figures)
    lines += scan.report_lines(summaries, ensembles, out, figures, params)
    lines += touchdown.report_lines(summaries)
    lines += survivability.report_lines(out, in_orbit=thermal.report_lines(out))
    lines += ["## Runs", "", "| case | connection | simulated [s] | wall [s] | steps | camera error max [deg] |",
              "|---|---|---|---|---|---|"]
    for (case, connection), summary in summaries.items():
        chaotic = pointing_report.is_chaotic(pointing_report.metric_of(ensembles, case, connection,
                                                                       "camera_attitude_error_max_deg"))
        error = number(summary["metrics"]["camera_attitude_error_max_deg"]) + pointing_report.ONE_SAMPLE * chaotic
        lines.append(f"| {case} | {connection} | {summary['simulated_time_s']:g} | {summary['wall_time_s']:.1f} | "
                     f"{summary['solver']['steps']} | {error} |")
    lines += ["", *clearance_step_lines(summaries)]
    lines += ["", "## Figures", ""]
    lines += [f"![{caption}](figures/{name})\n\n{caption}\n" for name, caption in made]
    report = out / REPORT
    report.write_text("\n".join(lines) + "\n")
    return report


def publish(out: Path, destination: Path) -> Path:
    """Copy REPORT.md and figures/ to `destination`, replacing an earlier copy only when the new
    one is complete."""
    destination.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{destination.name}.incomplete-", dir=destination.parent))
    shutil.copy2(out / REPORT, staging / REPORT)
    shutil.copytree(out / "figures", staging / "figures")
    move_into_place(staging, destination)
    return destination
