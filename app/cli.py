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
error), 2 bad input (unreadable file, invalid JSON, a field out of range, an unreachable pose; the
message on standard error).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn, TextIO, TypeVar

from pydantic import BaseModel, ValidationError

if TYPE_CHECKING:
    from app.errors import ApiProblem
    from figures import ImageFormat
    from schemas import FeasibilityResponse, PlanRequest, PlanResponse

# The solver, the schemas and matplotlib are imported by the commands that use them, so that
# ``ffplan --help`` and argument errors answer at once.

__all__ = ["EXAMPLE_NAMES", "EXIT_BAD_INPUT", "EXIT_OK", "EXIT_REFUSED", "build_parser", "main"]

EXIT_OK = 0
EXIT_REFUSED = 1
EXIT_BAD_INPUT = 2

#: The paper's examples ``ffplan example`` runs.
EXAMPLE_NAMES = ("A", "B", "C")

#: Problem codes that mean the input itself is wrong (exit 2); other refusals exit 1.
_INPUT_CODES = {"validation_error", "unreachable_pose"}


M = TypeVar("M", bound=BaseModel)


class BadInput(Exception):
    """Input the CLI cannot use; its message goes to standard error and the exit status is 2."""


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors reported as ``ffplan: error: ...`` and exit status 2 (its default)."""

    def error(self, message: str) -> NoReturn:
        self.print_usage(sys.stderr)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


# ---------------------------------------------------------------- reading requests


def _read_text(path: str) -> str:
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


def _problem_text(problem: ApiProblem) -> str:
    if problem.errors:
        return "; ".join(f"{e.field}: {e.message}" for e in problem.errors)
    return problem.detail


def _parse(model: type[M], text: str, where: str) -> M:
    """``text`` validated as ``model``; every invalid field named, as the service names them."""
    from app.errors import validation_problem

    try:
        json.loads(text)
    except ValueError as error:
        raise BadInput(f"{where}: not valid JSON: {error}") from None
    try:
        return model.model_validate_json(text)
    except ValidationError as error:
        problem = validation_problem(error.errors(include_url=False))
        raise BadInput(f"{where}: {_problem_text(problem)}") from None


# ---------------------------------------------------------------- summaries


def _deg(value: float | None, digits: int = 3) -> str:
    if value is None:
        return "–"
    text = f"{value:.{digits}f}"
    if text.startswith("-") and float(text) == 0.0:
        text = text[1:]
    return f"{text}°"


def _span(pair: Sequence[float] | None, digits: int = 2) -> str:
    return f"[{_deg(pair[0], digits)}, {_deg(pair[1], digits)}]" if pair else "–"


def _rows(rows: Sequence[tuple[str, str]]) -> str:
    width = max(len(k) for k, _ in rows)
    return "".join(f"{k.ljust(width)}  {v}\n" for k, v in rows)


def plan_summary(request: PlanRequest, plan: PlanResponse) -> str:
    """The one-screen summary of a plan: method, b4, θ0_fin, peaks, certificate, solver."""
    theta0_in = plan.trajectory.theta0_deg[0]
    delta = plan.theta0_final_deg - theta0_in
    tau, rate = plan.peak_torque_nm, plan.peak_joint_rate_deg_s
    cert = plan.certificate
    exact = " (exact)" if cert.exact else ""
    steps = " → ".join(f"{s.kind} {s.duration_s:.3g} s" for s in plan.segments)
    s = plan.solver
    return _rows(
        [
            ("status", plan.status),
            ("method", plan.method),
            ("objective", request.objective.value),
            ("steps", steps),
            ("duration", f"{plan.duration_s:.6g} s"),
            ("b4", f"{plan.b4:.6g}" if plan.b4 is not None else "– (three-step plan)"),
            ("θ0_fin", f"{_deg(plan.theta0_final_deg)}  (θ0_in {_deg(theta0_in)}, Δθ0 {_deg(delta)})"),
            ("bounds Δθ0", f"tight {_span(plan.bounds_deg.tight)}, paper {_span(plan.bounds_deg.paper)}"),
            ("peak torque", f"|τ1| = {tau[0]:.4g} N m, |τ2| = {tau[1]:.4g} N m"),
            ("peak rate", f"|q̇1| = {rate[0]:.4g} deg/s, |q̇2| = {rate[1]:.4g} deg/s"),
            ("certificate", f"cos q2 ∈ [{cert.x_min:.6g}, {cert.x_max:.6g}]{exact}: |x| <= 1 holds"),
            ("solver", f"{s.name} ({s.status}), {s.iterations} iterations, {s.solve_time_ms:.3g} ms"),
        ]
    )


def feasibility_summary(report: FeasibilityResponse) -> str:
    """The one-screen summary of a feasibility report: verdict, bounds and what one step reaches."""
    single = report.single_step
    bounds = report.bounds_deg
    delta = report.delta_theta0_deg
    b4 = f"[{single.b4_range[0]:.6g}, {single.b4_range[1]:.6g}]" if single.b4_range else "–"
    return _rows(
        [
            ("verdict", report.verdict),
            ("reason", report.reason),
            ("Δθ0 requested", _deg(delta) if delta is not None else "free"),
            ("within bounds", "yes" if report.within_bounds else "no"),
            ("tight bounds", _span(bounds.tight) if bounds else "–"),
            ("paper bounds", _span(bounds.paper) if bounds else "–"),
            ("Δθ1, Δq2", f"{_deg(report.delta_theta1_deg)}, {_deg(report.delta_q2_deg)}"),
            ("one step θ0_fin", _span(single.theta0_final_range_deg)),
            ("feasible b4", b4),
            ("three steps", "feasible" if report.three_step.feasible else "not feasible"),
        ]
    )


# ---------------------------------------------------------------- commands


def _write_json(path: Path, model: BaseModel) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(model.model_dump_json(indent=2) + "\n", encoding="utf-8")


def _exit_for(problem: ApiProblem) -> int:
    return EXIT_BAD_INPUT if problem.code in _INPUT_CODES else EXIT_REFUSED


def _run_plan(request: PlanRequest, out: Path | None, figures_dir: Path | None, fmt: ImageFormat) -> int:
    from app import drawing, mapping
    from app.errors import ApiProblem

    try:
        plan = mapping.plan(request)
    except ApiProblem as problem:
        sys.stderr.write(f"ffplan: {problem.code}: {_problem_text(problem)}\n")
        if figures_dir is not None and problem.code not in _INPUT_CODES:
            # The feasibility map of a refused request still shows why.
            solved = drawing.solve(request)
            for path in drawing.write_figures(solved, figures_dir, fmt):
                sys.stderr.write(f"ffplan: wrote {path}\n")
        return _exit_for(problem)
    sys.stdout.write(plan_summary(request, plan))
    if out is not None:
        _write_json(out, plan)
        sys.stdout.write(f"{'plan'.ljust(11)}  written to {out}\n")
    if figures_dir is not None:
        paths = drawing.write_figures(drawing.solve(request), figures_dir, fmt)
        sys.stdout.write(f"{'figures'.ljust(11)}  {', '.join(str(p) for p in paths)}\n")
    return EXIT_OK


def _progress(stream: TextIO, done: int, total: int, started: float, last: str) -> None:
    elapsed = time.monotonic() - started
    pct = 100.0 * done / total if total else 100.0
    eta = elapsed / done * (total - done) if done else math.nan
    eta_text = f", ~{eta:.0f} s left" if done < total and math.isfinite(eta) else ""
    line = f"plan {done}/{total} ({pct:.0f}%), {elapsed:.1f} s{eta_text}: {last}"
    if stream.isatty():
        stream.write(f"\r\x1b[K{line}" + ("\n" if done == total else ""))
    else:
        stream.write(line + "\n")
    stream.flush()


def _run_batch(source: str, out: Path | None) -> int:
    """Plan every line of a JSON Lines file; one summary line each, progress on standard error."""
    from app import mapping
    from app.errors import ApiProblem
    from schemas import PlanRequest

    lines = [(n, line) for n, line in enumerate(_read_text(source).splitlines(), start=1) if line.strip()]
    if not lines:
        raise BadInput(f"{source}: no requests (one JSON request per line is expected)")
    answers: list[dict[str, Any]] = []
    bad = refused = False
    started = time.monotonic()
    sys.stdout.write(
        f"{'line':>5}  {'status':<24} {'method':<12} {'b4':>10} {'θ0_fin':>10} {'|τ1|':>9} {'|τ2|':>9}\n"
    )
    for done, (number, line) in enumerate(lines, start=1):
        where = f"{source}:{number}"
        try:
            request = _parse(PlanRequest, line, where)
            plan = mapping.plan(request)
        except BadInput as error:
            answers.append({"line": number, "status": "bad_input", "detail": str(error)})
            sys.stderr.write(f"ffplan: {error}\n")
            bad = True
            label = "bad_input"
            sys.stdout.write(f"{number:>5}  {label}\n")
        except ApiProblem as problem:
            answers.append(
                {"line": number, **problem.to_model(None).model_dump(mode="json", exclude_none=True)}
            )
            sys.stderr.write(f"ffplan: {where}: {problem.code}: {_problem_text(problem)}\n")
            bad = bad or _exit_for(problem) == EXIT_BAD_INPUT
            refused = refused or _exit_for(problem) == EXIT_REFUSED
            label = problem.code
            sys.stdout.write(f"{number:>5}  {label}\n")
        else:
            answers.append({"line": number, **plan.model_dump(mode="json")})
            label = "ok"
            b4 = f"{plan.b4:.4g}" if plan.b4 is not None else "–"
            sys.stdout.write(
                f"{number:>5}  {'ok':<24} {plan.method:<12} {b4:>10} {_deg(plan.theta0_final_deg, 2):>10} "
                f"{plan.peak_torque_nm[0]:>9.4g} {plan.peak_torque_nm[1]:>9.4g}\n"
            )
        sys.stdout.flush()
        _progress(sys.stderr, done, len(lines), started, label)
    ok = sum(1 for a in answers if a.get("status") == "ok")
    sys.stdout.write(f"{ok} of {len(lines)} planned in {time.monotonic() - started:.2f} s\n")
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text("".join(json.dumps(a) + "\n" for a in answers), encoding="utf-8")
        sys.stdout.write(f"answers written to {out}\n")
    return EXIT_BAD_INPUT if bad else EXIT_REFUSED if refused else EXIT_OK


def cmd_plan(args: argparse.Namespace) -> int:
    """``ffplan plan``."""
    from figures import ImageFormat
    from schemas import PlanRequest

    if args.batch:
        if args.figures is not None:
            raise BadInput("--figures draws one plan; it cannot be combined with --batch")
        return _run_batch(args.request, args.out)
    request = _parse(PlanRequest, _read_text(args.request), args.request)
    return _run_plan(request, args.out, args.figures, ImageFormat(args.format))


#: Fields of a plan request that a feasibility request does not have.
_PLAN_ONLY = {"duration_s", "objective", "b4", "method", "limits", "samples"}


def _is_plan_request(text: str) -> bool:
    try:
        value = json.loads(text)
    except ValueError:
        return False
    return isinstance(value, dict) and bool(_PLAN_ONLY & value.keys())


def cmd_feasibility(args: argparse.Namespace) -> int:
    """``ffplan feasibility``."""
    from app import mapping
    from app.errors import ApiProblem
    from schemas import FeasibilityRequest, PlanRequest

    text = _read_text(args.request)
    if _is_plan_request(text):
        plan = _parse(PlanRequest, text, args.request)
        request = FeasibilityRequest(system=plan.system, start=plan.start, goal=plan.goal)
    else:
        request = _parse(FeasibilityRequest, text, args.request)
    try:
        report = mapping.feasibility(request)
    except ApiProblem as problem:
        sys.stderr.write(f"ffplan: {problem.code}: {_problem_text(problem)}\n")
        return _exit_for(problem)
    sys.stdout.write(feasibility_summary(report))
    if args.out is not None:
        _write_json(args.out, report)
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


def build_parser() -> argparse.ArgumentParser:
    """The ``ffplan`` argument parser, with ``--help`` for every command."""
    parser = _Parser(
        prog="ffplan",
        description="Smooth motion planning for a planar free-floating space robot (base + two-link arm).",
        epilog="Exit status: 0 success, 1 the planner refuses a valid request, 2 bad input.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=_Parser)

    serve = sub.add_parser(
        "serve", help="run the HTTP service and the web page", description=cmd_serve.__doc__
    )
    serve.add_argument("--host", help="interface to listen on (default: FFPLAN_HOST or 127.0.0.1)")
    serve.add_argument("--port", type=int, help="TCP port (default: FFPLAN_PORT or 8000)")
    serve.set_defaults(func=cmd_serve)

    def add_figure_options(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--figures",
            type=Path,
            metavar="DIR",
            help="write the snapshots, trajectory, torques and feasibility figures to DIR",
        )
        p.add_argument("--format", choices=["png", "svg"], default="png", help="figure format (default: png)")

    plan = sub.add_parser(
        "plan",
        help="plan a request (the JSON body of POST /v1/plan)",
        description="Plan REQUEST (a JSON file, - for standard input) and print a summary. With --batch, "
        "REQUEST is JSON Lines (one request per line): each is planned, with progress on standard error.",
    )
    plan.add_argument(
        "request", metavar="REQUEST", help="request file (JSON; JSON Lines with --batch; - for stdin)"
    )
    plan.add_argument(
        "--out", type=Path, metavar="FILE", help="write the full answer (JSON; JSON Lines with --batch)"
    )
    plan.add_argument("--batch", action="store_true", help="REQUEST holds one request per line")
    add_figure_options(plan)
    plan.set_defaults(func=cmd_plan)

    feas = sub.add_parser(
        "feasibility",
        help="bounds and verdict for a request (the JSON body of POST /v1/feasibility)",
        description="Check REQUEST: the bounds on the base rotation, what one smooth step reaches and a "
        "verdict. A plan request works too (it is validated whole; its system, start and goal are checked).",
    )
    feas.add_argument("request", metavar="REQUEST", help="request file (JSON; - for standard input)")
    feas.add_argument("--out", type=Path, metavar="FILE", help="write the full report (JSON)")
    feas.set_defaults(func=cmd_feasibility)

    example = sub.add_parser(
        "example",
        help="plan one of the paper's examples A, B, C",
        description="Plan the seed paper's example A (new configuration), B (new end-point position) or C "
        "(largest base rotation, q2 held at 0) on the Table 1 system in 10 s.",
    )
    example.add_argument("name", metavar="NAME", type=str.upper, choices=EXAMPLE_NAMES, help="A, B or C")
    example.add_argument("--out", type=Path, metavar="FILE", help="write the full answer (JSON)")
    add_figure_options(example)
    example.set_defaults(func=cmd_example)
    from atlas.cli import add_atlas_parser  # ffplan atlas: its own package (Dask, Parquet)

    add_atlas_parser(sub)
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
        sys.stderr.write(f"ffplan: {problem.code}: {_problem_text(problem)}\n")
        return _exit_for(problem)
    except KeyboardInterrupt:
        sys.stderr.write("ffplan: interrupted\n")
        return 130
    return status


if __name__ == "__main__":
    sys.exit(main())
