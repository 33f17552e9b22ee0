"""Manual use: ``python -m zrm_pin.bench [--quick]`` prints the table of ``zrm bench``."""

from __future__ import annotations

import sys

from . import format_table, run_benchmarks

if __name__ == "__main__":  # pragma: no cover - manual use
    print(format_table(run_benchmarks(quick="--quick" in sys.argv)))
