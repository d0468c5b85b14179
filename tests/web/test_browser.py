"""The web editor in a real browser: Debian's Chromium driven by Playwright, against a real
``fof serve`` (thesis 8.2.1's touch-and-pick task built by clicking, run in pybullet).

Skipped, visibly, only where Chromium cannot be installed (see ``conftest.chromium``).
With ``FOF_SCREENSHOT_DIR`` set, the main views are saved there (docs/images/ holds the
committed ones: ``FOF_SCREENSHOT_DIR=docs/images pytest tests/web/test_browser.py``).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

pytestmark = pytest.mark.sim

RUN_TIMEOUT_MS = 300_000  # a generous bound for a loaded CI machine, not a performance goal
STEP_TIMEOUT_MS = 60_000


def _shot(page: Any, name: str) -> None:
    folder = os.environ.get("FOF_SCREENSHOT_DIR")
    if folder:
        Path(folder).mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(Path(folder) / f"{name}.png"))


@pytest.fixture
def page(browser: Any, serve: Any) -> Iterator[Any]:
    context = browser.new_context(viewport={"width": 1500, "height": 950})
    # the replay runs four times faster than real time: the same events, sooner
    context.add_init_script("window.FOF_RECOGNITION_SPEED = 4;")
    tab = context.new_page()
    errors: list[str] = []
    tab.on("pageerror", lambda exc: errors.append(str(exc)))
    tab.set_default_timeout(STEP_TIMEOUT_MS)
    tab.goto(serve.url)
    tab.wait_for_selector("body[data-ready=true]")
    yield tab
    context.close()
    assert not errors, f"errors on the page: {errors}"


def _add_equip_device(page: Any) -> None:
    page.click("[data-testid=palette-equip_device]")
    page.wait_for_selector("[data-testid=input-tool] option[value='vw:gripper']", state="attached")
    page.select_option("[data-testid=input-tool]", "vw:gripper")
    page.click("[data-testid=add-step]")
    page.wait_for_selector("[data-testid=step-0]")


def _add_touch_from_demonstration(page: Any, demo: Path) -> None:
    page.click(".tabs button[data-tab=demos]")
    page.set_input_files("[data-testid=demo-upload]", str(demo))
    # the recognition streams in: shaded skills appear, then "Add to task" is enabled
    page.wait_for_selector("[data-testid=recognized] li")
    page.wait_for_selector("#accept:not([disabled])")
    _shot(page, "demonstration")
    page.click("#accept")
    page.wait_for_selector("[data-testid=step-1] [data-testid=origin-1]")


def test_touch_and_pick_built_by_clicking_runs_in_simulation(
    page: Any, serve: Any, touch_demo_file: Path
) -> None:
    _add_equip_device(page)
    _add_touch_from_demonstration(page, touch_demo_file)
    assert "from demonstration demonstrations/touch0.h5" in page.text_content(
        "[data-testid=origin-1]"
    )
    assert page.get_attribute("[data-testid=step-1]", "data-skill") == "touch"
    # pick: the artifact is the touch's output, offered as a value of the form
    page.click("[data-testid=palette-pick]")
    option = "[data-testid=input-artifact] option[value='ref:1:touched_artifact']"
    page.wait_for_selector(option, state="attached")
    page.select_option("[data-testid=input-artifact]", "ref:1:touched_artifact")
    page.click("[data-testid=add-step]")
    page.wait_for_selector("[data-testid=step-2]")
    assert page.text_content("#validation-summary") == "fits its world"
    page.click(".tabs button[data-tab=workcell]")
    page.wait_for_timeout(500)  # let the 3D view draw once (a screenshot, not an assertion)
    _shot(page, "task")

    page.click("#run")
    page.wait_for_function(
        "['succeeded','failed','error','stopped']"
        ".includes(document.getElementById('run-status').dataset.status)",
        timeout=RUN_TIMEOUT_MS,
    )
    assert page.get_attribute("#run-status", "data-status") == "succeeded", page.text_content(
        "#run-status"
    )
    for index in range(3):
        assert page.text_content(f"[data-testid=run-state-{index}]") == "succeeded"
    assert page.is_visible("#run-kb")
    _shot(page, "run")
    page.click(".tabs button[data-tab=workcell]")
    page.wait_for_timeout(500)
    _shot(page, "workcell-after-run")
    trace = page.text_content("#run-trace")
    assert '"outcome": "success"' in trace


def test_an_invalid_parameter_shows_its_message_next_to_the_field(page: Any) -> None:
    _add_equip_device(page)
    page.click("[data-testid=palette-touch]")
    page.wait_for_selector(
        "[data-testid=input-storage] option[value='vw:housing_storage']", state="attached"
    )
    page.select_option("[data-testid=input-storage]", "vw:housing_storage")
    page.select_option("[data-testid=input-object]", "vw:HousingDesign")
    page.click("[data-testid=add-step]")
    page.wait_for_selector("[data-testid=step-1]")
    page.click("[data-testid=step-1] button:has-text('edit')")
    speed = page.wait_for_selector("[data-testid=input-speed]")
    speed.fill("fast")
    speed.press("Tab")  # change event
    message = page.locator("[data-testid=message-speed]")
    message.wait_for()
    page.wait_for_function(
        "document.querySelector('[data-testid=message-speed]').textContent.length > 0"
    )
    assert "float" in message.text_content()
    _shot(page, "invalid-parameter")
    # and the task did not change
    assert "speed" not in page.text_content("[data-testid=step-1] .params")


def test_a_reload_keeps_the_task(page: Any) -> None:
    _add_equip_device(page)
    page.reload()
    page.wait_for_selector("body[data-ready=true]")
    page.wait_for_selector("[data-testid=step-0]")
    assert page.get_attribute("[data-testid=step-0]", "data-skill") == "equip_device"


def test_two_tabs_never_silently_lose_an_edit(browser: Any, serve: Any, page: Any) -> None:
    other = browser.new_context(viewport={"width": 1500, "height": 950})
    second = other.new_page()
    second.set_default_timeout(STEP_TIMEOUT_MS)
    # the second tab hears nothing of the first one's edits (a dropped event stream)
    second.route("**/api/events", lambda route: route.abort())
    second.goto(serve.url)
    second.wait_for_selector("body[data-ready=true]")
    _add_equip_device(page)
    # the stale tab edits: refused, and it says so instead of overwriting
    second.click("[data-testid=palette-equip_device]")
    second.wait_for_selector(
        "[data-testid=input-tool] option[value='vw:gripper']", state="attached"
    )
    second.select_option("[data-testid=input-tool]", "vw:gripper")
    second.click("[data-testid=add-step]")
    second.wait_for_selector("#banner:not([hidden])")
    assert "another tab" in second.text_content("#banner-text")
    assert second.is_visible("#banner-reload")
    second.click("#banner-reload")
    second.wait_for_selector("[data-testid=step-0]")
    assert second.locator(".step").count() == 1
    other.close()
    # a tab that does hear the events shows the other tab's edit and says where it came from
    third_context = browser.new_context()
    third = third_context.new_page()
    third.goto(serve.url)
    third.wait_for_selector("body[data-ready=true]")
    third.wait_for_function("window.fofEvents && window.fofEvents.readyState === 1")
    page.click("[data-testid=step-0] button:has-text('copy')")
    page.wait_for_selector("[data-testid=step-1]")
    third.wait_for_selector("[data-testid=step-1]")
    assert "changed elsewhere" in third.text_content("#banner-text")
    third_context.close()


def test_bench_web_runs_in_the_browser(chromium: str) -> None:
    """benchmarks/bench_web.py keeps running (its timings are its output, not asserted)."""
    import subprocess
    import sys

    from ..conftest import REPO

    script = REPO / "benchmarks" / "bench_web.py"
    result = subprocess.run(
        [sys.executable, str(script), "--repeat", "1", "--speed", "20", "--chromium", chromium],
        capture_output=True,
        text=True,
        timeout=900,
        env={**os.environ, "COLUMNS": "200"},
    )
    assert result.returncode == 0, result.stdout + result.stderr
    for text in ("first load", "valid values after opening a form", "recognition update"):
        assert text in result.stdout, text
