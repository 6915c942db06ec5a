"""The report's pointing and ensemble sections: the ECSS indices and jitter spectra per case and
connection, and every result as its ensemble shows it: a distribution where it is chaotic, a
single number where it is not (docs/pointing.md)."""
from __future__ import annotations

import math
import shutil
from pathlib import Path

from models.paper_results import COLLISION_WINDOW_S, published
from runs.core.cases import CASES
from runs.core.outputs import run_folder
from runs.report import pointing_plots, side_by_side
from runs.report.numbers import number
from runs.report.plots import ERROR_FLOOR_DEG
from runs.sweeps import ensemble as ensembles_module
from runs.sweeps.ensemble import CHAOTIC_SPREAD, scaled_spread
from runs.sweeps.studies import ENSEMBLES, folder

ENSEMBLE_METRICS = ("camera_attitude_error_max_deg", "jitter_amplitude_deg", "pointing_ape_max_arcsec",
                    "pointing_rpe_max_arcsec", "jitter_rms_arcsec", "contact_events_total",
                    f"contact_episodes_first_{COLLISION_WINDOW_S:g}s")
ENSEMBLE_FIGURES = (("polynomial", "clearance", "jitter_amplitude_deg"),
                    ("polynomial", "clearance", f"contact_episodes_first_{COLLISION_WINDOW_S:g}s"),
                    ("flywheel_spin", "clearance", "jitter_amplitude_deg"))


ONE_SAMPLE = " (one sample)"   # marks a number of one run of a chaotic quantity, where no ensemble has it


def load_ensembles(out: Path) -> dict:
    """(case, connection) -> ensemble.json of the studies' ensembles found under `out`."""
    found = {}
    for study in ENSEMBLES:
        result = ensembles_module.load(folder(out, study))
        if result is not None:
            found[(study.case, study.connection)] = result
    return found


def metric_of(ensembles, case: str, connection: str, metric: str) -> dict | None:
    """The statistics of `metric` in the ensemble of (case, connection), with its scaled spread
    and whether that makes it chaotic; None without that ensemble or metric."""
    result = ensembles.get((case, connection))
    if result is None or metric not in result["metrics"]:
        return None
    spread = scaled_spread(result, metric)
    return {**result["metrics"][metric], "spread": spread, "chaotic": spread is not None and spread > CHAOTIC_SPREAD}


def is_chaotic(statistics: dict | None) -> bool:
    return bool(statistics and statistics["chaotic"])


def _digits(statistics: dict) -> int:
    """Significant digits that tell the 5 % and 95 % quantiles apart (3 to 6)."""
    width, median = statistics["q95"] - statistics["q05"], abs(statistics["median"])
    if width <= 0 or median == 0:
        return 3
    return int(min(6, max(3, 1 + math.ceil(math.log10(median / width)))))


def distribution(statistics: dict) -> str:
    """'median [5 %, 95 %] (n)', with the digits that tell a narrow range's ends apart."""
    d = _digits(statistics)
    return (f"{number(statistics['median'], d)} [{number(statistics['q05'], d)}, "
            f"{number(statistics['q95'], d)}] ({statistics['count']})")


def placed(paper: float, statistics: dict) -> str:
    """Where the paper's number falls against the ensemble's 5-95 % range."""
    if paper < statistics["q05"]:
        return "below the 5-95 % range"
    if paper > statistics["q95"]:
        return "above the 5-95 % range"
    return "inside the 5-95 % range"


def ensemble_cell(statistics: dict | None, paper: float | None = None) -> str:
    """The comparison table's ensemble column: the range and the paper's place in it for a
    chaotic metric, the spread for a deterministic one."""
    if statistics is None:
        return ""
    if statistics["chaotic"]:
        where = f"; paper {placed(paper, statistics)}" if paper is not None else ""
        d = _digits(statistics)
        return (f"chaotic: 5-95 % {number(statistics['q05'], d)} to {number(statistics['q95'], d)} over "
                f"{statistics['count']} samples{where}")
    return f"deterministic: spread {statistics['spread']:.1e} over {statistics['count']} samples"


def shown(ensembles, case: str, connection: str, metrics, metric: str) -> str:
    """A cell of a run's `metric` (`metrics`: the run's, or None): the distribution of the case's
    ensemble where it shows the metric chaotic, else the run's number."""
    statistics = metric_of(ensembles, case, connection, metric)
    if is_chaotic(statistics):
        return distribution(statistics)
    return number((metrics or {}).get(metric))


def central(ensembles, case: str, connection: str, metrics, metric: str):
    """The ensemble's median where it shows the metric chaotic, else the run's value."""
    statistics = metric_of(ensembles, case, connection, metric)
    if is_chaotic(statistics):
        return statistics["median"]
    return (metrics or {}).get(metric)


POINTING_COLUMNS = (("pointing_ape_max_arcsec", "APE max"), ("pointing_rpe_max_arcsec", "RPE max"),
                    ("pointing_rpe_rms_arcsec", "RPE rms"), ("pointing_pde_max_arcsec", "PDE max"),
                    ("jitter_rms_arcsec", "jitter rms"))


def _peak(summary, params) -> str:
    """The jitter's largest spectral peak [Hz]; one in the lowest bins is what the linear detrend
    leaves of a slow drift, not a vibration."""
    frequency = summary["metrics"].get("jitter_peak_frequency_hz")
    if frequency is not None and frequency < 1.5 * params["jitter_frequency_resolution"]:
        return f"{number(frequency)} (drift)"
    return number(frequency)


def pointing_lines(summaries, ensembles, out: Path, figures: Path, params) -> list[str]:
    """The pointing section: per case a table of the indices per connection (chaotic ones as
    median [5 %, 95 %] (samples) of the case's ensemble) and the ratio mechanical / magnetic, and
    the jitter spectra side by side per connection (written to `figures`)."""
    window, separation = params["pointing_window"], params["pointing_pde_separation"]
    requirement = params["pointing_requirement_rpe_arcsec"]
    lines = ["## Pointing performance (ECSS-E-ST-60-10C)", "",
             "The camera's line of sight relative to the bus (its two tilt components) over each case's analysis "
             f"window, after the maneuver or after 1 s (docs/pointing.md): APE = max |e|; RPE = max |e - ē_k| with "
             f"ē_k the mean over consecutive {window:g} s windows; PDE = max |ē_k+m - ē_k| for windows "
             f"{separation:g} s apart (n/a where the window is too short for it); jitter rms and peak from the Welch "
             "PSD (linear trend removed in each segment: a drift counts in the RPE, not in the jitter rms; a peak "
             "in the lowest bin is left of a drift). In arcsec. Chaotic values are the median [5 %, 95 %] "
             "(samples) of the case's ensemble, the others the single run's."
             + (f" RPE requirement: {requirement:g} arcsec." if requirement else ""), ""]
    blocks, spectra = [], []      # per case its table's lines, then its spectrum's figure
    for case in CASES:
        connections = [c for (k, c) in summaries if k == case]
        if not connections:
            continue
        header = " | ".join(f"{label} [arcsec]" for _, label in POINTING_COLUMNS)
        table = [f"### {case}", "", f"| connection | {header} | jitter peak [Hz] |",
                 "|---" * (len(POINTING_COLUMNS) + 2) + "|"]
        for connection in connections:
            summary = summaries[(case, connection)]
            cells = [shown(ensembles, case, connection, summary["metrics"], metric) for metric, _ in POINTING_COLUMNS]
            table.append(f"| {connection} | " + " | ".join(cells) + f" | {_peak(summary, params)} |")
        magnetic = summaries.get((case, "magnetic"))
        for connection, label in (("clearance", "Mechanical"), ("ball", "Ball-bearing pair")):
            other = summaries.get((case, connection))
            if not (other and magnetic):
                continue
            ratios = []
            for metric, column in POINTING_COLUMNS:
                a = central(ensembles, case, connection, other["metrics"], metric)
                b = central(ensembles, case, "magnetic", magnetic["metrics"], metric)
                if a is not None and b:
                    ratios.append(f"{column} {a / b:.3g}")
            if ratios:
                table += ["", f"{label} / magnetic (medians where chaotic): " + ", ".join(ratios) + "."]
        moving = [c for c in connections
                  if summaries[(case, c)]["metrics"].get("pointing_ape_max_deg", 0) > ERROR_FLOOR_DEG]
        name = f"jitter_{case}.png"
        blocks.append((case, connections, moving, name, table))
        spectra.append((pointing_plots.jitter_spectra, ({c: run_folder(out, case, c) for c in moving}, figures / name,
                                                        f"{case}: jitter spectrum of the line of sight after "
                                                        f"{CASES[case].quiet_from(params):g} s",
                                                        CASES[case].quiet_from(params), params)))
    for (case, connections, moving, name, table), plotted in zip(blocks, side_by_side.draw(spectra), strict=True):
        lines += table
        if plotted is not None:
            caption = (f"Jitter spectrum, {case} case: PSD and cumulative rms per connection"
                       + (f" (not {', '.join(sorted(set(connections) - set(moving)))}: round-off, see the table)"
                          if len(moving) < len(connections) else "") + ".")
            lines += ["", f"![{caption}](figures/{name})", "", caption]
        lines.append("")
    return lines


def ensemble_lines(ensembles, out: Path, figures: Path) -> list[str]:
    """The ensembles section: what was perturbed, per ensemble the reported metrics (chaotic or
    deterministic), its cost, and the histograms of the chaotic results against the paper."""
    if not ensembles:
        return []
    any_result = next(iter(ensembles.values()))
    lines = ["## Ensembles: chaotic and deterministic results", "",
             "Generated by `python -m runs studies` (`python -m runs ensemble` for one): the first sample the "
             "control (the unperturbed run, the paper command's), each other a run with seeded perturbations "
             f"({', '.join(f'`{p}`' for p in any_result['perturbations'])}; docs/pointing.md). "
             "Spread = (max - min) over the samples, relative to the median largest camera error for an angle and "
             f"to the median otherwise. A metric whose spread exceeds {CHAOTIC_SPREAD:g}, 100 times the "
             "perturbation, is chaotic and reported as median [5 %, 95 %] (samples), with the bootstrap 95 % "
             "confidence interval of the median; the others are deterministic and stay single numbers.", "",
             "| case | connection | quantity | median [5 %, 95 %] (samples) | CI of the median | spread | "
             "paper | |", "|---|---|---|---|---|---|---|---|"]
    for case, connection in ensembles:
        paper = published(case, connection)
        for metric in ENSEMBLE_METRICS:
            statistics = metric_of(ensembles, case, connection, metric)
            if statistics is None:
                continue
            low, high = statistics["median_ci95"]
            verdict = "chaotic" if statistics["chaotic"] else "deterministic"
            reference = paper.get(metric)
            where = ("" if reference is None else f"{number(reference)} ({placed(reference, statistics)})"
                     if statistics["chaotic"] else f"{number(reference)} (ours / paper "
                     f"{statistics['median'] / reference:.3g})")
            spread = "n/a" if statistics["spread"] is None else f"{statistics['spread']:.1e}"
            lines.append(f"| {case} | {connection} | {metric} | {distribution(statistics)} | "
                         f"[{number(low)}, {number(high)}] | {spread} | {where} | {verdict} |")
    lines += ["", "Cost on this machine (wall time of the command that ran the samples, for `studies` the one pool "
              "that ran every study's points and samples together; the sum of the samples' own wall times; the "
              "1-minute load average before and after, on a machine shared with other jobs):", "",
              "| ensemble | samples | workers | wall [s] | samples' sum [s] | load |", "|---|---|---|---|---|---|"]
    for (case, connection), result in ensembles.items():
        commands = result.get("commands", [])
        workers = ", ".join(sorted({c["workers"] for c in commands})) or "n/a"
        loads = "; ".join(f"{c['load_average'][0]:.1f} / {c['load_average'][1]:.1f} on {c['cpu_count']} cores"
                          if c.get("load_average") else "n/a" for c in commands) or "n/a"
        lines.append(f"| {case} / {connection} | {result['samples']} | {workers} | {result['wall_time_s']:.0f} | "
                     f"{result['sample_wall_time_s']['total']:.0f} | {loads} |")
    lines.append("")
    for case, connection, metric in ENSEMBLE_FIGURES:
        study = next((s for s in ENSEMBLES if (s.case, s.connection) == (case, connection)), None)
        source = folder(out, study) / "plots" / f"histogram_{metric}.png" if study else None
        if source is not None and source.exists():
            target = f"ensemble_{case}_{connection}_{metric}.png"
            shutil.copy2(source, figures / target)
            caption = f"{case}, {connection}: {metric} over the ensemble, with the paper's number."
            lines += [f"![{caption}](figures/{target})", "", caption, ""]
    return lines
