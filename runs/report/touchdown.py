"""The report's "Touchdown bearing in the paper's cases" section (docs/magnetic-bearing.md): each
paper case's magnetic run without the touchdown bearing (the paper's bearing) beside its
touchdown variant (runs.core.cases.TOUCHDOWN_VARIANTS), in numbers from the run folders."""
from __future__ import annotations

from runs.core.cases import TOUCHDOWN_VARIANTS
from runs.report.numbers import number


def _row(case: str, touchdown: str, summary) -> str:
    m, p = summary["metrics"], summary["parameters"]
    excursion = m["bearing_excursion_max_m"]
    where = (" beyond the air gap" if excursion > p["mag_air_gap"]
             else " at the touchdown bearing" if m.get("touchdown_contact_events_total") else "")
    penetration = m.get("touchdown_penetration_max_m")
    return (f"| {case} | {touchdown} | {number(m['camera_attitude_error_max_deg'], 4)} | "
            f"{number(m['camera_attitude_error_final_deg'])} | {number(excursion * 1e3)}{where} | "
            f"{number(m.get('touchdown_contact_events_total'))} | {number(m.get('touchdown_contact_force_max_n'))} | "
            f"{number(None if penetration is None else penetration * 1e6)} |")


def report_lines(summaries) -> list[str]:
    """The section, or nothing when no touchdown variant has run."""
    pairs = [(case, summaries.get((case, "magnetic")), summaries.get((variant, "magnetic")))
             for case, variant in TOUCHDOWN_VARIANTS.items()]
    pairs = [pair for pair in pairs if pair[2] is not None]
    if not pairs:
        return []
    gaps = pairs[0][2]["parameters"]
    lines = ["## Touchdown bearing in the paper's cases", "",
             "The magnetic bearing of each paper case without (`off`: the paper's bearing, the case's own run) and "
             "with its touchdown bearing (`on`: the case's `_touchdown` variant, `mag_touchdown = on`; "
             "`bearing_friction = auto` is off there, as in the paper's cases), docs/magnetic-bearing.md. "
             f"Air gap {gaps['mag_air_gap'] * 1e3:g} mm, "
             f"touchdown gap {gaps['mag_touchdown_gap'] * 1e3:g} mm; a rotor excursion beyond the air gap would pass "
             "through the stator (the excursion is taken at the output samples, the penetration at every step).", "",
             "| case | touchdown | camera error max [deg] | camera error final [deg] | rotor excursion max [mm] | "
             "touchdown contact events | touchdown force max [N] | penetration max [µm] |",
             "|---|---|---|---|---|---|---|---|"]
    for case, without, with_ in pairs:
        if without is not None:
            lines.append(_row(case, "off", without))
        lines.append(_row(case, "on", with_))
    touching = [case for case, _, with_ in pairs if with_["metrics"].get("touchdown_contact_events_total")]
    lines += ["", f"Reaching the touchdown bearing: {', '.join(touching) or 'none'}.", ""]
    return lines
