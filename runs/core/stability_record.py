"""The stability review's record, <out>/stability/: stability.json (the review of
runs.analysis.stability_review on this module's linearisations, with the run key a resumed main
job reuses it by) and the plots drawn from it."""
from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Callable

from runs.analysis.stability_review import analyse
from runs.core import outputs

FOLDER = "stability"
RECORD = "stability.json"


def review(params) -> tuple[dict, dict]:
    """The review of the linearised satellite (runs.analysis.stability_review.analyse) and its
    sensitivity curves."""
    from runs.core.linearize import plant, spinning_state_matrix

    return analyse(params, plant(params), spinning_state_matrix)


def write(out: Path, params, overwrite: bool = False, plot: Callable | None = None) -> Path:
    """<out>/stability/ with stability.json and, with `plot` (plot(record, curves, folder)),
    its plots in plots/ (staged: it appears only when complete, and replaces an existing one
    only with `overwrite`). Returns the JSON file."""
    folder = Path(out) / FOLDER
    with outputs.staged_folder(folder, overwrite) as staging:
        shutil.rmtree(staging / "sensors")
        record, curves = review(params)
        record["run_key"] = outputs.run_key(params)
        (staging / RECORD).write_text(json.dumps(record, indent=2) + "\n")
        if plot is not None:
            (staging / "plots").mkdir()
            plot(record, curves, staging / "plots")
    return folder / RECORD
