"""Shared fixtures: the paper's examples (the service's request bodies) planned once per session."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from app.drawing import solve
from schemas import PlanRequest
from schemas.examples import PLAN_EXAMPLES
from solver import FeasibilityReport, PlanResult, System


@dataclass(frozen=True)
class Case:
    """A planned example and its feasibility report."""

    name: str
    system: System
    result: PlanResult
    report: FeasibilityReport


@pytest.fixture(scope="session")
def cases() -> dict[str, Case]:
    """Examples A, B and C, planned."""
    out: dict[str, Case] = {}
    for name in ("A", "B", "C"):
        solved = solve(PlanRequest.model_validate(PLAN_EXAMPLES[name]["value"]))
        assert solved.result.success, solved.result.message
        out[name] = Case(name, solved.system, solved.result, solved.report())
    return out
