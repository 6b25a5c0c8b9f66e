"""The one exception type for input the planner refuses before any computation."""

from __future__ import annotations

from typing import Any

__all__ = ["InputError"]


class InputError(ValueError):
    """Invalid input: names the offending ``field``, its ``value`` and the ``rule`` it breaks.

    ``code`` is a short machine-readable reason (``validation_error`` or ``unreachable_pose``) that
    transports (the HTTP service, the CLI) pass on unchanged.
    """

    def __init__(self, field: str, value: Any, rule: str, code: str = "validation_error") -> None:
        self.field = field
        self.value = value
        self.rule = rule
        self.code = code
        super().__init__(f"{field} = {value!r}: {rule}")
