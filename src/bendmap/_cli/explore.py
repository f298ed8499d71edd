"""``bendmap explore [MAP.json] -o explore.html``: the interactive explorer page of a map.

Where ``MAP.json`` is left out, the map of the embedded reference data
(:func:`bendmap.reference.reference_map`) is used. See :mod:`bendmap.export.explorer`.
"""

from __future__ import annotations

import argparse
from typing import Any

__all__ = ["register"]


def register(subparsers: Any) -> None:
    """Add the ``explore`` parser."""
    p = subparsers.add_parser(
        "explore", help="write an interactive HTML page of a statics or multi-section map (sliders, shape)",
        description="One self-contained HTML page (no network) that evaluates the map in the "
        "browser, with the C export's arithmetic: sliders for T_l and T_s [g] draw the "
        "robot's shape and list every unit's angle [deg], regime and feasibility; the inverse "
        "mode shows the T_s [g] that bends a chosen unit to a target angle. A multi-section map "
        "gets a (T_l, T_s) slider pair per section, and an inverse mode: a target bend [deg] "
        "per section gives every section's T_s [g].")
    p.add_argument("map", nargs="?", metavar="MAP.json",
                   help="a statics map or a multi-section map (default: the map of the "
                   "embedded reference data)")
    p.add_argument("-o", "--out", default="explore.html", metavar="FILE.html",
                   help="the page to write (default explore.html)")
    p.set_defaults(func=cmd_explore)


def cmd_explore(args: argparse.Namespace) -> int:
    from bendmap.export.explorer import write_explorer

    if args.map is None:
        from bendmap.reference import reference_map

        smap: Any = reference_map()
    else:  # any map file: a statics map or a multi-section map
        from bendmap.statics.io_sections import load_any_map

        smap = load_any_map(args.map)
    path = write_explorer(smap, args.out)
    print(f"wrote {path}")
    return 0
