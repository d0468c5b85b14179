"""Headless Chromium for the page's tests and benchmarks (Debian's package, no download).

Playwright for Python drives the system's Chromium through ``executable_path``; its own
browser download is never used (a closed network would refuse it). Used by
``tests/web`` and ``benchmarks/bench_web.py``.
"""

from __future__ import annotations

import os
import shutil

CHROMIUM_ARGS = (
    "--no-sandbox",
    "--disable-gpu",
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
)
"""Headless Chromium on a machine without a GPU or network: WebGL through SwiftShader, and
none of the background connections a closed network would refuse."""


def system_chromium() -> str | None:
    """The Chromium executable: ``FOF_CHROMIUM``, else ``chromium`` on the PATH."""
    given = os.environ.get("FOF_CHROMIUM")
    if given:
        return given if os.path.isfile(given) else None
    return shutil.which("chromium") or shutil.which("chromium-browser")
