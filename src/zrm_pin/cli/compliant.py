"""``zrm simulate --base compliant`` and ``zrm view --base compliant``: a motion on a base that rocks on its springs.

The run is :func:`~zrm_pin.simulation.compliant.simulate_compliant`'s (the motors tracking the planned joint angles
relative to the base, the fixed-base computed torque from the encoders); with ``--shaper`` the reference is shaped
for the base's slowest mode (:func:`~zrm_pin.compliant_study.shaped`) and the unshaped motion runs too,
for the comparison: the JSON's ``unshaped`` table holds its residuals, ``--png`` draws both.
"""

from __future__ import annotations

import argparse
import math
from typing import TYPE_CHECKING, Any

from ..errors import SimulationError
from ..files import output_batch, write_atomic
from ._common import _compliant_base, _emit, _fields, _warn

if TYPE_CHECKING:
    from ..arm import Arm

__all__ = ["cmd_simulate_compliant", "compliant_view_pose"]

#: The labels and units of a compliant run's fields.
_LABELS: dict[str, tuple[str, str]] = {
    "duration": ("motion duration", "s"), "settle": ("simulated after its end", "s"),
    "base_residual_attitude": ("residual base rotation", "rad"),
    "base_residual_translation": ("residual base translation", "m"),
    "base_residual_energy": ("vibration energy at the end", "J"), "tip_residual": ("tip residual (ground frame)", "m"),
    "base_final_equilibrium": ("base's final equilibrium", "rad"), "peak_base_attitude": ("peak base rotation", "rad"),
    "base_mode_frequencies_hz": ("base modes at the start", "Hz"),
    "base_mode_damping_ratios": ("their damping ratios", ""),
    "energy_balance_error": ("energy balance error", "J"), "energy_flow": ("energy flow (motors, dampers)", "J"),
    "shaper_frequency_hz": ("shaper tuned to", "Hz"), "shaper_damping_ratio": ("shaper damping ratio", ""),
    "shaper_length": ("shaper lengthens the move by", "s"),
    "residual_cut": ("residual rotation cut by the shaper", ""),
}

#: What a compliant run does not take (the fixed and floating bases' options), with their defaults.
_REFUSED = (("floating_control", None, "--floating-control"), ("controller", None, "--controller"),
            ("compensation", "none", "--compensation"), ("initial_offset", None, "--initial-offset"),
            ("reaction_budget", 0.0, "--reaction-budget"))


def cmd_simulate_compliant(args: argparse.Namespace, arm: Arm, name: str, description: str, reference: Any) -> None:
    """Run ``reference`` (named ``name``) on the compliant base the options give; print or write what it shows."""
    from ..compliant_study import shaped
    from ..show.figures import save_png
    from ..show.figures.compliant import plot_compliant
    from ..simulation.compliant import simulate_compliant

    for attr, default, flag in _REFUSED:
        if getattr(args, attr, default) != default:
            raise SimulationError(f"{flag} is for a fixed or a floating base; on --base compliant the motors run the "
                                  "fixed-base computed torque from their encoders: drop it")
    if arm.friction is not None:
        raise SimulationError("joint friction is not modelled on a compliant base; drop --friction (or the "
                              "parameter file's [friction]) or simulate the fixed base")
    base = _compliant_base(args)
    runs: dict[str, Any] = {}
    extra: dict[str, Any] = {}
    if args.shaper is not None:
        runs[f"{name} unshaped"] = simulate_compliant(arm, reference, base, args.dt, settle=args.settle,
                                                      tau_max=args.tau_max, name=f"{name} unshaped")
        shaped_ref, modes = shaped(arm, reference, base, args.shaper)
        sh = shaped_ref.shaper
        extra = {"shaper": sh.kind, "shaper_frequency_hz": sh.frequency / (2 * math.pi),
                 "shaper_damping_ratio": sh.damping, "shaper_length": sh.length}
        reference, name = shaped_ref, f"{name} {sh.kind}-shaped"
    res = simulate_compliant(arm, reference, base, args.dt, settle=args.settle, tau_max=args.tau_max, name=name)
    runs[name] = res
    s = res.summary()
    if args.shaper is not None:
        unshaped = next(iter(runs.values()))
        s["residual_cut"] = 1.0 - res.residual_attitude / unshaped.residual_attitude
        s |= extra
        s["unshaped"] = {k: v for k, v in unshaped.summary().items() if k in _LABELS}
    with output_batch():  # both or neither
        if args.csv:
            write_atomic(args.csv, res.csv())
        if args.png:
            save_png(plot_compliant(runs, f"{name} on the {base.describe()}"), args.png)
    gravity = f"gravity {arm.gravity:.4g} m/s^2 along -y" if arm.gravity else "gravity off (g = 0)"
    head = f"{name}: {description}\n{base.describe()}\n{gravity}"
    head += ("\nthe motors track the planned joint angles relative to the base (fixed-base computed torque from the "
             "encoders); residuals after the motion ends, the rotation from the base's final equilibrium")
    warnings = []
    if res.modes.overdamped:
        warnings.append("the base is overdamped (a mode's damping ratio >= 1): it creeps back instead of ringing")
    rows = {k: v for k, v in s.items() if k in _LABELS}
    if args.shaper is not None:
        u = s["unshaped"]
        head += (f"\nunshaped: residual base rotation {u['base_residual_attitude']:.4g} rad, tip residual "
                 f"{u['tip_residual']:.4g} m, duration {u['duration']:.4g} s")
    _emit(args, {"name": name, "description": description} | s, head + "\n" + _fields(rows, _LABELS))
    _warn(warnings)


def compliant_view_pose(args: argparse.Namespace, arm: Arm, reference: Any) -> tuple[Any, Any, Any, Any]:
    """Return what ``zrm view --base compliant`` draws: times [s], motor angles [rad], base moment [N m] (the
    rotational spring's and damper's on the base, ``-K theta - C theta'``, the rate by differences) and base pose
    (x, y, theta) [m, m, rad]."""
    import numpy as np

    from ..simulation.compliant import simulate_compliant

    base = _compliant_base(args)
    if args.shaper is not None:
        from ..compliant_study import shaped

        reference = shaped(arm, reference, base, args.shaper)[0]
    res = simulate_compliant(arm, reference, base, settle=args.settle)
    theta = res.pose[:, 2]
    spring = -base.stiffness * theta - base.damping * np.gradient(theta, res.t)
    return res.t, res.q, np.asarray(spring), res.pose
