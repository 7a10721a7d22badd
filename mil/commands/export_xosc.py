"""`mil export-xosc`: scenarios as ASAM OpenSCENARIO 1.2 (.xosc) + OpenDRIVE (.xodr)."""
from __future__ import annotations

HELP = "export scenarios as ASAM OpenSCENARIO 1.2 (.xosc) with an OpenDRIVE road (.xodr)"


def add_arguments(parser) -> None:
    parser.add_argument("patterns", nargs="+", metavar="SCENARIO",
                        help="scenario files, folders or glob patterns")
    parser.add_argument("--out", metavar="DIR", required=True, help="output folder")


def run(args) -> int:
    import importlib.util

    from mil.errors import InputError

    if importlib.util.find_spec("scenariogeneration") is None:
        raise InputError("needs the scenariogeneration package: pip install -e '.[xosc]' "
                         "(or pip install scenariogeneration)")
    from mil.export.xosc import export_scenarios

    written = export_scenarios(args.patterns, args.out)
    for paths in written:
        print("  ".join(str(p) for p in paths))
    print(f"{len(written)} scenarios exported to {args.out}")
    return 0
