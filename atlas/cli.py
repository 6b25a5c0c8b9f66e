"""``ffplan atlas SPEC.json --out DIR``: run an atlas from the shell, with progress and a summary.

Without ``--scheduler`` a local Dask cluster runs the chunks (one single-threaded worker process per
core, or ``--workers N``); with ``--scheduler tcp://HOST:8786`` the workers of that cluster do (they need
ffplan installed and ``DIR`` on a file system they share). Progress (cases done, rate, ETA) goes to
standard error, the summary to standard output. Exit status: 0 done, 2 a bad spec or option (the field
named on standard error), 130 interrupted (a rerun resumes).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

if TYPE_CHECKING:
    from atlas.run import AtlasSummary, Progress

__all__ = ["add_atlas_parser", "run_atlas_command"]

EXIT_OK, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 2, 130


def add_atlas_parser(sub: Any) -> None:
    """Add the ``atlas`` command to the ``ffplan`` sub-parsers ``sub``."""
    from atlas.run import DEFAULT_MAX_CASES

    p = sub.add_parser(
        "atlas",
        help="sweep many requests on Dask into a Parquet dataset (a reachability atlas)",
        description=(__doc__ or "").split("\n\n")[1].replace("``", ""),
    )
    p.add_argument("spec", metavar="SPEC", help="atlas spec (JSON; - for standard input)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="dataset directory (resumed)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--workers", type=int, metavar="N", help="local worker processes (default: one per core)")
    p.add_argument("--yes", action="store_true", help="run atlases of more than --max-cases cases")
    p.add_argument(
        "--max-cases",
        type=int,
        default=DEFAULT_MAX_CASES,
        metavar="N",
        help=f"largest atlas run without --yes (default {DEFAULT_MAX_CASES})",
    )
    p.add_argument("--figure", type=Path, metavar="FILE", help="draw the heat map to FILE (.png or .svg)")
    p.add_argument("--quantity", metavar="COLUMN", help="column the figure shows (default: by compute)")
    p.add_argument("--agg", choices=["min", "max", "mean"], help="how a start's cases combine (figure)")
    p.set_defaults(func=run_atlas_command)


class _Bar:
    """The progress line: a bar, cases done, rate and ETA; redrawn in place on a terminal."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self.tty = stream.isatty()
        self.last = 0.0

    def __call__(self, p: Progress) -> None:
        now = time.monotonic()
        final = p.cases_done == p.cases_total
        if not final and now - self.last < (0.2 if self.tty else 5.0):
            return
        self.last = now
        width = 30
        filled = round(width * p.cases_done / p.cases_total) if p.cases_total else width
        eta = f"ETA {p.eta:.0f} s" if p.eta == p.eta and not final else f"{p.elapsed:.1f} s"
        line = (
            f"atlas [{'#' * filled}{'.' * (width - filled)}] {p.cases_done}/{p.cases_total} cases, "
            f"{p.chunks_done}/{p.chunks_total} chunks, {p.rate:.0f} cases/s, {eta}"
        )
        self.stream.write(f"\r\x1b[K{line}" + ("\n" if final else "") if self.tty else line + "\n")
        self.stream.flush()


def summary_text(summary: AtlasSummary) -> str:
    """The final summary: cases, chunks run and skipped, outcomes, wall time, cases per second."""
    outcomes = ", ".join(f"{k} {v}" for k, v in summary.outcomes.items()) or "–"
    rows = [
        ("cases", f"{summary.cases} in {summary.chunks} chunks"),
        ("chunks", f"{summary.chunks_run} run, {summary.chunks_skipped} already written (skipped)"),
        ("statuses" if summary.outcome_column == "status" else "verdicts", outcomes),
        ("wall time", f"{summary.wall_time:.2f} s"),
        ("rate", f"{summary.cases_per_second:.1f} cases/s ({summary.cases_run} cases computed)"),
        ("dataset", str(summary.out)),
    ]
    width = max(len(k) for k, _ in rows)
    return "".join(f"{k.ljust(width)}  {v}\n" for k, v in rows)


def _read_spec(source: str) -> str:
    if source == "-":
        return sys.stdin.read()
    try:
        return Path(source).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        from atlas.spec import AtlasSpecError

        raise AtlasSpecError(f"{source}: cannot be read ({error})") from None


def _draw(out: Path, figure: Path, quantity: str | None, agg: Any) -> None:
    from app.convert import to_system
    from atlas.spec import AtlasSpec
    from atlas.store import load
    from figures import ImageFormat, render
    from figures.atlas import atlas_figure

    frame = load(out)
    spec = AtlasSpec.model_validate(frame.attrs["atlas"]["spec"])
    fmt = ImageFormat.SVG if figure.suffix.lower() == ".svg" else ImageFormat.PNG
    fig = atlas_figure(frame, to_system(spec.system), quantity=quantity, agg=agg)
    figure.parent.mkdir(parents=True, exist_ok=True)
    figure.write_bytes(render(fig, fmt))


def run_atlas_command(args: argparse.Namespace) -> int:
    """``ffplan atlas``: check the spec, run it (local cluster or ``--scheduler``), summarise, draw."""
    from atlas.spec import AtlasSpecError, parse_spec

    try:
        spec = parse_spec(_read_spec(args.spec), args.spec)
        if args.workers is not None and args.workers < 1:
            raise AtlasSpecError(f"--workers {args.workers}: must be at least 1")
        if args.workers is not None and args.scheduler:
            raise AtlasSpecError("--workers starts a local cluster; it cannot be combined with --scheduler")
        return _run(args, spec)
    except AtlasSpecError as error:
        sys.stderr.write(f"ffplan: error: {error}\n")
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        sys.stderr.write(f"\nffplan: interrupted; rerun the same command to finish {args.out}\n")
        return EXIT_INTERRUPTED


def _run(args: argparse.Namespace, spec: Any) -> int:
    from atlas.cases import build_cases
    from atlas.compute import schema_for
    from atlas.run import check_size, run_atlas
    from atlas.spec import AtlasSpecError
    from figures.atlas import AtlasFigureError

    cases = build_cases(spec)  # every check before a cluster starts
    check_size(cases, args.max_cases, args.yes)
    if args.quantity is not None and args.quantity not in schema_for(cases).names:
        names = ", ".join(n for n in schema_for(cases).names if n != "case")
        raise AtlasSpecError(f"--quantity {args.quantity}: not a column of this atlas; one of {names}")
    bar = _Bar(sys.stderr)
    if args.scheduler:
        from distributed import Client

        try:
            client = Client(args.scheduler, timeout=10)
        except (OSError, TimeoutError, ValueError) as error:
            raise AtlasSpecError(f"--scheduler {args.scheduler}: cannot connect ({error})") from None
        with client:
            summary = run_atlas(
                spec, args.out, client, max_cases=args.max_cases, confirm=args.yes, progress=bar
            )
    else:
        summary = run_atlas(
            spec, args.out, workers=args.workers, max_cases=args.max_cases, confirm=args.yes, progress=bar
        )
    sys.stdout.write(summary_text(summary))
    if args.figure is not None:
        try:
            _draw(args.out, args.figure, args.quantity, args.agg)
        except AtlasFigureError as error:
            raise AtlasSpecError(f"--figure: {error}") from None
        sys.stdout.write(f"{'figure'.ljust(9)}  {args.figure}\n")
    return EXIT_OK
