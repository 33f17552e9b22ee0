"""The reactionless motion against input shaping on a compliant base: residual vibration and duration, compared.

:func:`shaped` shapes a reference for the base's slowest mode as the model gives it (:meth:`~zrm_pin.model.compliant.
CompliantRobot.modes` at the reference's start, the joints held by the run's servo): its natural frequency and
damping ratio, the impulses timed to its damped period. :func:`compare_on_compliant` runs, on the same base, the
Fig. 5 Cartesian motion unshaped, the same motion shaped (ZV or ZVD), and the reactionless motion (case 3, on the
plane), and then the robustness: the base mistuned by a factor on its frequency (its springs ``factor^2`` times
stiffer, the shaper still tuned to the nominal base), the three motions again. The reactionless motion needs no
tuning: it puts no moment on the base, whatever the base.

Units: SI (s, rad, m, J, Hz).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ._checks import positive, shown
from .arm import Arm
from .cases import build_case
from .errors import SimulationError
from .model.compliant import BaseModes, CompliantBase, load_compliant
from .simulation._inputs import reference_samples
from .simulation.compliant import CompliantResult, simulate_compliant
from .simulation.control import Gains
from .timing.shaping import ShapedTrajectory, shaper

__all__ = ["MISTUNING", "CompliantComparison", "compare_on_compliant", "shaped"]

#: The default mistuning of the base's frequency for the robustness rows: +-20 %.
MISTUNING = 0.2


def shaped(arm: Arm, reference: Any, base: CompliantBase, kind: str = "zv",
           gains: Gains | None = None) -> tuple[ShapedTrajectory, BaseModes]:
    """Return ``reference`` shaped for ``base``'s slowest mode at its start, and the modes it was tuned to.

    Raises:
        SimulationError: The base's slowest mode is overdamped (it has no period to shape for).
        ChoiceError: An unknown ``kind``.
    """
    gains = Gains() if gains is None else gains
    q0 = reference_samples(reference, np.array([0.0]))[0][0]
    modes = load_compliant(arm.robot, base, q0).modes(servo=(gains.Kp, gains.Kd))
    if modes.damping_ratios[0] >= 1:
        raise SimulationError(f"the base's slowest mode is overdamped (zeta = {modes.damping_ratios[0]:.4g}): it "
                              "does not ring, and a shaper has no period to time its impulses to; lower "
                              "--base-damping or do not shape")
    return ShapedTrajectory(reference, shaper(kind, float(modes.frequencies[0]), float(modes.damping_ratios[0]))), modes


@dataclass(frozen=True)
class CompliantComparison:
    """The motions compared on one compliant base (see the module notes).

    Attributes:
        base: The nominal base.
        shaper: ``"zv"`` or ``"zvd"``.
        modes: The nominal base's modes at the start (what the shaper is tuned to).
        runs: The nominal runs: ``"cartesian"``, ``"cartesian shaped"``, ``"reactionless"``.
        mistuned: Per frequency factor (e.g. 0.8 and 1.2), the same three runs on the mistuned base.
    """

    base: CompliantBase
    shaper: str
    modes: BaseModes
    runs: dict[str, CompliantResult]
    mistuned: dict[float, dict[str, CompliantResult]]

    @property
    def cut(self) -> float:
        """The shaped Cartesian motion's residual attitude cut from the unshaped one's, nominal base [-]."""
        return 1.0 - self.runs["cartesian shaped"].residual_attitude / self.runs["cartesian"].residual_attitude

    def rows(self) -> list[dict[str, Any]]:
        """One row per run: the base's frequency factor, the motion, its duration [s], its residual attitude [rad],
        translation [m], energy [J], tip residual [m] and the base's mode there [Hz]."""
        out = []
        for factor, runs in ((1.0, self.runs), *sorted(self.mistuned.items())):
            for name, r in runs.items():
                out.append({"frequency_factor": factor, "motion": name, "duration": r.duration,
                            "base_residual_attitude": r.residual_attitude,
                            "base_residual_translation": r.residual_translation,
                            "base_residual_energy": r.residual_energy, "tip_residual": r.tip_residual,
                            "base_mode_hz": float(r.modes.hertz[0])})
        return out


def compare_on_compliant(arm: Arm, base: CompliantBase, kind: str = "zv", mistuning: float = MISTUNING,
                         dt: float = 1e-3, gains: Gains | None = None) -> CompliantComparison:
    """Run the Cartesian motion unshaped and shaped and the reactionless motion on ``base``, and on the base
    mistuned by ``1 +- mistuning`` in frequency (see the module notes).

    Args:
        arm: The arm (the Fig. 5 cases from the paper's A to B on it; a fixed base, no friction).
        base: The compliant base.
        kind: The shaper, ``"zv"`` or ``"zvd"``.
        mistuning: The fraction the base's frequency is off for the robustness rows, in (0, 1).
        dt: The control period [s].
        gains: The computed-torque gains (default :class:`~zrm_pin.simulation.control.Gains`).

    Raises:
        SimulationError: A mistuning outside (0, 1), and as :func:`~zrm_pin.simulation.compliant.simulate_compliant`.
    """
    m = positive(mistuning, "mistuning", "-", SimulationError)
    if m >= 1:
        raise SimulationError(f"mistuning = {shown(mistuning)} must be below 1 (a fraction of the frequency); "
                              f"give e.g. {MISTUNING:g}")
    cartesian = build_case("cartesian", arm).trajectory
    reactionless = build_case("reactionless", arm).trajectory
    reference, modes = shaped(arm, cartesian, base, kind, gains)

    def three(b: CompliantBase) -> dict[str, CompliantResult]:
        return {name: simulate_compliant(arm, ref, b, dt, gains=gains, name=name)
                for name, ref in (("cartesian", cartesian), ("cartesian shaped", reference),
                                  ("reactionless", reactionless))}

    mistuned = {f: three(base.with_stiffness(f * f)) for f in (1.0 - m, 1.0 + m)}
    return CompliantComparison(base, kind, modes, three(base), mistuned)
