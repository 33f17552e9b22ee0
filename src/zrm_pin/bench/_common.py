"""What the benchmark families of ``zrm bench`` share: the sizes of a quick and a full run, and the motions' names.

:data:`SIZES` says what ``--quick`` makes smaller (:func:`quick_text` is the option's help);
:func:`motion_name` names a benchmark motion by its case, design and gravity.
"""

from __future__ import annotations

from typing import Any

#: Perturbed arms of each robustness measurement (quick, full).
ROBUSTNESS_ARMS = (8, 48)

#: Designs of each sweep measurement (quick, full).
SWEEP_DESIGNS = (8, 32)

#: What ``--quick`` makes smaller: what -> (quick, full).
SIZES: dict[str, tuple[int, int]] = {
    "repeats": (3, 7),
    "planning queries": (12, 60),
    "random states": (2000, 20000),
    "perturbed arms": ROBUSTNESS_ARMS,
    "sweep designs": SWEEP_DESIGNS,
    "accuracy reference sub-steps": (4, 8),
}


def quick_text() -> str:
    """Return what ``zrm bench --quick`` does, from :data:`SIZES` (the option's help)."""
    reps = SIZES["repeats"]
    rest = ", ".join(f"{quick} {what} instead of {full}" for what, (quick, full) in SIZES.items() if what != "repeats")
    return (f"fewer repeats ({reps[0]} instead of {reps[1]}) and smaller sizes: {rest}, a shorter RK45 ladder; "
            "the last line says how long the run took")


_DESIGN_WORDS = {"exact": "Table I made exact", "table-i": "Table I as printed"}


def motion_name(case_name: str, arm: Any) -> str:
    """Return the name of a benchmark motion: its case, the design and gravity (e.g. ``"cartesian, ..."``).

    Args:
        case_name: The case of :data:`zrm_pin.cases.CASES`.
        arm: The arm it is built and simulated on.
    """
    design = _DESIGN_WORDS.get(arm.name, f"design {arm.name}")
    return f"{case_name}, {design}, gravity {'on' if arm.gravity != 0.0 else 'off'}"
