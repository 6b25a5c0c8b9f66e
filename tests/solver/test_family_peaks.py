"""The richer families' peak NLPs bound the peaks between their time nodes (solver.families.peak_rows.py).

A min-max optimum equioscillates; with rows at its instants only, the (8, 4) family's optimum hid its
peaks between them (its dense peak was 0.12% above the NLP's objective for example A, 0.25% for B).
The rows on the parabola tops of peak_grid's clusters bound the peaks themselves.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

import solver
from solver import Objective, PlanStatus
from solver.families import FamilySegment
from solver.families.peak_rows import cluster_tops, peak_grid_clusters, peak_grid_uniform
from solver.nlp_step import peak_grid
from tests.paper_cases import CASES


def _parabola_max(values: tuple[float, float, float], spacing: float) -> float:
    """Independent reference: the largest value, on 20001 points of the cluster, of the quadratic
    through the three values (numpy's polynomial fit)."""
    s = np.array([-spacing, 0.0, spacing])
    coeffs = np.polyfit(s, np.asarray(values), 2)
    return float(np.max(np.polyval(coeffs, np.linspace(-spacing, spacing, 20001))))


@pytest.mark.parametrize(
    "values",
    [
        (0.9, 1.0, 0.95),  # vertex inside the cluster
        (0.5, 0.9, 1.0),  # still rising at its right end: the vertex lies outside
        (1.0, 0.9, 0.5),  # falling: the vertex lies outside on the left
        (1.0, 0.8, 0.9),  # convex: the larger end
        (0.7, 0.7, 0.7),  # one instant repeated (peak_grid's padding)
    ],
)
def test_cluster_tops_are_the_top_of_the_parabola_over_the_cluster(
    values: tuple[float, float, float],
) -> None:
    term = ca.DM([0.3, *values, 0.2])  # one uniform value before, one after the cluster
    top = float(ca.evalf(cluster_tops(term, 1, 1)))
    assert top == pytest.approx(_parabola_max(values, 0.01), rel=1e-9)


def test_cluster_tops_bound_the_clusters_own_values() -> None:
    """The lean refined NLP leaves out the rows at the clusters' instants: each top is at least each of
    its three values (random clusters, concave, convex and flat ones; to round-off: the larger end value
    is recomputed as c₀ + |a| − d/2), so its feasible set is the same."""
    rng = np.random.default_rng(3)
    values = rng.normal(size=(2000, 3))
    values[:100] = values[:100, :1]  # one instant repeated
    values[100:200, 2] = values[100:200, 0]  # symmetric
    term = ca.DM(values.ravel())
    tops = np.asarray(ca.evalf(cluster_tops(term, 0, values.shape[0]))).ravel()
    assert np.all(tops >= values.max(axis=1) - 1e-15 * np.abs(values).max(axis=1))


def test_peak_grid_puts_the_clusters_where_the_rows_expect_them() -> None:
    """The NLP reads three evenly spaced instants per cluster after peak_grid's uniform part."""
    start, goal = CASES["A"]
    result = solver.plan(start, goal, objective=Objective.MIN_PEAK_TORQUE, u_degree=8, w_extra=4)
    assert result.plan is not None
    seg = result.plan.trajectory.segments[0]
    assert isinstance(seg, FamilySegment)
    n = 101
    taus = peak_grid(seg, n, (1.0, 1.0), (1.0, 1.0), False)
    first, count = peak_grid_uniform(n), peak_grid_clusters(n)
    assert taus.size == n and first + 3 * count <= n
    np.testing.assert_allclose(taus[:first], np.linspace(0.0, 1.0, first))
    clusters = taus[first : first + 3 * count].reshape(count, 3)
    steps = np.diff(clusters, axis=1)
    assert np.all(steps >= 0.0)
    np.testing.assert_allclose(steps[:, 0], steps[:, 1], atol=1e-15)
    assert np.count_nonzero(steps[:, 0]) >= 2  # at least two real peaks (τ1 and τ2 each have one)


@pytest.mark.parametrize("name", ["A", "B"])
def test_family_optimum_measures_its_own_peak(name: str) -> None:
    """The NLP's objective (its epigraph on the nodes and the clusters' tops) agrees with the plan's
    peak torque, checked independently on 20001 instants, to 5e-4 (it was 1.2e-3 for A and 2.5e-3 for
    B with rows at the instants only)."""
    start, goal = CASES[name]
    result = solver.plan(start, goal, objective=Objective.MIN_PEAK_TORQUE, u_degree=8, w_extra=4)
    assert result.status is PlanStatus.OK and result.plan is not None
    t = np.linspace(0.0, result.plan.duration, 20001)
    m = result.plan.trajectory.evaluate(t)
    dense = max(float(np.max(np.abs(m.tau1))), float(np.max(np.abs(m.tau2))))
    assert dense == pytest.approx(max(result.plan.peak_torque), rel=1e-6)  # the core's 1001 instants
    assert abs(dense - result.solver.objective) <= 5e-4 * dense


def test_min_time_keeps_its_torque_limit_at_every_equal_peak() -> None:
    """Table 1, the (6, 2) family, min_time with a free attitude: four peaks of |τ1| equal to 4e-6;
    the plan's peak was the refined top of the lobe with the largest sample (t/T = 0.14), and the lobe
    at t/T = 0.876, higher between its samples, broke the torque limit by 3.6e-6 relative."""
    start = solver.JointConfig(1.4491055726724698, 1.047226480226696, -0.5915178853571184)
    goal = solver.JointConfig(1.5356520562336478, -2.852013492112556, -5.5891178977776015)
    limits = solver.Limits(
        torque=(0.2188614674263305, 0.266944155926444), joint_rate=(0.25479238097383544, 0.8203353014534115)
    )
    result = solver.plan(
        start,
        goal,
        duration=5.0,
        objective=Objective.MIN_TIME,
        limits=limits,
        goal_attitude=solver.AttitudeWindow.free(),
        u_degree=6,
        w_extra=2,
    )
    _assert_keeps_torque_limits(result, limits, 1e-6)  # the parabola's O(h⁴) on 1001 instants: 7e-8 here


def _assert_keeps_torque_limits(result: solver.PlanResult, limits: solver.Limits, rel: float) -> None:
    """``result`` is an OK plan whose |τj| on 200001 instants keep ``limits`` and do not exceed its
    reported peaks, both within ``rel``."""
    assert result.status is PlanStatus.OK and result.plan is not None
    plan = result.plan
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 200_001))
    dense = (float(np.max(np.abs(m.tau1))), float(np.max(np.abs(m.tau2))))
    assert limits.torque is not None
    for j in range(2):
        assert dense[j] <= limits.torque[j] * (1.0 + rel)
        assert plan.peak_torque[j] >= dense[j] * (1.0 - rel)


def test_min_time_keeps_its_torque_limit_at_a_lopsided_peak() -> None:
    """A random system, the (5, 1) family, min_time: the |τ2| lobe is lopsided, and the parabola through
    the three largest of 1001 samples put its top 1.8e-6 relative below the true one, so the plan broke
    its torque limit by that much."""
    bodies = (
        solver.Body(239.45785123116036, 10.888972170690227, 1.9251005140101445, 0.0),
        solver.Body(10.624460783371228, 15.537572183478696, 0.6347643167951886, 0.8663283441579471),
        solver.Body(78.2109536028783, 7.657865571794416, 0.6163554693561147, 0.06590173571180495),
    )
    start = solver.JointConfig(1.3947319368909818, -3.0923549417057403, -1.355043733771556)
    goal = solver.JointConfig(-20.15599887957445, 2.8538172088135454, 4.613319494654179)
    limits = solver.Limits(torque=(0.4057537687771536, 0.1464562647363647))
    result = solver.plan(
        start,
        goal,
        system=solver.System(bodies),
        duration=5.0,
        objective=Objective.MIN_TIME,
        limits=limits,
        u_degree=5,
        w_extra=1,
        attitude=solver.Attitude.ORIENTATION,
        max_sweep=1.4653316975151303,
    )
    _assert_keeps_torque_limits(result, limits, 1e-9)
