"""Headless Chromium for the page tests (Debian's chromium): ``BROWSER`` (None when absent),
``needs_browser`` (a skip marker naming the reason), ``chromium(tmp_path, *args)`` and
``page_check(page, tmp_path, query)`` (an explorer page's ``#check=JSON`` results)."""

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
