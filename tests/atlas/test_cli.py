"""``ffplan atlas`` as a user runs it (the installed console script in a subprocess), and its figure."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from distributed import Client
from PIL import Image

import solver
from app.cli import main
from atlas import build_cases, load
from figures import ImageFormat, render
from figures.atlas import atlas_figure
from tests.atlas.conftest import FEASIBILITY_SPEC, PLAN_SPEC, spec_of
from tests.cli_helpers import summary_row, write_json

FFPLAN = Path(sys.executable).parent / "ffplan"


def ffplan(*args: str) -> subprocess.CompletedProcess[str]:
    """Run the installed console script."""
    assert FFPLAN.exists(), f"the ffplan console script is not installed at {FFPLAN} (pip install -e .)"
    return subprocess.run([str(FFPLAN), *args], capture_output=True, text=True, timeout=300, check=False)


def test_atlas_on_an_existing_scheduler_with_its_figure(
    client: Client, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = write_json(tmp_path / "spec.json", FEASIBILITY_SPEC)
    out, figure = tmp_path / "atlas", tmp_path / "atlas.png"
    address = str(client.scheduler_info()["address"])
    run = ffplan("atlas", str(spec), "--out", str(out), "--scheduler", address, "--figure", str(figure))
    assert run.returncode == 0, run.stderr
    cases = build_cases(spec_of(FEASIBILITY_SPEC))
    assert summary_row(run.stdout, "cases") == f"{cases.count} in {cases.chunks} chunks"
    assert summary_row(run.stdout, "chunks") == f"{cases.chunks} run, 0 already written (skipped)"
    verdicts = dict(re.findall(r"(\w+) (\d+)", summary_row(run.stdout, "verdicts")))
    frame = load(out)
    assert {k: int(v) for k, v in verdicts.items()} == frame["verdict"].value_counts().to_dict()
    assert re.fullmatch(r"[\d.]+ cases/s \(\d+ cases computed\)", summary_row(run.stdout, "rate"))
    assert f"{cases.count}/{cases.count} cases" in run.stderr and "cases/s" in run.stderr
    with Image.open(figure) as image:
        assert image.size == (720, 600)
    # The heat map's cells are the largest θ0_fin range width over each start's cases.
    fig = atlas_figure(frame, solver.System.table1())
    array = fig.axes[0].collections[0].get_array()
    assert array is not None
    cells = np.ma.filled(array, np.nan).ravel()
    expected = frame.groupby(["start_y_m", "start_x_m"])["theta0_fin_width_deg"].max()
    assert np.count_nonzero(np.isfinite(cells)) == int(expected.notna().sum())
    assert np.allclose(np.sort(cells[np.isfinite(cells)]), np.sort(expected.dropna().to_numpy()), rtol=1e-12)
    assert render(fig, ImageFormat.SVG).startswith(b"<?xml")
    assert main(["atlas", str(spec), "--out", str(out), "--scheduler", address]) == 0
    rerun = capsys.readouterr().out
    assert summary_row(rerun, "chunks") == f"0 run, {cases.chunks} already written (skipped)"


def test_atlas_on_a_local_cluster_of_plans(tmp_path: Path) -> None:
    spec = write_json(tmp_path / "plan.json", PLAN_SPEC)
    figure = tmp_path / "torque.svg"
    run = ffplan(
        "atlas", str(spec), "--out", str(tmp_path / "out"), "--workers", "1", "--figure", str(figure)
    )
    assert run.returncode == 0, run.stderr
    assert summary_row(run.stdout, "cases") == "8 in 3 chunks"
    assert "ok" in summary_row(run.stdout, "statuses")
    assert figure.read_bytes().startswith(b"<?xml")
    assert len(load(tmp_path / "out")) == 8


@pytest.mark.parametrize(
    ("body", "extra", "message"),
    [
        (FEASIBILITY_SPEC | {"start": FEASIBILITY_SPEC["start"] | {"x_m": []}}, [], "start.x_m"),
        (FEASIBILITY_SPEC | {"start": FEASIBILITY_SPEC["start"] | {"skip_outside": False}}, [], "annulus"),
        (FEASIBILITY_SPEC, ["--max-cases", "10"], "pass --yes"),
        (FEASIBILITY_SPEC, ["--quantity", "colour"], "--quantity colour: not a column"),
        (FEASIBILITY_SPEC, ["--workers", "0"], "--workers 0"),
    ],
)
def test_bad_specs_and_options_exit_2_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], body: dict[str, Any], extra: list[str], message: str
) -> None:
    # In process (the console script's own entry point), so that no cluster could hide in a subprocess.
    spec = write_json(tmp_path / "spec.json", body)
    assert main(["atlas", str(spec), "--out", str(tmp_path / "out"), *extra]) == 2
    captured = capsys.readouterr()
    assert message in captured.err and captured.err.startswith("ffplan: error:")
    assert captured.out == ""
    assert not (tmp_path / "out").exists()


def test_an_out_directory_that_cannot_be_made_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Fuzzing (qa): --out inside a regular file (mkdir fails) was an internal error (exit 3)."""
    spec = write_json(tmp_path / "spec.json", FEASIBILITY_SPEC)
    out = tmp_path / "spec.json" / "atlas"
    assert main(["atlas", str(spec), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ffplan: error:") and f"--out {out}: cannot be made" in err, err
