"""The serial chain O-P-S-E the end effector rides (links 1, 5 and 9 of the mechanism): its tip, Eq. (16).

One formula, below the arm and the planner, so that both (the arm's reachable radii, the planner's forward
kinematics, IK and self-motion grids) compute the tip the same way, bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

__all__ = ["chain_tip"]


def chain_tip(lengths: Sequence[float], c: Sequence[Any], s: Sequence[Any]) -> tuple[Any, Any]:
    """Return the tip E of the serial chain O-P-S-E (links 1, 5, 9; Eq. 16) from the angles' cosines and sines.

    ``x = l1 c1 - l5 c2 - l9 c3``, ``y = l1 s1 - l5 s2 - l9 s3``, evaluated left to right (so the partial sums
    are the joints P and S). The one home of the law: the same expressions serve floats (``math``, the scalar
    hot paths) and arrays of any shape (numpy), bit for bit alike. In the frame of link 1 (``q1 = 0``,
    relative angles ``alpha1``, ``alpha2``) pass ``c = (1, cos a1, -cos(a1 + a2))`` and
    ``s = (0, sin a1, -sin(a1 + a2))``.

    Args:
        lengths: ``(l1, l5, l9)`` [m] (:attr:`~zrm_pin.arm.Arm.scalars`).
        c: ``(cos q1, cos q2, cos q3)``, floats or arrays that broadcast.
        s: ``(sin q1, sin q2, sin q3)``, alike.

    Returns:
        ``(x, y)`` [m], floats or arrays as given.
    """
    l1, l5, l9 = lengths
    return l1 * c[0] - l5 * c[1] - l9 * c[2], l1 * s[0] - l5 * s[1] - l9 * s[2]
