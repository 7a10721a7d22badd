"""The ``mil`` command. Thin: each subcommand is one library call.

Subcommands live in ``mil/commands/<name>.py``; each module defines ``HELP`` (one line),
``add_arguments(parser)`` and ``run(args) -> int``. Heavy imports (torch, casadi, fmpy)
happen inside ``run`` so that ``mil --help`` stays fast.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from mil.errors import EXIT_BAD_INPUT, EXIT_INTERRUPTED, MilError, printable

COMMANDS = ("synth", "extract", "build", "run", "train", "evaluate", "falsify", "export-xosc")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mil", description=__doc__.splitlines()[0])
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f"mil.commands.{name.replace('-', '_')}")
        p = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except MilError as exc:
        if args.debug:
            raise
        print(f"mil {args.command}: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print(f"mil {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as exc:  # a file missing or unreadable, a disk full, a folder read-only
        if args.debug:
            raise
        print(f"mil {args.command}: error: {printable(exc, 600)}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
