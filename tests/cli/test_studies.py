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
    assert abs(s["linear_peak_base_moment"]["p95"] / p["p95"] - 1) < 0.05  # the linear model on the same errors
    assert s["linear_draws"] == 100_000 and s["linear_p95_ci"][0] <= s["linear_p95"] <= s["linear_p95_ci"][1]
    assert s["p95_ci"][1] is None and s["samples_needed"] > 3  # three arms bound no upper side of a p95
    assert len(s["sensitivity"]) == 32 and s["within_budget"] == 0.0  # 1 mm puts far more than 1e-6 N m on the base
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(("args", "needle"), [
    (["--sigma-lc", "-1e-3"], "sigma_lc"), (["--sigma-m", "nan"], "--sigma-m"), (["--sigma-I", "0.5"], "sigma_I"),
    (["--sigma-l", "inf"], "--sigma-l"), (["--budget", "-0.1"], "budget"), (["--n", "0"], "--n"),
    (["--seed", "-1"], "--seed"), (["--seed", "1.5"], "--seed"), (["--workers", "0"], "--workers"),
    (["--png", "/nonexistent/dir/r.png"], "/nonexistent"), (["--budget", "0"], "budget = 0 N m must be > 0"),
    (["--budget", "nan"], "--budget"), (["--precision", "1"], "precision = 1 is not in (0, 1)"),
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


def test_robustness_help_states_each_sigma_s_unit(capsys):
    """Each --sigma-* option's help names its unit: metres for lc and l, a fraction [-] for m and I."""
    rc, out, _ = call(["robustness", "--help"], capsys)
    text = " ".join(out.split())
    assert rc == 0
    for option, unit in (("--sigma-lc", "[m]"), ("--sigma-m", "[-], a fraction"), ("--sigma-I", "[-], a fraction"),
                         ("--sigma-l", "[m]")):
        start = text.index(f"{option} S ")
        assert unit in text[start:start + 120], option


def test_robustness_budget_allocates_tolerances_and_checks_them(capsys):
    """`zrm robustness --budget NM --json` prints the allocated sigmas per group with the given ratios, the
    per-group allocation, and each check's p95 with its interval and verdicts; the text says meets or misses."""
    rc, out, err = call(["robustness", "--budget", "0.05", "--sigma-lc", "1e-3", "--sigma-m", "0.01",
                         "--sigma-I", "0", "--sigma-l", "0", "--n", "3", "--workers", "1", "--json"], capsys)
    assert rc == 0, err
    s = json.loads(out)
    assert s["budget"] == 0.05 and s["given_sigma"] == {"lc": 1e-3, "m": 0.01, "I": 0.0, "l": 0.0}
    a = s["allocated"]
    assert a["I"] == 0 and a["l"] == 0 and a["lc"] / a["m"] == pytest.approx(0.1, rel=1e-12)
    assert s["predicted_p95"] == pytest.approx(0.05, rel=1e-5) and s["sigma_units"]["m"] == "fraction"
    for check in (s["check"], s["per_group"]["check"]):
        assert {"p95", "p95_ci", "meets_budget", "budget_in_p95_ci", "within_budget"} <= set(check)
        assert check["n"] == 3 and check["meets_budget"] == (check["p95"] <= 0.05)
    assert set(s["per_group"]["allocated"]) == {"lc", "m", "I", "l"} and s["per_group"]["variance_per_unit"]
    rc, out, err = call(["robustness", "--budget", "0.05", "--sigma-lc", "1e-3", "--sigma-m", "0", "--sigma-I", "0",
                         "--sigma-l", "0", "--n", "2", "--workers", "1"], capsys)
    assert rc == 0 and "ratios kept: sigma lc" in out and ("meets the budget" in out or "misses the budget" in out)
