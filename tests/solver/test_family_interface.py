"""The Family interface: the paper family and the general (n, k) family behind one small interface;
a smaller family's member embeds into a larger one as the same motion (the families are nested)."""

from __future__ import annotations

import numpy as np
import pytest

import solver
from solver import SingleStepProblem, resolve_endpoints
from solver.families import FamilyShape, PaperFamily, PolynomialFamily, family_of
from tests.paper_cases import CASES, TABLE1


def _problem(name: str) -> SingleStepProblem:
    return SingleStepProblem(TABLE1, *resolve_endpoints(TABLE1, *CASES[name]))


def test_family_of_picks_the_paper_family_for_4_0() -> None:
    assert isinstance(family_of(FamilyShape(4, 0)), PaperFamily)
    rich = family_of(FamilyShape(6, 2))
    assert isinstance(rich, PolynomialFamily) and rich.n_free == 3 + 2
    assert PaperFamily().n_free == 1


@pytest.mark.parametrize("name", ["A", "B"])
@pytest.mark.parametrize("shape", [FamilyShape(5, 0), FamilyShape(6, 2), FamilyShape(8, 4)])
def test_a_paper_member_embeds_as_the_same_motion(name: str, shape: FamilyShape) -> None:
    """The paper's plan (solver.plan) embedded into a richer family is the same motion, with the same
    certificate: the embedding a warm start relies on."""
    result = solver.plan(*CASES[name], samples=11)
    assert result.plan is not None and result.plan.b4 is not None
    problem = _problem(name)
    paper, rich = PaperFamily(), family_of(shape)
    theta = result.plan.goal.theta0
    params = rich.embed(problem, paper.start(problem, result.plan.b4, theta))
    assert len(params) == rich.n_free
    t = np.linspace(0.0, 10.0, 201)
    a = paper.segment(problem, (result.plan.b4,), theta, 10.0).evaluate(t)
    b = rich.segment(problem, params, theta, 10.0).evaluate(t)
    for field in ("theta0", "theta1", "theta2", "tau1", "tau2"):
        assert getattr(b, field) == pytest.approx(getattr(a, field), rel=1e-9, abs=1e-9), field
    ca, cb = paper.certificate(problem, (result.plan.b4,), theta), rich.certificate(problem, params, theta)
    assert (cb.x_min, cb.x_max, cb.satisfied) == pytest.approx((ca.x_min, ca.x_max, ca.satisfied), abs=1e-12)
    assert paper.embed(problem, paper.start(problem, result.plan.b4, theta)) == pytest.approx(
        (result.plan.b4,)
    )
