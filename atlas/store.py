"""An atlas on disk: a directory of Parquet files, one per chunk, and its manifest.

Layout of ``DIR``: ``chunk-000000.parquet``, ``chunk-000001.parquet``, ... (the name derived from the
chunk's index), ``_common_metadata`` (the Arrow schema) and ``_atlas.json`` (the spec, its digest, the
code version, the case and chunk counts). The spec and the code version are in every file's schema
metadata too. A chunk is written to a hidden temporary name and renamed (``os.replace``), so a file
either is whole or is not there: a rerun skips the chunks present and a retried chunk replaces its
file with the same rows. Files whose names start with ``_`` or ``.`` are not part of the dataset.
"""

from __future__ import annotations

import hashlib
import json
import os
import uuid
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.dataset as ds
import pyarrow.parquet as pq

from atlas.spec import AtlasSpecError

__all__ = [
    "MANIFEST",
    "chunk_path",
    "existing_chunks",
    "load",
    "load_dataset",
    "metadata_for",
    "prepare",
    "read_manifest",
    "remove_temporaries",
    "spec_digest",
    "write_chunk",
]

#: The manifest's file name.
MANIFEST = "_atlas.json"
_PREFIX, _SUFFIX = "chunk-", ".parquet"


def spec_digest(spec_json: str) -> str:
    """SHA-256 of the canonical spec JSON."""
    return hashlib.sha256(spec_json.encode()).hexdigest()


def chunk_path(out: Path, index: int) -> Path:
    """The file of chunk ``index``."""
    return out / f"{_PREFIX}{index:06d}{_SUFFIX}"


def existing_chunks(out: Path) -> set[int]:
    """Indices of the chunks already written in ``out``."""
    found: set[int] = set()
    if not out.is_dir():
        return found
    for entry in os.scandir(out):
        name = entry.name
        if name.startswith(_PREFIX) and name.endswith(_SUFFIX):
            digits = name[len(_PREFIX) : -len(_SUFFIX)]
            if digits.isdigit():
                found.add(int(digits))
    return found


def metadata_for(spec_json: str, version: str) -> dict[bytes, bytes]:
    """The schema metadata of every file: the spec and the code version."""
    return {b"ffplan.atlas.spec": spec_json.encode(), b"ffplan.version": version.encode()}


def _atomic_write_text(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def read_manifest(out: Path) -> dict[str, Any]:
    """The manifest of the atlas in ``out``."""
    path = out / MANIFEST
    try:
        value: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise AtlasSpecError(f"{out}: not an atlas (no {MANIFEST})") from None
    return value


def prepare(out: Path, spec_json: str, version: str, schema: pa.Schema, cases: int, chunks: int) -> None:
    """Create ``out`` for an atlas of this spec, or check that the atlas already there is of this spec.

    Raises :class:`AtlasSpecError` when ``out`` holds another spec's atlas, another version's, or
    files that are not an atlas. Left-over temporary files of interrupted writes are removed."""
    digest = spec_digest(spec_json)
    if out.exists() and not out.is_dir():
        raise AtlasSpecError(f"--out {out}: exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:  # a parent that is a file, no permission, a read-only file system
        raise AtlasSpecError(f"--out {out}: cannot be made ({error.strerror or error})") from None
    if (out / MANIFEST).exists():
        manifest = read_manifest(out)
        if manifest.get("spec_sha256") != digest:
            raise AtlasSpecError(
                f"--out {out}: holds an atlas of another spec; choose another directory or remove it"
            )
        if manifest.get("ffplan_version") != version:
            raise AtlasSpecError(
                f"--out {out}: was written by ffplan {manifest.get('ffplan_version')}, this is {version}; "
                "choose another directory or remove it"
            )
    elif any(not e.name.startswith(".") for e in os.scandir(out)):
        raise AtlasSpecError(f"--out {out}: is not empty and holds no atlas; choose an empty directory")
    remove_temporaries(out)
    pq.write_metadata(schema.with_metadata(metadata_for(spec_json, version)), out / "_common_metadata")
    manifest = {
        "format": 1,
        "spec": json.loads(spec_json),
        "spec_sha256": digest,
        "ffplan_version": version,
        "cases": cases,
        "chunks": chunks,
    }
    _atomic_write_text(out / MANIFEST, json.dumps(manifest, indent=2) + "\n")


def remove_temporaries(out: Path) -> None:
    """Remove the temporary files of writes that never finished (a worker killed mid-write)."""
    for entry in os.scandir(out):
        if entry.name.startswith(".") and entry.name.endswith(".tmp"):
            Path(entry.path).unlink(missing_ok=True)


def write_chunk(out: Path, index: int, table: pa.Table) -> Path:
    """Write chunk ``index`` atomically (temporary name, then rename); returns its path."""
    final = chunk_path(out, index)
    tmp = final.with_name(f".{final.name}.{os.getpid()}-{uuid.uuid4().hex}.tmp")
    try:
        pq.write_table(table, tmp)
        os.replace(tmp, final)
    finally:
        if tmp.exists():
            tmp.unlink()
    return final


def load_dataset(out: Path | str) -> ds.Dataset:
    """The atlas in ``out`` as a pyarrow dataset (for atlases too large for memory)."""
    out = Path(out)
    read_manifest(out)
    files = sorted(str(chunk_path(out, i)) for i in existing_chunks(out))
    schema = pq.read_schema(out / "_common_metadata")
    return ds.dataset(files, schema=schema, format="parquet")


def load(out: Path | str) -> Any:
    """The atlas in ``out`` as a pandas DataFrame, one row per case, ordered by ``case``.

    ``DataFrame.attrs`` holds the manifest (spec, version, counts)."""
    out = Path(out)
    frame = load_dataset(out).to_table().to_pandas()
    frame = frame.sort_values("case", kind="stable").reset_index(drop=True)
    frame.attrs["atlas"] = read_manifest(out)
    return frame
