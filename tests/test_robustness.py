"""Tests of zrm_pin.robustness: reproducible errors, the simulated peaks, the linear map and its two checks.

The linear map is checked against a central difference of the closed-loop simulation computed here (other
step, parameters perturbed by hand), and against a second computation of the physics: on the balanced design
the moment's derivative is the plant's own base moment along the nominal reference seen through the
computed-torque loop (Kd s + Kp) / (s^2 + Kd s + Kp).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.patches import Rectangle
from scipy import signal

from zrm_pin import Arm
from zrm_pin import robustness as rb
from zrm_pin.cases import build_case
from zrm_pin.errors import PlanningError, SimulationError, ZrmError
from zrm_pin.model.robot import load_robot
from zrm_pin.show.figures import DPI, plot_robustness
from zrm_pin.simulation import Gains, simulate

SIGMAS = {"sigma_lc": 1e-3, "sigma_m": 5e-3, "sigma_I": 1e-2, "sigma_l": 2e-4}


@pytest.fixture(scope="module")
def result(arm, reference):
    """Small tolerances of every kind on 16 arms, with the linear map, on two workers."""
    return rb.robustness(arm, reference, **SIGMAS, n=16, seed=7, workers=2, budget=0.02)


def _by_hand(params, name: str, h: float):
    """Return the parameter set with ``h`` added to one parameter of PARAMETERS (fractions for m and I), by hand."""
    if name.startswith("lc"):
        lc = list(params.lc)
        lc[int(name[2:]) - 1] += h
        return replace(params, lc=tuple(lc))
    if name[0] in "mI":
        values = list(getattr(params, name[0]))
        values[int(name[1:]) - 1] *= 1 + h
        return replace(params, **{name[0]: tuple(values)})
    links = [int(part[1:]) for part in name.split("=")]
    lengths = list(params.l)
    for k in links:
        lengths[k - 1] += h
    return replace(params, l=tuple(lengths))


def test_errors_follow_the_seed_and_the_arm_index_only():
    """An arm's errors depend on the seed and its index alone: not on n, and not on the other kinds' sigmas."""
    tol = rb.Tolerances(lc=1e-3, m=0.01)
    five, three = rb.parameter_errors(tol, 5, 11), rb.parameter_errors(tol, 3, 11)
    np.testing.assert_array_equal(five[:3], three)
    other = rb.parameter_errors(rb.Tolerances(lc=1e-3, I=0.02, l=1e-4), 5, 11)
    np.testing.assert_array_equal(other[:, :9], five[:, :9])
    assert not np.array_equal(rb.parameter_errors(tol, 5, 12), five)


def test_errors_have_the_standard_deviations_asked_for():
    """Over many arms each error's spread is its kind's sigma (within sampling error), and zero without one."""
    tol = rb.Tolerances(lc=2e-3, m=0.03, I=0.0, l=5e-4)
    e = rb.parameter_errors(tol, 4000, 0)
    sigma = tol.per_parameter()
    for k, kind in enumerate(rb.PARAMETER_KINDS):
        assert sigma[k] == getattr(tol, kind)
        if sigma[k] == 0:
            assert np.all(e[:, k] == 0)
        else:
            assert abs(e[:, k].std() / sigma[k] - 1) < 0.06  # 4000 draws: the std's error is about 1.1 %
            assert abs(e[:, k].mean()) < 0.06 * sigma[k]
    corr = np.corrcoef(e[:, sigma > 0].T)
    assert np.abs(corr - np.eye(len(corr))).max() < 0.07


def test_perturbed_arms_keep_their_loops_closed_and_apply_each_error(arm):
    """Every perturbed parameter set keeps the shared lengths equal (its robot's closures close) and applies
    each error as documented (checked parameter by parameter against the hand-made perturbation)."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        e = rng.normal(0.0, 1e-3, len(rb.PARAMETERS))
        p = rb.perturbed_params(arm.params, e)
        load_robot(p)  # raises if a closure is open at its check configurations
        for group in ((1, 4, 6), (5, 8), (3, 7)):
            assert len({p.l[k - 1] for k in group}) == 1
    p0 = arm.params
    for k, name in enumerate(rb.PARAMETERS):
        step = np.zeros(len(rb.PARAMETERS))
        step[k] = 1e-3
        assert rb.perturbed_params(p0, step) == _by_hand(p0, name, 1e-3), name


def test_peaks_are_the_simulated_arms(arm, reference, result):
    """Each reported peak is the peak base moment of its perturbed arm simulated here under the nominal controller."""
    for i in (0, 9):
        plant = Arm(rb.perturbed_params(arm.params, result.errors[i]), arm.limits)
        run = simulate(plant, reference, controller=arm)
        assert result.peaks[i] == float(np.abs(run.wrench[:, 5]).max())  # bit for bit: the runs are the same
    np.testing.assert_array_equal(result.errors, rb.parameter_errors(result.tolerances, 16, 7))


def test_a_given_linear_map_gives_the_result_of_the_map_computed_again(arm, reference, result):
    """An analysis given an earlier result's map returns the same figures as one that computes the map."""
    again = rb.robustness(arm, reference, **SIGMAS, n=4, seed=7, workers=1, budget=0.02)
    reused = rb.robustness(arm, reference, **SIGMAS, n=4, seed=7, workers=1, budget=0.02,
                           linear_map=result.linear_map)
    assert reused.summary() == again.summary()
    with pytest.raises(SimulationError, match="linear_map") as info:
        rb.robustness(arm, reference, **SIGMAS, n=4, workers=1, linear_map=(result.times, result.nominal_moment))
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("name", ["lc3", "m4", "I1", "l3=l7"])
def test_sensitivity_matches_an_independent_central_difference(arm, reference, result, name):
    """The sensitivity of a parameter equals a central difference of the simulated moment (another step,
    the parameter perturbed by hand) to 1e-3."""
    h = 1e-4
    plus, minus = (simulate(Arm(_by_hand(arm.params, name, s), arm.limits), reference, controller=arm).wrench[:, 5]
                   for s in (h, -h))
    derivative = (plus - minus) / (2 * h)
    assert result.sensitivity[name] == pytest.approx(float(np.abs(derivative).max()), rel=1e-3)
    column = result.moment_map[:, rb.PARAMETERS.index(name)]
    assert np.abs(column - derivative).max() <= 1e-3 * np.abs(derivative).max()


def test_linear_map_is_the_plant_moment_through_the_closed_loop(arm, reference, result):
    """On the balanced design each column of the map is the plant's own base moment along the nominal reference
    (the torque the nominal model misses) filtered by the loop (Kd s + Kp) / (s^2 + Kd s + Kp), to 2 %."""
    t = result.times
    q, qd, qdd = reference.sample(t)
    gains = Gains()
    loop = signal.lti([gains.Kd, gains.Kp], [1.0, gains.Kd, gains.Kp])
    h = 1e-5
    for k, name in enumerate(rb.PARAMETERS):
        plus, minus = (load_robot(_by_hand(arm.params, name, s)).base_wrench(q, qd, qdd)[:, 5] for s in (h, -h))
        _, filtered, _ = signal.lsim(loop, (plus - minus) / (2 * h), t)
        column = result.moment_map[:, k]
        assert np.abs(column - filtered).max() <= 0.02 * np.abs(column).max() + 1e-9, name


def test_workers_and_repeats_give_identical_results(arm, reference):
    """One worker, two workers and a second run of the same seed give the same peaks, bit for bit."""
    runs = [rb.robustness(arm, reference, sigma_lc=1e-3, sigma_l=1e-4, n=6, seed=5, workers=w, linear=False)
            for w in (1, 2, 2)]
    for other in runs[1:]:
        np.testing.assert_array_equal(other.peaks, runs[0].peaks)
        assert other.summary() == runs[0].summary()
    observed = [float(np.abs(simulate(Arm(rb.perturbed_params(arm.params, e), arm.limits), reference,
                                      controller=arm).wrench[:, 5]).max()) for e in runs[0].errors]
    np.testing.assert_array_equal(runs[0].peaks, observed)  # the unobserved runs are simulate's runs


def test_a_job_samples_its_reference_once_and_gives_the_same_samples(arm, reference):
    """A job's shared reference gives the reference's own samples at any instants, as fresh copies each time
    (a run that changes them changes nothing for the next), and keeps one entry per set of instants."""
    shared = rb._job(arm, reference).sampled
    t = np.linspace(0.0, reference.duration, 57)
    first = shared.sample(t)
    for mine, theirs in zip(first, reference.sample(t), strict=True):
        np.testing.assert_array_equal(mine, theirs)
    first[1][:] = 0.0
    again = shared.sample(t.copy())
    np.testing.assert_array_equal(again[1], reference.sample(t)[1])
    assert shared.duration == reference.duration and len(shared._kept) == 1


def test_progress_counts_every_run(arm, reference):
    """The progress callback rises to the total number of runs (arms, plus 33 with the linear map)."""
    seen: list[tuple[int, int]] = []
    rb.robustness(arm, reference, sigma_lc=1e-3, n=5, seed=0, workers=1, linear=False,
                  progress=lambda done, total: seen.append((done, total)))
    assert seen[-1] == (5, 5)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)


@pytest.mark.parametrize("kwargs, needle", [
    ({"sigma_lc": -1e-3}, "sigma_lc"), ({"sigma_m": float("nan")}, "sigma_m"), ({"sigma_I": float("inf")}, "sigma_I"),
    ({"sigma_m": 0.5}, "sigma_m"), ({"sigma_l": 0.05}, "sigma_l"), ({"sigma_lc": "1e-3"}, "sigma_lc"),
    ({"budget": -1.0}, "budget"), ({"budget": float("nan")}, "budget"), ({"n": 0}, "n ="), ({"n": 2.5}, "n ="),
    ({"n": True}, "n ="), ({"n": rb.MAX_RUNS + 1}, "n ="), ({"seed": -1}, "seed"), ({"seed": 2**40}, "seed"),
    ({"seed": 1.0}, "seed"), ({"workers": 0}, "workers"), ({"linear": "yes"}, "linear"), ({"progress": 3}, "progress"),
    ({"reference": "a motion"}, "reference"), ({"motion": 3}, "motion"),
    ({"duration_s": 1e-6}, "less than 10 control periods"), ({}, "every standard deviation is 0"),
    ({"draws": 0}, "draws"), ({"draws": rb.MAX_DRAWS + 1}, "draws"), ({"precision": 1.0}, "precision"),
    ({"precision": 0}, "precision"),
])
def test_bad_input_is_a_one_line_error(arm, kwargs, needle):
    """Bad tolerances (or none), counts, seeds, budgets, workers, flags and references (or one too short to
    control) raise one line naming them."""
    if "duration_s" in kwargs:  # a motion shorter than ten control periods, with a tolerance given
        kwargs = {"reference": build_case("reactionless", arm, duration=kwargs["duration_s"]).trajectory,
                  "sigma_lc": 1e-3}
    with pytest.raises(SimulationError) as info:
        rb.robustness(arm, **kwargs)
    text = str(info.value)
    assert needle in text and "\n" not in text and "np." not in text and "Traceback" not in text


def test_not_an_arm_is_refused():
    """Anything but an Arm is refused with a one-line PlanningError."""
    with pytest.raises(PlanningError, match="takes an Arm"):
        rb.robustness("exact")


def test_a_reference_that_cannot_reach_the_workers_is_a_one_line_error(arm, reference):
    """A reference that cannot be pickled is refused before any run when workers are asked for."""

    class Local:  # a class defined in a function does not pickle
        duration = reference.duration

        def sample(self, t):
            return reference.sample(t)

    with pytest.raises(SimulationError, match="workers=1"):
        rb.robustness(arm, Local(), sigma_lc=1e-3, n=9, workers=2, linear=False)


def test_a_failing_run_names_its_arm(arm, reference, monkeypatch):
    """A run that raises ends the analysis with one line naming the arm."""

    def fail(plant, controller, ref):
        raise SimulationError("the simulation diverged at t = 0.1 s")

    monkeypatch.setattr(rb, "_moment", fail)
    with pytest.raises(ZrmError) as info:
        rb.robustness(arm, reference, sigma_lc=1e-3, n=8, workers=1, linear=False)
    assert "perturbed arm 0" in str(info.value) and "diverged" in str(info.value)


class _Diverging:
    """A picklable reference (worker processes import this module) whose samples raise after its start."""

    def __init__(self, reference):
        self.reference = reference
        self.duration = reference.duration

    def sample(self, t):
        if np.max(t) > 0.1:
            raise SimulationError("the simulation diverged at t = 0.1 s")
        return self.reference.sample(t)


def test_a_failing_run_on_worker_processes_names_its_arm(arm, reference):
    """A run that raises in a worker process of the Dask cluster ends the analysis with one line naming the
    first arm that failed (the worker processes are spawned: the error comes from the data they are sent)."""
    with pytest.raises(ZrmError) as info:
        rb.robustness(arm, _Diverging(reference), sigma_lc=1e-3, n=8, workers=2, linear=False)
    assert "perturbed arm 0" in str(info.value) and "diverged" in str(info.value) and "\n" not in str(info.value)


def test_figure_shows_the_budget_and_one_bar_per_parameter(result, tmp_path):
    """The figure is wide, its legend gives the budget with the count within it, and it has one bar per
    parameter whose length is the sensitivity times its kind's sigma."""
    fig = plot_robustness(result)
    FigureCanvasAgg(fig)
    fig.canvas.draw()
    assert fig.get_figwidth() * DPI >= 1600
    hist, bars = fig.axes[:2]
    labels = [t.get_text() for t in hist.get_legend().get_texts()]
    assert any(f"{result.within_budget_count} of {result.n} arms within" in text for text in labels)
    widths = sorted(p.get_width() for p in bars.patches if isinstance(p, Rectangle))
    expected = sorted(result.one_sigma.values())
    np.testing.assert_allclose(widths, expected, rtol=1e-12)


def test_the_readme_states_the_default_tolerances_and_the_shortest_reference():
    """The README's default tolerances of zrm robustness and its shortest simulated reference are the code's."""
    from pathlib import Path

    from zrm_pin.simulation import MIN_CONTROL_STEPS

    readme = " ".join((Path(__file__).resolve().parents[1] / "README.md").read_text().split())
    tol = rb.DEFAULT_TOLERANCES
    assert f"(lc {1e3 * tol.lc:g} mm, m {100 * tol.m:g} %, I {100 * tol.I:g} %, l {1e3 * tol.l:g} mm;" in readme
    assert f"refuses a reference shorter than {MIN_CONTROL_STEPS} control periods" in readme
    assert f"the linear map on 10^{round(np.log10(rb.LINEAR_DRAWS))} fresh draws" in readme
    assert 10 ** round(np.log10(rb.LINEAR_DRAWS)) == rb.LINEAR_DRAWS
