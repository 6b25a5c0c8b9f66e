"""The figures of a plan with joint ranges and a keep-out disc (issue 12): the disc about each snapshot's
base CM, the q1 and q2 ranges as bands on the angle plot, through the request path (app.drawing.solve)."""

from __future__ import annotations

import io
import math

import numpy as np
import pytest
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon, Rectangle
from PIL import Image

from app.drawing import Solved, solve
from figures import FigureKind, ImageFormat, draw, pixel_size, render
from schemas import PlanRequest
from schemas.examples import PLAN_EXAMPLES
from solver import Limits

RANGES = PLAN_EXAMPLES["joint_ranges"]["value"]


def _artist(fig: Figure, gid: str) -> object:
    found = [a for a in fig.findobj() if a.get_gid() == gid]
    assert len(found) == 1, f"{gid}: {len(found)} artists"
    return found[0]


@pytest.fixture(scope="module")
def solved() -> Solved:
    """The joint_ranges example (q1, q2 ranges and a 0.9 m disc), planned through the request path."""
    out = solve(PlanRequest.model_validate(RANGES))
    assert out.result.success, out.result.message
    return out


def test_snapshots_draw_the_disc_about_each_base(solved: Solved) -> None:
    fig = draw(FigureKind.SNAPSHOTS, system=solved.system, result=solved.result, limits=solved.limits)
    radius = RANGES["limits"]["keep_out_radius_m"]
    i = 0
    while [a for a in fig.findobj() if a.get_gid() == f"base-{i}"]:
        disc = _artist(fig, f"keep-out-{i}")
        assert isinstance(disc, Circle)
        base = _artist(fig, f"base-{i}")
        assert isinstance(base, Polygon)
        centre = np.asarray(base.get_xy())[:4].mean(axis=0)  # the square's centre: the base CM
        assert np.allclose(disc.center, centre, atol=1e-12)
        assert disc.radius == radius
        # the snapshot's elbow and end effector lie outside the disc they are drawn with
        link2 = _artist(fig, f"link2-{i}")
        xs, ys = link2.get_data()  # type: ignore[attr-defined]
        for x, y in zip(xs, ys, strict=True):
            assert math.hypot(x - centre[0], y - centre[1]) >= radius - 1e-9
        i += 1
    assert i >= 2
    without = draw(FigureKind.SNAPSHOTS, system=solved.system, result=solved.result)
    assert not [a for a in without.findobj() if str(a.get_gid()).startswith("keep-out")]


def test_trajectory_draws_the_ranges_as_bands(solved: Solved) -> None:
    fig = draw(FigureKind.TRAJECTORY, system=solved.system, result=solved.result, limits=solved.limits)
    for name in ("q1", "q2"):
        band = _artist(fig, f"{name}-range")
        assert isinstance(band, Rectangle)
        lo, hi = RANGES["limits"][f"{name}_deg"]
        assert (band.get_y(), band.get_y() + band.get_height()) == pytest.approx((lo, hi), abs=1e-9)
    # the q2 range's ends are near the data: the axis shows them whole
    bottom, top = fig.axes[0].get_ylim()
    assert bottom <= RANGES["limits"]["q2_deg"][0] and top >= RANGES["limits"]["q2_deg"][1]


def test_a_wide_range_does_not_flatten_the_curves(solved: Solved) -> None:
    wide = Limits(q1=(math.radians(-3000.0), math.radians(3000.0)))
    plain = draw(FigureKind.TRAJECTORY, system=solved.system, result=solved.result)
    fig = draw(FigureKind.TRAJECTORY, system=solved.system, result=solved.result, limits=wide)
    lo, hi = plain.axes[0].get_ylim()
    w_lo, w_hi = fig.axes[0].get_ylim()
    assert w_hi - w_lo <= 2.0 * (hi - lo) + 1e-9
    assert isinstance(_artist(fig, "q1-range"), Rectangle)


@pytest.mark.parametrize("kind", list(FigureKind))
def test_every_kind_renders_with_limits(solved: Solved, kind: FigureKind) -> None:
    fig = draw(kind, system=solved.system, result=solved.result, report=solved.report(), limits=solved.limits)
    image = Image.open(io.BytesIO(render(fig, ImageFormat.PNG)))
    assert image.size == pixel_size(kind)
