"""Configurations, limits and a reference shared by the simulation tests."""

from __future__ import annotations

import math

import numpy as np

#: A configuration and a goal with link 9 folded to the other side of link 5 (alpha2 = q3 - q2 + pi above
#: pi): outside the default limits, which keep alpha2 below pi - 0.2, inside :data:`OTHER_FOLD`.
Q_A = np.array([1.75, 2.95, 3.90])
Q_GOAL = np.array([1.55, 3.30, 4.20])

#: The alpha2 limits mirrored about the stretched arm (alpha2 = pi): link 9 on the other side of link 5.
OTHER_FOLD = (math.pi + 0.2, 2.0 * math.pi - 0.2)


def other_fold(arm):
    """Return the arm with link 9 folded to the other side (alpha2 in :data:`OTHER_FOLD`), where Q_A lies."""
    return arm.with_limits(alpha2=OTHER_FOLD)
