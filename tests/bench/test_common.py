"""Tests of zrm_pin.bench._common: the sizes of a quick run, and the --quick help made from them."""

from __future__ import annotations

import re

import pytest

from zrm_pin import bench


def test_the_quick_option_says_what_it_does_from_the_sizes_it_uses(results, capsys):
    """`zrm bench --help` describes --quick by the sizes the run uses (no time is promised), and a quick run uses
    the quick sizes."""
    from zrm_pin.cli import main

    with pytest.raises(SystemExit):
        main(["bench", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert " ".join(bench.quick_text().split()) in help_text
    for what, (quick, full) in bench.SIZES.items():
        assert f"{quick} {what} instead of {full}" in bench.quick_text() or what == "repeats"
    assert not re.search(r"\d+ ?s\b|seconds|minute", bench.quick_text())
    d, quick = results["details"], {what: sizes[0] for what, sizes in bench.SIZES.items()}
    assert d["robustness"]["arms"] == quick["perturbed arms"] and d["sweep"]["designs"] == quick["sweep designs"]
    assert d["verification"]["states"] == quick["random states"]
    assert d["simulation"]["reference_substeps"] == quick["accuracy reference sub-steps"]
    assert d["planning"]["queries"] <= quick["planning queries"]
