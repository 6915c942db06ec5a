"""Speed of the rotating scan (docs/scan.md, speed): the `scan` case (30 s of steady scanning)
with each connection, the solver's wall time (model building and metrics excluded), best of N
(the machine may be shared), against the targets: clearance under 30 s, magnetic under 5 s, ball
under 10 s (and the ball bearing's sinusoidal maneuver, 40 s, under 10 s: --case sinusoidal);
with the process's CPU time of that run (model building included), less disturbed by others' jobs.

    python benchmarks/scan.py [--case CASE] [--repeat N] [--connection C ...] [--set NAME=VALUE ...]

It also prints the machine's load average before and after: on a 2-core machine shared with
other jobs the figures are only comparable at a similar load."""
from __future__ import annotations

import argparse
import os
import time
import warnings

from models import panel
from models.parameters import parse_assignments, resolve
from runs.core.cases import CASES
from runs.core.simulate import run
from runs.tools.bench import machine

TARGETS_S = {("scan", "clearance"): 30.0, ("scan", "magnetic"): 5.0, ("scan", "ball"): 10.0,
             ("sinusoidal", "ball"): 10.0}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=2, help="runs per connection, the fastest counts")
    parser.add_argument("--case", default="scan", choices=("scan", "sinusoidal"))
    parser.add_argument("--connection", action="append", choices=("ideal", "clearance", "magnetic", "ball"))
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    args = parser.parse_args()
    params = resolve(parse_assignments(args.set))
    panel.reduced_panel(params)
    print(f"machine: {machine()}; load average {os.getloadavg()[0]:.2f}")
    case = CASES[args.case]
    print(f"{args.case} case, {case.duration(params):g} s simulated, best of {args.repeat}")
    print(f"{'connection':10s} {'wall [s]':>8s} {'CPU [s]':>8s} {'steps':>7s} {'Newton it.':>10s} {'us/step':>8s} "
          f"{'target [s]':>10s}")
    failed = 0
    for connection in args.connection or ("ideal", "magnetic", "ball", "clearance"):
        best, best_cpu = None, None
        for _ in range(args.repeat):
            start = time.process_time()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                result = run(case, connection, params)
            if best is None or result.wall_time_s < best.wall_time_s:
                best, best_cpu = result, time.process_time() - start
        steps = best.solver["steps"]
        target = TARGETS_S.get((args.case, connection))
        met = "" if target is None else (" met" if best.wall_time_s < target else " MISSED")
        failed += met == " MISSED"
        print(f"{connection:10s} {best.wall_time_s:8.2f} {best_cpu:8.2f} {steps:7d} "
              f"{best.solver['newton_iterations']:10d} {best.wall_time_s / steps * 1e6:8.0f} "
              f"{'-' if target is None else f'{target:g}':>10s}{met}", flush=True)
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
