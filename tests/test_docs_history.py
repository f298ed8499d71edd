"""The long docs pages and their history files: each page links its history, each history file
links back, and every relative Markdown link in them resolves."""

import re
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
PAGES = ("multisection", "studies", "twin", "planning")
LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")


@pytest.mark.parametrize("name", PAGES)
def test_page_and_history_link_each_other(name):
    page = (DOCS / f"{name}.md").read_text(encoding="utf-8")
    history = (DOCS / "history" / f"{name}.md").read_text(encoding="utf-8")
    assert f"](history/{name}.md)" in page.split("## History", 1)[1]
    assert history.startswith(f"# History of docs/{name}.md\n")
    assert f"](../{name}.md)" in history


@pytest.mark.parametrize("path", [f"{n}.md" for n in PAGES] + [f"history/{n}.md" for n in PAGES])
def test_relative_links_resolve(path):
    doc = DOCS / path
    for target in LINK.findall(doc.read_text(encoding="utf-8")):
        if "://" in target:
            continue
        assert (doc.parent / target).exists(), f"{path}: link to {target} does not resolve"
