"""Schemathesis hooks for tests/app/test_clients.py (loaded with SCHEMATHESIS_HOOKS=<this file>).

The built-in ``positive_data_acceptance`` check treats every 422 to a schema-valid request as a
rejection; but a valid request the planner refuses (``outside_physical_bounds``, ``unreachable_pose``,
``no_single_step_solution``, ...) is rightly a 422 with its own ``code``. The test therefore lets that
check accept 422 and adds :func:`positive_data_is_not_invalid`: a schema-valid request must never be
answered ``validation_error``, except for the rules JSON Schema cannot express, which the document's
descriptions state (:data:`INEXPRESSIBLE`).

Two more hooks act only when their environment variable is set (the anchored run of the test):

- :data:`ANCHOR_ENV` set: :func:`before_load_schema` narrows the body of POST /v1/plan to the documented
  examples turned into ``min_time`` requests (start, goal and system pinned to each example's, torque
  limits required), so that generation varies the rest (the limits to the schema's ends, the method,
  the samples, the family) on bodies the planner solves rather than refuses as invalid: the region of
  issue 11 item 1 (``min_time`` with ``limits.torque_nm: [1e-160, 1e-160]`` answered 500). The narrowed
  body is the original schema *and* an anchor, so every body valid for it is valid for the server.
- :data:`TALLY_ENV` set to a file: :func:`after_call` appends one JSON line per answer to POST /v1/plan
  (phase, status, problem ``code`` and fields, the torque limits sent), from which the test counts the
  share of cases that reached the planner and the torque limits tried.
"""

from __future__ import annotations

import json
import os
import threading
from typing import Any

import schemathesis

#: Error types of rules JSON Schema cannot express (their field descriptions state them):
#: window_order, a goal window [lo, hi] needs lo <= hi; limits_rule, the joint ranges' and the keep-out
#: disc's rules (lo < hi, one elbow branch, the endpoints inside, the elbow outside the disc).
INEXPRESSIBLE = frozenset({"window_order", "limits_rule"})

#: Environment variable: any non-empty value anchors POST /v1/plan bodies (see the module docstring).
ANCHOR_ENV = "FFPLAN_SCHEMATHESIS_ANCHOR"
#: Environment variable: the file to which :func:`after_call` appends one line per /v1/plan answer.
TALLY_ENV = "FFPLAN_SCHEMATHESIS_TALLY"
#: The anchored operation.
PLAN_PATH = "/v1/plan"
#: Torque limits [N m] given to an anchored example that documents none (example end_effector's).
DEFAULT_TORQUE_NM = [15.0, 15.0]

_TALLY_LOCK = threading.Lock()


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


def min_time_anchor(value: dict[str, Any], default_system: Any) -> dict[str, Any]:
    """The JSON Schema of the min_time requests anchored at one documented example ``value``: its start,
    goal and system (``default_system`` when it gives none) pinned, objective min_time with torque
    limits, no b4 and no refinement (both belong to other objectives); every other field free."""
    pinned: dict[str, Any] = {
        "start": {"const": value["start"]},
        "goal": {"const": value["goal"]},
        "system": {"const": value.get("system", default_system)},
        "objective": {"const": "min_time"},
        "b4": {"type": "null"},
        "refine": {"const": False},
        "limits": {
            "type": "object",
            "required": ["torque_nm"],
            "properties": {"torque_nm": {"type": "array"}},
        },
    }
    return {
        "type": "object",
        "required": ["start", "goal", "system", "objective", "limits"],
        "properties": pinned,
    }


def min_time_example(value: dict[str, Any], default_system: Any) -> dict[str, Any]:
    """A documented example ``value`` as the min_time request its anchor starts from (its own torque
    limits, else :data:`DEFAULT_TORQUE_NM`)."""
    limits = dict(value.get("limits") or {})
    limits["torque_nm"] = limits.get("torque_nm") or DEFAULT_TORQUE_NM
    body = {key: item for key, item in value.items() if key not in ("b4", "refine")}
    return {**body, "system": value.get("system", default_system), "objective": "min_time", "limits": limits}


@schemathesis.hook
def before_load_schema(ctx: Any, raw_schema: dict[str, Any]) -> None:
    """With :data:`ANCHOR_ENV` set: POST /v1/plan's body becomes the original schema and any one of the
    documented examples' min_time anchors, and its examples those min_time requests."""
    if not os.environ.get(ANCHOR_ENV):
        return
    content = raw_schema["paths"][PLAN_PATH]["post"]["requestBody"]["content"]["application/json"]
    default_system = raw_schema["components"]["schemas"]["PlanRequest"]["properties"]["system"]["default"]
    examples = {name: example["value"] for name, example in content["examples"].items()}
    anchors = [min_time_anchor(value, default_system) for value in examples.values()]
    content["schema"] = {
        "allOf": [
            content["schema"],
            {"anyOf": list({json.dumps(a): a for a in anchors}.values())},  # each distinct anchor once
        ]
    }
    content["examples"] = {
        name: {"summary": f"{name} as min_time", "value": min_time_example(v, default_system)}
        for name, v in examples.items()
    }


@schemathesis.hook
def after_call(ctx: Any, case: Any, response: Any) -> None:
    """With :data:`TALLY_ENV` set: append the phase, status, problem code and torque limits of each
    /v1/plan case."""
    path = os.environ.get(TALLY_ENV)
    if not path or case.operation.path != PLAN_PATH:
        return
    code, fields = None, None
    if response.status_code >= 400:
        try:
            problem = json.loads(response.content)
            code = problem.get("code")
            fields = [error.get("field") for error in problem.get("errors") or []]
        except (ValueError, AttributeError):
            code = "not_json"
    body = case.body if isinstance(case.body, dict) else {}
    limits = body.get("limits")
    torque = limits.get("torque_nm") if isinstance(limits, dict) else None
    record = {
        "phase": case.meta.phase.name.value if case.meta is not None else None,
        "status": response.status_code,
        "code": code,
        "fields": fields,
        "torque_nm": torque,
    }
    line = json.dumps(record)
    with _TALLY_LOCK, open(path, "a", encoding="utf-8") as tally:
        tally.write(line + "\n")
