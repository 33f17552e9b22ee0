"""The reaction benchmark of ``zrm bench``: one floating-base reaction query on a real arm's URDF.

:func:`_bench_reaction` times :func:`zrm_pin.multibody.reaction.reaction` on the Panda of example-robot-data
(:data:`REACTION_JOINTS` moving, the fingers locked) on a free-floating spacecraft (:data:`REACTION_BASE_MASS`,
:data:`REACTION_BASE_INERTIA`, gravity off): the base pose integrated along the joint line :data:`REACTION_LINE`
and its :data:`~zrm_pin.multibody.reaction.DEFAULT_SAMPLES` samples (momentum and CM checks included). The arm is
read once, before the timed queries.
"""

from __future__ import annotations

from typing import Any

from ._measure import _stats, _timed

#: The Panda's moving joints in the benchmark.
REACTION_JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))

#: The joint line of the benchmark query, from and to [rad] (inside the Panda's URDF limits), and its duration [s].
REACTION_LINE = ((0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.5), (1.0, 0.3, -0.8, -1.2, 0.9, 2.5, -0.7), 2.0)

#: The spacecraft the Panda floats on: mass [kg] and diagonal inertia about the root link's origin [kg m^2].
REACTION_BASE_MASS = 100.0
REACTION_BASE_INERTIA = (10.0, 10.0, 10.0)


def _bench_reaction(reps: int) -> dict[str, Any]:
    """Time one floating-base reaction query on the Panda (see the module); return the latency and the answer."""
    from ..multibody import Multibody, robot_urdf
    from ..multibody.reaction import reaction

    body = Multibody.from_urdf(robot_urdf("panda"), joints=REACTION_JOINTS, base="floating",
                               base_mass=REACTION_BASE_MASS, base_inertia=REACTION_BASE_INERTIA, gravity=False)
    q0, q1, duration = REACTION_LINE
    times, r = _timed(lambda: reaction(body, q0, q1, duration=duration), reps)
    s = r.summary()
    return {"motion": f"the Panda's joint line over {duration:g} s on a {REACTION_BASE_MASS:g} kg floating base, "
                      "gravity off",
            "latency_ms": _stats([1e3 * t for t in times]), "samples": s["samples"],
            "evaluations": r.evaluations, "base_attitude_final_rad": s["base_attitude_final"],
            "momentum_drift": s["momentum_drift"], "cm_drift_m": s["cm_drift"]}
