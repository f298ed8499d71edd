"""The explorer page builder in plain Python: structure, embedded tables, no network."""

from __future__ import annotations

import dataclasses
import json
import re

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.export.explorer import (
    EXPLORER_FORMAT,
    explorer_data_from_map,
    explorer_html_from_map,
    write_explorer,
)
from bendmap.export.tables import c_tables_from_map
from bendmap.geometry import UnitGeometry
from bendmap.reference import reference_map


@pytest.fixture(scope="module")
def smap():
    return reference_map()


def _data_of(page: str) -> dict:
    blocks = re.findall(r'<script type="application/json" id="bendmap-data">(.*?)</script>', page,
                        re.S)
    assert len(blocks) == 1
    return json.loads(blocks[0])


def test_page_embeds_the_c_tables_exactly(smap):
    page = explorer_html_from_map(smap)
    data = _data_of(page)
    assert data["format"] == EXPLORER_FORMAT
    t = c_tables_from_map(smap)
    for name in t.__dataclass_fields__:  # JSON floats round-trip: bit for bit the C tables
        np.testing.assert_array_equal(np.asarray(data["tables"][name]), getattr(t, name))
    assert data["tables"]["nc"] == t.nc
    assert data["sizes"] == [1, 2, 3]
    assert data["units"]["3"] == ["distal", "middle", "proximal"]
    assert data["directions"]["2"] == ["bend", "release"]
    assert data["unit_height_mm"] == 17.5


def test_page_is_self_contained(smap):
    page = explorer_html_from_map(smap)
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    assert not re.search(r"https?://|//cdn|<link|\bsrc=|@import|url\(", page, re.I)
    assert page.count("<script") == 2 and page.count("</script>") == 2
    for element in ('id="tl"', 'id="ts"', 'id="theta"', 'id="mode-inverse"', 'id="shape"',
                    'id="check-results"', "window.bendmap"):
        assert element in page, element
    assert not re.search(r"__[A-Z]+__", page)  # every placeholder filled
    # gram-force is written g, as everywhere (docs/cli.md); never gf in what the page shows
    assert not re.search(r"\bgf\b", re.sub(r"<script.*?</script>", "", page, flags=re.S))
    assert '" g</b>' in page and " gf<" not in page


def test_ranges_follow_the_map(smap):
    r = explorer_data_from_map(smap)["ranges"]
    um = smap.unit_map(3, "middle")
    assert r["3"]["bend"]["tl_lo_g"] == um.levels_g[0] and r["3"]["bend"]["tl_hi_g"] == um.levels_g[-1]
    top = max(float(smap.unit_map(3, u).ts_from_theta(smap.unit_map(3, u).theta_max_deg[-1],
                                                       um.levels_g[-1], extrapolate=True))
              for u in ("distal", "middle", "proximal"))
    assert top < r["3"]["bend"]["ts_hi_g"] <= 1.1 * top + 100.0  # the slider passes every stop
    assert r["3"]["bend"]["theta_hi_deg"] > max(
        float(np.max(smap.unit_map(3, u).theta_max_deg)) for u in ("distal", "middle", "proximal"))


def test_hostile_source_name_cannot_break_the_page(smap):
    bad = dataclasses.replace(smap, source="</script><b>x__DATA__")
    page = explorer_html_from_map(bad)
    assert page.count("</script>") == 2
    assert "&lt;/script&gt;&lt;b&gt;x__DATA__" in page  # escaped in the text, not filled in
    assert _data_of(page)["source"] == "</script><b>x__DATA__"


def test_unit_geometry_and_colours(smap):
    from bendmap.viz.sweeps import UNIT_COLOURS

    data = explorer_data_from_map(smap, unit=UnitGeometry(height_mm=20.0))
    assert data["unit_height_mm"] == 20.0
    assert data["unit_colours"]["3"] == [UNIT_COLOURS[u] for u in ("distal", "middle", "proximal")]


def test_write_explorer(smap, tmp_path):
    path = write_explorer(smap, tmp_path / "e.html")
    assert path.read_text(encoding="utf-8") == explorer_html_from_map(smap)
    with pytest.raises(DataError, match=r"explore: .* is a folder; give the page's file name"):
        write_explorer(smap, tmp_path)


def test_sections_map_refused():
    with pytest.raises(DataError, match="explorer takes a statics map or a multi-section map; got object"):
        explorer_data_from_map(object())
