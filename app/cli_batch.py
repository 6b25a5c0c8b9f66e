"""``ffplan plan --batch``: one plan request per line, one answer per line, whatever the other lines do.

Every non-empty line gets its answer line, in order: a plan, a refusal, bad input, or (for a failure of
ffplan itself) an internal error; ``--out`` is written line by line as the answers come, so a batch
cut short keeps the answers it has. Every ``--out`` record has ``line`` and a string ``status``:
``ok`` (the plan's fields follow), ``refused`` or ``bad_input`` (``code`` and, for problems the
planner reports, the whole ``problem``), or ``error`` (``code`` internal_error and ``detail``).
Standard input (``-``) is read line by line, so requests can be streamed in.
"""

from __future__ import annotations

import json
import math
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any, TextIO

from app.cli_io import (
    EXIT_BAD_INPUT,
    EXIT_INTERNAL,
    EXIT_OK,
    EXIT_REFUSED,
    BadInput,
    exit_for,
    parse,
    problem_text,
    read_text,
    writing,
)
from app.cli_summaries import deg

__all__ = ["answer_line", "run_batch"]

_HEADER = f"{'line':>5}  {'status':<24} {'method':<12} {'b4':>10} {'θ0_fin':>10} {'|τ1|':>9} {'|τ2|':>9}\n"


def _progress(stream: TextIO, done: int, total: int | None, started: float, last: str) -> None:
    elapsed = time.monotonic() - started
    if total is None:  # streamed from standard input: the count is not known
        line = f"plan {done}, {elapsed:.1f} s: {last}"
    else:
        pct = 100.0 * done / total if total else 100.0
        eta = elapsed / done * (total - done) if done else math.nan
        eta_text = f", ~{eta:.0f} s left" if done < total and math.isfinite(eta) else ""
        line = f"plan {done}/{total} ({pct:.0f}%), {elapsed:.1f} s{eta_text}: {last}"
    if stream.isatty():
        stream.write(f"\r\x1b[K{line}" + ("\n" if done == total else ""))
    else:
        stream.write(line + "\n")
    stream.flush()


def answer_line(number: int, line: str, where: str) -> tuple[dict[str, Any], str, int]:
    """Plan one batch line: its ``--out`` record, its summary row and its exit status. Never raises
    (but for KeyboardInterrupt): a failure of any kind is that line's answer."""
    from app import mapping
    from app.errors import ApiProblem
    from schemas import PlanRequest

    try:
        request = parse(PlanRequest, line, where)
        plan = mapping.plan(request)
    except BadInput as error:
        sys.stderr.write(f"ffplan: {error}\n")
        record = {"line": number, "status": "bad_input", "code": "validation_error", "detail": str(error)}
        return record, f"{number:>5}  bad_input\n", EXIT_BAD_INPUT
    except ApiProblem as problem:
        sys.stderr.write(f"ffplan: {where}: {problem.code}: {problem_text(problem)}\n")
        status = exit_for(problem)
        record = {
            "line": number,
            "status": "bad_input" if status == EXIT_BAD_INPUT else "refused",
            "code": problem.code,
            "problem": problem.to_model(None).model_dump(mode="json", exclude_none=True),
        }
        return record, f"{number:>5}  {problem.code}\n", status
    except Exception as error:  # a bug: this line's answer, not the end of the batch
        detail = f"{type(error).__name__}: {error}"
        sys.stderr.write(f"ffplan: {where}: internal error: {detail}\n")
        record = {"line": number, "status": "error", "code": "internal_error", "detail": detail}
        return record, f"{number:>5}  internal_error\n", EXIT_INTERNAL
    b4 = f"{plan.b4:.4g}" if plan.b4 is not None else "–"
    row = (
        f"{number:>5}  {'ok':<24} {plan.method:<12} {b4:>10} {deg(plan.theta0_final_deg, 2):>10} "
        f"{plan.peak_torque_nm[0]:>9.4g} {plan.peak_torque_nm[1]:>9.4g}\n"
    )
    return {"line": number, **plan.model_dump(mode="json")}, row, EXIT_OK


def _lines(source: str) -> tuple[Iterator[tuple[int, str]], int | None]:
    """The numbered non-empty lines of ``source`` and their count (None for standard input, read lazily)."""
    if source == "-":
        stream = ((n, line) for n, line in enumerate(sys.stdin, start=1) if line.strip())
        return stream, None
    lines = [(n, line) for n, line in enumerate(read_text(source).splitlines(), start=1) if line.strip()]
    if not lines:
        raise BadInput(f"{source}: no requests (one JSON request per line is expected)")
    return iter(lines), len(lines)


_SEVERITY = (EXIT_OK, EXIT_REFUSED, EXIT_BAD_INPUT, EXIT_INTERNAL)


def run_batch(source: str, out: Path | None) -> int:
    """Plan every line of a JSON Lines file; one summary row each, progress on standard error.

    Exit status: the worst over the lines (internal error 3, bad input 2, refused 1, else 0).
    """
    lines, total = _lines(source)
    sink: TextIO | None = None
    if out is not None:
        with writing("--out", out):
            out.parent.mkdir(parents=True, exist_ok=True)
            sink = out.open("w", encoding="utf-8")
    status = EXIT_OK
    done = ok = 0
    started = time.monotonic()
    sys.stdout.write(_HEADER)
    try:
        for number, line in lines:
            record, row, line_status = answer_line(number, line, f"{source}:{number}")
            done += 1
            ok += record["status"] == "ok"
            status = max(status, line_status, key=_SEVERITY.index)
            if sink is not None:
                sink.write(json.dumps(record) + "\n")
                sink.flush()
            sys.stdout.write(row)
            sys.stdout.flush()
            _progress(sys.stderr, done, total, started, record.get("code", record["status"]))
    finally:
        if sink is not None:
            sink.close()
    if done == 0:
        raise BadInput(f"{source}: no requests (one JSON request per line is expected)")
    sys.stdout.write(f"{ok} of {done} planned in {time.monotonic() - started:.2f} s\n")
    if out is not None:
        sys.stdout.write(f"answers written to {out}\n")
    return status
