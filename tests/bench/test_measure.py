"""Tests of zrm_pin.bench._measure: the CPU clock of the load measurements."""

from __future__ import annotations

import math

from zrm_pin.bench._measure import _cpu_clock, _load


def test_the_cpu_clock_counts_this_process_as_the_os_does():
    """Over a busy loop, the CPU time the bench's clock gives this process tree is at least this process's own
    (time.process_time), and the machine's busy time is at least both."""
    import time

    c0, p0 = _cpu_clock(), time.process_time()
    x = 0.0
    while time.process_time() - p0 < 0.3:
        x += math.sqrt(x + 1.0)
    c1, p1 = _cpu_clock(), time.process_time()
    load = _load(c0, c1, 1)
    assert load is not None
    assert load["cpu_s"] >= (p1 - p0) - 0.05  # the kernel's CPU clocks tick every 10 ms
    assert (load["other_cores"] + load["own_cores"]) * load["wall_s"] >= load["cpu_s"] - 0.05
