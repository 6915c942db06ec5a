"""Figures drawn side by side. Each figure of a report or of the studies is a call independent of
the others, and matplotlib draws on one core: on a machine with more, the calls go to forked
processes, which inherit the loaded data and modules, and their results come back in order."""
from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
import signal
from typing import Callable, Sequence

_CALLS: list = []    # the calls of the current draw(), inherited by its forked processes


def _ignore_interrupt() -> None:
    """A worker leaves Ctrl-C to the parent, which stops the pool and reports it in one line."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _call(index: int):
    function, args = _CALLS[index]
    return function(*args)


def draw(calls: Sequence[tuple[Callable, tuple]], workers: int | None = None) -> list:
    """The results of `calls` ((function, arguments) pairs), in order, on `workers` forked
    processes (None: one per core); here, one after the other, where one process is enough.
    The results must pickle (a figure's path or None); the arguments need not."""
    global _CALLS
    calls = list(calls)
    workers = min(workers or os.cpu_count() or 1, len(calls))
    if workers <= 1:
        return [function(*args) for function, args in calls]
    _CALLS = calls
    pool = concurrent.futures.ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"),
                                                  initializer=_ignore_interrupt)
    try:
        return list(pool.map(_call, range(len(calls))))
    finally:        # after Ctrl-C or a failed call, the figures not started are not drawn
        pool.shutdown(cancel_futures=True)
        _CALLS = []
