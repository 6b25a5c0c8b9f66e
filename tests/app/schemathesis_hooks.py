"""Schemathesis hooks for tests/app/test_clients.py (loaded with SCHEMATHESIS_HOOKS=<this file>).

The built-in ``positive_data_acceptance`` check treats every 422 to a schema-valid request as a
rejection; but a valid request the planner refuses (``outside_physical_bounds``, ``unreachable_pose``,
``no_single_step_solution``, ...) is rightly a 422 with its own ``code``. The test therefore lets that
check accept 422 and adds :func:`positive_data_is_not_invalid`: a schema-valid request must never be
answered ``validation_error``, except for the rules JSON Schema cannot express, which the document's
descriptions state (:data:`INEXPRESSIBLE`).
"""

from __future__ import annotations

import json
from typing import Any

import schemathesis

#: Error types of rules JSON Schema cannot express (their field descriptions state them):
#: window_order, a goal window [lo, hi] needs lo <= hi; limits_rule, the joint ranges' and the keep-out
#: disc's rules (lo < hi, one elbow branch, the endpoints inside, the elbow outside the disc).
INEXPRESSIBLE = frozenset({"window_order", "limits_rule"})


@schemathesis.check
def positive_data_is_not_invalid(ctx: Any, response: Any, case: Any) -> bool | None:
    """A schema-valid request is never refused as invalid input (``code`` validation_error)."""
    meta = case.meta
    if meta is None or not meta.generation.mode.is_positive or response.status_code != 422:
        return None
    try:
        problem = json.loads(response.content)
    except ValueError:
        return None  # the content checks report a non-JSON answer
    if problem.get("code") != "validation_error":
        return None  # a planner refusal of a valid request, with its reason
    kinds = {e.get("type") for e in problem.get("errors") or []}
    if kinds and kinds <= INEXPRESSIBLE:
        return None
    raise AssertionError(f"a schema-valid request was refused as invalid: {problem.get('detail')}: {kinds}")
