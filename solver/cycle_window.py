"""A multi-cycle manoeuvre into a θ0_fin window: the window's point nearest the reach first
(:func:`solver.cycle_bounds.window_target`), then, when that plan breaks the limits, other attitudes
of the window, nearest first (QA round 3 of issue 9: a q1 range the target's cycles left by 14.2° was
kept by the cycles to another attitude of the window; elsewhere only a band 0.07 rad wide near the
target kept the limits).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from solver.nlp import expired
from solver.result import PlanResult, PlanStatus

__all__ = ["ATTITUDES", "SPAN", "window_cycles"]

#: Other attitudes of the window tried: target ± SPAN / 2^k, k < ATTITUDES (nearest first), so both the
#: neighbourhood of the target (where the limits often leave a narrow band) and the far window are met.
ATTITUDES = 12
#: How far from the target [rad] the other attitudes may lie (a longer way needs more cycles).
SPAN = 2.0 * math.pi


def window_cycles(
    plan_at: Callable[[float], PlanResult], lo: float, hi: float, target: float, deadline: float | None
) -> PlanResult:
    """``plan_at(target)`` (a plan whose limits are checked), unless it is ``limits_infeasible``: then
    the first of the attitudes target ± SPAN / 2^k (k < :data:`ATTITUDES`) in the window [``lo``,
    ``hi``], nearest first, whose plan succeeds; that first refusal when none does."""
    first = plan_at(target)
    if first.status is not PlanStatus.LIMITS_INFEASIBLE:
        return first
    steps = SPAN / 2.0 ** np.arange(ATTITUDES)[::-1]
    others = [float(t) for d in steps for t in (target - d, target + d) if lo <= t <= hi]
    for theta in others:
        if expired(deadline):
            break
        result = plan_at(theta)
        if result.success:
            return result
    return first
