"""A headless chromium driven by playwright, for the replay's tests and its frame-rate benchmark.

The system's chromium is used (Debian: ``apt-get install chromium``; ``SIDESTEP_CHROMIUM`` names
another binary), never playwright's own browser download. playwright comes with the ``viz-test``
extra and is imported only here, when called.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Any

#: Flags for a headless chromium in a container without a GPU (WebGL drawn by SwiftShader).
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
)


def chromium_path() -> Path | None:
    """The chromium binary to drive: ``$SIDESTEP_CHROMIUM``, else ``chromium`` on the PATH, else
    ``/usr/bin/chromium``; None if there is none."""
    found = os.environ.get("SIDESTEP_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
    return Path(found) if Path(found).is_file() else None


def launch(playwright: Any) -> Any:
    """A headless chromium browser (playwright's ``Browser``) from a started ``sync_playwright``.

    Raises:
        FileNotFoundError: there is no chromium (see `chromium_path`).
    """
    path = chromium_path()
    if path is None:
        raise FileNotFoundError("no chromium: apt-get install chromium, or set SIDESTEP_CHROMIUM")
    return playwright.chromium.launch(executable_path=str(path), args=list(FLAGS))
