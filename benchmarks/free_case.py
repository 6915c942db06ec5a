"""Speed of the 10 s free-floating case per connection (panel cache warmed first).

    python benchmarks/free_case.py [--repeat N]

Prints wall time, steps per second, real-time factor (simulated / wall) and the ratio to the
5 s target of issue 'The satellite model and the free-floating case, end to end'."""
from __future__ import annotations

import argparse
import platform
import time
import warnings

from models import panel
from models.parameters import resolve
from runs.cases import CASES
from runs.simulate import run

TARGET_WALL_S = 5.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per connection; the best counts")
    args = parser.parse_args()
    params = resolve()
    start = time.perf_counter()
    panel.reduced_panel(params)
    print(f"machine: {platform.machine()}, {platform.python_implementation()} {platform.python_version()}; "
          f"panel model ready in {time.perf_counter() - start:.2f} s (cache)")
    print(f"{'connection':12s} {'wall [s]':>9s} {'steps/s':>9s} {'RTF':>7s} {'wall/target':>12s}")
    for connection in ("ideal", "magnetic"):
        walls, result = [], None
        for _ in range(args.repeat):
            start = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                result = run(CASES["free"], connection, params)
            walls.append(time.perf_counter() - start)   # build + solve + metrics
        wall = min(walls)
        print(f"{connection:12s} {wall:9.2f} {result.solver['steps'] / wall:9.0f} "
              f"{result.simulated_time_s / wall:7.2f} {wall / TARGET_WALL_S:12.2f}")


if __name__ == "__main__":
    main()
