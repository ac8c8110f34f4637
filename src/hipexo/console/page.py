"""The console page: one HTML document with every script and style inside it (uPlot, vendored
under static/vendor with its licence, and the console's own), so it works offline and needs
no second request that could leak the token or fail."""

from __future__ import annotations

from functools import cache
from importlib import resources

from hipexo.config.defaults import CONSOLE_WINDOW_S, SOFTWARE_FUSE_N

REFUSAL = """<!doctype html><html><head><meta charset="utf-8"><title>hipexo console</title></head>
<body style="font-family: sans-serif; margin: 3em">
<h1 id="refusal">401: this console needs its access token</h1>
<p>Open the link that <code>hipexo run --console</code> printed; it ends in
<code>?token=...</code>. Nothing is shown without it.</p></body></html>"""


def _static(name: str) -> str:
    return resources.files("hipexo.console").joinpath("static", name).read_text("utf-8")


@cache
def render(replay: bool = False) -> str:
    """The page, with its scripts and styles inlined."""
    html = _static("index.html")
    parts = {
        "{{UPLOT_CSS}}": _static("vendor/uPlot.min.css"),
        "{{CONSOLE_CSS}}": _static("console.css"),
        "{{UPLOT_JS}}": _static("vendor/uPlot.iife.min.js"),
        "{{CONSOLE_JS}}": _static("console.js"),
        "{{CONFIG}}": (f'{{"replay": {str(replay).lower()}, "window_s": {CONSOLE_WINDOW_S}, '
                       f'"fuse_n": {SOFTWARE_FUSE_N}}}'),  # fmt: skip
    }
    for key, text in parts.items():
        html = html.replace(key, text)
    return html
