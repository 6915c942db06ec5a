"""Figures drawn side by side (runs.report.side_by_side): the same results in the same order as
one after the other, from forked processes that need no picklable arguments."""
import os

import pytest

from runs.report import side_by_side


def test_calls_on_forked_processes_give_the_serial_results_in_order():
    offsets = {"base": 10}         # a closure over local data: it would not pickle, a fork inherits it
    calls = [(lambda i: (i + offsets["base"], os.getpid()), (i,)) for i in range(7)]
    parallel, serial = side_by_side.draw(calls, workers=2), side_by_side.draw(calls, workers=1)
    assert [value for value, _ in parallel] == [value for value, _ in serial] == list(range(10, 17))
    assert {pid for _, pid in serial} == {os.getpid()}
    assert os.getpid() not in {pid for _, pid in parallel}     # drawn in the forked processes
    assert side_by_side.draw([], workers=2) == []


def test_a_failing_call_raises_its_error_in_the_caller():
    def fails():
        raise ValueError("no such sensor file")

    with pytest.raises(ValueError, match="no such sensor file"):
        side_by_side.draw([(fails, ()), (fails, ())], workers=2)
