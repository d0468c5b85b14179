"""Web editor benchmarks, in Debian's Chromium against a real ``fof serve``.

Run:  python benchmarks/bench_web.py [--repeat 10] [--speed 1] [--check]

Targets of issue 14 (2-core machine, headless Chromium with SwiftShader WebGL):

* first load: navigation start to a usable page (palette, task, forms) <= 1 s; the 3D
  view of the workcell (scene geometry fetched and drawn) is reported beside it;
* a parameter's valid values on the page <= 100 ms after its form was opened, for a new
  step of every skill of the library and for every step of the touch-and-pick task;
* recognition updates on the page <= 200 ms after the first sample that caused them was
  due, while a demonstration is replayed at ``--speed`` (1: real time) — a touch (contact
  recognition, thesis 4.2) and a whole stamping task (online sequence recognition,
  Algorithm 3), both recorded by the teaching simulator. The server stamps every event
  with that due time, the page the time it handled the event (one clock: one machine).
"""

from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from rich.console import Console

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _report import print_table
from fof_framework.resources import ontology_dir
from fof_framework.web.browser import CHROMIUM_ARGS, system_chromium

FULL_STORAGE = ontology_dir() / "workcells" / "scenarios" / "full_housing_storage.ttl"


def start_server(workspace: Path) -> tuple[subprocess.Popen[str], str]:
    command = [sys.executable, "-m", "fof_framework", "serve", "--workspace", str(workspace)]
    process = subprocess.Popen(
        [*command, "--port", "0", "--kb", str(FULL_STORAGE)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    assert process.stdout is not None
    for line in process.stdout:
        match = re.search(r"at (http://127\.0\.0\.1:\d+/)", line)
        if match:
            return process, match.group(1)
    raise SystemExit("fof serve did not start")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--repeat", type=int, default=10, help="page loads to time")
    parser.add_argument("--speed", type=float, default=1.0, help="replay speed (1: real time)")
    parser.add_argument("--chromium", default=system_chromium(), help="Chromium executable")
    parser.add_argument("--check", action="store_true", help="exit 1 when a target is missed")
    args = parser.parse_args(argv)
    console = Console()
    if not args.chromium:
        console.print("no Chromium found: apt-get install chromium, or give --chromium PATH")
        return 2

    from playwright.sync_api import sync_playwright

    from fof_framework import scenarios
    from fof_framework.demo.io import write_kroco, write_sequence

    with tempfile.TemporaryDirectory(prefix="fof-bench-web-") as tmp:
        workspace = Path(tmp) / "ws"
        workspace.mkdir()
        touch_file, stamping_file = Path(tmp) / "touch.h5", Path(tmp) / "stamping.h5"
        with console.status("recording demonstrations with the teaching simulator"):
            touch = scenarios.touch_demonstration(0)
            write_kroco(touch_file, [touch])
            write_sequence(stamping_file, [scenarios.stamping_demonstration(0)])
            task = scenarios.touch_pick_task(touch)
        from fof_framework.tasks import task_to_yaml

        (workspace / "task.yaml").write_text(task_to_yaml(task), encoding="utf-8")
        process, url = start_server(workspace)
        try:
            with sync_playwright() as p:
                browser = p.chromium.launch(executable_path=args.chromium, args=list(CHROMIUM_ARGS))
                rows = measure_all(browser, url, args, touch_file, stamping_file, console)
                browser.close()
        finally:
            process.terminate()
            process.wait(20)
    failed = print_table(console, "web editor (Chromium, headless)", rows)
    return 1 if args.check and failed else 0


def measure_all(browser, url, args, touch_file, stamping_file, console):  # type: ignore[no-untyped-def]
    rows = []
    ready, scene = [], []
    for _ in range(args.repeat + 1):  # the first load warms the server's caches
        page = browser.new_page(viewport={"width": 1500, "height": 950})
        page.goto(url)
        page.wait_for_selector("body[data-ready=true]")
        page.wait_for_function("performance.getEntriesByName('fof-scene').length > 0")
        ready.append(page.evaluate("performance.getEntriesByName('fof-ready')[0].startTime"))
        scene.append(page.evaluate("performance.getEntriesByName('fof-scene')[0].startTime"))
        page.close()
    ready, scene = ready[1:], scene[1:]
    rows.append(("first load: page usable", statistics.median(ready) / 1e3, min(ready) / 1e3, 1.0))
    rows.append(
        ("first load: 3D view drawn", statistics.median(scene) / 1e3, min(scene) / 1e3, None)
    )

    page = browser.new_page(viewport={"width": 1500, "height": 950})
    page.add_init_script(f"window.FOF_RECOGNITION_SPEED = {args.speed};")
    page.goto(url)
    page.wait_for_selector("body[data-ready=true]")
    skills = page.eval_on_selector_all(".palette li", "items => items.map(i => i.dataset.skill)")
    steps = page.locator(".step").count()
    forms = []
    for _ in range(3):
        for skill in skills:
            page.click(f"[data-testid=palette-{skill}]")
            forms.append(wait_form(page, len(forms)))
        for index in range(steps):
            page.click(f"[data-testid=step-{index}] button:has-text('edit')")
            forms.append(wait_form(page, len(forms)))
    rows.append(
        ("valid values after opening a form", statistics.median(forms) / 1e3, min(forms) / 1e3, 0.1)
    )
    rows.append(("  slowest form", max(forms) / 1e3, max(forms) / 1e3, 0.1))

    page.click(".tabs button[data-tab=demos]")
    for name, path in (("touch", touch_file), ("stamping", stamping_file)):
        page.evaluate("window.fofLatencies = []")
        page.set_input_files("[data-testid=demo-upload]", str(path))
        with console.status(f"replaying the {name} demonstration at speed {args.speed}"):
            page.wait_for_function(
                f"document.getElementById('demo-title').textContent.includes('{path.name}')"
                " && document.getElementById('demo-title').textContent.includes('recognized')",
                timeout=600_000,
            )
        latencies = sorted(page.evaluate("window.fofLatencies"))
        p95 = latencies[int(0.95 * (len(latencies) - 1))]
        rows.append(
            (
                f"recognition update, {name} (median; best)",
                statistics.median(latencies),
                latencies[0],
                0.2,
            )
        )
        rows.append((f"  {name}: 95th percentile ({len(latencies)} updates)", p95, p95, 0.2))
        rows.append((f"  {name}: slowest", latencies[-1], latencies[-1], None))
    page.close()
    return rows


def wait_form(page, count: int) -> float:  # type: ignore[no-untyped-def]
    page.wait_for_function(f"performance.getEntriesByName('fof-form').length > {count}")
    return float(page.evaluate(f"performance.getEntriesByName('fof-form')[{count}].duration"))


if __name__ == "__main__":
    raise SystemExit(main())
