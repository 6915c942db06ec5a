"""The README's headline numbers are the published report's: each value quoted there is read
back from docs/reproduction/REPORT.md (the main job writes it), so prose cannot drift from the run."""
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
REPORT = (ROOT / "docs" / "reproduction" / "REPORT.md").read_text(encoding="utf-8")
CASES = {"sinusoidal maneuver": "sinusoidal", "quintic maneuver": "polynomial"}
CONNECTIONS = {"mechanical": "clearance", "magnetic": "magnetic"}


def report_value(case: str, connection: str, quantity: str) -> float:
    """`ours` of a row of the report's comparison table."""
    for line in REPORT.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if cells[:2] == [case, connection] and cells[2].startswith(quantity):
            return float(cells[4])
    raise AssertionError(f"no report row {case}/{connection}/{quantity}")


def headline_rows():
    section = README.split("## Headline results", 1)[1].split("\n## ", 1)[0]
    rows, case = [], None
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 5 and cells[1] in CONNECTIONS:
            case = cells[0] or case
            rows.append((CASES[case.split(",")[0]], CONNECTIONS[cells[1]], float(cells[3].rstrip("°"))))
    return rows


def test_headline_table_has_the_four_maneuver_rows():
    assert len(headline_rows()) == 4


@pytest.mark.parametrize("case, connection, ours", headline_rows())
def test_headline_numbers_are_the_reports(case, connection, ours):
    assert ours == pytest.approx(report_value(case, connection, "camera_attitude_error_max_deg"), rel=5e-3)


def test_headline_ratios_are_the_reports():
    section = README.split("## Headline results", 1)[1]
    quoted = [int(x) for x in re.findall(r"(\d+)×\s+and\s+(\d+)×", section)[0]]
    found = [int(x) for x in re.findall(r"largest camera error is (\d+)x the magnetic", REPORT)]
    assert quoted == found


def _steady_scan_row(connection: str) -> list[str]:
    section = REPORT.split("### Steady scan (`scan`)", 1)[1].split("\n### ", 1)[0]
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells[0] == connection:
            return cells
    raise AssertionError(f"no steady-scan row for {connection}")


def _leading_number(cell: str) -> float:
    """A table cell's value: the number itself, or an ensemble's median in 'median [5 %, 95 %] (n)'."""
    return float(cell.split()[0])


def test_scan_headline_is_the_reports():
    """The README's scanning bullet: camera error rms of both bearings, their ratio and the 1x
    force on the bus, as the report's steady-scan table and finding give them."""
    bullet = README.split("- **Scanning.**", 1)[1].split("\n- **", 1)[0]
    mechanical, magnetic = (float(x) for x in re.findall(r"([\d.]+)″ rms", bullet))
    assert mechanical == pytest.approx(_leading_number(_steady_scan_row("clearance")[2]), rel=5e-3)
    assert magnetic == pytest.approx(_leading_number(_steady_scan_row("magnetic")[2]), rel=5e-3)
    ratio = re.search(r"mechanical bearing's camera error is (\d+)x the magnetic one's \(rms\)", REPORT).group(1)
    assert re.search(rf"\b{ratio}× less", bullet)
    forces = [float(x) for x in re.findall(r"([\d.]+) N", bullet)]
    assert forces == pytest.approx([_leading_number(_steady_scan_row(c)[6].split("/")[0])
                                    for c in ("clearance", "magnetic")], rel=5e-3)
