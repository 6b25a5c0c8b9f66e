"""``ffplan``: the planner from a shell.

    ffplan serve [--host H] [--port P]
    ffplan plan REQUEST.json [--out plan.json] [--figures DIR] [--format png|svg]
    ffplan plan --batch REQUESTS.jsonl [--out plans.jsonl]
    ffplan feasibility REQUEST.json [--out report.json]
    ffplan example A|B|C [--out plan.json] [--figures DIR] [--format png|svg]

Requests are the JSON bodies of ``POST /v1/plan`` and ``POST /v1/feasibility`` (``-`` reads standard
input) and take the same road as they do through the service: the request models, then
:mod:`app.mapping`. The answer is a one-screen summary on standard output; ``--out`` writes the full
JSON answer. Exit status: 0 success, 1 a valid request the planner refuses (the reason on standard
error), 2 bad input (unreadable file, invalid or too deeply nested JSON, a field out of range, an
unreachable pose; the message on standard error), 3 an internal error of ffplan (one line, no traceback).
The batch mode lives in :mod:`app.cli_batch`, the summaries in :mod:`app.cli_summaries`, the shared
reading and exit statuses in :mod:`app.cli_io`.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

from app.cli_io import (
    EXIT_BAD_INPUT,
    EXIT_INTERNAL,
    EXIT_OK,
    EXIT_REFUSED,
    INPUT_CODES,
    BadInput,
    exit_for,
    load_json,
    parse,
    problem_text,
    read_text,
    write_json,
    writing,
)
from app.cli_summaries import feasibility_summary, plan_summary
from atlas.cli import add_atlas_parser

if TYPE_CHECKING:
    from figures import ImageFormat
    from schemas import PlanRequest

# The solver, the schemas and matplotlib are imported by the commands that use them, so that
# ``ffplan --help`` and argument errors answer at once.

__all__ = [
    "COMMANDS",
    "EXAMPLE_NAMES",
    "EXIT_BAD_INPUT",
    "EXIT_INTERNAL",
    "EXIT_OK",
    "EXIT_REFUSED",
    "Register",
    "build_parser",
    "main",
]

#: The paper's examples ``ffplan example`` runs.
EXAMPLE_NAMES = ("A", "B", "C")

#: Adds one sub-command to the ``ffplan`` sub-parsers (its parser's ``func`` default runs it).
Register = Callable[["argparse._SubParsersAction[argparse.ArgumentParser]"], None]


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors reported as ``ffplan: error: ...`` and exit status 2 (its default)."""

    def error(self, message: str) -> NoReturn:
        self.print_usage(sys.stderr)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


# ---------------------------------------------------------------- commands


def _run_plan(request: PlanRequest, out: Path | None, figures_dir: Path | None, fmt: ImageFormat) -> int:
    from app import drawing, mapping
    from app.errors import ApiProblem

    try:
        plan = mapping.plan(request)
    except ApiProblem as problem:
        sys.stderr.write(f"ffplan: {problem.code}: {problem_text(problem)}\n")
        if figures_dir is not None and problem.code not in INPUT_CODES:
            # The feasibility map of a refused request still shows why.
            solved = drawing.solve(request)
            with writing("--figures", figures_dir):
                written = drawing.write_figures(solved, figures_dir, fmt)
            for path in written:
                sys.stderr.write(f"ffplan: wrote {path}\n")
        return exit_for(problem)
    sys.stdout.write(plan_summary(request, plan))
    if out is not None:
        write_json(out, plan)
        sys.stdout.write(f"{'plan'.ljust(11)}  written to {out}\n")
    if figures_dir is not None:
        solved = drawing.solve(request)
        with writing("--figures", figures_dir):
            paths = drawing.write_figures(solved, figures_dir, fmt)
        sys.stdout.write(f"{'figures'.ljust(11)}  {', '.join(str(p) for p in paths)}\n")
    return EXIT_OK


def cmd_plan(args: argparse.Namespace) -> int:
    """``ffplan plan``."""
    from figures import ImageFormat
    from schemas import PlanRequest

    if args.batch:
        if args.figures is not None:
            raise BadInput("--figures draws one plan; it cannot be combined with --batch")
        from app.cli_batch import run_batch

        return run_batch(args.request, args.out)
    request = parse(PlanRequest, read_text(args.request), args.request)
    return _run_plan(request, args.out, args.figures, ImageFormat(args.format))


#: Fields of a plan request that a feasibility request does not have (and the plan-only limits).
_PLAN_ONLY = {"duration_s", "objective", "b4", "method", "samples", "u_degree", "w_extra", "refine"}
_PLAN_ONLY_LIMITS = {"torque_nm", "joint_rate_deg_s"}


def _is_plan_request(text: str, where: str) -> bool:
    value = load_json(text, where)
    if not isinstance(value, dict):
        return False
    limits = value.get("limits")
    return bool(_PLAN_ONLY & value.keys()) or (
        isinstance(limits, dict) and bool(_PLAN_ONLY_LIMITS & limits.keys())
    )


def cmd_feasibility(args: argparse.Namespace) -> int:
    """``ffplan feasibility``."""
    from app import mapping
    from app.errors import ApiProblem
    from schemas import FeasibilityRequest, PlanRequest, RangeLimitsSpec

    text = read_text(args.request)
    if _is_plan_request(text, args.request):
        plan = parse(PlanRequest, text, args.request)
        limits = plan.limits
        request = FeasibilityRequest(
            system=plan.system,
            start=plan.start,
            goal=plan.goal,
            allow_cycles=plan.allow_cycles,
            max_sweep_deg=plan.max_sweep_deg,
            attitude=plan.attitude,
            limits=RangeLimitsSpec(
                q1_deg=limits.q1_deg, q2_deg=limits.q2_deg, keep_out_radius_m=limits.keep_out_radius_m
            ),
        )
    else:
        request = parse(FeasibilityRequest, text, args.request)
    try:
        report = mapping.feasibility(request)
    except ApiProblem as problem:
        sys.stderr.write(f"ffplan: {problem.code}: {problem_text(problem)}\n")
        return exit_for(problem)
    sys.stdout.write(feasibility_summary(report))
    if args.out is not None:
        write_json(args.out, report)
        sys.stdout.write(f"report written to {args.out}\n")
    return EXIT_OK


def cmd_example(args: argparse.Namespace) -> int:
    """``ffplan example``."""
    from figures import ImageFormat
    from schemas import PlanRequest
    from schemas.examples import PLAN_EXAMPLES

    name = args.name.upper()
    example = PLAN_EXAMPLES[name]
    sys.stdout.write(f"example {name}: {example['summary']}\n")
    if example.get("description"):
        sys.stdout.write(f"{example['description']}\n")
    sys.stdout.write("\n")
    request = PlanRequest.model_validate(example["value"])
    return _run_plan(request, args.out, args.figures, ImageFormat(args.format))


def cmd_serve(args: argparse.Namespace) -> int:
    """``ffplan serve``: the HTTP service and its page, until interrupted."""
    import uvicorn

    from app.settings import Settings

    settings = Settings()
    uvicorn.run(
        "app.main:app",
        host=args.host if args.host is not None else settings.host,
        port=args.port if args.port is not None else settings.port,
        log_level=settings.log_level,
        server_header=False,
    )
    return EXIT_OK


def _add_figure_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--figures",
        type=Path,
        metavar="DIR",
        help="write the snapshots, trajectory, torques and feasibility figures to DIR",
    )
    p.add_argument("--format", choices=["png", "svg"], default="png", help="figure format (default: png)")


def _port(text: str) -> int:
    """``--port``'s value: an integer from 0 (any free port) to 65535, as FFPLAN_PORT."""
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if not 0 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"{port} is not a TCP port: give 0 to 65535")
    return port


def _register_serve(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    serve = sub.add_parser(
        "serve", help="run the HTTP service and the web page", description=cmd_serve.__doc__
    )
    serve.add_argument("--host", help="interface to listen on (default: FFPLAN_HOST or 127.0.0.1)")
    serve.add_argument("--port", type=_port, help="TCP port, 0 to 65535 (default: FFPLAN_PORT or 8000)")
    serve.set_defaults(func=cmd_serve)


def _register_plan(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    plan = sub.add_parser(
        "plan",
        help="plan a request (the JSON body of POST /v1/plan)",
        description="Plan REQUEST (a JSON file, - for standard input) and print a summary. With --batch, "
        "REQUEST is JSON Lines (one request per line): each is planned, with progress on standard error, "
        "and gets its answer line whatever the other lines do; --out is written as the answers come.",
    )
    plan.add_argument(
        "request", metavar="REQUEST", help="request file (JSON; JSON Lines with --batch; - for stdin)"
    )
    plan.add_argument(
        "--out", type=Path, metavar="FILE", help="write the full answer (JSON; JSON Lines with --batch)"
    )
    plan.add_argument("--batch", action="store_true", help="REQUEST holds one request per line")
    _add_figure_options(plan)
    plan.set_defaults(func=cmd_plan)


def _register_feasibility(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    feas = sub.add_parser(
        "feasibility",
        help="bounds and verdict for a request (the JSON body of POST /v1/feasibility)",
        description="Check REQUEST: the bounds on the base rotation, what one smooth step reaches and a "
        "verdict. A plan request works too (it is validated whole; its system, start and goal are checked).",
    )
    feas.add_argument("request", metavar="REQUEST", help="request file (JSON; - for standard input)")
    feas.add_argument("--out", type=Path, metavar="FILE", help="write the full report (JSON)")
    feas.set_defaults(func=cmd_feasibility)


def _register_example(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    example = sub.add_parser(
        "example",
        help="plan one of the paper's examples A, B, C",
        description="Plan the seed paper's example A (new configuration), B (new end-point position) or C "
        "(largest base rotation, q2 held at 0) on the Table 1 system in 10 s.",
    )
    example.add_argument("name", metavar="NAME", type=str.upper, choices=EXAMPLE_NAMES, help="A, B or C")
    example.add_argument("--out", type=Path, metavar="FILE", help="write the full answer (JSON)")
    _add_figure_options(example)
    example.set_defaults(func=cmd_example)


#: The sub-commands, in the order ``ffplan --help`` lists them. Another package's command (e.g. ``atlas``)
#: is one more registrar here: a function adding its parser, whose ``func`` default runs it.
COMMANDS: tuple[Register, ...] = (
    _register_serve,
    _register_plan,
    _register_feasibility,
    _register_example,
    add_atlas_parser,
)


def build_parser() -> argparse.ArgumentParser:
    """The ``ffplan`` argument parser, with ``--help`` for every command."""
    parser = _Parser(
        prog="ffplan",
        description="Smooth motion planning for a planar free-floating space robot (base + two-link arm).",
        epilog="Exit status: 0 success, 1 the planner refuses a valid request, 2 bad input, 3 an internal "
        "error of ffplan.",
    )
    sub: argparse._SubParsersAction[argparse.ArgumentParser] = parser.add_subparsers(
        dest="command", required=True, metavar="COMMAND", parser_class=_Parser
    )
    for register in COMMANDS:
        register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``ffplan`` with ``argv`` (default: the command line); returns the exit status."""
    args = build_parser().parse_args(argv)
    from app.errors import ApiProblem

    try:
        status: int = args.func(args)
    except BadInput as error:
        sys.stderr.write(f"ffplan: error: {error}\n")
        return EXIT_BAD_INPUT
    except ApiProblem as problem:  # input the solver refused while drawing figures
        sys.stderr.write(f"ffplan: {problem.code}: {problem_text(problem)}\n")
        return exit_for(problem)
    except KeyboardInterrupt:
        sys.stderr.write("ffplan: interrupted\n")
        return 130
    except Exception as error:  # a bug in ffplan: one line, not a traceback
        sys.stderr.write(f"ffplan: internal error: {type(error).__name__}: {error}\n")
        return EXIT_INTERNAL
    return status


if __name__ == "__main__":
    sys.exit(main())
