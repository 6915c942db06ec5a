"""`python -m runs stability`: the magnetic bearing's linear stability review written to
<out>/stability/ (stability.json and plots/): closed-loop poles, per loop the sensitivity peak,
ISO 14839-3 zone and margins for the continuous and the digital controller, a small gain
study for zone A (runs.analysis.stability on the plant of runs.core.linearize), and the
Campbell diagram of the camera's bearing modes over the scan rate (runs.analysis.campbell on
runs.core.linearize.spinning_state_matrix); and the report's section made from it."""
from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (backend first: runs on machines with no display)
import numpy as np  # noqa: E402

from joints import amb  # noqa: E402
from runs.analysis import campbell, stability  # noqa: E402
from runs.analysis.stability import ZONE_LIMITS  # noqa: E402
from runs.core import outputs  # noqa: E402
from runs.report.plots import save  # noqa: E402

FOLDER = "stability"
RECORD = "stability.json"     # the review, with the run key a resumed main job reuses it by
# the zone-A study: proportional and derivative gain factors applied to radial and axial alike
STUDY_KP_FACTORS = (0.5, 1.0, 2.0)
STUDY_KD_FACTORS = tuple(float(f) for f in np.round(np.logspace(0.0, math.log10(300.0), 13), 3))
STUDY_POINTS = 1500          # frequencies per response in the study (each peak is refined after)
RELEVANT = ("mag_sign", "mag_ks_radial", "mag_ki_radial", "mag_kp_radial", "mag_kd_radial", "mag_ks_axial",
            "mag_ki_axial", "mag_kp_axial", "mag_kd_axial", "mag_sample_rate", "mag_delay_samples",
            "mag_amplifier_bandwidth_hz", "mag_integral_radial", "mag_integral_axial", "panel_model")
# the Campbell diagram's scan rates [rev/s]: 0 to beyond the scan studies' 0.5-4 rev/s
CAMPBELL_REV_S = tuple(float(f) for f in np.round(np.arange(0.0, 6.0 + 1e-9, 0.1), 3))
CAMPBELL_ORDERS = (1, 2)     # the harmonics of the scan frequency whose crossings are critical speeds
CAMPBELL_SEARCH_REV_S = 20.0  # beyond the diagram, the unbalance-excited critical speed is searched up to here
CAMPBELL_METHOD = ("central differences of Exudyn's accelerations of the assembled satellite (mass matrix, ODE2 "
                   "right-hand side, Euler-parameter constraints) in physical coordinates (rotations as global "
                   "rotation vectors) about the balanced camera spinning steadily on the continuous PD bearings, bus "
                   "at rest (runs.core.linearize.spinning_state_matrix); ComputeLinearizedSystem's frozen "
                   "Euler-parameter linearisation misses the whirl kinematics")


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _scaled(controller, kp_factor, kd_factor):
    return stability.replace(controller, kp=controller.kp * kp_factor, kd=controller.kd * kd_factor)


def zone_study(plant, controllers, sampled) -> dict:
    """Sensitivity peak of every loop over the gain factors (the paper's gains times K_P and
    K_D factors); per controller and loop the smallest derivative factor that reaches zone A at
    each proportional factor, and the best point."""
    study = {}
    for kind, controller in controllers.items():
        rows = []
        for kp_factor in STUDY_KP_FACTORS:
            for kd_factor in STUDY_KD_FACTORS:
                trial = _scaled(controller, kp_factor, kd_factor)
                row = {"kp_factor": kp_factor, "kd_factor": kd_factor,
                       "stable": stability.stable(plant, trial, sampled[kind])}
                for loop in amb.LOOPS:
                    axes = [i for i, owner in enumerate(amb.AXIS_LOOP) if owner == loop][:1]   # x stands for y
                    row[loop] = (max(stability.sensitivity_peak(plant, trial, i, sampled[kind], STUDY_POINTS)[0]
                                     for i in axes) if row["stable"] else None)
                rows.append(row)
        reach = {}
        for loop in amb.LOOPS:
            reach[loop] = {}
            for kp_factor in STUDY_KP_FACTORS:
                hits = [r["kd_factor"] for r in rows if r["kp_factor"] == kp_factor and r[loop] is not None
                        and r[loop] < ZONE_LIMITS[0][1]]
                reach[loop][f"kp_factor_{kp_factor:g}"] = min(hits) if hits else None
            candidates = [r for r in rows if r[loop] is not None]
            best = min(candidates, key=lambda r: r[loop]) if candidates else None
            reach[loop]["best"] = (None if best is None else
                                   {"kp_factor": best["kp_factor"], "kd_factor": best["kd_factor"],
                                    "sensitivity_peak": best[loop], "zone": stability.zone(best[loop])})
        study[kind] = {"rows": rows, "zone_a_kd_factor": reach}
    return study


def analyse(params) -> dict:
    """The whole review as a JSON-ready dict (the plant is linearised once)."""
    from runs.core.linearize import plant as linear_plant

    plant = linear_plant(params)
    controllers = stability.controllers(params)
    sampled = {"continuous": None, "digital": stability._sampled_plant(plant, controllers["digital"])}
    report = {"operating_point": "satellite and camera at rest, rotor centred (Exudyn's linearisation of the "
                                 "assembled model; rigid motions removed)",
              "zone_limits": {name: limit for name, limit in ZONE_LIMITS},
              "zone_source": "ISO 14839-3:2006, zones of the peak sensitivity per control axis",
              "plant": {"reduced_coordinates": int(plant.mass.shape[0]), "rigid_modes_removed": plant.rigid_modes},
              "parameters": {name: params[name] for name in RELEVANT}, "controllers": {}}
    for kind, controller in controllers.items():
        report["controllers"][kind] = {
            "stable": stability.stable(plant, controller, sampled[kind]),
            "poles": stability.poles(plant, controller, sampled[kind]),
            "loops": stability.loop_report(plant, controller, sampled[kind])}
    report["zone_a_study"] = {"kp_factors": STUDY_KP_FACTORS, "kd_factors": STUDY_KD_FACTORS,
                              **zone_study(plant, controllers, sampled)}
    report["campbell"] = campbell_diagram(params)
    report["unbalance_rejection"] = notch_review(params, controllers["continuous"])
    return _jsonable(report), plant, controllers, sampled


def notch_review(params, controller) -> dict:
    """The continuous loop about the camera spinning at scan_rate with the unbalance rejection
    (whatever mag_unbalance_rejection says): stable or not, the notch's own poles (the closed
    loop's nearest the scan frequency) against the design rate ε/2, and the bearing modes."""
    from joints.magnetic_law import notch_settings
    from runs.core.linearize import spinning_state_matrix

    rate = params["scan_rate"]
    closed = spinning_state_matrix(params, rate, closed=True)
    opened = spinning_state_matrix(params, rate, closed=False)
    b, mismatch = stability.spinning_actuation(opened.state, closed.state, opened.sensing, controller)
    notch = notch_settings(params)
    system = stability.notched_system(opened.state, b, opened.sensing, controller, notch)
    values = np.linalg.eigvals(system)
    upper = sorted((s for s in values if s.imag > 0.0), key=lambda s: abs(s.imag - notch[0]))
    notch_poles = [{"frequency_hz": abs(s) / (2.0 * math.pi), "real": float(s.real)}
                   for s in upper[:sum(g != 0.0 for g in notch[2])]]
    return {"scan_rate_rad_s": rate, "notch_bandwidth_hz": params["mag_notch_bandwidth_hz"],
            "stable": stability.spinning_stable(system),
            "notch_poles": notch_poles, "design_real": -notch[1] / 2.0,
            "bearing_modes": campbell.bearing_modes(closed.state, closed.sensing, rate),
            "actuation_mismatch": mismatch}


def campbell_diagram(params) -> dict:
    """The bearing modes' frequency and damping at each scan rate of CAMPBELL_REV_S (the sign of
    scan_rate gives the direction), and their crossings with the 1x and 2x scan frequency."""
    from runs.core.linearize import spinning_state_matrix

    direction = math.copysign(1.0, params["scan_rate"])
    rates = [direction * 2.0 * math.pi * f for f in CAMPBELL_REV_S]
    modes = {name: {"frequency_hz": [], "damping_ratio": []} for name in campbell.NAMES}
    residual = 0.0
    for rate in rates:
        linear = spinning_state_matrix(params, rate)
        residual = max(residual, linear.residual)
        for name, mode in campbell.bearing_modes(linear.state, linear.sensing, rate).items():
            modes[name]["frequency_hz"].append(mode["frequency_hz"])
            modes[name]["damping_ratio"].append(mode["damping_ratio"])
    critical = [{"mode": name, "order": order, "scan_rate_rad_s": direction * at,
                 "scan_rate_hz": at / (2.0 * math.pi), "excited_by_unbalance": order == 1 and name.endswith("forward")}
                for name, values in modes.items() for order in CAMPBELL_ORDERS
                for at in campbell.crossings(np.abs(rates), values["frequency_hz"], order)]
    return {"method": CAMPBELL_METHOD, "controller": "continuous (the paper's PD)",
            "scan_rate_rad_s": rates, "scan_rate_hz": list(CAMPBELL_REV_S), "modes": modes,
            "critical_speeds": sorted(critical, key=lambda c: c["scan_rate_hz"]),
            "tilt_forward_critical_speed_hz": _forward_tilt_critical(params, rates, modes),
            "operating_point_acceleration_max": residual}


def _forward_tilt_critical(params, rates, modes) -> float | None:
    """The scan rate [rev/s] at which the forward tilt whirl meets 1x the scan frequency, the
    critical speed the unbalance excites: from the diagram, or searched beyond it up to
    CAMPBELL_SEARCH_REV_S (root of f(Ω) - Ω/2π on the linearisation); None if there is none."""
    import scipy.optimize

    from runs.core.linearize import spinning_state_matrix

    found = campbell.crossings(np.abs(rates), modes["tilt_forward"]["frequency_hz"], 1)
    if found:
        return found[0] / (2.0 * math.pi)
    direction = math.copysign(1.0, params["scan_rate"])

    def gap(rev_s):
        rate = direction * 2.0 * math.pi * rev_s
        linear = spinning_state_matrix(params, rate)
        return campbell.bearing_modes(linear.state, linear.sensing, rate)["tilt_forward"]["frequency_hz"] - rev_s

    low, high = CAMPBELL_REV_S[-1], CAMPBELL_SEARCH_REV_S
    if gap(high) > 0.0:
        return None
    return float(scipy.optimize.brentq(gap, low, high, xtol=1e-3))


ZONE_COLORS = ("tab:green", "tab:olive", "tab:red")


def _zone_lines(ax, decibel=True, label=True):
    """The ISO 14839-3 zone limits as dashed lines (a legend entry each)."""
    for (name, limit), color in zip(ZONE_LIMITS, ZONE_COLORS, strict=True):
        value = 20 * math.log10(limit) if decibel else limit
        ax.axhline(value, color=color, lw=0.8, ls="--",
                   label=f"zone {name} below {20 * math.log10(limit):.1f} dB ({limit:g})" if label else None)


def plot_sensitivity(plant, controllers, sampled, path: Path) -> Path:
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True, constrained_layout=True)
    for ax, (kind, controller) in zip(axes, controllers.items(), strict=True):
        grid = stability.frequency_grid(controller)
        for axis, name in enumerate(amb.AXES):
            if name.endswith("_y"):
                continue
            response = stability.loop_response(plant, controller, axis, grid, sampled[kind])
            label = name.removesuffix("_x").removesuffix("_z")
            ax.semilogx(grid, 20 * np.log10(np.abs(1.0 / (1.0 + response))), label=label, lw=1.0)
        ax.set_xlim(grid[0], grid[-1])
        _zone_lines(ax)
        ax.set_title(f"{kind} controller")
        ax.set_xlabel("frequency [Hz]")
        ax.grid(alpha=0.3, which="both")
    return _finish_panels(fig, axes, "|S(jω)| [dB]", 8,
                          "Sensitivity of each loop (x axis of the radial bearings) with the others closed", path)


def plot_poles(report, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    for kind, marker in (("continuous", "o"), ("digital", "x")):
        modes = [m for m in report["controllers"][kind]["poles"] if m["frequency_hz"] > 1e-6]
        ax.semilogx([m["frequency_hz"] for m in modes], [m["damping_ratio"] for m in modes], marker, label=kind,
                    mfc="none")
    ax.set_xlabel("natural frequency [Hz]")
    ax.set_ylabel("damping ratio ζ")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    ax.set_title("Closed-loop modes of the linearised satellite")
    return save(fig, path)


def plot_zone_study(report, path: Path) -> Path:
    study = report["zone_a_study"]
    fig, axes = plt.subplots(1, len(amb.LOOPS), figsize=(13, 4), sharey=True, constrained_layout=True)
    for ax, loop in zip(axes, amb.LOOPS, strict=True):
        for kind, style in (("continuous", "-"), ("digital", "--")):
            for kp_factor in study["kp_factors"]:
                rows = [r for r in study[kind]["rows"] if r["kp_factor"] == kp_factor]
                ax.loglog([r["kd_factor"] for r in rows], [r[loop] if r[loop] is not None else np.nan for r in rows],
                          style, marker=".", label=f"{kind}, K_P x{kp_factor:g}")
        _zone_lines(ax, decibel=False, label=False)
        ax.set_title(loop)
        ax.set_xlabel("K_D factor (paper's gains = 1)")
        ax.grid(alpha=0.3, which="both")
    return _finish_panels(fig, axes, "sensitivity peak (ratio)", 7,
                          "Gains for ISO 14839-3 zone A (peak < 3): radial and axial gains scaled alike", path)


CAMPBELL_STYLE = {"tilt": "tab:blue", "radial": "tab:red", "axial": "tab:green"}


def plot_campbell(report, path: Path) -> Path:
    """Frequency and damping of the bearing modes over the scan rate, the 1x and 2x lines and
    the critical speeds."""
    data = report["campbell"]
    hz = np.asarray(data["scan_rate_hz"])
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), constrained_layout=True)
    for name, values in data["modes"].items():
        kind = name.split("_")[0]
        style = "--" if name.endswith("backward") else "-"
        label = name.replace("_", " ") + (" whirl" if kind != "axial" else "")
        axes[0].plot(hz, values["frequency_hz"], style, color=CAMPBELL_STYLE[kind], label=label)
        axes[1].plot(hz, values["damping_ratio"], style, color=CAMPBELL_STYLE[kind], label=label)
    for order, style in zip(CAMPBELL_ORDERS, (":", "-."), strict=True):
        axes[0].plot(hz, order * hz, style, color="k", lw=0.9, label=f"{order}x scan frequency")
    for point in data["critical_speeds"]:
        frequency = point["order"] * point["scan_rate_hz"]
        axes[0].plot(point["scan_rate_hz"], frequency, "o", mfc="none", color="k", ms=7)
        axes[0].annotate(f"{point['scan_rate_hz']:.2f}", (point["scan_rate_hz"], frequency), textcoords="offset points",
                         xytext=(4, -11), fontsize=7)
    axes[0].set_yscale("log")
    axes[0].set_ylim(1.0, 100.0)
    axes[0].set_ylabel("natural frequency [Hz]")
    axes[1].set_yscale("log")
    axes[1].set_ylabel("damping ratio ζ")
    for ax in axes:
        ax.set_xlabel("scan rate [rev/s]")
        ax.set_xlim(hz[0], hz[-1])
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(fontsize=7, loc="lower right")
    fig.suptitle("Campbell diagram: the camera's modes on its magnetic bearings (continuous PD), circles: critical "
                 "speeds")
    return save(fig, path)


def _finish_panels(fig, axes, ylabel: str, legend_size: int, title: str, path: Path) -> Path:
    """A row of panels sharing their y axis: its label and the legend on the first, the title."""
    axes[0].set_ylabel(ylabel)
    axes[0].legend(fontsize=legend_size)
    fig.suptitle(title)
    return save(fig, path)


def write(out: Path, params, overwrite: bool = False) -> Path:
    """<out>/stability/ with stability.json and plots/ (staged: it appears only when complete,
    and replaces an existing one only with `overwrite`). Returns the JSON file."""
    folder = Path(out) / FOLDER
    with outputs.staged_folder(folder, overwrite) as staging:
        shutil.rmtree(staging / "sensors")
        report, plant, controllers, sampled = analyse(params)
        report["run_key"] = outputs.run_key(params)
        (staging / RECORD).write_text(json.dumps(report, indent=2) + "\n")
        (staging / "plots").mkdir()
        plot_sensitivity(plant, controllers, sampled, staging / "plots" / "sensitivity.png")
        plot_poles(report, staging / "plots" / "poles.png")
        plot_zone_study(report, staging / "plots" / "zone_study.png")
        plot_campbell(report, staging / "plots" / "campbell.png")
    return folder / RECORD


def summary_lines(report) -> list[str]:
    """One line per controller and loop: zone, sensitivity peak, margins."""
    lines = []
    for kind, entry in report["controllers"].items():
        for loop, values in entry["loops"].items():
            gm = values["gain_margin_db"]
            lower = values["gain_margin_lower_db"]
            pm = values["phase_margin_deg"]
            lines.append(f"{kind:10s} {loop:12s} zone {values['zone']}  S-peak {values['sensitivity_peak']:.3g} "
                         f"({values['sensitivity_peak_db']:.1f} dB at {values['sensitivity_peak_frequency_hz']:.3g} Hz)"
                         f"  GM {'inf' if gm is None else f'{gm:.1f}'} dB"
                         f"{'' if lower is None else f' / {lower:.2f} dB'}"
                         f"  PM {'n/a' if pm is None else f'{pm:.2f}'} deg")
    notch = report["unbalance_rejection"]
    slowest = max(pole["real"] for pole in notch["notch_poles"])
    return lines + campbell_lines(report["campbell"]) + [
        f"notch      at {abs(notch['scan_rate_rad_s']):.3g} rad/s: loop {'stable' if notch['stable'] else 'UNSTABLE'}, "
        f"the notch's slowest pole decays at {-slowest:.3g} 1/s (design {-notch['design_real']:.3g})"]


def campbell_lines(data) -> list[str]:
    """The critical speeds, one line each."""
    forward = data["tilt_forward_critical_speed_hz"]
    lines = ["campbell   forward tilt whirl (excited by the unbalance) meets 1x the scan frequency at "
             + (f"{forward:.3g} rev/s" if forward is not None else f"no rate up to {CAMPBELL_SEARCH_REV_S:g} rev/s")]
    return lines + [f"campbell   {c['mode'].replace('_', ' ')} meets {c['order']}x the scan frequency at "
            f"{c['scan_rate_hz']:.3g} rev/s ({abs(c['scan_rate_rad_s']):.3g} rad/s)"
            f"{', excited by the unbalance' if c['excited_by_unbalance'] else ''}" for c in data["critical_speeds"]]


def _fmt_factor(factor) -> str:
    return "more than the study's largest factor" if factor is None else f"{factor:.3g}×"


def report_lines(out: Path, figures: Path) -> list[str]:
    """The report's "Magnetic bearing: stability" section from <out>/stability/ (none without
    it): per controller and loop the ISO 14839-3 zone and margins, and the Campbell diagram's
    critical speeds, with its figure copied to `figures`."""
    path = Path(out) / FOLDER / RECORD
    if not path.exists():
        return []
    report = json.loads(path.read_text())
    lines = ["## Magnetic bearing: stability", "",
             "`python -m runs stability` (docs/magnetic-bearing.md): the bearing's loops around Exudyn's linearised "
             "satellite, ISO 14839-3 zones by the peak sensitivity (A < 3, B < 4, C < 5).", "",
             "| controller | loop | zone | S peak | at [Hz] | gain margin [dB] | phase margin [deg] |",
             "|---|---|---|---|---|---|---|"]
    for kind, entry in report["controllers"].items():
        for loop, values in entry["loops"].items():
            gm, pm = values["gain_margin_db"], values["phase_margin_deg"]
            lines.append(f"| {kind} | {loop} | {values['zone']} | {values['sensitivity_peak']:.3g} | "
                         f"{values['sensitivity_peak_frequency_hz']:.3g} | {'∞' if gm is None else f'{gm:.1f}'} | "
                         f"{'n/a' if pm is None else f'{pm:.2g}'} |")
    lines.append("")
    for kind, study in report["zone_a_study"].items():
        if kind not in report["controllers"]:
            continue
        needed = study["zone_a_kd_factor"]
        lines.append(f"- {kind}: with the paper's K_P, zone A needs "
                     + ", ".join(f"{_fmt_factor(needed[loop].get('kp_factor_1'))} the paper's K_D in the {loop} loop"
                                 for loop in needed) + " (the zone-A study: K_D scaled at K_P × 0.5, 1, 2).")
    data = report["campbell"]
    modes, hz = data["modes"], data["scan_rate_hz"]
    at = {f: hz.index(f) for f in (0.0, 1.0, 4.0) if f in hz}
    backward, forward = modes["tilt_backward"]["frequency_hz"], modes["tilt_forward"]["frequency_hz"]
    split = ", ".join(f"{backward[k]:.3g} / {forward[k]:.3g} Hz at {f:g} rev/s" for f, k in at.items())
    lines += ["", "Campbell diagram (continuous PD; the balanced camera spinning steadily on its bearings, linearised "
              "about the spin): the camera's tilt whirl splits under its gyroscopic moment, backward / forward "
              f"{split}; the radial translation ({modes['radial_forward']['frequency_hz'][0]:.3g} Hz) and the axial "
              f"mode ({modes['axial']['frequency_hz'][0]:.3g} Hz) hardly move.", ""]
    lines += [f"- {c['mode'].replace('_', ' ')} whirl meets {c['order']}x the scan frequency at "
              f"{c['scan_rate_hz']:.3g} rev/s" for c in data["critical_speeds"]]
    forward = data["tilt_forward_critical_speed_hz"]
    lines.append("- the forward tilt whirl, the one the unbalance excites, meets 1x the scan frequency "
                 + (f"at {forward:.3g} rev/s." if forward is not None else f"nowhere up to {CAMPBELL_SEARCH_REV_S:g} "
                                                                            "rev/s."))
    notch = report["unbalance_rejection"]
    reals = [pole["real"] for pole in notch["notch_poles"]]
    lines.append(f"- with the unbalance rejection (a notch at {abs(notch['scan_rate_rad_s']) / (2 * math.pi):.3g} Hz, "
                 f"{notch['notch_bandwidth_hz']:g} Hz wide) the loop about the spinning camera is "
                 f"{'stable' if notch['stable'] else '**unstable**'}; the notch's poles decay at "
                 f"{-max(reals):.3g} to {-min(reals):.3g} 1/s (design ε/2 = {-notch['design_real']:.3g}).")
    figure = Path(out) / FOLDER / "plots" / "campbell.png"
    if figure.exists():
        figures.mkdir(parents=True, exist_ok=True)
        shutil.copy2(figure, figures / "stability_campbell.png")
        lines += ["", f"![Campbell diagram]({figures.name}/stability_campbell.png)", "",
                  "Campbell diagram of the camera's bearing modes.", ""]
    return lines + [""]
