"""Helpers shared by the tests of the installed ``ffplan`` command (tests/app, tests/atlas)."""

from __future__ import annotations

import json
import re
from pathlib import Path


def write_json(path: Path, body: object) -> Path:
    """Write ``body`` as JSON to ``path`` and return the path."""
    path.write_text(json.dumps(body), encoding="utf-8")
    return path


def summary_row(stdout: str, key: str) -> str:
    """The value of the summary row named ``key`` in a command's standard output (the row must exist)."""
    match = re.search(rf"^{re.escape(key)}\s+(.+)$", stdout, re.MULTILINE)
    assert match, f"no {key!r} row in:\n{stdout}"
    return match.group(1)
