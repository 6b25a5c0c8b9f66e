"""The service version: the installed ``ffplan`` distribution's, else the one in ``pyproject.toml``."""

from __future__ import annotations

import tomllib
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

__all__ = ["VERSION"]


def _version() -> str:
    try:
        return version("ffplan")
    except PackageNotFoundError:  # a source tree that is not installed (the container image)
        pyproject = Path(__file__).resolve().parent.parent / "pyproject.toml"
        try:
            return str(tomllib.loads(pyproject.read_text())["project"]["version"])
        except (OSError, KeyError, tomllib.TOMLDecodeError):
            return "0.0.0"


VERSION = _version()
