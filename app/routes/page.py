"""The web page at ``/``: one HTML file, a script and a style sheet from ``app/static`` (no build step,
nothing fetched from elsewhere), and the presets it is prefilled with (Table 1 and the paper's examples).
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

from fastapi import APIRouter, HTTPException
from fastapi.responses import Response

from schemas import TABLE1
from schemas.examples import PLAN_EXAMPLES

__all__ = ["PRESET_NAMES", "STATIC_DIR", "presets", "router"]

#: Where the page's files live.
STATIC_DIR = Path(__file__).resolve().parent.parent / "static"

#: The paper's examples offered as presets.
PRESET_NAMES = ("A", "B", "C")

#: The files served under /static/, with their media types (nothing else is served).
_FILES = {
    "app.js": "text/javascript; charset=utf-8",
    "style.css": "text/css; charset=utf-8",
    "favicon.svg": "image/svg+xml",
}

_NO_STORE = {"Cache-Control": "no-cache"}

router = APIRouter(include_in_schema=False)


# Read once, at import: nothing on the request path opens a file.
_CONTENT = {name: (STATIC_DIR / name).read_bytes() for name in ("index.html", *_FILES)}


def _read(name: str) -> bytes:
    return _CONTENT[name]


def presets() -> dict[str, Any]:
    """The page's presets: the Table 1 system and the plan request bodies of examples A, B and C."""
    examples = {}
    for name in PRESET_NAMES:
        example = PLAN_EXAMPLES[name]
        body = copy.deepcopy(example["value"])
        body.setdefault("system", TABLE1.model_dump(mode="json"))
        body["samples"] = 201
        examples[name] = {
            "summary": example["summary"],
            "description": example.get("description", ""),
            "body": body,
        }
    return {"system": TABLE1.model_dump(mode="json"), "examples": examples}


@router.get("/")
async def page() -> Response:
    """The planner's page."""
    return Response(_read("index.html"), media_type="text/html; charset=utf-8", headers=_NO_STORE)


_PRESETS_JSON = json.dumps(presets()).encode()


@router.get("/static/presets.json")
async def page_presets() -> Response:
    """The presets the page's form is filled from."""
    return Response(_PRESETS_JSON, media_type="application/json", headers=_NO_STORE)


@router.get("/static/{name}")
async def static_file(name: str) -> Response:
    """One of the page's own files."""
    media_type = _FILES.get(name)
    if media_type is None:
        raise HTTPException(status_code=404, detail=f"no static file {name!r}")
    return Response(_read(name), media_type=media_type, headers=_NO_STORE)


@router.get("/favicon.ico")
async def favicon() -> Response:
    """The page's icon, also where browsers look for it by default."""
    return Response(_read("favicon.svg"), media_type="image/svg+xml")
