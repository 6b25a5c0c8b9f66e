"""What every ``ffplan`` command shares: exit statuses, reading and validating requests, writing JSON."""

from __future__ import annotations

import json
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

from pydantic import BaseModel, ValidationError

if TYPE_CHECKING:
    from app.errors import ApiProblem

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_INTERNAL",
    "EXIT_OK",
    "EXIT_REFUSED",
    "INPUT_CODES",
    "BadInput",
    "exit_for",
    "load_json",
    "parse",
    "problem_text",
    "read_text",
    "write_json",
    "writing",
]

EXIT_OK = 0
EXIT_REFUSED = 1
EXIT_BAD_INPUT = 2
#: An unexpected failure of ffplan itself (a bug): a one-line message, never a traceback.
EXIT_INTERNAL = 3

#: Problem codes that mean the input itself is wrong (exit 2); other refusals exit 1.
INPUT_CODES = frozenset({"validation_error", "unreachable_pose"})

M = TypeVar("M", bound=BaseModel)


class BadInput(Exception):
    """Input the CLI cannot use; its message goes to standard error and the exit status is 2."""


def read_text(path: str) -> str:
    """The text of the file ``path`` (``-``: standard input); unreadable files are :class:`BadInput`."""
    if path == "-":
        return sys.stdin.read()
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise BadInput(f"{path}: no such file") from None
    except IsADirectoryError:
        raise BadInput(f"{path}: is a directory, not a request file") from None
    except UnicodeDecodeError:
        raise BadInput(f"{path}: not UTF-8 text") from None
    except OSError as error:
        raise BadInput(f"{path}: cannot be read ({error.strerror})") from None


def load_json(text: str, where: str) -> object:
    """``text`` parsed as JSON; malformed or too deeply nested text is :class:`BadInput`."""
    try:
        return json.loads(text)
    except RecursionError:
        raise BadInput(f"{where}: not valid JSON: nested too deeply") from None
    except ValueError as error:
        raise BadInput(f"{where}: not valid JSON: {error}") from None


def problem_text(problem: ApiProblem) -> str:
    """The fields a problem names with their messages, or its detail."""
    if problem.errors:
        return "; ".join(f"{e.field}: {e.message}" for e in problem.errors)
    return problem.detail


def parse(model: type[M], text: str, where: str) -> M:
    """``text`` validated as ``model``; every invalid field named, as the service names them."""
    from app.errors import validation_problem

    load_json(text, where)
    try:
        return model.model_validate_json(text)
    except ValidationError as error:
        problem = validation_problem(error.errors(include_url=False))
        raise BadInput(f"{where}: {problem_text(problem)}") from None


def exit_for(problem: ApiProblem) -> int:
    """The exit status of a problem: 2 for bad input, 1 for a refusal."""
    return EXIT_BAD_INPUT if problem.code in INPUT_CODES else EXIT_REFUSED


@contextmanager
def writing(flag: str, path: Path) -> Iterator[None]:
    """A failure to write ``path``, the value of the option ``flag``, as :class:`BadInput` naming both
    (a directory, a folder that is a file, no permission: the option is wrong, not ffplan)."""
    try:
        yield
    except OSError as error:
        reason = error.strerror or type(error).__name__
        raise BadInput(f"{flag} {path}: cannot write there ({reason})") from None


def write_json(path: Path, model: BaseModel, flag: str = "--out") -> None:
    """Write ``model`` as indented JSON to ``path`` (creating its folder); ``flag`` names the option
    that gave ``path`` when it cannot be written (:func:`writing`)."""
    with writing(flag, path):
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(model.model_dump_json(indent=2) + "\n", encoding="utf-8")
