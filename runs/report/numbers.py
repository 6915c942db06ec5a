"""The report's one number formatter: every section prints its numbers with `number`."""
from __future__ import annotations

import math


def number(value, digits: int = 3) -> str:
    """`digits` significant digits ("n/a" for a missing or non-finite value; a whole number as
    it is): in the g format from 1e-3 up, below it in the e format (6.16e-04, not 0.000616).
    Digits beyond the default 3 are asked for to tell close numbers apart, so their trailing
    zeros are kept (0.0291540)."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    if isinstance(value, int):
        return str(value)
    if value == 0:
        return "0"
    keep = "#" if digits > 3 else ""
    return f"{value:{keep}.{digits}g}" if abs(value) >= 1e-3 else f"{value:{keep}.{digits - 1}e}"
