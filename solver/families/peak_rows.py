"""Rows on the peaks between the time nodes of the richer families' peak NLPs.

The refined stage of a peak objective has its instants on :func:`solver.nlp_step.peak_grid`: a uniform
part, then three instants around each of the largest local maxima of the previous optimum. A min-max
optimum equioscillates: with rows at the instants only, it moves its peaks between them (measured on
the bench's (8, 4) cases: the dense peak 0.1-0.8% above the NLP's epigraph). A row on the top of the
parabola through each cluster's three values bounds the peak itself, to second order, wherever it
lies inside the cluster.
"""

from __future__ import annotations

from typing import Any

import casadi as ca


def peak_grid_uniform(n: int) -> int:
    """How many uniform instants lead :func:`solver.nlp_step.peak_grid`'s ``n`` (then the clusters)."""
    return max(3, (2 * n) // 3)


def peak_grid_clusters(n: int) -> int:
    """How many clusters of three instants :func:`solver.nlp_step.peak_grid` puts after its uniform
    part (one per peak; those beyond the peaks found repeat the highest one's instant)."""
    return max(1, (n - peak_grid_uniform(n)) // 3)


def cluster_tops(term: Any, first: int, count: int) -> Any:
    """The largest value over each of ``count`` clusters of three evenly spaced instants (from index
    ``first`` of the column ``term``, a CasADi expression) of the parabola through its three values:
    with a = (c₊ − c₋)/2 and d = 2c₀ − c₊ − c₋, c₀ + a²/(2d) when its vertex lies inside the cluster
    (|a| <= d), else the larger end value c₀ + |a| − d/2 (the two agree, with their first derivatives,
    at |a| = d). A row on it bounds the peak between the instants; it is c₀ on a cluster of one instant
    repeated (a = d = 0)."""
    lo = term[first : first + 3 * count : 3]
    mid = term[first + 1 : first + 3 * count : 3]
    hi = term[first + 2 : first + 3 * count : 3]
    a = 0.5 * (hi - lo)
    d = 2.0 * mid - hi - lo
    # d >= |a| where the vertex is taken: the guard keeps the other branch (and its derivatives) finite
    vertex = mid + a * a / (2.0 * ca.fmax(d, ca.fmax(ca.fabs(a), 1e-12)))
    return ca.if_else(ca.fabs(a) <= d, vertex, mid + ca.fabs(a) - 0.5 * d)
