"""The figures of the studies of a design: a robustness analysis and a design sweep.

* :func:`plot_robustness` (``zrm robustness --png``): :func:`plot_peak_histogram`,
  the peak base moment [N m] of the perturbed arms against the budget, beside
  :func:`plot_sensitivity`, the moment each tolerance causes alone; the peaks on
  a log axis, so that a budget far below them is still seen.
* :func:`plot_pareto` (``zrm sweep``): a design sweep's fronts, the workspace
  area against the added inertia and against the motion time, each front design
  numbered, the base design marked.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from numpy.typing import NDArray

from ...robustness import KINDS, PARAMETER_KINDS, PARAMETERS, RobustnessResult
from ._common import DPI, axes_of, entry, legend_outside, phrase, suptitle

__all__ = ["plot_pareto", "plot_peak_histogram", "plot_robustness", "plot_sensitivity"]

#: The colour of each kind of tolerance (the sensitivity chart).
_KIND_COLOURS = {"lc": "tab:blue", "m": "tab:orange", "I": "tab:green", "l": "tab:purple"}

#: The error each kind's bar shows when it has no tolerance: 1 mm of a length, 1 % of a mass or an inertia.
_UNIT_ERRORS = {"m": (1e-3, "1 mm"), "fraction": (1e-2, "1 %")}

#: What each kind of tolerance is, in the legend (its symbol in mathtext: I and l differ there).
_KIND_WORDS = {"lc": r"$l_c$, CM distance", "m": "$m$, mass", "I": "$I$, inertia", "l": "$l$, length"}


def _parameter_label(name: str) -> str:
    """Return a parameter of :data:`~zrm_pin.robustness.PARAMETERS` in mathtext: ``lc3`` -> $l_{c3}$, ``I3`` ->
    $I_{3}$, ``l3=l7`` -> $l_{3} = l_{7}$ (so that I and l look apart)."""
    if name.startswith("lc"):
        return f"$l_{{c{name[2:]}}}$"
    return "$" + " = ".join(f"{part[0]}_{{{part[1:]}}}" for part in name.split("=")) + "$"


def _log_bins(values: NDArray[np.float64], also: float, count: int) -> NDArray[np.float64]:
    """Return log-spaced bin edges [N m] over the positive ``values`` and the value ``also`` (the budget): ``count``
    bins across the values' own span (at least a twentieth of a decade each), continued out to ``also``."""
    positive = values[values > 0]
    lo_v, hi_v = (float(positive.min()), float(positive.max())) if positive.size else (also, also)
    step = max(np.log10(hi_v / lo_v) / count, 0.05)
    lo = np.log10(min(lo_v, also)) - step
    hi = np.log10(max(hi_v, also)) + step
    return np.asarray(10.0 ** np.arange(lo, hi + step / 2, step), dtype=float)


def plot_peak_histogram(result: RobustnessResult, ax: Axes | None = None, legend_below: bool = False) -> Figure:
    """Plot the histogram of the perturbed arms' peak base moment [N m] on a log axis, with the budget.

    The simulated arms are filled; the linear model on the same errors, when computed, is the black outline;
    vertical lines mark the budget (red), the simulated p50 and p95 and the linear model's p95. The axis is
    logarithmic and reaches the budget, so that a budget decades below the arms' moments (1e-6 N m, the
    reactionless tolerance, against moments of 0.01 N m) is still seen, apart from them; the legend says so.
    A peak of exactly 0 (an arm with no error) is counted in the lowest bin.

    Args:
        result: What :func:`zrm_pin.robustness.robustness` returned.
        ax: Axes to draw into (a new figure if None).
        legend_below: Put the legend below the axes (else right of them).
    """
    fig, ax = axes_of(ax, (10.0, 6.0))
    peaks = np.asarray(result.peaks, dtype=float)
    every = peaks if result.linear_peaks is None else np.concatenate([peaks, np.asarray(result.linear_peaks)])
    bins = _log_bins(every, float(result.budget) if result.budget > 0 else float(every.max() or 1.0),
                     int(np.clip(2 * np.sqrt(result.n), 10, 60)))

    def floor(values: Any) -> NDArray[np.float64]:
        return np.maximum(np.asarray(values, dtype=float), bins[0])

    ax.hist(floor(peaks), bins=bins.tolist(), color="tab:blue", alpha=0.6, label=f"simulated arms ({result.n})")
    p = result.percentiles
    if result.linear_peaks is not None:
        ax.hist(floor(result.linear_peaks), bins=bins.tolist(), histtype="step", color="k", lw=1.4,
                label="linear model, same errors")
    within = f"{result.within_budget_count} of {result.n} arms within ({100 * result.within_budget:.3g} %)"
    ax.axvline(max(result.budget, bins[0]), color="tab:red", lw=2.2,
               label=entry(f"budget {result.budget:.3g} N m (log x axis)", within))
    ax.axvline(p["p50"], color="tab:blue", ls="--", lw=1.4, label=f"simulated p50 = {p['p50']:.3g} N m")
    ax.axvline(p["p95"], color="tab:blue", ls="-.", lw=1.4, label=f"simulated p95 = {p['p95']:.3g} N m")
    if result.linear_p95 is not None:
        ax.axvline(result.linear_p95, color="k", ls=":", lw=1.4,
                   label=f"linear p95, fresh draws = {result.linear_p95:.3g} N m")
    ax.set_xscale("log")
    ax.set_xlim(float(bins[0]), float(bins[-1]))
    ax.set_xlabel(r"peak base moment max$_t |n_z|$ [N m], log scale")
    ax.set_ylabel("arms")
    ax.set_title(f"(a) peak base moment of {result.n} perturbed arms (seed {result.seed})", loc="left")
    ax.grid(True, alpha=0.3)
    legend_outside(ax, below=legend_below)
    return fig


def plot_sensitivity(result: RobustnessResult, ax: Axes | None = None, legend_below: bool = False) -> Figure:
    """Plot, per parameter, the peak base moment its error alone causes [N m]: which tolerance matters most.

    Each bar is the linear sensitivity (N m per unit error) times an error of the parameter's kind: its
    standard deviation when the analysis has one, else 1 mm (lengths, CM distances) or 1 % (masses,
    inertias), as the legend says for each colour. Bars are sorted, the largest on top.

    Args:
        result: What :func:`zrm_pin.robustness.robustness` returned (with its linear map).
        ax: Axes to draw into (a new figure if None).
        legend_below: Put the legend below the axes (else right of them).
    """
    fig, ax = axes_of(ax, (8.0, 9.0))
    ax.set_title("(b) sensitivity: the peak base moment of each error alone", loc="left")
    sens = result.sensitivity
    if sens is None:
        ax.text(0.5, 0.5, "no linear map (computed with linear=False)", transform=ax.transAxes, ha="center")
        ax.set_axis_off()
        return fig
    kinds = dict(zip(PARAMETERS, PARAMETER_KINDS, strict=True))
    sizes, handles = {}, []
    for kind, unit in KINDS.items():
        sigma = result.tolerances.as_dict()[kind]
        size, text = _UNIT_ERRORS[unit]
        if sigma > 0:
            size, text = sigma, (f"sigma = {1e3 * sigma:.3g} mm" if unit == "m" else f"sigma = {100 * sigma:.3g} %")
        else:
            text += " (no tolerance given)"
        sizes[kind] = size
        handles.append(Patch(color=_KIND_COLOURS[kind], label=f"{_KIND_WORDS[kind]}: an error of {text}"))
    value = {name: sens[name] * sizes[kinds[name]] for name in PARAMETERS}
    order = sorted(PARAMETERS, key=lambda name: value[name])
    ax.barh(range(len(order)), [value[name] for name in order], color=[_KIND_COLOURS[kinds[name]] for name in order])
    ax.set_yticks(range(len(order)), [_parameter_label(name) for name in order], fontsize="small")
    ax.set_ylim(-0.6, len(order) - 0.4)
    ax.set_xlabel("peak base moment [N m]")
    ax.grid(True, axis="x", alpha=0.3)
    legend_outside(ax, handles, below=legend_below)
    return fig


def plot_robustness(result: RobustnessResult, title: str = "") -> Figure:
    """Plot :func:`plot_peak_histogram` and :func:`plot_sensitivity` side by side (``zrm robustness --png``), each
    legend below its panel (the panels take the figure's width).

    Args:
        result: What :func:`zrm_pin.robustness.robustness` returned.
        title: Figure title (wrapped to the figure's width); default two lines: the motion and the design, then
            the errors' standard deviations (each a phrase the wrapping keeps whole).
    """
    fig = Figure(figsize=(17.0, 9.5), dpi=DPI, layout="constrained")
    ax_h, ax_s = fig.subplots(1, 2, width_ratios=(1.25, 1.0))
    plot_peak_histogram(result, ax_h, legend_below=True)
    plot_sensitivity(result, ax_s, legend_below=True)
    tol = result.tolerances
    errors = ", ".join(phrase(e) for e in (f"lc {1e3 * tol.lc:.3g} mm", f"m {100 * tol.m:.3g} %",
                                            f"I {100 * tol.I:.3g} %", f"l {1e3 * tol.l:.3g} mm"))
    suptitle(fig, title or f"{result.motion}, design {result.design}, on {result.n} perturbed arms\n"
                            f"errors of standard deviation {errors}")
    return fig


def plot_pareto(result: Any, title: str = "") -> Figure:
    """Plot a design sweep's two fronts (``zrm sweep``): the workspace area [m^2] against the added inertia
    [kg m^2] and against the reference motion's TOPPRA duration [s].

    Each point is one design of the sweep: every feasible design a grey dot, the designs of each front (no other
    design has both a larger area and a smaller cost) blue dots joined in order and numbered with their design
    index, design 0 (the base design: Table I made exact by default) the red star, labelled, with whether it
    is on the front; infeasible designs have no point, and the legend counts them. Each panel's title says
    which way is better; the legends sit below the panels.

    Args:
        result: What :func:`zrm_pin.sweep.sweep` returned (a :class:`~zrm_pin.sweep.result.SweepResult`).
        title: Figure title (default: the designs, the space and the feasible count).
    """
    fig = Figure(figsize=(17.0, 8.0), dpi=DPI, layout="constrained")
    axes = fig.subplots(1, len(result.front_columns))
    fronts = result.fronts()
    ok = result.feasible
    area = result.column("area").astype(float)
    position = result.base_position()
    labels = {"added_inertia": "added inertia: sum $h_{ii}$ minus the unbalanced baseline's [kg m$^2$]",
              "duration": "TOPPRA duration of the reference motion [s]"}
    costs = {"added_inertia": "less added inertia", "duration": "a shorter motion"}
    for k, (ax, (name, (_, other))) in enumerate(zip(axes, result.front_columns.items(), strict=True)):
        letter = chr(97 + k)
        x = result.column(other).astype(float)
        ax.scatter(x[ok], area[ok], s=12, color="0.6",
                   label=f"a feasible design (one point each: {int(ok.sum())} of {result.n})")
        idx = sorted(fronts[name], key=lambda i: x[i])
        plural = "s" if len(idx) != 1 else ""
        ax.plot(x[idx], area[idx], "o-", color="tab:blue", ms=5, lw=1.5,
                label=f"Pareto front ({len(idx)} design{plural}), numbered by design index")
        for i in idx:
            ax.annotate(str(i), (x[i], area[i]), xytext=(4, 4), textcoords="offset points", color="tab:blue",
                        fontsize="small")
        where = position[name]
        beaten = where["dominated_by"]
        text = ("on the front" if where["on_front"] else f"dominated by {beaten} design{'s' if beaten > 1 else ''}"
                if position["feasible"] else "infeasible")
        if position["feasible"]:
            ax.plot([x[0]], [area[0]], "*", color="tab:red", ms=16, label=entry("design 0, the base design", text))
            ax.annotate("base", (x[0], area[0]), xytext=(8, -12), textcoords="offset points", color="tab:red",
                        fontsize="small")
        else:
            ax.plot([], [], "*", color="tab:red", ms=16, label=entry("design 0, the base design", text))
        if int((~ok).sum()):
            ax.plot([], [], ls="none", label=f"infeasible designs: {int((~ok).sum())}, not drawn")
        ax.set_xlabel(labels[other])
        ax.set_ylabel("reactionless workspace area [m$^2$]")
        ax.set_title(f"({letter}) area against {other.replace('_', ' ')}: better is up (more area) and left "
                     f"({costs[other]})", loc="left", fontsize="medium")
        ax.grid(True, alpha=0.3)
        legend_outside(ax, below=True)
    suptitle(fig, title or (f"design sweep of {result.n} designs of {result.space.name} "
                             f"({', '.join(result.space.variables)}): {int(ok.sum())} feasible"))
    return fig


