"""The report of the main job, run once for the tests of zrm_pin.report."""

from __future__ import annotations

import pytest

from zrm_pin.report import reproduce


@pytest.fixture(scope="package")
def report(tmp_path_factory):
    """Run the main job once into a fresh folder."""
    out = tmp_path_factory.mktemp("report") / "zrm-report"
    return out, reproduce(out, progress=False)
