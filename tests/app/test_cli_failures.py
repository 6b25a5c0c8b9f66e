"""The CLI on hostile input (issue 11, item 5): a message and the documented exit status, never a
traceback; in a batch, every line gets its answer line, in order, and ``--out`` grows as they come.

Run through the installed ``ffplan`` command, as a user runs it.
"""

from __future__ import annotations

import json
import subprocess
import time
from pathlib import Path
from typing import Any

import pytest

import solver
from app.cli import main
from schemas import PlanResponse
from schemas.examples import PLAN_EXAMPLES
from tests.app.test_cli import FFPLAN, ffplan

A_BODY: dict[str, Any] = PLAN_EXAMPLES["A"]["value"]
#: Nested 10 000 deep: Python's json module raises RecursionError on it.
DEEP = "[" * 10_000 + "]" * 10_000
#: Issue 11, item 1: torque limits that overflowed min_time's arithmetic (OverflowError, a 500).
TINY_TORQUE = {
    **{k: v for k, v in A_BODY.items() if k != "b4"},
    "objective": "min_time",
    "limits": {"torque_nm": [1e-160, 1e-160]},
}
FAR = {**A_BODY, "goal": {**A_BODY["goal"], "theta0_deg": 120.0}}


def test_deeply_nested_json_exits_2_with_a_message(tmp_path: Path) -> None:
    path = tmp_path / "deep.json"
    path.write_text(DEEP, encoding="utf-8")
    for command in ("plan", "feasibility"):
        run = ffplan(command, str(path))
        assert run.returncode == 2, (command, run.stderr[-2000:])
        assert "nested too deeply" in run.stderr and "Traceback" not in run.stderr


def test_tiny_torque_limits_exit_2_naming_the_field(tmp_path: Path) -> None:
    path = tmp_path / "tiny.json"
    path.write_text(json.dumps(TINY_TORQUE), encoding="utf-8")
    run = ffplan("plan", str(path))
    assert run.returncode == 2, run.stderr[-2000:]
    assert "limits.torque_nm[0]" in run.stderr and "Traceback" not in run.stderr


def test_batch_answers_every_line_whatever_the_others_do(tmp_path: Path) -> None:
    """Good, deep, tiny torque, far, broken JSON, good: six answer lines in order, statuses strings."""
    lines = [
        json.dumps(A_BODY),
        DEEP,
        json.dumps(TINY_TORQUE),
        json.dumps(FAR),
        "{broken",
        json.dumps(A_BODY),
    ]
    source = tmp_path / "mixed.jsonl"
    source.write_text("\n".join(lines) + "\n", encoding="utf-8")
    out = tmp_path / "answers.jsonl"
    run = ffplan("plan", "--batch", str(source), "--out", str(out))
    assert run.returncode == 2, run.stderr[-2000:]
    assert "Traceback" not in run.stderr
    assert "2 of 6 planned" in run.stdout
    answers = [json.loads(line) for line in out.read_text(encoding="utf-8").splitlines()]
    assert [a["line"] for a in answers] == [1, 2, 3, 4, 5, 6]
    assert all(isinstance(a["status"], str) for a in answers)
    assert [(a["status"], a.get("code")) for a in answers] == [
        ("ok", None),
        ("bad_input", "validation_error"),
        ("bad_input", "validation_error"),
        ("refused", "outside_physical_bounds"),
        ("bad_input", "validation_error"),
        ("ok", None),
    ]
    assert "nested too deeply" in answers[1]["detail"]
    assert "limits.torque_nm[0]" in answers[2]["detail"]
    PlanResponse.model_validate({k: v for k, v in answers[5].items() if k != "line"})


def _wait_for_lines(path: Path, count: int, process: subprocess.Popen[str], timeout_s: float) -> list[str]:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        lines = path.read_text(encoding="utf-8").splitlines() if path.exists() else []
        if len(lines) >= count:
            return lines
        assert process.poll() is None, "ffplan exited early"
        time.sleep(0.05)
    raise AssertionError(f"{path} did not reach {count} lines")


def test_batch_writes_out_as_the_answers_come(tmp_path: Path) -> None:
    """Streaming requests on standard input: the first answer is in --out while ffplan still waits for
    the second request."""
    out = tmp_path / "stream.jsonl"
    process = subprocess.Popen(
        [str(FFPLAN), "plan", "--batch", "-", "--out", str(out)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert process.stdin is not None
        process.stdin.write(json.dumps(A_BODY) + "\n")
        process.stdin.flush()
        first = _wait_for_lines(out, 1, process, 120.0)
        assert json.loads(first[0])["status"] == "ok"
        assert process.poll() is None  # still waiting for more lines
        process.stdin.write(json.dumps(FAR) + "\n")
        stdout, stderr = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 1, stderr
    answers = [json.loads(line) for line in out.read_text(encoding="utf-8").splitlines()]
    assert [(a["line"], a["status"]) for a in answers] == [(1, "ok"), (2, "refused")]
    assert "1 of 2 planned" in stdout


def test_a_bug_is_one_line_and_exit_3(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """An unexpected exception (here a patched solver failing on one sample count) ends a single plan
    with exit 3 and one line; in a batch it is that line's answer and the other lines still plan.
    (In process, through app.cli.main, the console script's entry point, so that the solver can be
    patched.)"""
    original = solver.plan

    def flaky(*args: Any, **kwargs: Any) -> solver.PlanResult:
        """solver.plan, failing for 7 samples."""
        if kwargs.get("samples") == 7:
            raise ZeroDivisionError("a bug")
        return original(*args, **kwargs)

    monkeypatch.setattr(solver, "plan", flaky)
    single = tmp_path / "seven.json"
    single.write_text(json.dumps({**A_BODY, "samples": 7}), encoding="utf-8")
    assert main(["plan", str(single)]) == 3
    err = capsys.readouterr().err
    assert "internal error: ZeroDivisionError: a bug" in err and "Traceback" not in err
    batch = tmp_path / "batch.jsonl"
    batch.write_text(f"{json.dumps({**A_BODY, 'samples': 7})}\n{json.dumps(A_BODY)}\n", encoding="utf-8")
    out = tmp_path / "answers.jsonl"
    assert main(["plan", "--batch", str(batch), "--out", str(out)]) == 3
    answers = [json.loads(line) for line in out.read_text(encoding="utf-8").splitlines()]
    assert [(a["status"], a.get("code")) for a in answers] == [("error", "internal_error"), ("ok", None)]


# fuzzing (qa): an output path that cannot be written, or a port no socket has, is a bad flag (exit 2,
# the flag named), not an internal error (exit 3 with an OSError's text) nor a server on another port


def _bad_flag(argv: list[str], flag: str, capsys: pytest.CaptureFixture[str]) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert flag in err and "internal error" not in err and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("command", ["plan", "feasibility", "batch"])
def test_an_out_path_that_cannot_be_written_exits_2(
    command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    request = tmp_path / "a.json"
    request.write_text(json.dumps(A_BODY), encoding="utf-8")
    args = ["plan", "--batch"] if command == "batch" else [command]
    for out in (tmp_path, request / "inside-a-file.json"):  # a directory; a folder that is a file
        err = _bad_flag([*args, str(request), "--out", str(out)], "--out", capsys)
        assert str(out) in err


def test_a_figures_folder_that_cannot_be_made_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    request = tmp_path / "a.json"
    request.write_text(json.dumps(A_BODY), encoding="utf-8")
    _bad_flag(["plan", str(request), "--figures", str(request)], "--figures", capsys)


@pytest.mark.parametrize("port", ["-1", "65536", "99999"])
def test_a_port_out_of_range_exits_2(port: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        main(["serve", "--port", port])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert "--port" in err and "0 to 65535" in err, err
