"""The web page in a real browser: headless Chromium (Debian's ``chromium``) driven by Playwright, against
the live uvicorn service on a loopback port.

Chromium must be installed (``apt-get install -y chromium``); without it these tests fail, saying so.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from playwright.sync_api import BrowserContext, ConsoleMessage, Page, expect, sync_playwright

from tests.app.conftest import LiveServer

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
    "--disable-sync",
]
#: Chromium logs every 4xx answer to a fetch as a console error. The page asks for refusals on purpose in
#: the error test; those lines (and only those) are expected there.
REFUSAL_LOG = re.compile(r"^Failed to load resource: the server responded with a status of 422\b")


@dataclass
class Console:
    """Everything the page said on its console, and every uncaught error."""

    messages: list[tuple[str, str]] = field(default_factory=list)
    page_errors: list[str] = field(default_factory=list)

    def errors(self) -> list[str]:
        """Console messages of type error or warning."""
        return [text for kind, text in self.messages if kind in ("error", "warning")]


@pytest.fixture(scope="module")
def browser(tmp_path_factory: pytest.TempPathFactory) -> Iterator[BrowserContext]:
    """Headless Chromium with a fresh profile."""
    if not CHROMIUM.exists():
        pytest.fail(
            f"{CHROMIUM} is missing: the browser tests need Debian's chromium: apt-get install -y chromium"
        )
    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_playwright() as playwright:
        context = playwright.chromium.launch_persistent_context(
            str(profile),
            executable_path=str(CHROMIUM),
            args=CHROMIUM_ARGS,
            headless=True,
            viewport={"width": 1280, "height": 1000},
        )
        try:
            yield context
        finally:
            context.close()


@pytest.fixture
def page(browser: BrowserContext, live_server: LiveServer) -> Iterator[tuple[Page, Console]]:
    """The planner's page, loaded from the live server, with its console recorded."""
    console = Console()
    tab = browser.new_page()
    tab.set_default_timeout(30_000)

    def on_console(message: ConsoleMessage) -> None:
        console.messages.append((message.type, message.text))

    tab.on("console", on_console)
    tab.on("pageerror", lambda error: console.page_errors.append(str(error)))
    tab.goto(f"{live_server.base_url}/")
    expect(tab.locator("body")).to_have_attribute("data-ready", "true")
    try:
        yield tab, console
    finally:
        tab.close()


def drawn_base_angle(tab: Page) -> float:
    """The base's attitude [deg] as drawn: the direction of the base polygon's first edge."""
    points = tab.get_attribute("#robot-base", "points")
    assert points, "the base is not drawn"
    (x0, y0), (x1, y1) = [tuple(map(float, p.split(","))) for p in points.split()[:2]]
    return math.degrees(math.atan2(y1 - y0, x1 - x0))


def test_example_a_checked_planned_and_animated(
    page: tuple[Page, Console], tmp_path_factory: pytest.TempPathFactory
) -> None:
    tab, console = page
    tab.click("button[data-preset=A]")
    expect(tab.locator('[data-field="start.theta0_deg"]')).to_have_value("-50")
    expect(tab.locator('[data-field="system.bodies.0.mass_kg"]')).to_have_value("400")

    tab.click("#check-button")
    expect(tab.locator("#feas-verdict")).to_have_text("single step")
    expect(tab.locator("#feas-tight")).to_have_text("[13.65°, 86.03°]")
    expect(tab.locator("#feas-paper")).to_have_text("[8.96°, 91.79°]")
    expect(tab.locator("#feas-delta")).to_have_text("50.00°")

    tab.click("#plan-button")
    expect(tab.locator("#sum-status")).to_have_text("ok")
    expect(tab.locator("#play-button")).to_have_text("Pause")  # playing on its own
    first = drawn_base_angle(tab)
    tab.wait_for_timeout(600)
    second = drawn_base_angle(tab)
    assert abs(second - first) > 0.05, f"the animation did not advance: base at {first}° then {second}°"

    expect(tab.locator("#play-button")).to_have_text("Play", timeout=15_000)  # played to the end
    expect(tab.locator("#sum-theta0")).to_have_text("0.0°")
    expect(tab.locator("#theta0-readout")).to_have_text("θ0 = 0.0°")
    assert drawn_base_angle(tab) == pytest.approx(0.0, abs=1e-3)
    # The slider scrubs back to the start, where the base is at −50°.
    tab.locator("#time-slider").fill("0")
    expect(tab.locator("#time-readout")).to_have_text("t = 0.00 s")
    assert drawn_base_angle(tab) == pytest.approx(-50.0, abs=1e-3)
    tab.locator("#time-slider").fill("1000")
    assert tab.locator("#angle-plot path.series").count() == 4
    assert tab.locator("#torque-plot path.series").count() == 2

    artifacts = tmp_path_factory.mktemp("browser-artifacts")
    shot = artifacts / "page-example-a.png"
    tab.screenshot(path=str(shot), full_page=True)
    assert shot.stat().st_size > 20_000
    print(f"screenshot: {shot}")

    assert console.page_errors == []
    assert console.errors() == []


def test_errors_are_shown_next_to_their_fields(page: tuple[Page, Console]) -> None:
    tab, console = page
    tab.click("button[data-preset=A]")

    # A goal attitude beyond the tight bounds, cycles not allowed: the planner refuses it, next to the
    # goal's θ0.
    tab.uncheck("#allow-cycles")
    goal_theta0 = tab.locator('[data-field="goal.theta0_deg"]')
    goal_theta0.fill("120")
    tab.click("#plan-button")
    message = tab.locator('.endpoint[data-endpoint="goal"] .field-error[data-error-for="goal.theta0_deg"]')
    expect(message).to_contain_text("beyond the upper tight bound")
    expect(goal_theta0).to_have_attribute("aria-invalid", "true")
    expect(tab.locator("#general-error")).to_be_empty()

    # Check says the same at once, without planning.
    tab.click("#check-button")
    expect(tab.locator("#feas-verdict")).to_have_text("infeasible")
    expect(message).to_contain_text("tight bound")

    # A problem with an errors list: each named field gets its message (an unreachable end effector).
    tab.click('input[name="goal-form"][value="end_effector"]')
    x = tab.locator('[data-field="goal.end_effector_m.0"]')
    expect(x).not_to_have_value("")  # converted from the joint angles
    x.fill("3")
    tab.locator('[data-field="goal.theta0_deg"]').fill("0")
    tab.click("#plan-button")
    reach = tab.locator('.endpoint[data-endpoint="goal"] .field-error[data-error-for="goal.end_effector_m"]')
    expect(reach).to_contain_text("outside the reachable annulus")
    expect(goal_theta0).not_to_have_attribute("aria-invalid", "true")  # earlier errors were cleared

    # And a plain validation error, next to the duration.
    tab.click("button[data-preset=A]")
    tab.locator('[data-field="duration_s"]').fill("-1")
    tab.click("#plan-button")
    expect(tab.locator('.field-error[data-error-for="duration_s"]')).to_contain_text("greater than")

    assert console.page_errors == []
    refusals = [text for text in console.errors() if REFUSAL_LOG.match(text)]
    assert len(refusals) == 3, console.messages
    assert [text for text in console.errors() if not REFUSAL_LOG.match(text)] == []


def test_an_attitude_beyond_the_bounds_plans_and_animates_every_cycle(page: tuple[Page, Console]) -> None:
    """Example A with goal θ0 = 180° (min peak torque): Check says multi step with one cycle; Plan
    animates the whole multi-step manoeuvre to 180° (the slider scrubs through it)."""
    tab, console = page
    tab.click("button[data-preset=A]")
    expect(tab.locator("#allow-cycles")).to_be_checked()
    tab.locator('[data-field="goal.theta0_deg"]').fill("180")
    tab.select_option("#objective", "min_peak_torque")  # the preset's fixed_b4 plans single steps only
    tab.click("#check-button")
    expect(tab.locator("#feas-verdict")).to_have_text("multi step")
    expect(tab.locator("#feas-cycles")).to_contain_text("1 needed (at most 144.76° per cycle)")
    tab.click("#plan-button")
    expect(tab.locator("#sum-method")).to_have_text("multi step")
    expect(tab.locator("#sum-cycles")).to_contain_text("1: ")
    expect(tab.locator("#play-button")).to_have_text("Play", timeout=30_000)  # played to the end
    expect(tab.locator("#theta0-readout")).to_have_text("θ0 = 180.0°")
    assert abs(abs(drawn_base_angle(tab)) - 180.0) <= 1e-3
    angles = []
    for position in ("0", "250", "500", "750", "1000"):
        tab.locator("#time-slider").fill(position)
        angles.append(float(tab.locator("#theta0-readout").inner_text().split("=")[1].strip().rstrip("°")))
    assert angles[0] == pytest.approx(-50.0, abs=0.05) and angles[-1] == pytest.approx(180.0, abs=0.05)
    assert len(set(angles)) == len(angles)
    assert console.page_errors == []
    assert console.errors() == []


def _circle(tab: Page, selector: str) -> tuple[float, float, float]:
    values = [tab.get_attribute(selector, name) for name in ("cx", "cy", "r")]
    assert all(v is not None for v in values), selector
    cx, cy, r = (float(v) for v in values if v is not None)
    return cx, cy, r


def _base_centre(tab: Page) -> tuple[float, float]:
    points = tab.get_attribute("#robot-base", "points")
    assert points
    corners = [tuple(map(float, p.split(","))) for p in points.split()]
    return sum(c[0] for c in corners) / 4, sum(c[1] for c in corners) / 4


def test_joint_ranges_and_the_keep_out_disc(page: tuple[Page, Console]) -> None:
    """Example A (min peak torque) with q2 in [20°, 100°] and a 0.95 m disc: Check reports the bounds
    with the range applied; the plan's margins are shown,
    the disc is drawn about the moving base CM, the q2 range is a band on the angle plot; a range the start
    breaks is refused next to its fields."""
    tab, console = page
    tab.click("button[data-preset=A]")
    tab.select_option("#objective", "min_peak_torque")
    tab.locator('[data-field="limits.q2_deg.0"]').fill("20")
    tab.locator('[data-field="limits.q2_deg.1"]').fill("100")
    tab.locator('[data-field="limits.keep_out_radius_m"]').fill("0.95")
    # Check applies the ranges: fact 4's bounds over cos q2 in [cos 100°, cos 20°] (test_limits_api.py).
    tab.click("#check-button")
    expect(tab.locator("#feas-tight")).to_have_text("[43.55°, 83.84°]")
    tab.click("#plan-button")
    expect(tab.locator("#sum-status")).to_have_text("ok")
    expect(tab.locator("#sum-margins")).to_contain_text("keep-out 0.05 m")
    expect(tab.locator("#sum-margins")).to_contain_text("q2 ")
    expect(tab.locator("#keep-out")).to_have_attribute("visibility", "visible")
    for position in ("0", "500", "1000"):
        tab.locator("#time-slider").fill(position)
        cx, cy, r = _circle(tab, "#keep-out")
        assert r == pytest.approx(0.95)
        assert (cx, cy) == pytest.approx(_base_centre(tab), abs=1e-4)
        ex, ey, _ = _circle(tab, "#robot-ee")
        assert math.hypot(ex - cx, ey - cy) >= 0.95 - 1e-4  # the end effector outside the disc
    band = tab.locator('#angle-plot rect.range[data-range="q2"]')
    expect(band).to_have_count(1)
    assert float(band.get_attribute("height") or 0) > 10

    # Without a radius the disc is hidden again.
    tab.locator('[data-field="limits.keep_out_radius_m"]').fill("")
    tab.click("#plan-button")
    expect(tab.locator("#keep-out")).to_have_attribute("visibility", "hidden", timeout=30_000)

    # A range the start (q2 = 30°) is outside of: the 422 names limits.q2_deg, shown next to it.
    tab.locator('[data-field="limits.q2_deg.0"]').fill("40")
    tab.click("#plan-button")
    message = tab.locator('.field-error[data-error-for="limits.q2_deg"]')
    expect(message).to_contain_text("must contain the start's q2 = 30°")
    expect(tab.locator("#general-error")).to_be_empty()

    assert console.page_errors == []
    refusals = [text for text in console.errors() if REFUSAL_LOG.match(text)]
    assert len(refusals) == 1, console.messages
    assert [text for text in console.errors() if not REFUSAL_LOG.match(text)] == []
