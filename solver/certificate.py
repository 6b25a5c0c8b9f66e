"""The exact certificate of the algorithmic restriction |x(w)| <= 1 (eq. 23; docs/method.md facts 2, 8).

x(w) is a cubic, so its extrema over the segment are at the ends or at the real roots of the
quadratic x'(w) inside it. Unlike a grid, this check cannot miss a violation. With joint ranges or a
keep-out disc the interior extremes are also compared with the band of x they allow.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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
    (docs/method.md fact 8; the full band [−1, 1] is the plain restriction |x| <= 1)."""
    crit = path.critical_points()
    omegas = np.concatenate(([0.0, path.h], crit))
    xs = np.asarray(path.x(omegas)[0], dtype=float)
    i_min, i_max = int(np.argmin(xs)), int(np.argmax(xs))
    x_min, x_max = float(xs[i_min]), float(xs[i_max])
    interior = np.abs(xs[2:]) if crit.size else np.zeros(0)
    ends = np.abs(xs[:2])
    worst = max(float(interior.max()) if interior.size else 0.0, float(ends.max()))
    satisfied = bool(np.all(np.isfinite(xs))) and (interior.size == 0 or float(interior.max()) < 1.0)
    excess = 0.0
    if not band.is_full and crit.size:
        excess = band.excess(float(np.min(xs[2:])), float(np.max(xs[2:])))
        satisfied = satisfied and excess <= BAND_TOL
    return Certificate(
        x_min=x_min,
        x_max=x_max,
        w_at_min=path.w_in + float(omegas[i_min]),
        w_at_max=path.w_in + float(omegas[i_max]),
        exact=True,
        satisfied=satisfied and worst <= 1.0 + SINGULAR_TOL,
        margin=1.0 - worst,
        band_excess=excess,
    )
