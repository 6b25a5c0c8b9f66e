"""The request examples of :mod:`schemas.examples` in the form FastAPI's ``openapi_examples`` takes."""

from __future__ import annotations

from typing import Any, cast

from fastapi.openapi.models import Example

__all__ = ["as_examples"]


def as_examples(examples: dict[str, dict[str, Any]]) -> dict[str, Example]:
    """``examples`` typed as OpenAPI example objects."""
    return {name: cast(Example, dict(example)) for name, example in examples.items()}
