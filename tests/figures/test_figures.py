"""Every figure kind renders for the paper's examples, at its size, not blank, and draws what it says."""

from __future__ import annotations

import io
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon
from PIL import Image

from app.drawing import solve
from figures import (
    MEDIA_TYPES,
    FigureKind,
    FigureUnavailable,
    ImageFormat,
    base_corners,
    base_side,
    draw,
    pixel_size,
    render,
    robot_pose,
    save_figures,
    single_step_region,
    snapshots_figure,
)
from schemas import PlanRequest
from schemas.examples import PLAN_EXAMPLES
from solver import Limits, PlanResult, PlanStatus, forward_kinematics
from tests.figures.conftest import Case

EXAMPLE_NAMES = ["A", "B", "C"]


def _figure(case: Case, kind: FigureKind, limits: Limits | None = None) -> Figure:
    return draw(kind, system=case.system, result=case.result, report=case.report, limits=limits)


def _gid(fig: Figure, gid: str) -> object:
    found = [a for a in fig.findobj() if a.get_gid() == gid]
    assert len(found) == 1, f"{gid}: {len(found)} artists"
    return found[0]


@pytest.mark.parametrize("kind", list(FigureKind), ids=lambda k: k.value)
@pytest.mark.parametrize("name", EXAMPLE_NAMES)
def test_png_has_its_size_and_is_not_blank(cases: dict[str, Case], name: str, kind: FigureKind) -> None:
    data = render(_figure(cases[name], kind), ImageFormat.PNG)
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    image = Image.open(io.BytesIO(data))
    assert image.size == pixel_size(kind)
    pixels = np.asarray(image.convert("L"), dtype=float)
    assert pixels.var() > 100.0, "the image is (nearly) blank"
    assert (pixels < 128).mean() > 0.005, "hardly anything dark is drawn"


@pytest.mark.parametrize("kind", list(FigureKind), ids=lambda k: k.value)
@pytest.mark.parametrize("name", EXAMPLE_NAMES)
def test_svg_is_an_svg_of_its_size(cases: dict[str, Case], name: str, kind: FigureKind) -> None:
    data = render(_figure(cases[name], kind), ImageFormat.SVG)
    root = ET.fromstring(data)
    assert root.tag == "{http://www.w3.org/2000/svg}svg"
    w_px, h_px = pixel_size(kind)
    assert float(root.attrib["width"].removesuffix("pt")) == pytest.approx(w_px * 72 / 100)
    assert float(root.attrib["height"].removesuffix("pt")) == pytest.approx(h_px * 72 / 100)
    assert len(list(root.iter("{http://www.w3.org/2000/svg}path"))) > 20


def test_media_types() -> None:
    assert MEDIA_TYPES[ImageFormat.PNG] == "image/png"
    assert MEDIA_TYPES[ImageFormat.SVG] == "image/svg+xml"


def _base_angle_deg(fig: Figure, i: int) -> float:
    patch = _gid(fig, f"base-{i}")
    assert isinstance(patch, Polygon)
    xy = np.asarray(patch.get_xy())
    edge = xy[1] - xy[0]
    return math.degrees(math.atan2(edge[1], edge[0]))


def test_snapshots_of_a_draw_the_base_from_minus_50_to_0_degrees(cases: dict[str, Case]) -> None:
    case = cases["A"]
    assert case.result.plan is not None
    fig = snapshots_figure(case.result.plan, case.system, count=6)
    assert _base_angle_deg(fig, 0) == pytest.approx(-50.0, abs=1e-9)
    assert _base_angle_deg(fig, 5) == pytest.approx(0.0, abs=1e-9)
    # In between the base turns through other attitudes; each base is a square of the plate's side.
    middle = [_base_angle_deg(fig, i) for i in range(1, 5)]
    assert all(abs(a) > 0.5 and abs(a + 50.0) > 0.5 for a in middle)
    xy = np.asarray(_gid(fig, "base-0").get_xy())[:4]  # type: ignore[attr-defined]
    sides = np.linalg.norm(np.roll(xy, -1, axis=0) - xy, axis=1)
    assert sides == pytest.approx([base_side(case.system)] * 4)


def test_snapshots_get_darker_and_end_at_the_goal(cases: dict[str, Case]) -> None:
    case = cases["B"]
    plan = case.result.plan
    assert plan is not None
    fig = snapshots_figure(plan, case.system, count=5)
    greys = []
    for i in range(5):
        link = _gid(fig, f"link2-{i}")
        assert isinstance(link, Line2D)
        greys.append(float(np.mean(to_rgb(link.get_color()))))
    assert greys == sorted(greys, reverse=True) and greys[-1] == 0.0
    ee = _gid(fig, "ee-4")
    assert isinstance(ee, Line2D)
    x, y = forward_kinematics(case.system, plan.goal.theta0, plan.goal.theta1, plan.goal.theta2)
    assert (float(np.asarray(ee.get_xdata())[0]), float(np.asarray(ee.get_ydata())[0])) == pytest.approx(
        (float(x), float(y)), abs=1e-12
    )


def test_pose_keeps_the_system_cm_at_the_origin(cases: dict[str, Case]) -> None:
    system = cases["A"].system
    rng = np.random.default_rng(1)
    t0, t1, t2 = rng.uniform(-math.pi, math.pi, (3, 50))
    pose = robot_pose(system, t0, t1, t2)
    b0, b1, b2 = system.bodies
    e1 = np.stack([np.cos(t1), np.sin(t1)], axis=-1)
    e2 = np.stack([np.cos(t2), np.sin(t2)], axis=-1)
    cm1 = pose.shoulder + b1.l * e1
    cm2 = pose.elbow + b2.l * e2
    cm = (b0.mass * pose.base + b1.mass * cm1 + b2.mass * cm2) / (b0.mass + b1.mass + b2.mass)
    assert np.abs(cm).max() < 1e-12
    x, y = forward_kinematics(system, t0, t1, t2)
    assert np.allclose(pose.end_effector, np.stack([x, y], axis=-1), atol=1e-12)


def test_base_corners_turn_with_the_attitude() -> None:
    corners = base_corners(np.array([0.5, -0.25]), math.radians(30.0), 2.0)
    assert corners.mean(axis=0) == pytest.approx([0.5, -0.25])
    edge = corners[1] - corners[0]
    assert math.degrees(math.atan2(edge[1], edge[0])) == pytest.approx(30.0)


def test_feasibility_region_matches_the_solver_map(cases: dict[str, Case]) -> None:
    case = cases["A"]
    region = single_step_region(case.system, case.report)
    single = case.report.single_step
    assert single.theta0_final_range is not None and single.b4_range is not None
    # The LP keeps a margin of 1e-3 on a coarser grid: the drawn region is slightly larger, never smaller.
    assert region.theta0_final.min() == pytest.approx(single.theta0_final_range.lo, abs=math.radians(0.5))
    assert region.theta0_final.max() == pytest.approx(single.theta0_final_range.hi, abs=math.radians(0.5))
    at_goal = int(np.argmin(np.abs(region.theta0_final - case.report.goal.theta0)))
    assert region.b4_lo[at_goal] == pytest.approx(single.b4_range.lo, rel=0.05)
    assert region.b4_hi[at_goal] == pytest.approx(single.b4_range.hi, rel=0.05)
    plan = case.result.plan
    assert plan is not None and plan.b4 is not None
    assert region.b4_lo[at_goal] <= plan.b4 <= region.b4_hi[at_goal]
    tight = case.report.bounds.tight
    theta0_in = case.report.start.theta0
    assert theta0_in + tight.lo - 1e-9 <= region.theta0_final.min()
    assert region.theta0_final.max() <= theta0_in + tight.hi + 1e-9


def test_feasibility_map_marks_the_chosen_point(cases: dict[str, Case]) -> None:
    fig = _figure(cases["A"], FigureKind.FEASIBILITY)
    chosen = _gid(fig, "chosen")
    assert isinstance(chosen, Line2D)
    assert float(np.asarray(chosen.get_xdata())[0]) == pytest.approx(-15.0)
    assert float(np.asarray(chosen.get_ydata())[0]) == pytest.approx(0.0, abs=1e-9)


def test_feasibility_of_c_is_one_point(cases: dict[str, Case]) -> None:
    region = single_step_region(cases["C"].system, cases["C"].report)
    assert region.locked is not None
    assert math.degrees(region.locked[1]) == pytest.approx(-50.17742197996, abs=1e-9)


def test_torque_limits_are_drawn(cases: dict[str, Case]) -> None:
    fig = _figure(cases["A"], FigureKind.TORQUES, Limits(torque=(8.0, 5.0)))
    for i, lim in ((1, 8.0), (2, 5.0)):
        upper, lower = _gid(fig, f"limit{i}-upper"), _gid(fig, f"limit{i}-lower")
        assert isinstance(upper, Line2D) and isinstance(lower, Line2D)
        assert float(np.asarray(upper.get_ydata())[0]) == lim
        assert float(np.asarray(lower.get_ydata())[0]) == -lim


def test_motion_figures_of_a_refused_plan_are_unavailable(cases: dict[str, Case]) -> None:
    case = cases["A"]
    refused = PlanResult(PlanStatus.OUTSIDE_BOUNDS, "outside", case.report.bounds)
    with pytest.raises(FigureUnavailable, match="outside_physical_bounds"):
        draw(FigureKind.SNAPSHOTS, system=case.system, result=refused)
    with pytest.raises(FigureUnavailable):
        draw(FigureKind.FEASIBILITY, system=case.system, result=refused)
    fig = draw(FigureKind.FEASIBILITY, system=case.system, result=refused, report=case.report)
    assert not [a for a in fig.findobj() if a.get_gid() == "chosen"]


def test_save_figures_writes_every_kind(cases: dict[str, Case], tmp_path: Path) -> None:
    case = cases["C"]
    paths = save_figures(
        tmp_path / "out", system=case.system, result=case.result, report=case.report, fmt=ImageFormat.SVG
    )
    assert [p.name for p in paths] == [f"{k.value}.svg" for k in FigureKind]
    assert all(p.stat().st_size > 1000 for p in paths)


def test_rendering_is_deterministic(cases: dict[str, Case]) -> None:
    fig = _figure(cases["B"], FigureKind.TORQUES)
    assert render(fig, ImageFormat.SVG) == render(fig, ImageFormat.SVG)
    assert render(fig, ImageFormat.PNG) == render(fig, ImageFormat.PNG)


@pytest.mark.parametrize("example", ["three_step", "free_attitude"])
def test_other_requests_draw_every_kind(example: str) -> None:
    solved = solve(PlanRequest.model_validate(PLAN_EXAMPLES[example]["value"]))
    assert solved.result.success and solved.result.plan is not None
    report = solved.report()
    for kind in FigureKind:
        fig = draw(kind, system=solved.system, result=solved.result, report=report, limits=solved.limits)
        image = Image.open(io.BytesIO(render(fig, ImageFormat.PNG)))
        assert image.size == pixel_size(kind)
    if example == "three_step":
        # The steps' boundaries are marked on the time plots.
        plan = solved.result.plan
        fig = draw(FigureKind.TRAJECTORY, system=solved.system, result=solved.result)
        ax = fig.axes[0]
        vertical = [line for line in ax.get_lines() if len(set(np.asarray(line.get_xdata()))) == 1]
        assert len(vertical) == len(plan.trajectory.segments) - 1
