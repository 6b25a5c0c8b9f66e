"""The exact certificate of the algorithmic restriction |x(w)| <= 1 (eq. 23; docs/method.md facts 2, 8).

x(w) is a cubic, so its extrema over the segment are at the ends or at the real roots of the
quadratic x'(w) inside it. Unlike a grid, this check cannot miss a violation. With joint ranges or a
keep-out disc the interior extremes are also compared with the band of x they allow.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from solver.joint_limits import XBand
from solver.polynomial import QuarticPath

__all__ = ["Certificate", "certify"]

#: |x| at the ends equals |cos q2| there; at or above this, an end counts as singular (q2 = 0 or π).
SINGULAR_TOL = 1e-12

#: The interior extremes of x may pass an end of the band by this much (rounding; far below the 1e-9
#: rad the planner's limit check allows).
BAND_TOL = 1e-12

_FULL = XBand()


@dataclass(frozen=True)
class Certificate:
    """Range of x = cos q2 over a segment. ``exact`` is True when computed from the cubic's extrema.

    ``satisfied``: |x| < 1 strictly inside the segment (a smooth q2 exists there) and the interior
    extremes lie in the band of the joint ranges; ``margin`` = 1 − max|x| over the interior (negative
    when violated). ``w_at_min`` / ``w_at_max`` give where [rad]. ``band_excess``: how far the interior
    extremes reach beyond the band (0 inside it, and always 0 without ranges).
    """

    x_min: float
    x_max: float
    w_at_min: float
    w_at_max: float
    exact: bool
    satisfied: bool
    margin: float
    band_excess: float = 0.0


def certify(path: QuarticPath, band: XBand = _FULL) -> Certificate:
    """Exact extremes of x over [w_in, w_fin] for the quartic ``path``, checked against ``band``
    (docs/method.md fact 8; the full band [−1, 1] is the plain restriction |x| <= 1). At most four
    points: plain floats (the same numbers as arrays, without their overhead)."""
    omegas = [0.0, path.h, *path.critical_points().tolist()]
    xs = [float(path.x(w)[0]) for w in omegas]
    nan = [i for i, x in enumerate(xs) if math.isnan(x)]
    if nan:  # as numpy's argmin and max: the first NaN
        i_min = i_max = nan[0]
    else:
        i_min = min(range(len(xs)), key=xs.__getitem__)
        i_max = max(range(len(xs)), key=xs.__getitem__)
    interior = [abs(x) for x in xs[2:]]
    worst = math.nan if nan else max(max(interior, default=0.0), abs(xs[0]), abs(xs[1]))
    satisfied = all(math.isfinite(x) for x in xs) and (not interior or max(interior) < 1.0)
    excess = 0.0
    if not band.is_full and interior:
        excess = band.excess(min(xs[2:]), max(xs[2:]))
        satisfied = satisfied and excess <= BAND_TOL
    return Certificate(
        x_min=xs[i_min],
        x_max=xs[i_max],
        w_at_min=path.w_in + omegas[i_min],
        w_at_max=path.w_in + omegas[i_max],
        exact=True,
        satisfied=satisfied and worst <= 1.0 + SINGULAR_TOL,
        margin=1.0 - worst,
        band_excess=excess,
    )
