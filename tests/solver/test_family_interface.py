"""The Family interface: the paper family and the general (n, k) family behind one small interface;
a smaller family's member embeds into a larger one as the same motion (the families are nested)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

import solver
from solver import SingleStepProblem, resolve_endpoints
from solver.families import FamilyShape, PaperFamily, PolynomialFamily, family_of
from solver.nlp_step import pack_step, step_params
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


@pytest.mark.parametrize("shape", [FamilyShape(4, 0), FamilyShape(8, 4)])
def test_symbolic_profile_is_the_members_motion(shape: FamilyShape) -> None:
    """A family's symbolic profile (what its NLP's rows are made of), evaluated with the problem's
    NLP parameters, gives the torques and x of the family's own evaluable member: for the paper family
    the closed-form quartic segment, for (8, 4) a member with every coefficient non-zero."""
    problem = _problem("A")
    family = family_of(shape)
    result = solver.plan(*CASES["A"], samples=11)
    assert result.plan is not None and result.plan.b4 is not None
    theta = result.plan.goal.theta0
    values = np.asarray(family.embed(problem, PaperFamily().start(problem, result.plan.b4, theta)))
    if not shape.is_paper:  # leave the paper's member: small coefficients that keep |x| < 1
        values = values + 0.02 * np.cos(np.arange(values.size)) * np.max(np.abs(values))
    assert family.certificate(problem, tuple(values), theta).satisfied
    taus = np.linspace(0.0, 1.0, 41)
    params = step_params(taus.size)
    free = ca.SX.sym("free", family.n_free)
    theta_sym = ca.SX.sym("theta0_final")
    member = family.symbolic(params, [free[i] for i in range(family.n_free)], theta_sym)
    prof = member(params["taus"])
    fn = ca.Function("member", [free, theta_sym, params.sym], [prof.tau1, prof.tau2, member.x(prof.xi)])
    duration = 10.0
    p = pack_step(params, problem, 1.0, duration, (-1.0, 1.0), (1.0, 1.0), (1.0, 1.0), taus)
    tau1, tau2, x = (np.asarray(v).ravel() for v in fn(values, theta, p))
    m = family.segment(problem, tuple(values), theta, duration).evaluate(taus * duration)
    scale = float(np.max(np.abs(m.tau1)) + np.max(np.abs(m.tau2)))
    np.testing.assert_allclose(tau1, m.tau1, atol=1e-9 * scale)
    np.testing.assert_allclose(tau2, m.tau2, atol=1e-9 * scale)
    np.testing.assert_allclose(x, np.cos(m.q2), atol=1e-9)
