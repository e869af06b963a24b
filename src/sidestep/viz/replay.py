"""The HTML replay of a result folder: one self-contained file, opened offline in any browser.

The page (``assets/replay.html``, ``replay.css``, ``replay.js``) draws the scene with three.js,
vendored in ``vendor/three`` (r170, MIT, its licence beside it) and inlined into the file through
an import map of ``data:`` URLs, so the file needs no network and no server. The scene's data
(`sidestep.viz.payload.scene_payload`) is inlined as JSON.
"""

from __future__ import annotations

import base64
import html
import json
import re
from collections.abc import Sequence
from importlib import resources
from pathlib import Path

from sidestep.atomic import write_atomically
from sidestep.errors import OutputError
from sidestep.viz.folder import read_folder
from sidestep.viz.payload import scene_payload

#: The replay's file name inside a result folder.
REPLAY_FILE = "replay.html"
#: The comparison's file name, beside the folders compared.
COMPARE_FILE = "compare.html"

_PACKAGE = resources.files("sidestep.viz")
_MARKER = re.compile(r"@@([A-Z]+)@@")


def _text(*parts: str) -> str:
    return _PACKAGE.joinpath(*parts).read_text(encoding="utf-8")


def _module_url(*parts: str) -> str:
    """A vendored JavaScript module as a ``data:`` URL."""
    encoded = base64.b64encode(_PACKAGE.joinpath(*parts).read_bytes()).decode("ascii")
    return f"data:text/javascript;base64,{encoded}"


def _script_safe(text: str) -> str:
    """JSON text that cannot end its ``<script>`` element early."""
    return text.replace("</", "<\\/").replace("<!--", "<\\!--")


def replay_html(folders: Sequence[Path]) -> str:
    """The replay page of one result folder, or of several of one scenario overlaid (methods
    compared), as one HTML document.

    Raises:
        ScenarioError: a folder is not a complete result folder (see
            `sidestep.viz.folder.read_folder`), or the folders hold different scenarios.
    """
    results = [read_folder(folder) for folder in folders]
    payload = json.dumps(scene_payload(results), separators=(",", ":"), allow_nan=False)
    imports = {
        "three": _module_url("vendor", "three", "three.module.min.js"),
        "three/addons/controls/OrbitControls.js": _module_url(
            "vendor", "three", "OrbitControls.js"
        ),
    }
    parts = {
        "TITLE": html.escape(str(results[0].summary["scenario"])),
        "STYLE": _text("assets", "replay.css"),
        "IMPORTMAP": json.dumps({"imports": imports}),
        "PAYLOAD": _script_safe(payload),
        "APP": _text("assets", "replay.js"),
    }
    return _MARKER.sub(lambda found: parts[found.group(1)], _text("assets", "replay.html"))


def write_replay(folders: Path | Sequence[Path], out: Path | None = None) -> Path:
    """Write the replay of a result folder (or of several of one scenario, overlaid) to ``out``
    and return its path, whole or not at all.

    The default ``out`` is ``replay.html`` in the folder for one folder, ``compare.html``
    beside the first folder for several.

    Raises:
        ScenarioError: not complete result folders of one scenario.
        OutputError: the file cannot be written.
    """
    many = [Path(folders)] if isinstance(folders, str | Path) else [Path(f) for f in folders]
    if out is not None:
        target = Path(out)
    elif len(many) == 1:
        target = many[0] / REPLAY_FILE
    else:
        target = many[0].parent / COMPARE_FILE
    page = replay_html(many)
    try:
        write_atomically(target, page.encode("utf-8"))
    except OSError as error:
        raise OutputError(f"{target}: cannot write the replay ({error.strerror})") from None
    return target
