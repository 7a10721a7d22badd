"""`mil build [--native] [--out DIR] [--force] [--fmu FOLDER ...]`: build the plant,
predictor, controller and driver FMUs (Python ones with pythonfmu, or native C ones with
--native), and your own (docs/extending.md)."""
from __future__ import annotations

from pathlib import Path

from fmus.build import build_all_results
from mil.errors import InputError, printable

HELP = ("build the plant, predictor, controller and driver FMUs (and your own, --fmu), "
        "cached by content hash; prints each file's SHA-256")


def add_arguments(parser) -> None:
    """The options of `mil build`."""
    parser.add_argument("--out", metavar="DIR", default=None,
                        help="output folder (default: build/fmus/ in the repository, "
                             "build/fmus-native/ with --native)")
    parser.add_argument("--native", action="store_true",
                        help="build the native (C, no Python at run time) FMUs with the "
                             "system C compiler (docs/fmus.md)")
    parser.add_argument("--force", action="store_true",
                        help="rebuild even when the content hash is unchanged")
    parser.add_argument("--predictor-resources", metavar="DIR", default=None,
                        help="folder with the predictor's weights.npz + meta.json "
                             "(default: fmus/predictor/resources/)")
    parser.add_argument("--fmu", action="append", metavar="FOLDER", default=[],
                        help="also build the FMU of this folder (<name>/<name>_fmu.py, "
                             "docs/extending.md); repeatable")


def check_predictor_resources(folder_arg: str) -> None:
    """The weights must load (numeric arrays of the right shapes, valid meta.json) before
    anything is built: a bad folder is exit 2 naming it, and nothing is written."""
    from fmus.predictor.predictor_core import LstmPredictor  # numpy: only when checking

    folder = Path(folder_arg)
    if not folder.is_dir():
        raise InputError("not a folder (expected one with weights.npz + meta.json)",
                         file=str(folder), field="--predictor-resources")
    try:
        LstmPredictor.load(folder)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputError(f"unusable predictor weights: {printable(exc, 300)}",
                         file=str(folder), field="--predictor-resources") from None


def run(args) -> int:
    """Build (or reuse) the FMUs and print each one's path and SHA-256; the exit code."""
    if args.predictor_resources:
        check_predictor_resources(args.predictor_resources)
    try:
        if args.native:
            from fmus.native.build import NativeBuildError, build_native_all

            try:
                results = build_native_all(args.out, force=args.force,
                                           predictor_resources=args.predictor_resources)
            except NativeBuildError as exc:
                raise InputError(str(exc), field="--native") from None
        else:
            results = build_all_results(args.out, force=args.force,
                                        predictor_resources=args.predictor_resources,
                                        folders=args.fmu)
    except FileNotFoundError as exc:
        raise InputError(str(exc)) from None
    for r in results:
        what = "built " if r.rebuilt else "reused"
        print(f"{what} {r.name:<10} {r.path}  sha256 {r.sha256}")
    return 0
