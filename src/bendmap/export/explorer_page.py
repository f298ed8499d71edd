"""HTML and CSS of the interactive explorer pages, their slider ranges and the filling of a
template: :mod:`bendmap.export.explorer` (a single-section map) and
:mod:`bendmap.export.explorer_sections` (a multi-section map) fill in the map's tables and the
scripts (:mod:`bendmap.export.explorer_script`, :mod:`bendmap.export.explorer_sections_script`)."""

from __future__ import annotations

import html
import json
import math
import re
from typing import Any

import numpy as np

from bendmap.errors import DataError
from bendmap.naming import unit_names

__all__ = ["PAGE_TEMPLATE", "SECTIONS_TEMPLATE", "STYLE", "page_from_data", "slider_ranges"]


def slider_ranges(statics_map: Any, n: int, direction: str) -> dict[str, float]:
    """Slider ranges of an n-unit robot on one branch: the T_l levels every unit has [gf],
    T_s from 0 to past the largest stop tension [gf], target angles around the feasible ones."""
    ums = [statics_map.unit_map(n, u, direction) for u in unit_names(n)]
    tl_lo = max(float(um.levels_g[0]) for um in ums)
    tl_hi = min(float(um.levels_g[-1]) for um in ums)
    if not tl_lo < tl_hi:
        raise DataError(f"explore: the units of n_units={n} ({direction}) share no T_l range "
                        f"([{tl_lo:g}, {tl_hi:g}] g)")
    ts_stop = max(float(np.max(um.ts_from_theta(um.theta_max_deg, um.levels_g, extrapolate=True)))
                  for um in ums)
    theta_hi = max(float(np.max(um.theta_max_deg)) for um in ums)
    theta_lo = min(0.0, *(float(np.min(um.theta_rest_deg)) for um in ums))
    return {"tl_lo_g": tl_lo, "tl_hi_g": tl_hi,
            "ts_hi_g": float(100.0 * math.ceil(1.1 * max(ts_stop, 1.0) / 100.0)),
            "theta_lo_deg": theta_lo, "theta_hi_deg": float(math.ceil(theta_hi + 1.0))}


def page_from_data(template: str, script: str, data: dict[str, Any]) -> str:
    """``template`` with the style, ``script`` and ``data`` (JSON, in a data block) filled in."""
    try:
        blob = json.dumps(data, allow_nan=False, separators=(",", ":"))
    except ValueError:
        raise DataError("explore: the map has non-finite table values") from None
    blob = blob.replace("<", "\\u003c")  # no "</script>" inside the data block
    fill = {"STYLE": STYLE, "SCRIPT": script, "TITLE": html.escape(data["source"]),
            "SHA": html.escape(data["source_sha256"][:12]),
            "VERSION": html.escape(data["bendmap_version"]), "DATA": blob}
    # one pass, so that a placeholder inside a value (a file name) is left alone
    return re.sub(r"__([A-Z]+)__", lambda m: fill[m.group(1)], template)

STYLE = """\
body { font: 15px/1.4 system-ui, sans-serif; margin: 1.5em; color: #222; max-width: 70em; }
h1 { font-size: 1.4em; margin: 0 0 .2em; }
.src { color: #666; font-size: .85em; margin: 0 0 1em; }
.wrap { display: flex; gap: 2em; flex-wrap: wrap; }
.controls { flex: 0 0 22em; }
.controls label { display: block; margin: .6em 0 .1em; }
.controls input[type=range] { width: 100%; }
.controls output { font-variant-numeric: tabular-nums; font-weight: 600; }
fieldset { border: 1px solid #ccc; margin: .8em 0; }
svg { flex: 1 1 28em; min-width: 20em; border: 1px solid #ddd; background: #fcfcfc; }
table { border-collapse: collapse; margin-top: 1em; font-variant-numeric: tabular-nums; }
th, td { border-bottom: 1px solid #ddd; padding: .25em .8em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
.bad { color: #b00; font-weight: 600; }
.ok { color: #060; }
#inverse-result { margin-top: .6em; min-height: 2.6em; }
#check-results { display: none; }
"""

#: The head of both pages: title, inline style, the body tag the scripts mark errors on.
_HEAD = """\
<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>bendmap explorer: __TITLE__</title>
<style>
__STYLE__</style>
</head>
<body data-errors="0">
"""

#: The end of both pages: the browser tests' result box, the map's data and the script.
_TAIL = """<pre id="check-results"></pre>
<script type="application/json" id="bendmap-data">__DATA__</script>
<script>
__SCRIPT__</script>
</body>
</html>
"""

PAGE_TEMPLATE = _HEAD + """\
<h1>bendmap explorer</h1>
<p class="src">Map: __TITLE__ (sweeps sha256 __SHA__), bendmap __VERSION__. Evaluated in the
page from the map's coefficients, with the arithmetic of the C export. Units: tensions in
gram-force (g), angles in degrees.</p>
<div class="wrap">
<div class="controls">
<label for="n">Robot size</label><select id="n"></select>
<label for="dir">Branch</label><select id="dir"></select>
<fieldset><legend>Mode</legend>
<label><input type="radio" name="mode" id="mode-forward" checked> forward: set T<sub>s</sub></label>
<label><input type="radio" name="mode" id="mode-inverse"> inverse: set a unit's target angle</label>
</fieldset>
<label for="tl">T<sub>l</sub> = <output id="tl-out"></output> g</label>
<input type="range" id="tl" step="any">
<label for="ts">T<sub>s</sub> = <output id="ts-out"></output> g</label>
<input type="range" id="ts" step="any">
<fieldset id="inverse-box" disabled><legend>Inverse</legend>
<label for="unit">Unit</label><select id="unit"></select>
<label for="theta">target &theta; = <output id="theta-out"></output> deg</label>
<input type="range" id="theta" step="any">
<div id="inverse-result"></div>
</fieldset>
</div>
<svg id="shape" role="img"
 aria-label="the robot's shape: insertion channel in grey, units distal to proximal, tip in red"></svg>
</div>
<table><thead><tr><th>unit</th><th>&theta; [deg]</th><th>regime</th><th>T<sub>s</sub> at onset [g]</th>
<th>T<sub>s</sub> at stop [g]</th></tr></thead><tbody id="units"></tbody></table>
""" + _TAIL

SECTIONS_TEMPLATE = _HEAD + """\
<h1>bendmap explorer: a multi-section robot</h1>
<p class="src">Map: __TITLE__ (sweeps sha256 __SHA__), bendmap __VERSION__. Evaluated in the
page from every section's coefficients, with the arithmetic of the C export, composed as
<code>SectionsMap.forward</code> does: each joint's equivalent tendon pair from the
capstan-propagated tensions of every section whose tendons pass it, then its section's unit map.
Units: tensions in gram-force (g), angles in degrees. Sections are listed distal first.</p>
<p class="src">Inverse mode: a target bend (the sum of its units' angles) and T<sub>l</sub>
per section give every section's T<sub>s</sub>, solved together in the page as
<code>SectionsMap.ts_from_section_bend</code> does (bends within 1e-5 deg), or say that no
T<sub>s</sub> reaches them.</p>
<div class="wrap">
<div class="controls">
<fieldset><legend>Mode</legend>
<label><input type="radio" name="mode" id="mode-forward" checked> forward: set T<sub>s</sub> per
section</label>
<label><input type="radio" name="mode" id="mode-inverse"> inverse: set a target bend per section</label>
</fieldset>
<div id="inverse-result"></div>
<div id="sections"></div>
</div>
<svg id="shape" role="img"
 aria-label="the robot's shape: insertion channel in grey, sections in colour, tip in red"></svg>
</div>
<table><thead><tr><th>section</th><th>T<sub>l</sub> [g]</th><th>T<sub>s</sub> [g]</th>
<th>bend [deg]</th></tr></thead><tbody id="bends"></tbody></table>
<table><thead><tr><th>unit</th><th>&theta; [deg]</th><th>regime</th>
<th>equivalent T<sub>l</sub> [g]</th><th>equivalent T<sub>s</sub> [g]</th></tr></thead>
<tbody id="units"></tbody></table>
""" + _TAIL
