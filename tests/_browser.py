"""Headless Chromium for the page tests (Debian's chromium): ``BROWSER`` (None when absent),
``needs_browser`` (a skip marker naming the reason), ``chromium(tmp_path, *args)`` and
``page_check(page, tmp_path, query)`` (an explorer page's ``#check=JSON`` results); and
node for a page's model without the page: ``NODE``, ``needs_node``, ``node_model``."""

from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
import urllib.parse

import pytest

BROWSER = next((b for b in ("chromium", "chromium-browser") if shutil.which(b)), None)
needs_browser = pytest.mark.skipif(
    BROWSER is None, reason="chromium not installed (apt-get install -y chromium); "
    "the browser test needs a headless browser")

NODE = shutil.which("node")
needs_node = pytest.mark.skipif(NODE is None, reason="node not installed; the script test "
                                "needs a JavaScript engine")

FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--virtual-time-budget=10000", "--hide-scrollbars")


def chromium(tmp_path, *args) -> subprocess.CompletedProcess:
    """Run the browser with a fresh profile in ``tmp_path``; raises when it fails."""
    cmd = [BROWSER, *FLAGS, f"--user-data-dir={tmp_path / 'profile'}", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=True,
                          cwd=tmp_path)


def page_check(page, tmp_path, query) -> tuple:
    """``(results, dom)``: the explorer page ``page`` driven by ``#check=JSON`` (``query``),
    after asserting that it ran without a script error."""
    url = page.resolve().as_uri() + "#check=" + urllib.parse.quote(json.dumps(query))
    dom = chromium(tmp_path, "--dump-dom", url).stdout
    body = re.search(r"<body[^>]*>", dom).group(0)
    assert 'data-errors="0"' in body and 'data-check="done"' in body, body
    text = re.search(r'<pre id="check-results">(.*?)</pre>', dom, re.S).group(1)
    return json.loads(html.unescape(text)), dom


def node_model(model: str, data: dict, expression: str, args: dict) -> object:
    """The value (as JSON) of the JS ``expression`` inside a page's model script ``model``
    (its closure, opened by the script and closed here), run by node with ``data`` as the
    page's embedded JSON and every entry of ``args`` a constant."""
    consts = "".join(f"const {k} = {json.dumps(v)};\n" for k, v in args.items())
    js = ("globalThis.document = {getElementById: () => ({textContent: "
          + json.dumps(json.dumps(data)) + "})};\n" + model + consts
          + f"console.log(JSON.stringify({expression}));\n}})();\n")
    out = subprocess.run([NODE, "-"], input=js, capture_output=True, text=True, timeout=120,
                         check=True)
    return json.loads(out.stdout)
