"""The time-optimal section (beyond the paper): TOPPRA's timing of the reactionless path under the quintic's peak
torques, where its closed-loop overrun comes from, the timing held on the control clock, and their section of
``report.md``."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..cases import Case
from ..simulation import SimulationResult, diagnose_overrun
from ..simulation.held_timing import peak_torque_ratio
from ..timing import QUINTIC_FLOOR, peak_torques
from ._common import _fig

if TYPE_CHECKING:
    from ..model.robot import Robot


def toppra_section(robot: Robot, runs: dict[str, dict[str, SimulationResult]], cases: dict[str, Case],
                   out: Path) -> dict[str, Any]:
    """Return the report's ``timing`` from the exact design's cases and runs (``robot`` its Pinocchio model) and
    draw the closed-loop torques of both TOPPRA timings into the folder ``out``."""
    from ..show.figures import plot_trajectory, save_png

    quintic_case, toppra_case, held = cases["reactionless"], cases["toppra"], cases["toppra-held"].held
    assert held is not None  # the toppra-held case always carries how it was made
    limit = peak_torques(quintic_case.trajectory, robot.inverse_dynamics)
    overrun = diagnose_overrun(robot, toppra_case.trajectory, limit)
    section = {"quintic_duration": quintic_case.trajectory.duration,
               "toppra_duration": toppra_case.trajectory.duration,
               "toppra_over_quintic": toppra_case.trajectory.duration / quintic_case.trajectory.duration,
               "quintic_floor": QUINTIC_FLOOR, "torque_limit": limit.tolist(),
               "toppra_peak_torque_ratio": float(np.max(
                   peak_torques(toppra_case.trajectory, robot.inverse_dynamics) / limit)),
               "simulated_peak_torque_ratio": peak_torque_ratio(runs["exact"]["toppra"], limit),
               "overrun": overrun.summary(), "held": held.summary(),
               "held_simulated_peak_torque_ratio": peak_torque_ratio(runs["exact"]["toppra-held"], limit)}
    for name, png, label in (("toppra", "toppra.png", "TOPPRA-timed reactionless path"),
                             ("toppra-held", "toppra_held.png", "TOPPRA held on the control clock")):
        res = runs["exact"][name]
        title = f"{label} (closed loop): peak torque {peak_torque_ratio(res, limit):.4f} of the limits"
        save_png(plot_trajectory(res.t, res.q, res.tau, res.wrench[:, 5], title, limit), out / png)
    return section


def format_toppra(s: dict[str, Any]) -> list[str]:
    """Return the report's section on time-optimal reactionless motion (TOPPRA)."""
    t, ex = s["timing"], s["cases"]
    o, h = t["overrun"], t["held"]

    backed = (f"after {h['iterations']} timings, the limits backed off by {100 * h['backoff']:.2f} %"
              if h["iterations"] > 1 else "at the first timing, the limits not backed off")
    return [
        "## Beyond the paper: time-optimal reactionless motion (TOPPRA)",
        "",
        f"Under torque limits equal to the quintic's peak torques ({', '.join(f'{v:.4f}' for v in t['torque_limit'])}"
        f" N m), TOPPRA moves A to B in **{t['toppra_duration']:.3f} s** instead of {t['quintic_duration']:.3f} s "
        f"({t['toppra_over_quintic']:.4f} of it; the bound for a straight line with a constant mass matrix, "
        f"bang-bang against the quintic's peak acceleration, is sqrt(4 / (10 / sqrt(3))) = {t['quintic_floor']:.5f}) "
        f"and stays on the plane: simulated peak base moment {ex['toppra']['peak_base_moment']:.1e} N m. "
        f"Planned, its peak torque is {t['toppra_peak_torque_ratio']:.4f} of the limits; **simulated in closed loop it "
        f"is {t['simulated_peak_torque_ratio']:.4f}**: TOPPRA's timing breaks the limits it was made for.",
        "",
        _fig("toppra.png"),
        "",
        f"**Where the overrun comes from.** The path acceleration switches sign at t = {o['switch_time']:.4f} s, "
        f"{1e3 * o['switch_lag']:.3f} ms before the next control instant (period {1e3 * o['dt']:g} ms); the planned "
        f"torque jumps there by {o['torque_jump']:.3f} times a limit while the controller holds the command of the "
        "instant before. At the next instant the rate error is the acceleration jump times that lag, and the "
        f"computed-torque feedback (Kd = {o['gains']['Kd']:g} 1/s, Kp = {o['gains']['Kp']:g} 1/s^2) adds "
        f"(Kd lag + Kp lag^2 / 2) times the jump: predicted peak {o['predicted_ratio']:.4f}, simulated "
        f"{o['closed_loop_ratio']:.4f} of the limits. The feedforward alone (zero gains) stays at "
        f"{o['feedforward_ratio']:.4f} of the limits (but drifts {o['feedforward_tracking_error']:.1e} rad off the "
        f"path), and at half the period the closed-loop peak falls to {o['half_period_ratio']:.4f}: the zero-order "
        "hold at the bang-bang switch makes the error, the feedback turns it into torque.",
        "",
        f"**A timing that keeps the limits in closed loop (toppra-held).** TOPPRA's timing stretched to a whole number "
        f"of {1e3 * h['dt']:g} ms control periods and resampled so that its path acceleration is constant over each "
        "period, as the controller holds its command: the feedback then has nothing to correct. It takes "
        f"**{h['duration']:.4f} s, {h['duration_ratio']:.5f} of TOPPRA's** (at most one control period longer), and "
        f"its simulated closed-loop peak torque is **{t['held_simulated_peak_torque_ratio']:.4f} of the limits** "
        f"(accepted within {100 * h['tolerance']:g} %, {backed}). It is made for "
        "that control period (and its divisors); `zrm simulate --case toppra-held` runs it.",
        "",
        _fig("toppra_held.png"),
        "",
    ]
