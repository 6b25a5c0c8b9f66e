"""Reachability atlases: sweeps of many planning requests on Dask, written as a Parquet dataset.

``run_atlas(spec, out)`` splits the cases of an :class:`AtlasSpec` into chunks, maps them over Dask
workers (a local cluster by default, any cluster through ``client``) and writes one Parquet file per
chunk; a rerun skips the chunks written. ``load(out)`` reads the atlas back as a pandas DataFrame
(``load_dataset`` as a pyarrow dataset). The solver is called through its public API only.
"""

from atlas.cases import Cases, build_cases
from atlas.run import DEFAULT_MAX_CASES, AtlasSummary, Progress, local_client, run_atlas
from atlas.spec import AtlasSpec, AtlasSpecError, parse_spec
from atlas.store import load, load_dataset

__all__ = [
    "DEFAULT_MAX_CASES",
    "AtlasSpec",
    "AtlasSpecError",
    "AtlasSummary",
    "Cases",
    "Progress",
    "build_cases",
    "load",
    "load_dataset",
    "local_client",
    "parse_spec",
    "run_atlas",
]
