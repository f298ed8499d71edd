"""``bendmap export [MAP.json] -o DIR [--table]``: the statics map as C99 source."""

from __future__ import annotations

import argparse
from typing import Any

from bendmap._cli._common import add_map, add_out, statics_map_from_arg


def register_export(sub: Any) -> None:
    """Add the ``export`` subcommand."""
    p = sub.add_parser("export", help="write the statics map as C99 source for a controller",
                       description="Write <prefix>_map.h and <prefix>_map.c (inverse, forward, "
                       "feasibility; static tables, no dynamic memory) and, with --table, "
                       "<prefix>_table.c (dense lookup table of the inverse with its error bound). "
                       "Without MAP.json the map of the embedded reference data is used.")
    add_map(p)
    add_out(p, "DIR", "output folder of the C source", required=True, old=("--c",))
    p.add_argument("--table", action="store_true", help="also write the dense lookup table")
    p.add_argument("--table-points", type=int, default=1024,
                   metavar="K", help="angles per T_l level in the table (default 1024)")
    p.add_argument("--prefix", default="bendmap", metavar="NAME",
                   help="C identifier prefix (default bendmap)")
    p.set_defaults(func=_export)


def _export(args: argparse.Namespace) -> int:
    from bendmap.export.tables import write_c

    smap = statics_map_from_arg(args.map or None)
    paths = write_c(smap, args.out, prefix=args.prefix, table=args.table,
                    table_points=args.table_points)
    print(f"wrote {paths.header}")
    print(f"wrote {paths.source}")
    if paths.table is not None and paths.table_bound_g is not None:
        print(f"wrote {paths.table}: interpolation error bound {max(paths.table_bound_g):.4g} g "
              f"({args.table_points} angles per level)")
    return 0
