"""Shared building blocks of the HTTP schemas: the strict base model and the constrained number types.

Every request field refuses NaN and infinity, strings standing in for numbers and booleans standing in
for numbers; every model refuses unknown fields. Units are in the field names (``_deg``, ``_m``, ...).
"""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, Strict

__all__ = [
    "ANGLE_LIMIT_DEG",
    "ApiModel",
    "Degrees",
    "FiniteFloat",
    "Integer",
    "Pair",
    "ResponseModel",
]

#: Largest magnitude accepted for an angle [deg] (ten turns).
ANGLE_LIMIT_DEG = 3600.0

#: A finite JSON number (integers are accepted, strings and booleans are not).
FiniteFloat = Annotated[float, Strict(), Field(allow_inf_nan=False)]


def _integral(value: object) -> object:
    """A float with no fractional part as the int it is (JSON Schema's ``integer`` includes 8.0)."""
    if isinstance(value, float) and value.is_integer():
        return int(value)
    return value


#: A JSON integer: 8 or 8.0 (JSON Schema's ``integer``), not 8.5, "8" or true.
Integer = Annotated[int, Strict(), BeforeValidator(_integral)]

#: An angle in degrees, |angle| <= 3600°.
Degrees = Annotated[float, Strict(), Field(ge=-ANGLE_LIMIT_DEG, le=ANGLE_LIMIT_DEG, allow_inf_nan=False)]

#: Two finite numbers, written as a JSON array of length 2 (both joints, or [lo, hi]).
Pair = Annotated[list[FiniteFloat], Field(min_length=2, max_length=2)]


class ApiModel(BaseModel):
    """Base of every request model: unknown fields, NaN and infinity are refused."""

    model_config = ConfigDict(
        extra="forbid", allow_inf_nan=False, frozen=True, use_attribute_docstrings=False
    )


class ResponseModel(BaseModel):
    """Base of every response model: values are checked finite when the response is built."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)
