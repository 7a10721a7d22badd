"""`mil build [--out DIR] [--force]`: build the plant, predictor and controller FMUs."""
from __future__ import annotations

HELP = "build the plant, predictor and controller FMUs (cached by content hash)"


def add_arguments(parser) -> None:
    parser.add_argument("--out", metavar="DIR", default=None,
                        help="output folder (default: build/fmus/ in the repository)")
    parser.add_argument("--force", action="store_true",
                        help="rebuild even when the content hash is unchanged")
    parser.add_argument("--predictor-resources", metavar="DIR", default=None,
                        help="folder with the predictor's weights.npz + meta.json "
                             "(default: fmus/predictor/resources/)")


def run(args) -> int:
    from fmus.build import build_all_results
    from mil.errors import InputError

    try:
        results = build_all_results(args.out, force=args.force,
                                    predictor_resources=args.predictor_resources)
    except FileNotFoundError as exc:
        raise InputError(str(exc)) from None
    for r in results:
        what = "built " if r.rebuilt else "reused"
        print(f"{what} {r.name:<10} {r.path}  (sha256 {r.digest[:12]})")
    return 0
