"""Tests of zrm_pin.cli.studies: zrm robustness."""

from __future__ import annotations

import json

import pytest

from ._shared import assert_one_error_line, call


def test_robustness_defaults_are_tolerances_stated_in_help(capsys):
    """`zrm robustness` with no sigma runs the default tolerances --help states with units, so its arms differ;
    all four sigmas 0 is one error line."""
    from zrm_pin.robustness import DEFAULT_TOLERANCES

    tol = DEFAULT_TOLERANCES
    rc, out, _ = call(["robustness", "--help"], capsys)
    text = " ".join(out.split())
    assert rc == 0
    for value in (f"default {tol.lc:g} m", f"default {tol.m:g}", f"default {tol.I:g}", f"default {tol.l:g} m"):
        assert value in text, value
    rc, out, err = call(["robustness", "--n", "3", "--workers", "1", "--json"], capsys)
    assert rc == 0, err
    s = json.loads(out)
    assert s["sigma"] == tol.as_dict()
    assert s["peak_base_moment"]["min"] < s["peak_base_moment"]["max"]
    rc, out, err = call(["robustness", "--n", "2", "--sigma-lc", "0", "--sigma-m", "0", "--sigma-I", "0",
                          "--sigma-l", "0"], capsys)
    assert "every standard deviation is 0" in assert_one_error_line(rc, err)


def test_robustness_json_is_the_same_on_one_and_two_workers_and_writes_its_figure(tmp_path, capsys):
    """`zrm robustness --json` run twice with one seed, on two workers then one, prints the same JSON with the
    documented keys (p50 <= p95 <= max, the linear p95 near the simulated one), and --png writes a PNG."""
    png = tmp_path / "robustness.png"
    outs = []
    for workers, extra in (("2", ["--png", str(png)]), ("1", [])):
        rc, out, err = call(["robustness", "--sigma-lc", "1e-3", "--n", "3", "--seed", "0", "--json", "--workers",
                              workers, *extra], capsys)
        assert rc == 0 and err == "", err  # off a terminal: no progress bar
        outs.append(out)
    assert outs[0] == outs[1]
    s = json.loads(outs[0])
    assert {"n", "seed", "peak_base_moment", "within_budget", "linear_p95", "sensitivity"} <= set(s)
    assert s["n"] == 3 and s["seed"] == 0 and s["sigma"]["lc"] == 1e-3
    p = s["peak_base_moment"]
    assert p["p50"] <= p["p95"] <= p["max"]
    assert abs(s["linear_p95"] / p["p95"] - 1) < 0.2
    assert len(s["sensitivity"]) == 32 and s["within_budget"] == 0.0  # 1 mm puts far more than 1e-6 N m on the base
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(("args", "needle"), [
    (["--sigma-lc", "-1e-3"], "sigma_lc"), (["--sigma-m", "nan"], "--sigma-m"), (["--sigma-I", "0.5"], "sigma_I"),
    (["--sigma-l", "inf"], "--sigma-l"), (["--budget", "-0.1"], "budget"), (["--n", "0"], "--n"),
    (["--seed", "-1"], "--seed"), (["--seed", "1.5"], "--seed"), (["--workers", "0"], "--workers"),
    (["--png", "/nonexistent/dir/r.png"], "/nonexistent"),
])
def test_robustness_bad_input_is_one_error_line(args, needle, capsys):
    """Bad tolerances, budgets, counts, seeds, workers and outputs of `zrm robustness` are one error line, before
    any run."""
    rc, out, err = call(["robustness", "--n", "2", *args], capsys)
    assert needle in assert_one_error_line(rc, err)
    assert out == ""


def test_robustness_help_lists_its_options(capsys):
    """`zrm robustness --help` prints every tolerance, count and output option and exits 0."""
    rc, out, err = call(["robustness", "--help"], capsys)
    assert rc == 0, err
    for option in ("--sigma-lc", "--sigma-m", "--sigma-I", "--sigma-l", "--n", "--seed", "--budget", "--workers",
                   "--png", "--json"):
        assert option in out, option
